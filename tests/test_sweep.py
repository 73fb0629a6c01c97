"""roverfmu.sweep (issue 13, item 2): sweeps on Dask, through the real wheel rig FMU.

Every check compares with a computation that does not use roverfmu: a bare
fmpy FMU2Slave loop written out here (value references from fmpy's reading
of the modelDescription, items from its SimpleType Enumerations), the FMU's
own log message captured with conftest's LogCapture, scipy.stats' CDFs for
the samplers. Dask runs are real: a LocalCluster, and a scheduler plus two
workers started as separate processes with distributed's command line.
"""
from __future__ import annotations

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy.fmi1 import FMICallException

from conftest import ROOT, LogCapture, fmu_path, open_fmu

try:
    import roverfmu
except ImportError:  # not pip-installed: the source tree (workers and subprocesses too)
    sys.path.insert(0, str(ROOT / "tools" / "python"))
    os.environ["PYTHONPATH"] = os.pathsep.join(
        p for p in (str(ROOT / "tools" / "python"), os.environ.get("PYTHONPATH")) if p)
    import roverfmu

from roverfmu import sweep as sw  # noqa: E402

RIG = fmu_path("wheel_rig")
SOILS = ["dry_sand", "lete_sand", "snow_us", "lunar_nominal"]  # snow_us cannot carry 100 N: error rows
SLIPS = [-0.3, 0.0, 0.2, 0.5, 0.9]
OUTS = {"dpw": "drawbar_pull_coefficient", "sinkage": "sinkage", "torque": "torque_coefficient"}


def map_spec(**kw) -> sw.Spec:
    """The soil x slip DP/W map (initialize only: the rig's steady values at t0)."""
    return sw.Spec(
        fmu=RIG,
        fixed={"contact.model": "bekker_wong", "rig.load": (100.0, "N")},
        grid={"soil.name": SOILS, "cmd.slip": SLIPS},
        metrics={name: sw.Final(out) for name, out in OUTS.items()},
        **kw,
    )


def items_of(opened, type_name: str) -> dict[str, int]:
    t = next(t for t in opened.md.typeDefinitions if t.name == type_name)
    return {i.name: int(i.value) for i in t.items}


def raw_map() -> list[dict]:
    """The same map with a bare fmpy loop: one instance, fmi2Reset between runs,
    switches set by the numbers of the modelDescription's Enumerations."""
    log = LogCapture()
    o = open_fmu("wheel_rig")
    soil_no = items_of(o, "Soil")
    bekker = items_of(o, "ContactModel")["bekker_wong"]
    s = o.slave(callbacks=log.callbacks)
    rows = []
    out_vr = [o.vr[v] for v in OUTS.values()]
    for soil in SOILS:
        for slip in SLIPS:
            s.reset()
            s.setInteger([o.vr["contact.model"], o.vr["soil.name"]], [bekker, soil_no[soil]])
            s.setReal([o.vr["rig.load"], o.vr["cmd.slip"]], [100.0, slip])
            s.setupExperiment(startTime=0.0)
            n_log = len(log.messages)
            try:
                s.enterInitializationMode()
                s.exitInitializationMode()
            except FMICallException as e:
                msgs = [m[2] for m in log.messages[n_log:] if m[0] >= 2]
                rows.append(dict(soil=soil, slip=slip, status={2: "discard"}.get(e.status, "error"),
                                 message=" | ".join(msgs), values=None))
                continue
            rows.append(dict(soil=soil, slip=slip, status="ok", message="", values=s.getReal(out_vr)))
    s.freeInstance()
    o.cleanup()
    return rows


def assert_table_is_raw(table: pd.DataFrame, raw: list[dict]) -> None:
    assert list(table["run"]) == list(range(len(raw)))
    for (_, row), ref in zip(table.iterrows(), raw):
        assert (row["soil.name"], row["cmd.slip"]) == (ref["soil"], ref["slip"])
        assert row["status"] == ref["status"], (row["run"], row["message"])
        assert row["message"] == ref["message"]
        if ref["values"] is None:
            assert all(np.isnan(row[f"metric.{m}"]) for m in OUTS)
        else:
            assert [row[f"metric.{m}"] for m in OUTS] == ref["values"], "bit-identical to the raw loop"


@pytest.fixture(scope="module")
def raw() -> list[dict]:
    return raw_map()


@pytest.fixture(scope="module")
def local_table(tmp_path_factory) -> pd.DataFrame:
    """scheduler=None: sw.run starts its own LocalCluster (a process per core, 1 thread each)."""
    out = tmp_path_factory.mktemp("sweep") / "map.parquet"
    return sw.run(map_spec(), out, chunk_size=3, progress=False)


def test_local_cluster_sweep_equals_a_raw_fmpy_loop_and_records_the_fmu_refusal(local_table, raw):
    assert_table_is_raw(local_table, raw)
    bad = local_table[local_table["status"] != "ok"]
    assert set(bad["soil.name"]) == {"snow_us"} and len(bad) == len(SLIPS)
    assert bad["message"].str.contains("cannot carry a load of 100 N").all()
    assert local_table.attrs["units"]["metric.sinkage"] == "m"
    assert local_table.attrs["units"]["rig.load"] == "N"
    assert set(local_table["contact.model"]) == {"bekker_wong"}
    assert local_table.attrs["workers"] == (os.cpu_count() or 1)


def test_table_file_round_trips_with_units(local_table, tmp_path):
    for name in ("t.parquet", "t.csv"):
        p = tmp_path / name
        sw.run(map_spec(), p, scheduler="serial", progress=False)
        back = sw.read_table(p)
        pd.testing.assert_frame_equal(back, local_table, check_dtype=False)
        assert back.attrs["units"] == local_table.attrs["units"]


def test_discard_during_a_step_is_recorded_with_the_fmu_message(tmp_path):
    """Load from the input ramped to 1e5 N: the soil gives way in a step (fmi2Discard)."""
    ramp = (np.array([0.0, 0.2]), np.array([100.0, 1e5]))
    spec = sw.Spec(
        fmu=RIG,
        fixed={"contact.model": "bekker_wong", "soil.name": "lete_sand", "rig.load_source": "input",
               "cmd.slip": 0.2},
        scenarios={"steady": {"cmd.load": 100.0}, "ramp": {"cmd.load": ramp}},
        stop_time=0.2,
        step_size=0.01,
        metrics={"sink_mean": sw.Mean("sinkage", window=(0.05, 0.2)), "travel": sw.Final("carriage_travel")},
    )
    table = sw.run(spec, scheduler="serial", progress=False)
    assert list(table["scenario"]) == ["steady", "ramp"]
    # the raw loop: the same ramp set before each step
    log = LogCapture()
    o = open_fmu("wheel_rig")
    s = o.slave(callbacks=log.callbacks)
    s.setInteger([o.vr["contact.model"], o.vr["soil.name"], o.vr["rig.load_source"]],
                 [items_of(o, "ContactModel")["bekker_wong"], items_of(o, "Soil")["lete_sand"],
                  items_of(o, "LoadSource")["input"]])
    s.setReal([o.vr["cmd.slip"], o.vr["cmd.load"]], [0.2, 100.0])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    t = np.arange(21) * 0.01
    with pytest.raises(FMICallException) as e:
        for k in range(20):
            s.setReal([o.vr["cmd.load"]], [float(np.interp(t[k], *ramp))])
            s.doStep(t[k], 0.01)
    assert e.value.status == 2
    s.freeInstance()
    o.cleanup()
    msgs = [m[2] for m in log.messages if m[0] >= 2]
    ramp_row = table.iloc[1]
    assert ramp_row["status"] == "discard"
    assert ramp_row["message"] == " | ".join(msgs)
    assert np.isnan(ramp_row["metric.sink_mean"])
    steady = table.iloc[0]
    assert steady["status"] == "ok"
    # carriage at the imposed speeds: travel = v * t (v from the rig's own output at t0)
    with roverfmu.Model(RIG) as m:
        f = m.run(0.2, 0.01, parameters={"contact.model": "bekker_wong", "soil.name": "lete_sand"},
                  inputs={"cmd.slip": 0.2}, outputs=["carriage_speed", "sinkage"])
    assert steady["metric.travel"] == pytest.approx(f["carriage_speed"].iloc[0] * 0.2, rel=1e-12)
    assert steady["metric.sink_mean"] == pytest.approx(f["sinkage"].iloc[5:].mean(), rel=1e-12)


KILLER = """
import os
import signal

_calls = 0


def dpw_or_die(frame):
    \"\"\"The final DP/W; SIGKILLs its own process at call $ROVERFMU_TEST_KILL_AT (if set).\"\"\"
    global _calls
    _calls += 1
    if _calls == int(os.environ.get("ROVERFMU_TEST_KILL_AT", "0")):
        os.kill(os.getpid(), signal.SIGKILL)
    return float(frame["drawbar_pull_coefficient"].iloc[-1])
"""


def test_resume_after_killing_the_sweep_gives_the_full_table(tmp_path, monkeypatch):
    """The CLI sweep SIGKILLs itself in its 100th run (a metric function does it,
    so the interruption is deterministic); checkpoints after every chunk of 8 hold
    runs 0-95; the resumed sweep runs only the rest and equals a full run."""
    (tmp_path / "killer_metric.py").write_text(KILLER)
    monkeypatch.syspath_prepend(str(tmp_path))
    spec_file = tmp_path / "slow.toml"
    spec_file.write_text(f"""
fmu = "{RIG}"
stop_time = 0.1
step_size = 0.01
[fixed]
"contact.model" = "bekker_wong"
[grid]
"soil.name" = ["dry_sand", "lete_sand", "lunar_nominal", "toyoura_sand"]
"cmd.slip" = {{ linspace = [0.0, 0.9, 60] }}
[metrics]
dpw = {{ func = "killer_metric:dpw_or_die", unit = "1" }}
travel = {{ output = "carriage_travel", stat = "max" }}
""")
    out = tmp_path / "slow.parquet"
    parts = tmp_path / "slow.parquet.parts"
    env = dict(os.environ, ROVERFMU_TEST_KILL_AT="100",
               PYTHONPATH=os.pathsep.join(p for p in (str(tmp_path), os.environ.get("PYTHONPATH")) if p))
    cmd = [sys.executable, "-m", "roverfmu.sweep", str(spec_file), "--out", str(out), "--scheduler", "serial",
           "--chunk-size", "8", "--checkpoint-every", "0", "--no-progress"]
    p = subprocess.run(cmd, env=env, capture_output=True, timeout=120)
    assert p.returncode == -signal.SIGKILL, p.stderr.decode()
    assert not out.exists()
    assert len(list(parts.glob("*.parquet"))) == 12  # chunks 0-11: runs 0-95
    resumed = sw.run(sw.load_spec(spec_file), out, scheduler="serial", progress=False)
    assert resumed.attrs["runs_resumed"] == 96
    full = sw.run(sw.load_spec(spec_file), tmp_path / "full.parquet", scheduler="serial", progress=False)
    assert full.attrs["runs_resumed"] == 0
    pd.testing.assert_frame_equal(resumed, full)
    assert (resumed["status"] == "ok").all() and not parts.exists()
    assert (resumed["metric.dpw"] > -1).all()
    # a finished table is not run again; another spec on it is refused
    again = sw.run(sw.load_spec(spec_file), out, scheduler="serial", progress=False)
    assert again.attrs["runs_resumed"] == 240
    other = sw.load_spec(spec_file)
    other.stop_time = 0.2
    with pytest.raises(sw.SpecError, match="holds another sweep: another spec"):
        sw.run(other, out, scheduler="serial", progress=False)


@pytest.fixture(scope="module")
def cli_cluster(tmp_path_factory):
    """A dask scheduler and two single-thread workers, each its own process
    (distributed's command line, as on a real cluster), sharing a scheduler file.
    Yields the scheduler address."""
    from distributed import Client

    sched_file = tmp_path_factory.mktemp("cluster") / "scheduler.json"
    dask = Path(sys.executable).with_name("dask")
    # allowed-failures 0: a task whose worker dies is KilledWorker at once (Dask's default
    # retries it 3 times first: the same path, slower to test)
    env = dict(os.environ, DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES="0")
    procs = [subprocess.Popen([str(dask), "scheduler", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(sched_file)],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)]
    address = None
    try:
        deadline = time.monotonic() + 60
        while address is None and time.monotonic() < deadline:  # the file appears before it is written
            try:
                address = json.loads(sched_file.read_text())["address"]
            except (FileNotFoundError, ValueError, KeyError):
                time.sleep(0.05)
        assert address, "the dask scheduler wrote no address within 60 s"
        for _ in range(2):
            procs.append(subprocess.Popen([str(dask), "worker", "--scheduler-file", str(sched_file),
                                           "--nworkers", "1", "--nthreads", "1", "--no-dashboard"],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        with Client(address, timeout=60) as client:
            client.wait_for_workers(2, timeout=60)
        yield address
    finally:
        for p in procs[::-1]:  # workers first (each closes its nanny'd worker), then the scheduler
            p.terminate()
        deadline = time.monotonic() + 8
        for p in procs:
            try:
                p.wait(timeout=max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:  # a nanny still closing its restarted worker
                p.kill()
                p.wait(timeout=10)


def test_scheduler_and_two_worker_processes_give_the_same_table(local_table, cli_cluster, tmp_path):
    from distributed import Client

    with Client(cli_cluster) as client:
        before = client.run(lambda: (sw.MODELS_CREATED, sw.RUNS_DONE))
        table = sw.run(map_spec(), tmp_path / "cluster.parquet", scheduler=cli_cluster, chunk_size=2, progress=False)
        after = client.run(lambda: (sw.MODELS_CREATED, sw.RUNS_DONE))
    pd.testing.assert_frame_equal(table, local_table)
    assert table.attrs["workers"] == 2 and len(after) == 2
    runs = {w: after[w][1] - before.get(w, (0, 0))[1] for w in after}
    assert sum(runs.values()) == len(SOILS) * len(SLIPS)
    # the workers that ran runs opened the FMU once each (cached Model, reset between runs)
    assert all(after[w][0] == 1 for w, n in runs.items() if n), after
    # 10 chunks on 2 idle workers: Dask gives both some (both took part)
    assert all(n > 0 for n in runs.values()), runs


def test_a_worker_that_dies_has_its_chunk_run_again(tmp_path, cli_cluster):
    """A metric that kills its worker process the first time it runs (marker
    file): the nanny restarts the worker, Dask re-runs the chunk, no row is lost."""
    marker = tmp_path / "crashed"

    def crash_once(frame: pd.DataFrame) -> float:
        if not marker.exists():
            marker.write_text(str(os.getpid()))
            os._exit(1)
        return float(frame["drawbar_pull_coefficient"].iloc[0])

    spec = map_spec()
    spec.metrics = {"dpw": sw.Final("drawbar_pull_coefficient"), "again": sw.Func(crash_once, unit="1")}
    table = sw.run(spec, scheduler=cli_cluster, chunk_size=5, progress=False)
    assert marker.exists()
    ok = table[table["status"] == "ok"]
    assert len(table) == len(SOILS) * len(SLIPS) and len(ok) == len(table) - len(SLIPS)
    assert (ok["metric.again"] == ok["metric.dpw"]).all()


def test_a_run_that_always_kills_its_worker_is_an_error_row(cli_cluster):
    """The chunk dies, its runs are re-run one a task, the run that kills its worker
    again is an 'error' row; the other runs of the chunk are ok."""
    def die_at_slip_09(frame: pd.DataFrame) -> float:
        if abs(frame["slip_ratio_drive_positive"].iloc[0] - 0.9) < 1e-9:
            os._exit(1)
        return float(frame["drawbar_pull_coefficient"].iloc[0])

    spec = map_spec()
    spec.grid = {"soil.name": ["lete_sand"], "cmd.slip": SLIPS}
    spec.metrics = {"dpw": sw.Func(die_at_slip_09, unit="1")}
    table = sw.run(spec, scheduler=cli_cluster, chunk_size=len(SLIPS), progress=False)
    assert list(table["status"]) == ["ok"] * (len(SLIPS) - 1) + ["error"]
    assert "the worker process died running this run" in table["message"].iloc[-1]


TOML_SPEC = f"""
fmu = "{RIG}"
stop_time = 0.05
step_size = 0.01
[fixed]
"contact.model" = "bekker_wong"
"rig.load" = [120.0, "N"]
[grid]
"soil.name" = ["lete_sand", "dry_sand"]
[samples]
n = 6
seed = 7
method = "lhs"
[samples.dists]
"soil.n" = {{ dist = "uniform", low = 0.7, high = 0.9 }}
"soil.cohesion" = {{ dist = "normal", mean = 1040.0, sd = 100.0 }}
"soil.kphi" = {{ dist = "lognormal", median = 1.5e6, sigma = 0.2 }}
"soil.friction_angle" = {{ dist = "truncnormal", mean = 0.49, sd = 0.05, low = 0.4, high = 0.55 }}
[scenarios.low]
"cmd.slip" = 0.1
[scenarios.ramp]
"cmd.slip" = {{ t = [0.0, 0.05], v = [0.1, 0.6] }}
[metrics]
dpw = {{ output = "drawbar_pull_coefficient", stat = "final" }}
sink_max = {{ output = "sinkage", stat = "max", window = [0.0, 0.05] }}
"""


def python_spec() -> sw.Spec:
    return sw.Spec(
        fmu=RIG,
        fixed={"contact.model": "bekker_wong", "rig.load": (120.0, "N")},
        grid={"soil.name": ["lete_sand", "dry_sand"]},
        samples=sw.Samples(n=6, seed=7, method="lhs", dists={
            "soil.n": sw.Uniform(0.7, 0.9),
            "soil.cohesion": sw.Normal(1040.0, 100.0),
            "soil.kphi": sw.LogNormal(1.5e6, 0.2),
            "soil.friction_angle": sw.TruncNormal(0.49, 0.05, 0.4, 0.55),
        }),
        scenarios={"low": {"cmd.slip": 0.1}, "ramp": {"cmd.slip": (np.array([0.0, 0.05]), np.array([0.1, 0.6]))}},
        stop_time=0.05,
        step_size=0.01,
        metrics={"dpw": sw.Final("drawbar_pull_coefficient"), "sink_max": sw.Max("sinkage", window=(0.0, 0.05))},
    )


def test_toml_spec_and_python_spec_give_the_same_runs_and_table():
    a = sw.run(sw.load_spec(TOML_SPEC), scheduler="serial", progress=False)
    b = sw.run(python_spec(), scheduler="serial", progress=False)
    pd.testing.assert_frame_equal(a, b)
    assert len(a) == 2 * 2 * 6
    assert list(a.columns[:4]) == ["run", "status", "message", "scenario"]
    # run order: scenario, then grid point, then sample; sample k is the same draw everywhere
    assert list(a["scenario"]) == ["low"] * 12 + ["ramp"] * 12
    assert list(a["soil.name"][:12]) == ["lete_sand"] * 6 + ["dry_sand"] * 6
    assert (a["soil.n"].to_numpy()[:6] == a["soil.n"].to_numpy()[6:12]).all()
    # soil.* parameters of a library soil are not read (custom only): every row the same,
    # so a wrong sample or grid column would still be caught by the frame equality above
    assert (a["status"] == "ok").all()


def _phi(z):
    """Standard normal CDF from math.erf (not the sampler's statistics.NormalDist)."""
    return 0.5 * (1.0 + np.vectorize(math.erf)(np.asarray(z) / math.sqrt(2.0)))


def _ks_statistic(x, cdf) -> float:
    """Kolmogorov-Smirnov D of the sample x against a CDF."""
    f = np.sort(cdf(np.asarray(x)))
    n = len(f)
    return float(max(np.max(np.arange(1, n + 1) / n - f), np.max(f - np.arange(n) / n)))


def test_samplers_follow_their_distributions_and_lhs_fills_every_stratum():
    n = 400
    a, b = (0.4 - 0.49) / 0.05, (0.55 - 0.49) / 0.05
    dists = {  # each with its CDF written out here
        "u": (sw.Uniform(2.0, 5.0), lambda x: (x - 2.0) / 3.0),
        "n": (sw.Normal(1.0, 0.5), lambda x: _phi((x - 1.0) / 0.5)),
        "ln": (sw.LogNormal(3.0, 0.4), lambda x: _phi(np.log(x / 3.0) / 0.4)),
        "tn": (sw.TruncNormal(0.49, 0.05, 0.4, 0.55),
               lambda x: (_phi((x - 0.49) / 0.05) - _phi(a)) / (_phi(b) - _phi(a))),
    }
    d_crit = 1.628 / math.sqrt(n)  # KS critical value, alpha = 0.01 (asymptotic)
    for method in ("random", "lhs"):
        draws = sw.Samples(n=n, seed=3, method=method, dists={k: d for k, (d, _) in dists.items()}).draw()
        again = sw.Samples(n=n, seed=3, method=method, dists={k: d for k, (d, _) in dists.items()}).draw()
        assert draws == again, "seeded: reproducible"
        for k, (_, cdf) in dists.items():
            x = np.array(draws[k])
            assert _ks_statistic(x, cdf) < d_crit, (method, k)
            if method == "lhs":  # exactly one point in each of the n equal-probability strata
                strata = np.floor(cdf(x) * n + 1e-9).astype(int)
                assert sorted(strata) == list(range(n)), k
    tn = np.array(sw.Samples(n=n, seed=1, dists={"x": sw.TruncNormal(0.0, 1.0, -0.5, 0.3)}).draw()["x"])
    assert tn.min() >= -0.5 and tn.max() <= 0.3
    picks = sw.Samples(n=3000, seed=1, dists={"s": sw.Choice(["a", "b", "c"])}).draw()["s"]
    counts = np.array([picks.count(c) for c in "abc"])
    assert np.sum((counts - 1000.0) ** 2 / 1000.0) < 9.21  # chi-square, 2 dof, alpha = 0.01


def test_spec_errors_name_the_field_and_what_is_allowed():
    with pytest.raises(roverfmu.ParameterError, match="soil.nmae"):
        sw.run(sw.Spec(fmu=RIG, grid={"soil.nmae": [1]}, metrics={"d": sw.Final("sinkage")}), scheduler="serial")
    with pytest.raises(sw.SpecError, match="dist = 'gamma', allowed"):
        sw.load_spec(f'fmu = "{RIG}"\n[samples]\nn = 2\n[samples.dists]\n"soil.n" = {{ dist = "gamma" }}\n')
    with pytest.raises(sw.SpecError, match="window needs a stop_time"):
        sw.expand(sw.Spec(fmu=RIG, metrics={"d": sw.Max("sinkage", window=(0, 1))}))
    # a typo in a fixed or grid value is refused at once, before any run
    with pytest.raises(roverfmu.ParameterError, match="fixed 'contact.model': .*'bekker' is not one of its items"):
        sw.run(sw.Spec(fmu=RIG, fixed={"contact.model": "bekker"}, grid={"cmd.slip": [0.1]},
                       metrics={"d": sw.Final("sinkage")}), scheduler="serial", progress=False)
    with pytest.raises(roverfmu.UnitError, match="grid 'rig.load'"):
        sw.expand(sw.Spec(fmu=RIG, grid={"rig.load": sw.Values([100.0], "kg")}, metrics={"d": sw.Final("sinkage")}))
    with pytest.raises(roverfmu.ParameterError, match="grid 'soil.friction_angle': .*outside the allowed range"):
        sw.expand(sw.Spec(fmu=RIG, grid={"soil.friction_angle": [0.5, 2.0]}, metrics={"d": sw.Final("sinkage")}))
    # a SAMPLED value outside the variable's range (a tail of the draw) is that run's error row
    spec = sw.Spec(fmu=RIG, fixed={"soil.name": "custom", "contact.model": "bekker_wong"},
                   samples=sw.Samples(n=8, seed=0, dists={"soil.friction_angle": sw.Normal(1.45, 0.1)}),
                   metrics={"d": sw.Final("sinkage")})
    t = sw.run(spec, scheduler="serial", progress=False)
    out_of_range = t["soil.friction_angle"] > 1.5
    assert 0 < out_of_range.sum() < len(t)
    assert (t["status"][out_of_range] == "error").all() and (t["status"][~out_of_range] == "ok").all()
    assert t["message"][out_of_range].str.contains("is outside the allowed range \\[0, 1.5\\]").all()


@pytest.mark.parametrize("name, n_runs", [("wheel_rig_dpw_map.toml", 16 * 50),
                                          ("wheel_rig_load_slip_monte_carlo.toml", 2 * 500)])
def test_committed_specs_expand_to_the_runs_their_comments_state(name, n_runs):
    runs = sw.expand(sw.load_spec(ROOT / "tools" / "python" / "specs" / name))
    assert len(runs) == n_runs
    if "monte_carlo" in name:  # common random numbers: both soils see the same 500 draws
        loads = [r["rig.load"] for r in runs]
        assert loads[:500] == loads[500:] and 50.0 <= min(loads) and max(loads) <= 150.0
    else:
        o = open_fmu("wheel_rig")  # the modelDescription's Soil enumeration, in item order, without custom
        soils = [k for k, _ in sorted(items_of(o, "Soil").items(), key=lambda kv: kv[1]) if k != "custom"]
        o.cleanup()
        assert len(soils) == 16 and [r["soil.name"] for r in runs[::50]] == soils


def test_a_run_that_raises_is_an_error_row_and_the_sweep_goes_on():
    def slip(t: float) -> float:
        if t > 0.02:
            raise ValueError("slip table ends at 0.02 s")
        return 0.2

    spec = sw.Spec(fmu=RIG, fixed={"contact.model": "bekker_wong", "soil.name": "lete_sand"},
                   scenarios={"short": {"cmd.slip": slip}, "constant": {"cmd.slip": 0.2}},
                   stop_time=0.05, metrics={"dpw": sw.Final("drawbar_pull_coefficient")})
    t = sw.run(spec, scheduler="serial", progress=False)
    assert list(t["status"]) == ["error", "ok"]
    assert "ValueError: slip table ends at 0.02 s" in t["message"][0]
    with roverfmu.Model(RIG) as m:
        f = m.run(0.05, parameters={"contact.model": "bekker_wong", "soil.name": "lete_sand"},
                  inputs={"cmd.slip": 0.2}, outputs=["drawbar_pull_coefficient"])
    assert t["metric.dpw"][1] == f["drawbar_pull_coefficient"].iloc[-1]


def test_resume_refuses_a_table_of_another_fmu_build(tmp_path):
    import shutil
    import zipfile

    fmu = tmp_path / "wheel_rig.fmu"
    shutil.copy(RIG, fmu)
    spec = sw.Spec(fmu=fmu, grid={"cmd.slip": [0.1, 0.2]}, metrics={"d": sw.Final("sinkage")})
    out = tmp_path / "t.parquet"
    sw.run(spec, out, scheduler="serial", progress=False)
    assert sw.run(spec, out, scheduler="serial", progress=False).attrs["runs_resumed"] == 2
    with zipfile.ZipFile(fmu, "a") as z:  # "rebuilt": same modelDescription (same GUID), other bytes
        z.comment = b"rebuilt"
    with pytest.raises(sw.SpecError, match="the FMU changed since this table was written"):
        sw.run(spec, out, scheduler="serial", progress=False)


def test_time_series_per_run_equal_model_runs_and_go_with_overwrite(tmp_path):
    spec = sw.Spec(fmu=RIG, fixed={"contact.model": "bekker_wong", "rig.load": 100.0},
                   grid={"soil.name": ["lete_sand", "snow_us"], "cmd.slip": [0.1, 0.4]},
                   stop_time=0.05, metrics={"dpw": sw.Final("drawbar_pull_coefficient")})
    out = tmp_path / "ts.parquet"
    table = sw.run(spec, out, scheduler="serial", progress=False, timeseries=True)
    ts = tmp_path / "ts.timeseries"
    assert sorted(p.name for p in ts.glob("*.parquet")) == ["run-0.parquet", "run-1.parquet"]  # snow_us: none
    with roverfmu.Model(RIG) as m:
        for k in (0, 1):
            ref = m.run(0.05, parameters={"contact.model": "bekker_wong", "rig.load": 100.0, "soil.name": "lete_sand"},
                        inputs={"cmd.slip": table["cmd.slip"][k]})
            got = pd.read_parquet(ts / f"run-{k}.parquet")
            pd.testing.assert_frame_equal(got, ref, check_like=False)
            assert got["drawbar_pull_coefficient"].iloc[-1] == table["metric.dpw"][k]
    spec.grid = {"soil.name": ["lete_sand"], "cmd.slip": [0.2]}
    sw.run(spec, out, scheduler="serial", progress=False, timeseries=True, overwrite=True)
    assert sorted(p.name for p in ts.glob("*.parquet")) == ["run-0.parquet"]
