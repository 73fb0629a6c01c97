"""Checks every FMU the bundler produces must pass, whatever its physics:
the validator, the archive layout, simulation through fmpy with inputs and
start values, FMU-state round trips, independent instances, bad input, and
loading and stepping under two independent co-simulation masters.
"""
from __future__ import annotations

import math
import time
import zipfile

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu


def test_validator_reports_no_problems(any_fmu):
    problems = validate_fmu(str(any_fmu))
    print(f"fmpy.validate_fmu({any_fmu.name}): {len(problems)} problems")
    assert problems == []


def test_archive_layout_and_documentation(opened):
    ident = opened.md.coSimulation.modelIdentifier
    with zipfile.ZipFile(opened.path) as z:
        names = z.namelist()
        assert "modelDescription.xml" in names
        assert f"binaries/linux64/{ident}.so" in names
        assert "documentation/index.html" in names
        assert not any("\\" in n for n in names), names
        doc = z.read("documentation/index.html").decode()
    for v in opened.md.modelVariables:
        assert v.name in doc, f"{v.name} missing from documentation/index.html"


def test_every_variable_is_described_and_every_real_has_a_unit(opened):
    for v in opened.md.modelVariables:
        assert v.description, v.name
        if v.type == "Real":
            assert v.unit, f"{v.name} has no unit"


def real_inputs(opened):
    return [v for v in opened.md.modelVariables if v.causality == "input" and v.type == "Real"]


def perturbed(v) -> float:
    """A value 10 % of the allowed range (or 0.1) away from the start, inside the range."""
    start = float(v.start)
    lo = float(v.min) if v.min is not None else -math.inf  # fmpy keeps attributes as strings
    hi = float(v.max) if v.max is not None else math.inf
    span = (hi - lo) if math.isfinite(hi - lo) else 1.0
    x = start + 0.1 * span
    if x > hi:
        x = start - 0.1 * span
    return min(max(x, lo), hi)


def test_simulates_with_inputs_and_start_values(opened):
    md = opened.md
    ins = real_inputs(opened)
    t = np.linspace(0.0, 1.0, 11)
    signals = np.zeros(len(t), dtype=[("time", np.float64)] + [(v.name, np.float64) for v in ins])
    signals["time"] = t
    for v in ins:
        signals[v.name] = np.linspace(float(v.start), perturbed(v), len(t))
    # every tunable/fixed parameter set explicitly to its documented start value
    start_values = {
        v.name: v.start for v in md.modelVariables if v.causality == "parameter" and v.type in ("Real", "Integer", "Enumeration", "Boolean")
    }
    result = simulate_fmu(str(opened.path), start_time=0.0, stop_time=1.0, output_interval=0.01, input=signals, start_values=start_values)
    assert len(result) >= 100
    for name in result.dtype.names:
        col = result[name].astype(float)
        assert np.all(np.isfinite(col)), f"{name} not finite"


def run_steps(slave, outs, n, t0, h=0.01, inputs=None):
    rows = []
    t = t0
    for i in range(n):
        if inputs:
            vrs, vals = inputs
            slave.setReal(vrs, [x * (1.0 + 0.01 * math.sin(i)) if x else 0.01 * math.sin(i) for x in vals])
        slave.doStep(t, h)
        t += h
        rows.append(slave.getReal(outs))
    return np.array(rows), t


def init(slave):
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()


def output_vrs(opened):
    return [v.valueReference for v in opened.md.modelVariables if v.causality == "output" and v.type == "Real"]


def test_fmu_state_round_trip_continues_bit_identically(opened):
    outs = output_vrs(opened)
    ins = real_inputs(opened)
    inputs = ([v.valueReference for v in ins], [perturbed(v) for v in ins]) if ins else None
    s = opened.slave()
    init(s)
    _, t = run_steps(s, outs, 20, 0.0, inputs=inputs)
    state = s.getFMUstate()
    first, _ = run_steps(s, outs, 30, t, inputs=inputs)
    s.setFMUstate(state)
    second, _ = run_steps(s, outs, 30, t, inputs=inputs)
    assert np.array_equal(first, second), "continuation after fmi2SetFMUstate differs"
    # serialized, restored into a different instance
    blob = s.serializeFMUstate(state)
    s.freeFMUstate(state)
    other = opened.slave("other")
    init(other)
    restored = other.deSerializeFMUstate(blob)
    other.setFMUstate(restored)
    third, _ = run_steps(other, outs, 30, t, inputs=inputs)
    assert np.array_equal(first, third), "continuation after deserialization differs"
    other.freeFMUstate(restored)
    for x in (s, other):
        x.terminate()
        x.freeInstance()


def test_two_instances_run_independently(opened):
    outs = output_vrs(opened)
    ins = real_inputs(opened)
    assert ins, "every vehicle FMU has inputs"
    a, b, c = opened.slave("a"), opened.slave("b"), opened.slave("c")
    for x in (a, b, c):
        init(x)
    a.setReal([v.valueReference for v in ins], [perturbed(v) for v in ins])
    ra, _ = run_steps(a, outs, 50, 0.0)
    rb, _ = run_steps(b, outs, 50, 0.0)
    rc, _ = run_steps(c, outs, 50, 0.0)
    assert np.array_equal(rb, rc), "an instance was influenced by another"
    assert not np.array_equal(ra, rb), "the perturbed instance should differ"
    for x in (a, b, c):
        x.terminate()
        x.freeInstance()


def test_bad_input_gives_an_error_naming_the_variable(opened, log):
    ins = real_inputs(opened)
    s = opened.slave(callbacks=log.callbacks)
    init(s)
    with pytest.raises(FMICallException):
        s.setReal([ins[0].valueReference], [float("nan")])
    assert ins[0].name in log.last() and "finite" in log.last(), log.text()
    with pytest.raises(FMICallException):
        s.setReal([10_000_000], [1.0])
    assert "unknown value reference" in log.last()
    with pytest.raises(FMICallException):
        s.doStep(0.0, 0.0)
    assert "communicationStepSize" in log.last()
    with pytest.raises(FMICallException):
        s.doStep(0.5, 0.1)
    assert "currentCommunicationPoint" in log.last()
    # nothing was lost: the instance still steps
    s.doStep(0.0, 0.01)
    s.terminate()
    s.freeInstance()


def test_steps_under_libcosim(opened):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    ex = CosimExecution.from_step_size(step_size=int(1e7))  # 10 ms, libcosim counts ns
    idx = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(opened.path), instance_name="vehicle"))
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(idx)}
    outs = [v.name for v in opened.md.modelVariables if v.causality == "output" and v.type == "Real"]
    assert set(outs) <= set(refs)
    t0 = time.perf_counter()
    assert ex.simulate_until(target_time=int(1e9))
    wall = time.perf_counter() - t0
    values = obs.last_real_values(idx, [refs[n] for n in outs])
    status = ex.status()
    print(f"libcosim {opened.path.name}: 1 s simulated in {wall:.3f} s wall, status {status.error_code}")
    assert status.current_time == int(1e9)
    assert all(math.isfinite(x) for x in values)


def test_steps_under_ecos(opened):
    from ecospy import EcosSimulation, EcosSimulationStructure

    ss = EcosSimulationStructure()
    ss.add_model("vehicle", str(opened.path))
    outs = [v.name for v in opened.md.modelVariables if v.causality == "output" and v.type == "Real"]
    with EcosSimulation(structure=ss, step_size=0.01) as sim:
        sim.init()
        t0 = time.perf_counter()
        sim.step(100)
        wall = time.perf_counter() - t0
        values = [sim.get_real(f"vehicle::{n}") for n in outs]
        now = sim.get_time()
        sim.terminate()
    print(f"ecos {opened.path.name}: {now:.2f} s simulated in {wall:.3f} s wall")
    assert abs(now - 1.0) < 1e-6
    assert all(math.isfinite(x) for x in values)
