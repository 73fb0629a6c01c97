#!/usr/bin/env python3
"""Wheel-rig sweeps: runs per second through roverfmu.sweep on Dask (issue 13, item 2).

Cases, in one process, interleaved, ``--repeats`` times (medians, min-max):

* ``dask 2 workers`` / ``dask 1 worker``: ``roverfmu.sweep.run`` on a WARM
  LocalCluster (started once, untimed; its workers already hold their
  Model from a warm-up sweep) of 2 resp. 1 worker processes with 1 thread
  each: a soil x slip sweep of ``--runs`` runs, initialize-only (the rig's
  steady outputs right after initialization, 3 metrics), default chunking.
  The wall time includes expanding the spec, sending the chunks, building
  the table; no output file.
* ``DP/W map``: the 16-soil x 50-slip map of
  tools/python/specs/wheel_rig_dpw_map.toml (800 runs, 50 of them snow_us
  'error' rows) on the warm 2-worker cluster; also with its Parquet file
  written (``+ parquet``), and once COLD (cluster start included).
* ``serial``: ``sweep.run(..., scheduler="serial")``: the same sweep in this
  process, no Dask.
* ``Model loop``: a plain loop of ``roverfmu.Model.initialize`` + reading 3
  outputs (no sweep machinery), and ``bare fmpy loop``: FMU2Slave reset /
  set / initialize / getReal, one instance: what the Python per run costs.
* ``fmpy.simulate_fmu``: the peer, one call per run (``--peer-runs`` runs:
  each call unzips the FMU, reads and validates the model description,
  instantiates, initializes and does one 10 ms step; the rig's outputs at
  t0 are its steady values, so the rows are the same numbers).

Timings are reported, never asserted. The machine is shared (2 cores):
quote ratios measured side by side, say it was loaded.

usage: .venv/bin/python tools/bench/sweep_bench.py [--repeats 5] [--runs 4000] [--peer-runs 40]
"""
from __future__ import annotations

import argparse
import contextlib
import io
import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
try:
    import roverfmu
except ImportError:  # the source tree, not pip-installed (workers inherit PYTHONPATH)
    sys.path.insert(0, str(ROOT / "tools" / "python"))
    os.environ["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(ROOT / "tools" / "python"), os.environ.get("PYTHONPATH")) if p)
    import roverfmu

from roverfmu import sweep as sw  # noqa: E402

SPEC = ROOT / "tools" / "python" / "specs" / "wheel_rig_dpw_map.toml"
METRICS = ["drawbar_pull_coefficient", "torque_coefficient", "sinkage"]
#: the scheduler's HTTP server on a free localhost port (as sweep.run's own LocalCluster)
LOCAL_HTTP = {"dashboard_address": "127.0.0.1:0"}


def big_spec(n_runs: int) -> sw.Spec:
    """soil x slip with about n_runs runs (the 16 library soils)."""
    spec = sw.load_spec(SPEC)
    spec.grid["cmd.slip"] = list(np.linspace(-0.5, 0.98, max(1, round(n_runs / 16))))
    return spec


def summary(xs: list[float]) -> str:
    return f"{statistics.median(xs):8.3f} s ({min(xs):.3f}-{max(xs):.3f})"


def model_loop(n: int) -> float:
    """Model.initialize + 3 outputs per run, n runs over soils x slips; wall time."""
    with roverfmu.Model("wheel_rig") as m:
        soils = [k for k in m.variables["soil.name"].items if k != "custom"]
        t0 = time.perf_counter()
        for i in range(n):
            try:
                m.initialize({"contact.model": "bekker_wong", "soil.name": soils[i % 16]},
                             {"cmd.slip": -0.5 + 1.48 * i / n}, outputs=METRICS)
            except roverfmu.FMUError:
                pass
        return time.perf_counter() - t0


def _quiet(*_args) -> None:
    """Logger of the peers' instances: the 50 snow_us refusals per sweep are expected."""


#: fmpy's C logger proxy keeps one process-wide pointer to the last Python
#: logger given to it: every callback struct handed to it lives as long as the
#: process (tests/conftest.py LogCapture explains why).
_KEPT_ALIVE: list = []


def _quiet_callbacks():
    import ctypes

    from fmpy import calloc, free
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                           fmi2CallbackLoggerTYPE)
    from fmpy.logging import addLoggerProxy

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(_quiet)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(ctypes.byref(cb))
    _KEPT_ALIVE.append(cb)
    return cb


def bare_loop(n: int) -> float:
    """FMU2Slave: reset, one setInteger, one setReal, initialize, one getReal; wall time."""
    import shutil
    import tempfile

    from fmpy import extract, read_model_description
    from fmpy.fmi1 import FMICallException
    from fmpy.fmi2 import FMU2Slave

    path = str(roverfmu.product_fmu("wheel_rig"))
    md = read_model_description(path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(path, unzipdir=tempfile.mkdtemp(prefix="sweep-bench-"))
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName="bench")
    s.instantiate(callbacks=_quiet_callbacks())
    ints = [vr["contact.model"], vr["soil.name"]]
    reals = [vr["cmd.slip"]]
    outs = [vr[x] for x in METRICS]
    t0 = time.perf_counter()
    for i in range(n):
        s.reset()
        s.setInteger(ints, [4, 1 + i % 16])
        s.setReal(reals, [-0.5 + 1.48 * i / n])
        s.setupExperiment(startTime=0.0)
        try:
            s.enterInitializationMode()
            s.exitInitializationMode()
            s.getReal(outs)
        except FMICallException:
            pass
    dt = time.perf_counter() - t0
    s.freeInstance()
    shutil.rmtree(d, ignore_errors=True)
    return dt


def simulate_fmu_runs(n: int) -> float:
    """fmpy.simulate_fmu once per run (defaults: validate, unzip, one 10 ms step); wall time."""
    from fmpy import simulate_fmu

    path = str(roverfmu.product_fmu("wheel_rig"))
    t0 = time.perf_counter()
    for i in range(n):
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # fmpy prints the expected snow_us refusals
                simulate_fmu(path, stop_time=0.01, output_interval=0.01, output=METRICS,
                             start_values={"contact.model": 4, "soil.name": 1 + i % 16,
                                           "cmd.slip": -0.5 + 1.48 * i / n})
        except Exception:  # snow_us: fmpy raises on the refused initialization
            pass
    return time.perf_counter() - t0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--runs", type=int, default=4000, help="runs of the runs/s sweep")
    ap.add_argument("--peer-runs", type=int, default=40, help="fmpy.simulate_fmu calls per repeat")
    a = ap.parse_args(argv)

    from distributed import Client, LocalCluster

    dpw = sw.load_spec(SPEC)
    big = big_spec(a.runs)
    n_big = len(sw.expand(big))
    n_map = len(sw.expand(dpw))
    load = os.getloadavg()

    t0 = time.perf_counter()
    cold = sw.run(dpw, progress=False)
    t_cold = time.perf_counter() - t0
    assert len(cold) == n_map

    times: dict[str, list[float]] = {}
    runs: dict[str, int] = {}

    def timed(name: str, n: int, fn) -> None:
        t = time.perf_counter()
        fn()
        times.setdefault(name, []).append(time.perf_counter() - t)
        runs[name] = n

    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"sweep-bench-{os.getpid()}.parquet"
    import dask

    # as sweep.run's own LocalCluster: no dashboard, no worker profiler
    with dask.config.set({"distributed.worker.profile.enabled": False}), \
            LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                         scheduler_kwargs=LOCAL_HTTP) as c2, \
            Client(c2) as cl2, \
            LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                         scheduler_kwargs=LOCAL_HTTP) as c1, \
            Client(c1) as cl1:
        for cl in (cl1, cl2):  # warm-up: every worker opens its Model
            sw.run(dpw, client=cl, progress=False)
        for _ in range(a.repeats):
            timed("dask 2 workers", n_big, lambda: sw.run(big, client=cl2, progress=False))
            timed("dask 1 worker", n_big, lambda: sw.run(big, client=cl1, progress=False))
            timed("serial (no Dask)", n_big, lambda: sw.run(big, scheduler="serial", progress=False))
            timed("DP/W map, dask 2 workers", n_map, lambda: sw.run(dpw, client=cl2, progress=False))
            timed("DP/W map, dask 2 workers + parquet", n_map,
                  lambda: sw.run(dpw, out, client=cl2, progress=False, overwrite=True))
            timed("DP/W map, dask 1 worker", n_map, lambda: sw.run(dpw, client=cl1, progress=False))
            timed("Model loop (no sweep)", n_big, lambda: model_loop(n_big))
            timed("bare fmpy loop", n_big, lambda: bare_loop(n_big))
            timed("fmpy.simulate_fmu per run", a.peer_runs, lambda: simulate_fmu_runs(a.peer_runs))
    out.unlink(missing_ok=True)

    print(f"wheel rig, Bekker-Wong, initialize-only runs; {os.cpu_count()} cores, load average "
          f"{load[0]:.1f} at the start (shared machine); {a.repeats} repeats, interleaved")
    print(f"{'case':38s} {'runs':>5s}  {'wall time: median (min-max)':30s} {'runs/s median (min-max)'}")
    for name, xs in times.items():
        n = runs[name]
        rps = [n / x for x in xs]
        print(f"{name:38s} {n:5d}  {summary(xs):30s} {statistics.median(rps):8.0f} ({min(rps):.0f}-{max(rps):.0f})")
    print(f"{'DP/W map, COLD (LocalCluster start)':38s} {n_map:5d}  {t_cold:8.3f} s (once)")
    s2 = statistics.median(times["dask 2 workers"])
    s1 = statistics.median(times["dask 1 worker"])
    peer = statistics.median([runs["fmpy.simulate_fmu per run"] / x for x in times["fmpy.simulate_fmu per run"]])
    print(f"scaling 1 -> 2 workers ({n_big} runs): x{s1 / s2:.2f} (median wall times)")
    print(f"dask 2 workers vs fmpy.simulate_fmu per run: x{(n_big / s2) / peer:.0f} runs/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
