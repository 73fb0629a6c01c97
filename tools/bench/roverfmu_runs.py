#!/usr/bin/env python3
"""Wheel-rig runs per second (issue 13): ``roverfmu.Model`` (one instance,
fmi2Reset between runs) against ``fmpy.simulate_fmu`` per run, side by side
in one process, interleaved, medians with min-max. Timings are reported,
never asserted.

A *run* is one point of the DP/W map: the wheel rig FMU with the
Bekker-Wong contact model on one library soil at one imposed slip, started
from its start values and taken one 10 ms communication step (initialization
solves the rig's equilibrium); the result is DP/W after the step. The
configurations cycle through the 16 library soils x 50 slips in [0, 0.9].
Soils that cannot carry the rig's default 100 N load (snow) fail at
initialization in every case alike; they are counted, not skipped.

Cases:

* ``simulate_fmu``: ``fmpy.simulate_fmu(fmu, start_values=..., stop_time=0.01,
  output_interval=0.01)`` per run, its defaults (validates and parses the
  modelDescription, unzips, instantiates, frees, deletes the directory).
* ``fmpy loop, reset``: one fmpy FMU2Slave on a directory extracted once,
  fmi2Reset between runs, values set one call per variable with fmpy's
  wrappers, every Real output read (the hand-written fast version).
* ``Model.run``: ``roverfmu.Model.run(0.01, 0.01, parameters, inputs)``, a
  DataFrame of every output per run.
* ``Model.initialize+step``: ``initialize`` then one ``step`` and
  ``outputs_now(["drawbar_pull_coefficient"])`` (no DataFrame).
* ``Model.initialize``: outputs at t = 0 only (the rig's equilibrium; a DP/W
  map needs no step).

Every case's DP/W is compared with simulate_fmu's for the same
configurations (printed: the largest difference).

Then one longer run, where the per-step cost shows: 1 s of the rig at 1 ms
steps (1000 steps), Pacejka, cmd.slip ramping 0 -> 0.5 (a table input),
every output recorded: ``simulate_fmu`` (input as fmpy's structured
array, linear interpolation as well) against ``Model.run``; both record 1001
rows; the last DP/W is compared.

usage: .venv/bin/python tools/bench/roverfmu_runs.py [--repeats 5] [--runs 400] [--simulate-runs 20]
"""
from __future__ import annotations

import argparse
import contextlib
import io
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
ROOT = Path(__file__).resolve().parents[2]
try:
    import roverfmu
except ImportError:  # not pip-installed: the source tree
    sys.path.insert(0, str(ROOT / "tools" / "python"))
    import roverfmu

import peers  # noqa: E402

STEP = 0.01
DPW = "drawbar_pull_coefficient"


def configurations(model: roverfmu.Model) -> list[tuple[str, float]]:
    soils = [s for s in model.variables["soil.name"].items if s != "custom"]
    slips = [0.9 * i / 49 for i in range(50)]
    return [(soil, slip) for slip in slips for soil in soils]


def case_simulate(path: Path, numbers: dict[str, int], configs) -> list[float]:
    from fmpy import simulate_fmu

    out = []
    for soil, slip in configs:
        try:
            r = simulate_fmu(str(path), start_values={"contact.model": numbers["bekker_wong"],
                                                      "soil.name": numbers[soil], "cmd.slip": slip},
                             stop_time=STEP, output_interval=STEP)
            out.append(float(r[DPW][-1]))
        except Exception:  # noqa: BLE001 - fmpy raises FMICallException or a bare Exception
            out.append(float("nan"))
    return out


class FmpyLoop:
    """The hand-written fast version: one FMU2Slave, fmi2Reset between runs."""

    def __init__(self, path: Path, model: roverfmu.Model):
        from fmpy import extract
        from fmpy.fmi2 import FMU2Slave

        md = model.model_description
        self.dir = extract(str(path), unzipdir=tempfile.mkdtemp(prefix="bench-rig-"))
        self.s = FMU2Slave(guid=md.guid, unzipDirectory=self.dir, modelIdentifier=model.identifier,
                           instanceName="bench")
        self.s.instantiate()
        self.vr = {n: v.value_reference for n, v in model.variables.items()}
        self.outs = [self.vr[n] for n in model.outputs]
        self.ix = model.outputs.index(DPW)

    def run(self, numbers: dict[str, int], configs) -> list[float]:
        from fmpy.fmi1 import FMICallException

        out = []
        s = self.s
        for soil, slip in configs:
            s.reset()
            s.setInteger([self.vr["contact.model"]], [numbers["bekker_wong"]])
            s.setInteger([self.vr["soil.name"]], [numbers[soil]])
            s.setReal([self.vr["cmd.slip"]], [slip])
            s.setupExperiment(startTime=0.0)
            try:
                s.enterInitializationMode()
                s.exitInitializationMode()
                s.doStep(0.0, STEP)
                out.append(s.getReal(self.outs)[self.ix])
            except FMICallException:
                out.append(float("nan"))
        return out

    def close(self):
        self.s.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def case_model_run(model: roverfmu.Model, configs) -> list[float]:
    out = []
    for soil, slip in configs:
        try:
            df = model.run(STEP, STEP, {"contact.model": "bekker_wong", "soil.name": soil}, {"cmd.slip": slip})
            out.append(float(df[DPW].iloc[-1]))
        except roverfmu.FMUError:
            out.append(float("nan"))
    return out


def case_model_init(model: roverfmu.Model, configs, step: bool) -> list[float]:
    """``initialize`` per run, then (``step``) one ``step`` and ``outputs_now``."""
    out = []
    for soil, slip in configs:
        try:
            r = model.initialize({"contact.model": "bekker_wong", "soil.name": soil}, {"cmd.slip": slip},
                                 outputs=[DPW])
            if step:
                model.step(STEP)
                r = model.outputs_now([DPW])
            out.append(r[DPW])
        except roverfmu.FMUError:
            out.append(float("nan"))
    return out


def largest_difference(a: list[float], b: list[float]) -> str:
    import math

    pairs = [(x, y) for x, y in zip(a, b)]
    if any(math.isnan(x) != math.isnan(y) for x, y in pairs):
        return "DIFFERENT failures"
    d = max((abs(x - y) for x, y in pairs if not math.isnan(x)), default=0.0)
    return f"max |DP/W - simulate_fmu's| = {d:.1e}"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--runs", type=int, default=400, help="runs per repeat of the fast cases")
    ap.add_argument("--simulate-runs", type=int, default=20, help="runs per repeat of simulate_fmu")
    args = ap.parse_args(argv)

    path = roverfmu.product_fmu("wheel_rig")
    model = roverfmu.Model(path)
    numbers = dict(model.variables["soil.name"].items, **model.variables["contact.model"].items)
    configs = configurations(model)
    loop = FmpyLoop(path, model)
    print(peers.machine())
    print(f"wheel_rig, Bekker-Wong, {len(configs)} configurations (16 soils x 50 slips) cycled; one 10 ms step per run")

    cases = {
        "fmpy.simulate_fmu per run": (lambda c: case_simulate(path, numbers, c), args.simulate_runs),
        "fmpy loop, one instance, reset": (lambda c: loop.run(numbers, c), args.runs),
        "roverfmu Model.run (DataFrame)": (lambda c: case_model_run(model, c), args.runs),
        "roverfmu Model.initialize+step": (lambda c: case_model_init(model, c, True), args.runs),
        "roverfmu Model.initialize only": (lambda c: case_model_init(model, c, False), args.runs),
    }
    rates: dict[str, list[float]] = {k: [] for k in cases}
    failed: dict[str, int] = {}
    offset = 0
    check = configs[: args.simulate_runs]
    with contextlib.redirect_stdout(io.StringIO()):
        reference = case_simulate(path, numbers, check)
        agree = {k: largest_difference(fn(check), reference) for k, (fn, _) in cases.items()}
    for _ in range(args.repeats):
        for name, (fn, n) in cases.items():
            chunk = [configs[(offset + i) % len(configs)] for i in range(n)]
            with contextlib.redirect_stdout(io.StringIO()):  # fmpy prints the FMU's refusals (snow) to stdout
                t0 = time.perf_counter()
                res = fn(chunk)
                dt = time.perf_counter() - t0
            rates[name].append(n / dt)
            failed[name] = failed.get(name, 0) + sum(1 for x in res if x != x)
        offset += args.runs
    base = sorted(rates["fmpy.simulate_fmu per run"])[len(rates["fmpy.simulate_fmu per run"]) // 2]
    print(f"{'case':34s} {'runs/s median (min-max)':>28s} {'x simulate_fmu':>15s}  failed runs  agreement")
    for name in cases:
        med = sorted(rates[name])[len(rates[name]) // 2]
        print(f"{name:34s} {peers.summary(rates[name]):>28s} {med / base:15.1f}  {failed[name]:>11d}  {agree[name]}")
    print(f"{args.repeats} repeats, interleaved; runs counted include the failed ones (snow: no equilibrium under 100 N)")
    long_run(path, numbers, model, args.repeats)
    loop.close()
    model.close()
    return 0


def long_run(path: Path, numbers: dict[str, int], model: roverfmu.Model, repeats: int) -> None:
    import numpy as np
    from fmpy import simulate_fmu

    h, stop = 0.001, 1.0
    table = (np.array([0.0, 1.0]), np.array([0.0, 0.5]))
    signal = np.array(list(zip(*table)), dtype=[("time", np.float64), ("cmd.slip", np.float64)])
    times: dict[str, list[float]] = {"fmpy.simulate_fmu": [], "roverfmu Model.run": []}
    last: dict[str, float] = {}
    for _ in range(repeats):
        t0 = time.perf_counter()
        with contextlib.redirect_stdout(io.StringIO()):  # fmpy's "missing input" warnings, one per unset input
            r = simulate_fmu(str(path), start_values={"contact.model": numbers["pacejka"]}, input=signal,
                             stop_time=stop, step_size=h, output_interval=h)
        times["fmpy.simulate_fmu"].append(time.perf_counter() - t0)
        last["fmpy.simulate_fmu"] = float(r[DPW][-1])
        t0 = time.perf_counter()
        df = model.run(stop, h, {"contact.model": "pacejka"}, {"cmd.slip": table})
        times["roverfmu Model.run"].append(time.perf_counter() - t0)
        last["roverfmu Model.run"] = float(df[DPW].iloc[-1])
        assert len(r) == len(df) == 1001, (len(r), len(df))
    print(f"\n1 s at 1 ms steps (1000 steps, every output recorded), Pacejka, slip ramp; {repeats} repeats")
    print(f"{'case':34s} {'ms per run median (min-max)':>28s}  us per step  last DP/W")
    for name, xs in times.items():
        ms = [x * 1e3 for x in xs]
        per_step = statistics.median(ms)  # ms per 1000 steps = us per step
        print(f"{name:34s} {peers.summary(ms, '{:.1f}'):>28s} {per_step:12.1f}  {last[name]:.15g}")


if __name__ == "__main__":
    sys.exit(main())
