"""The roverfmu package (tools/python) through the real product FMUs.

Every check compares with something computed independently of the package:
a bare fmpy FMU2Slave loop written out here (numbers from the FMU's
modelDescription.xml read with fmpy / ElementTree), math.radians for a display
unit, the FMU's own log message captured with conftest's LogCapture.
"""
from __future__ import annotations

import math
import os
import shutil
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import ALL_FMUS, ROOT, LogCapture, fmu_path, open_fmu

try:
    import roverfmu
except ImportError:  # not pip-installed: the source tree
    sys.path.insert(0, str(ROOT / "tools" / "python"))
    import roverfmu

RIG = fmu_path("wheel_rig")
OUTS = ["drawbar_pull_coefficient", "drive_torque", "sinkage", "normal_force", "carriage_travel"]


def items_of(opened, type_name: str) -> dict[str, int]:
    """Item name -> number of a SimpleType Enumeration, as fmpy reads the modelDescription."""
    t = next(t for t in opened.md.typeDefinitions if t.name == type_name)
    return {i.name: int(i.value) for i in t.items}


def raw_run(params: dict, slip, stop: float, h: float, outputs=OUTS, log=None) -> np.ndarray:
    """A bare fmpy loop: set the start values one by one, initialize, then
    per step set cmd.slip(t) and doStep from t = k*h. Rows: t = 0, h, ..."""
    o = open_fmu("wheel_rig")
    s = o.slave(callbacks=None if log is None else log.callbacks)
    try:
        for name, value in params.items():
            (s.setInteger if isinstance(value, int) else s.setReal)([o.vr[name]], [value])
        n = round(stop / h)
        s.setupExperiment(startTime=0.0, stopTime=stop)
        s.setReal([o.vr["cmd.slip"]], [slip(0.0)])
        s.enterInitializationMode()
        s.exitInitializationMode()
        vrs = [o.vr[x] for x in outputs]
        rows = [s.getReal(vrs)]
        for k in range(n):
            t = k * h
            s.setReal([o.vr["cmd.slip"]], [slip(t)])
            s.doStep(t, (k + 1) * h - t)
            rows.append(s.getReal(vrs))
        return np.array(rows)
    finally:
        s.freeInstance()
        o.cleanup()


@pytest.fixture(scope="module")
def rig():
    with roverfmu.Model("wheel_rig") as m:
        yield m


def test_switches_by_name_equal_by_number_and_a_bare_fmpy_run(rig):
    o = open_fmu("wheel_rig")
    contact, soil = items_of(o, "ContactModel"), items_of(o, "Soil")
    o.cleanup()
    assert rig.variables["contact.model"].items == contact
    assert rig.variables["soil.name"].items == soil
    by_name = rig.run(0.2, 0.01, {"contact.model": "bekker_wong", "soil.name": "lete_sand"},
                      {"cmd.slip": 0.3}, OUTS)
    by_number = rig.run(0.2, 0.01, {"contact.model": contact["bekker_wong"], "soil.name": soil["lete_sand"]},
                        {"cmd.slip": 0.3}, OUTS)
    raw = raw_run({"contact.model": contact["bekker_wong"], "soil.name": soil["lete_sand"]}, lambda t: 0.3, 0.2, 0.01)
    assert np.array_equal(by_name[OUTS].to_numpy(), raw)
    assert np.array_equal(by_number[OUTS].to_numpy(), raw)
    np.testing.assert_allclose(by_name["time"], 0.01 * np.arange(21), rtol=0, atol=1e-15)
    # the switch took effect: another soil gives another sinkage
    dry = rig.run(0.2, 0.01, {"contact.model": "bekker_wong", "soil.name": "dry_sand"}, {"cmd.slip": 0.3}, OUTS)
    assert dry["sinkage"].iloc[-1] != by_name["sinkage"].iloc[-1]
    # result table records the item names
    assert by_number.attrs["parameters"] == {"contact.model": "bekker_wong", "soil.name": "lete_sand"}


def test_inputs_as_constant_callable_and_table_agree_with_a_bare_fmpy_loop_bit_for_bit(rig):
    params = {"contact.model": "bekker_wong", "soil.name": "lete_sand"}
    numbers = {"contact.model": 4, "soil.name": 12}
    assert rig.check(params) == numbers
    # constant three ways
    raw_c = raw_run(numbers, lambda t: 0.25, 0.3, 0.01)
    for given in (0.25, lambda t: 0.25, (np.array([0.0, 5.0]), np.array([0.25, 0.25]))):
        df = rig.run(0.3, 0.01, params, {"cmd.slip": given}, OUTS)
        assert np.array_equal(df[OUTS].to_numpy(), raw_c), given
    # a ramp: callable vs table (linear interpolation between the table's points)
    raw_r = raw_run(numbers, lambda t: 0.5 * t, 0.3, 0.01)
    f = rig.run(0.3, 0.01, params, {"cmd.slip": lambda t: 0.5 * t}, OUTS)
    tab = rig.run(0.3, 0.01, params, {"cmd.slip": (np.array([0.0, 1.0]), np.array([0.0, 0.5]))}, OUTS)
    assert np.array_equal(f[OUTS].to_numpy(), raw_r)
    assert np.array_equal(tab[OUTS].to_numpy(), raw_r)
    assert not np.array_equal(raw_r, raw_c)  # the input reached the FMU
    # a table with a kink at a non-grid time is interpolated linearly between its points
    kink = (np.array([0.0, 0.105, 0.3]), np.array([0.0, 0.42, 0.0]))
    raw_k = raw_run(numbers, lambda t: float(np.interp(t, *kink)), 0.3, 0.01, outputs=["cmd.slip", *OUTS])
    k = rig.run(0.3, 0.01, params, {"cmd.slip": kink}, ["cmd.slip", *OUTS])
    assert np.array_equal(k[["cmd.slip", *OUTS]].to_numpy(), raw_k)
    # cmd.slip read at t = 0.11 s holds the value set for the step from 0.10 s: 0.42 * 0.10 / 0.105
    assert k["cmd.slip"].iloc[11] == pytest.approx(0.42 * 0.10 / 0.105, rel=1e-12)


def test_repeated_runs_after_reset_are_bit_identical_and_start_from_the_start_values(rig):
    a = dict(parameters={"contact.model": "bekker_wong", "soil.name": "lunar_nominal", "rig.load": 80.0},
             inputs={"cmd.slip": lambda t: 0.6 * t}, outputs=OUTS)
    first = rig.run(0.2, 0.01, **a)
    other = rig.run(0.2, 0.01, parameters={"contact.model": "pacejka", "rig.load": 300.0},
                    inputs={"cmd.slip": 0.1}, outputs=OUTS)
    again = rig.run(0.2, 0.01, **a)
    assert np.array_equal(first.to_numpy(), again.to_numpy())
    assert not np.array_equal(first.to_numpy(), other.to_numpy())
    # a parameter not given is the start value again, not the previous run's value
    defaults = rig.initialize(outputs=["normal_force", "soil.used.n"])
    assert defaults["normal_force"] == pytest.approx(rig.variables["rig.load"].start, rel=1e-9)
    o = open_fmu("wheel_rig")
    s = o.slave()
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    assert defaults["soil.used.n"] == s.getReal([o.vr["soil.used.n"]])[0]
    s.freeInstance()
    o.cleanup()


def test_initialize_returns_the_outputs_a_bare_fmpy_initialization_gives(rig):
    got = rig.initialize({"contact.model": "bekker_wong", "soil.name": "toyoura_sand", "rig.load": 120.0},
                         inputs={"cmd.slip": 0.2})
    assert list(got) == rig.outputs
    o = open_fmu("wheel_rig")
    s = o.slave()
    s.setInteger([o.vr["contact.model"], o.vr["soil.name"]], [4, 15])
    s.setReal([o.vr["rig.load"], o.vr["cmd.slip"]], [120.0, 0.2])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    raw = s.getReal([o.vr[n] for n in rig.outputs])
    s.freeInstance()
    o.cleanup()
    assert list(got.values()) == raw
    # and the same as the first row of a run; step() continues it like run() does
    df = rig.run(0.02, 0.01, {"contact.model": "bekker_wong", "soil.name": "toyoura_sand", "rig.load": 120.0},
                 {"cmd.slip": 0.2})
    assert df[rig.outputs].iloc[0].tolist() == raw
    rig.initialize({"contact.model": "bekker_wong", "soil.name": "toyoura_sand", "rig.load": 120.0},
                   inputs={"cmd.slip": 0.2})
    rig.step(0.01)
    assert rig.step(0.01) == pytest.approx(0.02)
    assert list(rig.outputs_now().values()) == df[rig.outputs].iloc[-1].tolist()


def test_units_are_checked_against_the_model_description(rig):
    assert rig.check({"rig.load": (150.0, "N")}) == {"rig.load": 150.0}
    with pytest.raises(roverfmu.UnitError) as e:
        rig.check({"rig.load": (150.0, "kg")})
    assert "rig.load" in str(e.value) and "'kg'" in str(e.value) and "'N'" in str(e.value), str(e.value)
    # a display unit of the modelDescription converts: deg for soil.friction_angle (rad)
    assert rig.check({"soil.friction_angle": (30.0, "deg")})["soil.friction_angle"] == pytest.approx(
        math.radians(30.0), rel=1e-15)
    used = rig.initialize({"soil.name": "custom", "soil.friction_angle": (30.0, "deg")},
                          outputs=["soil.used.friction_angle"])
    assert used["soil.used.friction_angle"] == pytest.approx(math.radians(30.0), rel=1e-15)
    with pytest.raises(roverfmu.UnitError, match="'rad'"):
        rig.check({"soil.friction_angle": (30.0, "N")})


def test_bad_values_are_refused_before_the_fmu_naming_variable_value_and_range(rig):
    with pytest.raises(roverfmu.ParameterError) as e:
        rig.run(0.1, parameters={"rig.load": -5.0})
    assert "rig.load = -5.0" in str(e.value) and "[0, 100000] N" in str(e.value), str(e.value)
    with pytest.raises(roverfmu.ParameterError) as e:
        rig.check({"contact.model": "bekker"})
    assert "4 = bekker_wong" in str(e.value) and "1 = coulomb" in str(e.value)
    with pytest.raises(roverfmu.ParameterError, match="not one of its items"):
        rig.check({"soil.name": 17})
    with pytest.raises(roverfmu.ParameterError, match="did you mean rig.load"):
        rig.check({"rig.lod": 1.0})
    with pytest.raises(roverfmu.ParameterError, match="input"):
        rig.check({"cmd.slip": 0.1})
    with pytest.raises(roverfmu.ParameterError, match=r"cmd.slip = 1.5 at t = 0.3 s .*\[-1, 1\]"):
        rig.run(0.5, 0.1, inputs={"cmd.slip": lambda t: 5 * t})
    assert isinstance(e.value, ValueError)

    def boom(t):
        if t > 0.015:
            raise ValueError("no data")
        return 0.1

    with pytest.raises(roverfmu.ParameterError, match=r"cmd.slip: the input function raised ValueError: no data at t = 0.02 s"):
        rig.run(0.05, 0.01, inputs={"cmd.slip": boom})
    rig.initialize()
    with pytest.raises(roverfmu.ParameterError, match="step_size = -0.01"):
        rig.step(-0.01)


def test_fmu_refusals_surface_with_the_fmus_own_message(rig):
    snow = {"contact.model": "bekker_wong", "soil.name": "snow_us", "rig.load": 500.0}
    with pytest.raises(roverfmu.FMUError) as e:
        rig.run(0.1, parameters=snow)
    err = e.value
    assert err.status == "error" and err.function == "fmi2ExitInitializationMode"
    # the same message a bare fmpy host receives through its logger
    log = LogCapture()
    o = open_fmu("wheel_rig")
    s = o.slave(callbacks=log.callbacks)
    s.setInteger([o.vr["contact.model"], o.vr["soil.name"]], [4, 13])
    s.setReal([o.vr["rig.load"]], [500.0])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    s.freeInstance()
    o.cleanup()
    assert "cannot carry" in log.last()
    assert err.message == log.last() and log.last() in str(err)
    # LogCapture above took fmpy's process-wide logger proxy: the Model takes it
    # back at its next run, so a discard during a step still carries its message
    with pytest.raises(roverfmu.FMUError) as e:
        rig.run(0.1, parameters={**snow, "rig.load_source": "input"},
                inputs={"cmd.load": lambda t: 20.0 if t < 0.05 else 1000.0})
    assert e.value.status == "discard" and e.value.function == "fmi2DoStep"
    assert e.value.time == pytest.approx(0.05) and "cannot carry a load of 1000 N" in str(e.value), str(e.value)
    # a String parameter reaches the FMU (one fmi2SetString) and its refusal too
    with pytest.raises(roverfmu.FMUError, match="no_such_plugin.so.*not found"):
        rig.initialize({"contact.model": "plugin", "contact.plugin.path": "no_such_plugin.so"})
    # the instance is usable again: the next run equals a fresh Model's
    a = rig.run(0.05, 0.01, {"contact.model": "pacejka"}, {"cmd.slip": 0.1}, OUTS)
    with roverfmu.Model(RIG) as fresh:
        b = fresh.run(0.05, 0.01, {"contact.model": "pacejka"}, {"cmd.slip": 0.1}, OUTS)
    assert np.array_equal(a.to_numpy(), b.to_numpy())


def test_one_set_call_per_type(rig):
    calls: dict[str, int] = {}
    real = dict(rig._f_set)

    def counting(t):
        def f(*args):
            calls[t] = calls.get(t, 0) + 1
            return real[t](*args)
        return f

    rig._f_set = {t: counting(t) for t in real}
    try:
        rig.initialize({"contact.model": "bekker_wong", "soil.name": "lete_sand", "rig.load": 90.0,
                        "rig.radius": 0.12}, inputs={"cmd.slip": 0.2, "cmd.reference_speed": 0.05})
        assert calls == {"Real": 1, "Integer": 1}
        calls.clear()
        rig.run(0.05, 0.01, {"rig.load": 90.0}, {"cmd.slip": lambda t: t, "cmd.reference_speed": lambda t: 0.1})
        assert calls == {"Real": 1 + 4}  # start values, then one per step after the first
    finally:
        rig._f_set = real


def test_result_units_and_types_equal_the_model_descriptions():
    for fmu in ALL_FMUS:
        with zipfile.ZipFile(fmu) as z:
            root = ET.fromstring(z.read("modelDescription.xml"))
        xml = {}
        for sv in root.iter("ScalarVariable"):
            t = next(c for c in sv if c.tag in ("Real", "Integer", "Boolean", "String", "Enumeration"))
            xml[sv.get("name")] = (t.tag, t.get("unit", ""), int(sv.get("valueReference")), sv.get("causality"))
        with roverfmu.Model(fmu) as m:
            got = {n: (v.type, v.unit, v.value_reference, v.causality) for n, v in m.variables.items()}
            assert got == xml, fmu.name
            if fmu.stem in ("wheel_rig", "rover_mer"):
                df = m.run(0.02, 0.01)
                assert list(df.columns) == ["time", *[n for n, x in xml.items() if x[3] == "output"]]
                assert df.attrs["units"] == {"time": "s", **{c: xml[c][1] for c in df.columns[1:]}}
                for c in df.columns[1:]:
                    assert df[c].dtype == (bool if xml[c][0] == "Boolean" else np.float64), c
                assert df.attrs["fmu"] == str(fmu) and df.attrs["identifier"] == fmu.stem


def test_product_fmu_looks_in_roverfmu_fmu_dir(tmp_path, monkeypatch):
    shutil.copyfile(RIG, tmp_path / "wheel_rig.fmu")
    monkeypatch.setenv("ROVERFMU_FMU_DIR", str(tmp_path))
    assert roverfmu.product_fmu("wheel_rig") == tmp_path / "wheel_rig.fmu"
    with pytest.raises(FileNotFoundError, match="no FMU 'rover_nope'.*found: wheel_rig"):
        roverfmu.product_fmu("rover_nope")
    monkeypatch.delenv("ROVERFMU_FMU_DIR")
    assert roverfmu.product_fmu("wheel_rig").resolve() == Path(RIG).resolve()


def test_result_metadata_survives_pickling_and_derived_frames_and_is_read_only(rig):
    import pickle

    df = rig.run(0.02, 0.01, {"soil.name": "lete_sand"}, {"cmd.slip": 0.2}, ["sinkage", "drawbar_pull"])
    back = pickle.loads(pickle.dumps(df))  # how Dask moves frames between processes
    assert back.equals(df) and dict(back.attrs["units"]) == {"time": "s", "sinkage": "m", "drawbar_pull": "N"}
    assert dict(back.attrs["parameters"]) == {"soil.name": "lete_sand"}
    assert df[["time", "sinkage"]].attrs["units"]["sinkage"] == "m"
    with pytest.raises(TypeError, match="read-only"):
        df.attrs["units"]["sinkage"] = "mm"


def test_one_model_per_thread_each_gets_its_own_fmus_messages():
    """Two threads, one Model each, failing at once with different loads: each
    FMUError carries its own instance's message (the log dispatcher routes by
    the instance's componentEnvironment)."""
    import threading

    got: dict[float, list[str]] = {}

    def work(load: float) -> None:
        msgs = got.setdefault(load, [])
        with roverfmu.Model(RIG) as m:
            for _ in range(40):
                try:
                    m.initialize({"contact.model": "bekker_wong", "soil.name": "snow_us", "rig.load": load})
                    msgs.append("no error")
                except roverfmu.FMUError as e:
                    msgs.append(e.message)

    threads = [threading.Thread(target=work, args=(load,)) for load in (500.0, 700.0)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for load, msgs in got.items():
        assert len(msgs) == 40
        assert all(f"cannot carry a load of {load:g} N" in m and m.count("cannot carry") == 1 for m in msgs), (load, msgs[:3])


def test_switch_items_agree_with_the_system_writers_reader_on_every_fmu():
    """Two readers of the FMI layer's switch convention: roverfmu takes the items from
    the variable's description ("Items (Soil): …"), tools/systems/make_systems.py from
    the SimpleType's ("Item names of the Integer switch soil.name"). They must agree."""
    from fmpy import read_model_description

    sys.path.insert(0, str(ROOT / "tools" / "systems"))
    import make_systems

    switches = 0
    for fmu in ALL_FMUS:
        ours = roverfmu.read_variables(read_model_description(str(fmu)))
        theirs = make_systems.read_model(fmu).variables
        assert set(ours) == set(theirs), fmu.name
        for name, v in ours.items():
            assert v.items == theirs[name].items, (fmu.name, name)
            switches += bool(v.items)
    assert switches >= 30  # every product FMU's switches, not an empty comparison


def test_the_package_builds_as_a_wheel_offline_and_runs_from_a_fresh_venv(tmp_path):
    """`pip install ./tools/python` without the network: build the wheel from a clean copy
    of the source (no build isolation, no index), install it with --no-deps into a new
    venv that borrows only the third-party packages of this interpreter, and run the FMU
    from there; the result equals this process's Model."""
    import subprocess
    import sysconfig

    src = tmp_path / "src"
    shutil.copytree(ROOT / "tools" / "python", src,
                    ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    py = sys.executable
    run = dict(capture_output=True, text=True, timeout=120)
    r = subprocess.run([py, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-q",
                        "-w", str(tmp_path / "dist"), str(src)], **run)
    assert r.returncode == 0, r.stderr
    (wheel,) = (tmp_path / "dist").glob("roverfmu-*.whl")
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
    assert {f"roverfmu/{p.name}" for p in (src / "roverfmu").glob("*.py")} | {"roverfmu/py.typed"} <= names
    venv = tmp_path / "venv"
    r = subprocess.run([py, "-m", "venv", "--without-pip", str(venv)], **run)
    assert r.returncode == 0, r.stderr
    vpy = venv / "bin" / "python"
    site = Path(subprocess.run([str(vpy), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                               **run).stdout.strip())
    # into the venv's prefix (as `venv/bin/pip install` would place it; --ignore-installed:
    # this interpreter may hold an editable roverfmu)
    r = subprocess.run([py, "-m", "pip", "install", "--no-deps", "--no-index", "--ignore-installed", "-q",
                        "--prefix", str(venv), str(wheel)], **run)
    assert r.returncode == 0, r.stderr
    assert (venv / "bin" / "roverfmu-sweep").is_file()
    # then fmpy, numpy, pandas from this interpreter, after the venv's own site-packages
    # (a plain path: its .pth files, such as an editable roverfmu's, are not run)
    (site / "zz_borrowed.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    # outside the repository: the FMU found through ROVERFMU_FMU_DIR, or a clear error without it
    fmus = tmp_path / "fmus"
    fmus.mkdir()
    shutil.copyfile(RIG, fmus / "wheel_rig.fmu")
    env = {k: v for k, v in os.environ.items() if k not in ("CARGO_TARGET_DIR", "ROVERFMU_FMU_DIR", "PYTHONPATH")}
    code = (
        "import json, roverfmu; m = roverfmu.Model('wheel_rig'); "
        "df = m.run(0.05, 0.01, {'soil.name': 'lete_sand', 'contact.model': 'bekker_wong'}, {'cmd.slip': 0.3}, "
        "['sinkage']); print(json.dumps([roverfmu.__file__, df['sinkage'].tolist()]))"
    )
    r = subprocess.run([str(vpy), "-c", code], cwd=tmp_path, env={**env, "ROVERFMU_FMU_DIR": str(fmus)}, **run)
    assert r.returncode == 0, r.stderr
    lost = subprocess.run([str(vpy), "-c", "import roverfmu; roverfmu.product_fmu('wheel_rig')"], cwd=tmp_path, env=env,
                          **run)
    assert lost.returncode == 1 and "FileNotFoundError: cannot find the product FMUs: set ROVERFMU_FMU_DIR" in lost.stderr, \
        lost.stderr
    import json

    where, sinkage = json.loads(r.stdout.strip().splitlines()[-1])
    assert Path(where).resolve().is_relative_to(venv.resolve()), where
    with roverfmu.Model(RIG) as m:
        here = m.run(0.05, 0.01, {"soil.name": "lete_sand", "contact.model": "bekker_wong"}, {"cmd.slip": 0.3},
                     ["sinkage"])
    assert sinkage == here["sinkage"].tolist()


def test_unzipped_copies_are_removed_on_close_and_when_their_process_died(tmp_path):
    import subprocess

    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    pid = int(dead.stdout)  # this process has exited
    stale = tmp_path / f"roverfmu-wheel_rig-p{pid}-abc123"
    (stale / "binaries").mkdir(parents=True)
    alive = tmp_path / f"roverfmu-wheel_rig-p{os.getppid()}-def456"  # a live process's copy stays
    alive.mkdir()
    with roverfmu.Model(RIG, unzip_root=tmp_path) as m:
        (own,) = [d for d in tmp_path.iterdir() if d.name.startswith(f"roverfmu-wheel_rig-p{os.getpid()}-")]
        assert (own / "modelDescription.xml").is_file()
        assert m.initialize({"rig.load": 50.0}, outputs=["normal_force"])["normal_force"] == pytest.approx(50.0)
    assert not stale.exists() and alive.exists() and not own.exists()
