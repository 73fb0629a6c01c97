"""Internal steps past 10 ms (rover numerics.max_step up to 0.1 s under the step-size control), through fmpy.

Since 18 Dec 2026 the rover FMUs accept numerics.max_step up to 0.1 s when the step-size control is on
(numerics.rtol > 0; the presets' default), 10 ms with fixed steps (rtol = 0) as before. The control then
grows its steps past 10 ms where the error estimate lets it, which can happen only at communication steps
longer than 10 ms: an internal step never crosses a communication point. The other hosts run the same
setting in tests/test_host_matrix.py (experiment rover_mer_long_steps, every host bit-identical to fmpy).

What is asserted here, 10 s of MER from rest at 2 rad/s, flat and the 2 cm / 1 m sinusoid, Pacejka and
Coulomb:
1. at 100 ms calls, max_step 50 ms gives other internal steps than 10 ms (the outputs differ, so the
   setting is not lost) and drives the distance of fixed 1 ms steps (the finest the FMU allows) to 0.03 %
   (measured: 0.006-0.022 %);
2. the six wheel loads stay within the bounds stated per terrain and max_step (LOADS): on the flat within
   5 % of the mean wheel load at every max_step, on the sinusoid up to 20 ms only (16 % at 50 ms);
3. at 10 ms calls a max_step above 10 ms changes nothing, bit for bit (the contact Jacobian is reused
   below a max_step above 10 ms as at 10 ms, crates/rover model.rs REUSE_STEP);
4. max_step above 10 ms with fixed steps, and above 0.1 s, are refused naming the variable, the value
   and the bound;
5. the curvature limit numerics.load_tolerance (off by default; 18 Dec 2026, nineteenth pass of issue 10)
   keeps the wheel loads of max_step 100 ms on the sinusoid within 5 % of the mean wheel load (57 % without
   it), drives the fine distance to 0.03 %, changes nothing on the flat (bit for bit), and is refused outside
   [0, 1] and with fixed steps.
"""
from __future__ import annotations

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import LogCapture, open_fmu

COULOMB, PACEJKA = 1, 2
PROFILE = {"flat": 1, "sinusoid": 6}
FINE = {"numerics.rtol": 0.0, "numerics.max_step": 0.001}
OUTPUTS = ("chassis.x", "chassis.z", "chassis.pitch") + tuple(
    f"wheel.{side}_{pos}.normal_force" for side in ("left", "right") for pos in ("front", "middle", "rear"))


@pytest.fixture(scope="module")
def mer():
    o = open_fmu("rover_mer")
    yield o
    o.cleanup()


def run(o, contact: int, terrain: str, reals: dict[str, float], call: float, stop: float = 10.0) -> np.ndarray:
    """The outputs after every call of ``call`` s."""
    s = o.slave()
    try:
        s.setupExperiment(startTime=0.0)
        s.setInteger([o.vr["contact.model"], o.vr["terrain.profile"], o.vr["motor.mode"]],
                     [contact, PROFILE[terrain], 2])
        s.setReal([o.vr["terrain.amplitude"], o.vr["terrain.wavelength"]], [0.02, 1.0])
        for name, value in reals.items():
            s.setReal([o.vr[name]], [value])
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.setReal([o.vr["cmd.speed.all"]], [2.0])
        vrs = [o.vr[n] for n in OUTPUTS]
        rows = []
        for k in range(round(stop / call)):
            s.doStep(k * call, call)
            rows.append(s.getReal(vrs))
        s.terminate()
        return np.array(rows)
    finally:
        s.freeInstance()


CASES = [(t, c) for t in PROFILE for c in (PACEJKA, COULOMB)]


@pytest.mark.parametrize("terrain,contact", CASES)
def test_at_100_ms_calls_max_step_50_ms_takes_other_steps_and_drives_the_fine_distance(mer, terrain, contact):
    fine = run(mer, contact, terrain, FINE, 0.01)[9::10]
    bound = run(mer, contact, terrain, {"numerics.max_step": 0.01}, 0.1)
    long = run(mer, contact, terrain, {"numerics.max_step": 0.05}, 0.1)
    assert not np.array_equal(long, bound), "max_step 50 ms gave the 10 ms bound's steps: the setting was lost"
    x_fine, x_bound, x_long = fine[-1, 0], bound[-1, 0], long[-1, 0]
    print(f"{terrain}, contact {contact}: x at 10 s: fixed 1 ms {x_fine:.6f} m, max_step 10 ms {x_bound:.6f} m "
          f"({(x_bound / x_fine - 1) * 100:+.4f} %), 50 ms {x_long:.6f} m ({(x_long / x_fine - 1) * 100:+.4f} %)")
    assert x_fine > 2.0, "the rover drove"
    assert abs(x_long - x_fine) <= 3e-4 * x_fine


def load_deviation(run_rows: np.ndarray, fine_rows: np.ndarray) -> float:
    """The largest difference of any wheel's normal force at any call from the fine run's, relative to the
    fine run's mean wheel load."""
    loads, ref = run_rows[:, 3:9], fine_rows[:, 3:9]
    return float(np.max(np.abs(loads - ref)) / np.mean(np.abs(ref)))


#: What the wheel loads keep at 100 ms calls, per terrain and max_step: the bounds of the largest deviation
#: from fixed 1 ms steps (relative to the mean wheel load). Measured 18 Dec 2026, Pacejka (Coulomb): flat
#: 3.7 % (1.3 %) at every max_step, from the first 0.1 s, as at 10 ms; sinusoid 3.7 % (1.5 %) at 10 ms,
#: 4.6 % (3.6 %) at 20 ms, 16.2 % (16.5 %) at 50 ms, 57 % (57 %) at 100 ms. On the waves the steps past
#: 20 ms drive the same distance but shift the load between the wheels (a lag of the suspension's load
#: sharing): README, "Steps past 10 ms"; tools/bench/rover_vs_mujoco.py holds our step to 5 %.
LOADS = {"flat": {0.01: (0, 0.05), 0.02: (0, 0.05), 0.05: (0, 0.05), 0.1: (0, 0.05)},
         "sinusoid": {0.01: (0, 0.05), 0.02: (0, 0.06), 0.05: (0.10, 0.25), 0.1: (0.40, 0.75)}}


@pytest.mark.parametrize("terrain,contact", CASES)
def test_the_wheel_loads_at_100_ms_calls_keep_to_the_stated_bounds_per_max_step(mer, terrain, contact):
    fine = run(mer, contact, terrain, FINE, 0.01)[9::10]
    for max_step, (lo, hi) in LOADS[terrain].items():
        dev = load_deviation(run(mer, contact, terrain, {"numerics.max_step": max_step}, 0.1), fine)
        print(f"{terrain}, contact {contact}, max_step {max_step * 1e3:g} ms: wheel loads within {dev * 100:.1f} % "
              "of the mean wheel load")
        assert lo <= dev <= hi, (terrain, contact, max_step, dev)


@pytest.mark.parametrize("terrain", list(PROFILE))
def test_at_10_ms_calls_a_max_step_above_10_ms_changes_nothing(mer, terrain):
    a = run(mer, PACEJKA, terrain, {"numerics.max_step": 0.01}, 0.01, stop=3.0)
    b = run(mer, PACEJKA, terrain, {"numerics.max_step": 0.1}, 0.01, stop=3.0)
    assert np.array_equal(a, b)


def refused_at_set(o, name: str, value: float) -> str:
    """The log of an instance whose setReal refuses ``value`` for ``name`` (asserted)."""
    log = LogCapture()
    s = o.slave(callbacks=log.callbacks)
    try:
        with pytest.raises(FMICallException):
            s.setReal([o.vr[name]], [value])
        return log.text()
    finally:
        s.freeInstance()


def test_max_step_above_10_ms_with_fixed_steps_or_above_100_ms_is_refused_naming_it(mer):
    log = LogCapture()
    mer.refused_at_initialization({"numerics.rtol": 0.0, "numerics.max_step": 0.05}, log)
    text = log.text()
    assert "numerics.max_step = 0.05" in text and "<= 0.01 s with fixed steps" in text, text
    assert float(mer.var["numerics.max_step"].max) == 0.1
    text = refused_at_set(mer, "numerics.max_step", 0.2)
    assert "numerics.max_step" in text and "0.2" in text, text


CURVED = {"numerics.max_step": 0.1, "numerics.load_tolerance": 0.02}


@pytest.mark.parametrize("contact", [PACEJKA, COULOMB])
def test_the_curvature_limit_keeps_the_wheel_loads_of_100_ms_steps_on_the_waves(mer, contact):
    fine = run(mer, contact, "sinusoid", FINE, 0.01)[9::10]
    off = run(mer, contact, "sinusoid", {"numerics.max_step": 0.1}, 0.1)
    kept = run(mer, contact, "sinusoid", CURVED, 0.1)
    dev_off, dev_kept = load_deviation(off, fine), load_deviation(kept, fine)
    x_fine, x_kept = fine[-1, 0], kept[-1, 0]
    print(f"contact {contact}: wheel loads within {dev_off * 100:.1f} % of the mean load at max_step 100 ms, "
          f"{dev_kept * 100:.1f} % with load_tolerance 0.02; distance {(x_kept / x_fine - 1) * 100:+.4f} %")
    assert dev_off > 0.4
    assert dev_kept <= 0.05
    assert abs(x_kept - x_fine) <= 3e-4 * x_fine


def test_the_curvature_limit_changes_nothing_on_the_flat(mer):
    a = run(mer, PACEJKA, "flat", {"numerics.max_step": 0.1}, 0.1)
    b = run(mer, PACEJKA, "flat", CURVED, 0.1)
    assert np.array_equal(a, b)


def test_load_tolerance_is_refused_outside_0_1_and_with_fixed_steps_naming_it(mer):
    var = mer.var["numerics.load_tolerance"]
    assert (float(var.start), float(var.min), float(var.max)) == (0.0, 0.0, 1.0)
    text = refused_at_set(mer, "numerics.load_tolerance", 1.5)
    assert "numerics.load_tolerance" in text and "1.5" in text, text
    log = LogCapture()
    mer.refused_at_initialization({"numerics.rtol": 0.0, "numerics.load_tolerance": 0.02}, log)
    text = log.text()
    assert "numerics.load_tolerance = 0.02" in text and "with fixed steps" in text, text
