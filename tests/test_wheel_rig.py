"""The single-wheel test rig FMU through fmpy: every contact model against
its closed form evaluated independently in the test, both slip conventions, both drive
modes, the load input, the soil library and custom soils,
the bundled example plugin, and non-physical parameters refused by name.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import fmu_path, open_fmu

RIG = str(fmu_path("wheel_rig"))
MD = read_model_description(RIG)
SOIL = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "Soil").items}
CONTACT = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "ContactModel").items}
PLUGIN = {
    "contact.model": CONTACT["plugin"],
    "contact.plugin.path": "contact_plugin_example",
    "contact.plugin.p1": 1e6, "contact.plugin.p2": 1e4, "contact.plugin.p3": 5.0,
    "contact.plugin.p4": 5.0, "contact.plugin.p5": 0.8,
}


def at(start: dict, **outputs_wanted):
    """Outputs after one 10 ms step with these start values."""
    r = simulate_fmu(RIG, start_values=start, stop_time=0.01, output_interval=0.01)
    return r[-1]


def test_contact_model_enumeration_lists_all_five_models():
    assert set(CONTACT) == {"coulomb", "pacejka", "yoshida", "bekker_wong", "plugin"}


def magic_formula(x, B, C, D, E):
    """Pacejka's magic formula (seed 000), evaluated here in numpy,
    independently of the crate."""
    x = np.asarray(x, dtype=float)
    return D * np.sin(C * np.arctan(B * x - E * (B * x - np.arctan(B * x))))


def test_magic_formula_dry_tarmac_equals_an_independent_evaluation():
    """Not data: the dry-tarmac coefficients (B 10, C 1.9, D 1, E 0.97) are
    the published Simscape Tire-Road Interaction preset; no published
    force-slip *values* for them were found, so the check is the formula
    evaluated independently (numpy) at the rig's imposed slip, for the
    drawbar pull and the driving torque (T = mu*W*r with the test's own r and
    W, not the FMU's drawbar pull). The design note's sanity values
    0.73562 / 0.95584 / 0.99918 at slip 0.05 / 0.1 / 0.2 are that same
    evaluation, rounded to 5 digits."""
    r, W = 0.13, 80.0
    for slip in (-0.4, -0.05, 0.01, 0.05, 0.1, 0.2, 0.7):
        res = at({"contact.model": CONTACT["pacejka"], "cmd.slip": slip, "rig.radius": r, "rig.load": W,
                  "cmd.reference_speed": 0.2})
        mu = float(magic_formula(slip, 10.0, 1.9, 1.0, 0.97))
        assert res["drawbar_pull_coefficient"] == pytest.approx(mu, abs=1e-12), slip
        assert res["drive_torque"] == pytest.approx(mu * W * r, abs=1e-10), slip
    assert np.round(magic_formula([0.05, 0.1, 0.2], 10.0, 1.9, 1.0, 0.97), 5).tolist() == [0.73562, 0.95584, 0.99918]


@pytest.mark.parametrize("preset, B, C, D, E", [("snow", 5, 2, 0.3, 1), ("ice", 4, 2, 0.1, 1), ("wet", 12, 2.3, 0.82, 1)])
def test_magic_formula_presets_follow_the_formula(preset, B, C, D, E):
    for s in (-0.3, 0.03, 0.15, 0.6):
        r = at({"contact.model": CONTACT["pacejka"], "cmd.slip": s, "contact.pacejka.B": B, "contact.pacejka.C": C,
                "contact.pacejka.D": D, "contact.pacejka.E": E})
        x = B * s
        mu = D * math.sin(C * math.atan(x - E * (x - math.atan(x))))
        assert r["drawbar_pull_coefficient"] == pytest.approx(mu, abs=1e-9), (preset, s)


def test_coulomb_is_mu_times_load_times_tanh_of_slip_velocity():
    mu, vreg, load, V = 0.45, 0.02, 80.0, 0.1
    for s in (-0.5, -0.05, 0.0, 0.1, 0.8):
        r = at({"contact.model": CONTACT["coulomb"], "contact.coulomb.friction": mu, "contact.coulomb.regularisation_velocity": vreg,
                "rig.load": load, "cmd.slip": s, "cmd.reference_speed": V})
        slip_velocity = s * V  # r*omega - v = s * max(r*omega, v)
        assert r["drawbar_pull"] == pytest.approx(mu * load * math.tanh(slip_velocity / vreg), abs=1e-9)
        assert r["normal_force"] == load and r["sinkage"] == 0.0


def seed004_slip(v: float, vw: float) -> float:
    """Seed 004 eq. (1), typed from the seed: (vx - vw)/vx braking (vx > vw),
    (vx - vw)/vw accelerating (vx < vw)."""
    if v > vw:
        return (v - vw) / v
    if v < vw:
        return (v - vw) / vw
    return 0.0


def test_yoshida_traction_from_imposed_speeds_follows_seed_004_eqs_1_and_2():
    """Independent of the FMU's slip outputs: the wheel and carriage speeds
    are imposed, the slip is computed here from seed 004 eq. (1) (both
    branches), f(s) from the documented odd quadratic, clamped to [-1, 1]
    (eq. 2: f between -1 and 1), and compared with the rig's DP/W and
    T/(W*r). Cases: driving, braking, a locked wheel dragged (s = +1), a
    wheel spinning on a stalled carriage (s = -1) and a clamped steep curve."""
    r = 0.1
    cases = [  # (a1, a2, omega, carriage speed)
        (0.5, -0.25, 1.0, 0.07), (0.5, -0.25, 0.6, 0.1), (0.5, -0.25, 0.0, 0.1),
        (0.5, -0.25, 2.0, 0.0), (0.44, -0.22, 1.5, 0.12), (5.0, -1.0, 1.0, 0.05),
    ]
    for a1, a2, omega, v in cases:
        res = at({"contact.model": CONTACT["yoshida"], "contact.yoshida.a1": a1, "contact.yoshida.a2": a2,
                  "rig.drive_mode": 2, "cmd.omega": omega, "cmd.carriage_speed": v})
        s = seed004_slip(v, omega * r)
        f = min(1.0, max(-1.0, -(a1 * s + a2 * s * abs(s))))
        assert res["drawbar_pull_coefficient"] == pytest.approx(f, abs=1e-12), (a1, a2, omega, v)
        assert res["torque_coefficient"] == pytest.approx(f, abs=1e-12), (a1, a2, omega, v)
    # the clamp acted in the last case: f = -(5*(-0.5) - 1*0.25) = 2.75 -> 1
    assert res["drawbar_pull_coefficient"] == 1.0


def test_both_slip_conventions_and_both_drive_modes_agree():
    # imposed speeds: r*omega = 0.1 m/s, v = 0.07 m/s -> seed 000 slip 0.3, seed 004 slip -0.3
    r = at({"rig.drive_mode": 2, "cmd.omega": 1.0, "cmd.carriage_speed": 0.07})
    assert r["slip_ratio_drive_positive"] == pytest.approx(0.3, abs=1e-12)
    assert r["slip_ratio_drive_negative"] == pytest.approx(-0.3, abs=1e-12)
    same = at({"rig.drive_mode": 1, "cmd.slip": 0.3, "cmd.reference_speed": 0.1})
    assert same["drawbar_pull"] == pytest.approx(r["drawbar_pull"], rel=1e-12)
    # braking: locked wheel dragged along
    locked = at({"rig.drive_mode": 2, "cmd.omega": 0.0, "cmd.carriage_speed": 0.1})
    assert locked["slip_ratio_drive_positive"] == -1.0 and locked["drawbar_pull"] < 0


def test_load_can_come_from_the_input():
    t = np.array([0.0, 1.0])
    sig = np.zeros(2, dtype=[("time", float), ("cmd.load", float)])
    sig["time"] = t
    sig["cmd.load"] = [50.0, 150.0]
    r = simulate_fmu(RIG, start_values={"rig.load_source": 2, "cmd.slip": 0.2}, input=sig, stop_time=1.0, output_interval=0.1)
    assert r["normal_force"][0] == pytest.approx(50.0)
    # a row at t holds the outputs of the step from t - 0.1 s, taken with the input set at t - 0.1 s
    expected = np.interp(np.maximum(r["time"] - 0.1, 0.0), t, sig["cmd.load"])
    assert np.allclose(r["normal_force"][1:], expected[1:], rtol=1e-12)
    assert r["normal_force"][-1] == pytest.approx(140.0)


def test_bekker_wong_sinkage_balances_the_load_and_rises_with_it():
    sinkage = []
    for load in (50.0, 100.0, 200.0):
        r = at({"contact.model": CONTACT["bekker_wong"], "rig.load": load, "cmd.slip": 0.2})
        assert r["normal_force"] == pytest.approx(load, rel=1e-6)
        assert r["entry_angle"] > 0
        sinkage.append(r["sinkage"])
    assert sinkage[0] < sinkage[1] < sinkage[2]


def test_soil_chosen_by_name_and_a_custom_soil():
    base = {"contact.model": CONTACT["bekker_wong"], "cmd.slip": 0.2}
    dry = at({**base, "soil.name": SOIL["dry_sand"]})
    lete = at({**base, "soil.name": SOIL["lete_sand"]})
    assert lete["sinkage"] < dry["sinkage"], "LETE sand is much stiffer than dry sand"
    # custom: the soil.* start values are dry sand's; change only the cohesion
    stronger = at({**base, "soil.name": SOIL["custom"], "soil.cohesion": 5000.0})
    assert stronger["drawbar_pull"] > dry["drawbar_pull"]
    # custom at the start values is the default library soil (dry sand), to the bit
    same = at({**base, "soil.name": SOIL["custom"]})
    assert same["drawbar_pull"] == dry["drawbar_pull"] and same["sinkage"] == dry["sinkage"]
    # a library soil ignores soil.*: the same cohesion under dry_sand changes nothing
    ignored = at({**base, "soil.name": SOIL["dry_sand"], "soil.cohesion": 5000.0})
    assert ignored["drawbar_pull"] == dry["drawbar_pull"]


def test_soil_used_reports_the_library_values_and_the_custom_values():
    o = open_fmu("wheel_rig")
    for name, cohesion, kphi_expected, c_expected in [
        ("lunar_nominal", 321.0, 820e3, 170.0),  # library: soil.cohesion ignored (lunar nominal c = 0.17 kPa)
        ("custom", 321.0, 1_528.43e3, 321.0),  # custom: dry sand's kphi (start value), the given cohesion
    ]:
        s = o.slave()
        s.setInteger([o.vr["soil.name"]], [SOIL[name]])
        s.setReal([o.vr["soil.cohesion"]], [cohesion])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        kphi, c = s.getReal([o.vr["soil.used.kphi"], o.vr["soil.used.cohesion"]])
        assert kphi == pytest.approx(kphi_expected), name
        assert c == pytest.approx(c_expected), name
        s.terminate()
        s.freeInstance()
    o.cleanup()


def test_example_plugin_bundled_in_resources_runs_end_to_end():
    r = at({**PLUGIN, "cmd.slip": 0.1})
    # the example's law: Fx = min(C_sigma * sigma, mu) * Fn for this slip
    assert r["drawbar_pull_coefficient"] == pytest.approx(min(5.0 * 0.1, 0.8), rel=1e-9)
    sat = at({**PLUGIN, "cmd.slip": 0.9})
    assert sat["drawbar_pull_coefficient"] == pytest.approx(0.8, rel=1e-9)


def exit_init_error(log, start_values: dict) -> str:
    """The FMU's last message after exitInitializationMode refused ``start_values``."""
    o = open_fmu("wheel_rig")
    try:
        o.refused_at_initialization(start_values, log)
        return log.last()
    finally:
        o.cleanup()


def test_bad_plugins_give_clear_errors(log):
    msg = exit_init_error(log, {**PLUGIN, "contact.plugin.path": "no_such_plugin.so"})
    assert "no_such_plugin.so" in msg, msg
    msg = exit_init_error(log, {**PLUGIN, "contact.plugin.path": "/etc/hostname"})
    assert "/etc/hostname" in msg and "librar" in msg.lower(), msg
    msg = exit_init_error(log, {"contact.model": CONTACT["plugin"], "contact.plugin.path": ""})
    assert "contact.plugin.path is empty" in msg, msg
    # a friction outside the example plugin's declared range is refused by name
    msg = exit_init_error(log, {**PLUGIN, "contact.plugin.p5": -1.0})
    assert "linear-slip" in msg and "friction" in msg, msg


# Bad plugin output (NaN, negative normal force, failure status) at
# initialization and during steps, in the rig and a rover: tests/test_plugin.py.


@pytest.mark.parametrize("name, value, words", [
    ("rig.radius", 0.0, ["rig.radius = 0", "[0.001, 10]"]),
    ("rig.width", -0.1, ["rig.width = -0.1"]),
    ("rig.load", -5.0, ["rig.load = -5"]),
    ("contact.coulomb.friction", -0.2, ["contact.coulomb.friction = -0.2"]),
    ("contact.stiffness", -1.0, ["contact.stiffness = -1"]),
])
def test_non_physical_parameters_are_refused_by_name(log, name, value, words):
    o = open_fmu("wheel_rig")
    s = o.slave(callbacks=log.callbacks)
    with pytest.raises(FMICallException):
        s.setReal([o.vr[name]], [value])
    for w in words:
        assert w in log.last(), log.last()
    s.freeInstance()
    o.cleanup()


def test_model_rules_are_declared_ranges_refused_when_set(log):
    """The contact laws' own rules (Pacejka C <= 2.5, friction angle < pi/2)
    are the declared ranges: refused at set time, naming the range."""
    o = open_fmu("wheel_rig")
    s = o.slave(callbacks=log.callbacks)
    try:
        for name, value, words in [("contact.pacejka.C", 3.0, ["contact.pacejka.C = 3", "2.5"]),
                                   ("soil.friction_angle", 2.0, ["soil.friction_angle = 2", "1.5"])]:
            with pytest.raises(FMICallException):
                s.setReal([o.vr[name]], [value])
            for w in words:
                assert w in log.last(), log.last()
    finally:
        s.freeInstance()
        o.cleanup()


def test_fixed_parameter_cannot_change_after_initialization(log):
    o = open_fmu("wheel_rig")
    s = o.slave(callbacks=log.callbacks)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    with pytest.raises(FMICallException):
        s.setReal([o.vr["rig.radius"]], [0.2])
    assert "fixed" in log.last()
    # tunable ones may: the load
    s.setReal([o.vr["rig.load"]], [123.0])
    s.doStep(0.0, 0.01)
    assert s.getReal([o.vr["normal_force"]])[0] == pytest.approx(123.0)
    s.terminate()
    s.freeInstance()
    o.cleanup()


def test_soil_that_cannot_carry_the_load_discards_with_a_message(log):
    o = open_fmu("wheel_rig")
    s = o.slave(callbacks=log.callbacks)
    s.setInteger([o.vr["contact.model"]], [CONTACT["bekker_wong"]])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.setReal([o.vr["rig.load"]], [1e5])  # tunable, the largest allowed: the soil cannot carry it
    with pytest.raises(FMICallException) as e:
        s.doStep(0.0, 0.01)
    assert e.value.status == 2, "fmi2Discard"
    assert s.getBooleanStatus(3) is True or s.getBooleanStatus(3) == 1, "fmi2Terminated"
    assert s.getRealStatus(2) == 0.0, "fmi2LastSuccessfulTime"
    assert "cannot carry" in log.text() or "equilibrium" in log.text(), log.text()
    s.freeInstance()
    o.cleanup()
