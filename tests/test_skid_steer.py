"""The skid_steer FMU through fmpy: ICR kinematics of seed 003 (Alexa et
al., Mathematics 2023, 11, 3735) eqs. 5-8 and static loads (eq. 11) checked
on the outputs, the steady straight speed of the seed forces against its
closed form, the steady-turn force and moment balance (eqs. 14-16) and its
first-order convergence of the steady-turn balance, the contact-model mode against the wheel_rig FMU, and
non-physical parameters refused by name.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import fmu_path, open_fmu

SS = str(fmu_path("skid_steer"))
MD = read_model_description(SS)
START = {v.name: v.start for v in MD.modelVariables}
SOIL = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "Soil").items}
CONTACT = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "ContactModel").items}
WHEELS = ["fl", "fr", "rl", "rr"]
SEED, CONTACT_MODELS = 1, 2
TORQUE, SPEED = 1, 2


def par(name: str) -> float:
    return float(START[name])


M, G = par("vehicle.mass"), par("vehicle.gravity")
L, A, C, R = par("vehicle.wheelbase"), par("vehicle.cg_to_front_axle"), par("vehicle.half_tread"), par("vehicle.wheel_radius")
# body-frame wheel positions (seed numbering 1 FL, 2 FR, 3 RL, 4 RR; eq. 6)
POS = {"fl": (A, C), "fr": (A, -C), "rl": (-(L - A), C), "rr": (-(L - A), -C)}
WHEEL_OUTS = [f"wheel.{w}.{q}" for w in WHEELS for q in ("v_x", "v_y", "longitudinal_force", "lateral_force", "normal_load", "slip")]
BODY = ["v_x", "v_y", "yaw_rate", "icr.x", "icr.y", "side.left_velocity", "side.right_velocity",
        "axle.front_velocity", "axle.back_velocity", "turning_radius", "drawbar_pull"]


def run(start: dict, stop: float, outputs: list[str], interval: float = 0.05):
    return simulate_fmu(SS, start_values=start, stop_time=stop, output_interval=interval, output=outputs)


def check_kinematics(row):
    vx, vy, w = float(row["v_x"]), float(row["v_y"]), float(row["yaw_rate"])
    assert abs(w) > 1e-3, "the test needs a turn"
    # eq. 5: x_ICR = -v_y/omega, y_ICR = v_x/omega
    assert float(row["icr.x"]) * w == pytest.approx(-vy, abs=1e-12)
    assert float(row["icr.y"]) * w == pytest.approx(vx, rel=1e-12)
    # eq. 8 (rows per eq. 6)
    assert float(row["side.left_velocity"]) == pytest.approx(vx - C * w, rel=1e-12)
    assert float(row["side.right_velocity"]) == pytest.approx(vx + C * w, rel=1e-12)
    x_icr = -vy / w
    assert float(row["axle.front_velocity"]) == pytest.approx((-x_icr + A) * w, rel=1e-9)
    assert float(row["axle.back_velocity"]) == pytest.approx((-x_icr - (L - A)) * w, rel=1e-9)
    for wheel, (x, y) in POS.items():
        assert float(row[f"wheel.{wheel}.v_x"]) == pytest.approx(vx - w * y, rel=1e-12)
        assert float(row[f"wheel.{wheel}.v_y"]) == pytest.approx(vy + w * x, rel=1e-9, abs=1e-15)
    # every wheel velocity is perpendicular to its position relative to the ICR
    for wheel, (x, y) in POS.items():
        dx, dy = x - float(row["icr.x"]), y - float(row["icr.y"])
        assert dx * float(row[f"wheel.{wheel}.v_x"]) + dy * float(row[f"wheel.{wheel}.v_y"]) == pytest.approx(0.0, abs=1e-9)


@pytest.mark.parametrize("start", [
    {"vehicle.forces": SEED, "cmd.left_torque": -40.0, "cmd.right_torque": 80.0},
    {"vehicle.forces": CONTACT_MODELS, "contact.model": CONTACT["bekker_wong"], "soil.name": SOIL["lete_sand"],
     "vehicle.drive_mode": SPEED, "cmd.left_speed": 2.0, "cmd.right_speed": 6.0},
])
def test_icr_side_and_wheel_velocities_follow_eqs_5_to_8(start):
    r = run(start, 3.0, BODY + WHEEL_OUTS, interval=0.5)
    for row in r[1:]:
        check_kinematics(row)
    # eq. 11 static loads
    row = r[-1]
    front, rear = (L - A) / (2 * L) * M * G, A / (2 * L) * M * G
    for wheel, n in (("fl", front), ("fr", front), ("rl", rear), ("rr", rear)):
        assert float(row[f"wheel.{wheel}.normal_load"]) == pytest.approx(n, rel=1e-12)


def test_seed_forces_straight_speed_matches_the_torque_speed_limit_balance():
    """Seed forces, equal side torques: traction tau/r (eq. 9) with the motor's
    linear torque fade over the last 5 % of max_wheel_speed balances rolling
    resistance f_r N (seed 003 §4): tau (w_max - w)/(0.05 w_max) = f_r N r."""
    tau_side = 30.0
    r = run({"cmd.left_torque": tau_side, "cmd.right_torque": tau_side}, 8.0, ["v_x", "yaw_rate", "drawbar_pull"])[-1]
    wmax, fr = par("vehicle.max_wheel_speed"), par("vehicle.rolling_resistance")
    n_front = (L - A) / (2 * L) * M * G
    # every wheel gets tau_side/2; front and rear loads differ only when a != L/2
    assert A == pytest.approx(L / 2)
    omega = wmax - 0.05 * wmax * fr * n_front * R / (0.5 * tau_side)
    assert float(r["v_x"]) == pytest.approx(R * omega, rel=1e-6)
    assert abs(float(r["yaw_rate"])) < 1e-12
    assert float(r["drawbar_pull"]) == pytest.approx(0.0, abs=1e-6)


TURNING = {"vehicle.forces": CONTACT_MODELS, "contact.model": CONTACT["bekker_wong"], "soil.name": SOIL["lete_sand"],
           "vehicle.drive_mode": SPEED, "cmd.left_speed": 3.0, "cmd.right_speed": 6.0}


def steady_turn_residuals(max_substep: float):
    """Body-frame force and yaw-moment residuals of the steady turn,
    relative to the centripetal force m*|v|*|omega| (eqs. 14-16 with the CG
    moment arms: sum Fx = -m v_y w, sum Fy = m v_x w, sum Mz = 0)."""
    r = run({**TURNING, "vehicle.max_substep": max_substep}, 8.0, BODY + WHEEL_OUTS, interval=0.5)
    a, b = r[-2], r[-1]
    assert float(b["yaw_rate"]) == pytest.approx(float(a["yaw_rate"]), rel=1e-6), "not steady"
    check_kinematics(b)
    vx, vy, w = float(b["v_x"]), float(b["v_y"]), float(b["yaw_rate"])
    fx = sum(float(b[f"wheel.{k}.longitudinal_force"]) for k in WHEELS)
    fy = sum(float(b[f"wheel.{k}.lateral_force"]) for k in WHEELS)
    mz = sum(x * float(b[f"wheel.{k}.lateral_force"]) - y * float(b[f"wheel.{k}.longitudinal_force"]) for k, (x, y) in POS.items())
    assert float(b["drawbar_pull"]) == pytest.approx(fx, rel=1e-12)
    f_c = M * math.hypot(vx, vy) * abs(w)
    return np.array([fx + M * vy * w, fy - M * vx * w, mz / L]) / f_c


def test_steady_turn_balances_forces_and_yaw_moment_up_to_the_integration_error():
    """The skid-steer step holds the heading at its sub-step start while it
    updates the ground-frame velocities (crates/skid-steer, `step`), so a
    steady turn carries a bias of order h_s*(d force/d velocity)/m in the
    reported forces: it must be small at h_s = 0.1 ms and shrink in
    proportion to h_s (first order)."""
    coarse = steady_turn_residuals(1e-3)
    fine = steady_turn_residuals(1e-4)
    assert np.max(np.abs(fine)) < 5e-3, fine
    assert np.max(np.abs(fine)) < 0.2 * np.max(np.abs(coarse)), (fine, coarse)


@pytest.mark.parametrize("start, tolerance", [
    ({"vehicle.forces": SEED, "cmd.left_torque": 30.0, "cmd.right_torque": 30.0}, 2e-3),
    ({"vehicle.forces": CONTACT_MODELS, "contact.model": CONTACT["bekker_wong"], "soil.name": SOIL["lete_sand"],
      "vehicle.drive_mode": SPEED, "cmd.left_speed": 3.0, "cmd.right_speed": 6.0}, 2e-3),
])
def test_drive_energy_is_kinetic_energy_plus_dissipation(start, tolerance):
    """From rest: drive energy = kinetic energy + contact dissipation, to 0.2 %
    (linearly implicit Euler with 1 ms sub-steps, trapezoidal energy sums)."""
    outs = ["drive_energy", "kinetic_energy", "dissipated_energy", "drive_power", "dissipation", "kinetic_energy_rate"]
    r = run(start, 3.0, outs, interval=0.01)
    e_in = float(r["drive_energy"][-1])
    assert e_in > 20.0
    assert float(r["kinetic_energy"][-1] + r["dissipated_energy"][-1]) == pytest.approx(e_in, rel=tolerance)
    k = len(r) // 2
    assert float(r["drive_power"][k]) == pytest.approx(float(r["kinetic_energy_rate"][k] + r["dissipation"][k]), rel=1e-6)


def test_contact_model_wheels_match_the_wheel_rig_fmu_at_the_same_slip_and_load():
    """Straight running with Bekker-Wong wheels: each wheel's longitudinal
    force is the wheel_rig FMU's drawbar pull for the same wheel, load and
    slip (the same contact model through two FMUs)."""
    start = {"vehicle.forces": CONTACT_MODELS, "contact.model": CONTACT["bekker_wong"], "soil.name": SOIL["lete_sand"],
             "vehicle.drive_mode": SPEED, "cmd.left_speed": 5.0, "cmd.right_speed": 5.0}
    row = run(start, 0.5, WHEEL_OUTS, interval=0.25)[-1]
    rig = str(fmu_path("wheel_rig"))
    rig_md = read_model_description(rig)
    rig_soil = {i.name: int(i.value) for i in next(t for t in rig_md.typeDefinitions if t.name == "Soil").items}
    slip = float(row["wheel.fl.slip"])
    assert 0.05 < slip < 1.0
    x = simulate_fmu(rig, stop_time=0.01, output_interval=0.01, start_values={
        "contact.model": 4, "soil.name": rig_soil["lete_sand"], "rig.radius": R, "rig.width": par("vehicle.wheel_width"),
        "rig.load": float(row["wheel.fl.normal_load"]), "cmd.slip": slip, "cmd.reference_speed": 5.0 * R},
        output=["drawbar_pull"])[-1]
    assert float(row["wheel.fl.longitudinal_force"]) == pytest.approx(float(x["drawbar_pull"]), rel=1e-6)


def init_error(log, values: dict) -> str:
    o = open_fmu("skid_steer")
    s = o.slave(callbacks=log.callbacks)
    try:
        for name, value in values.items():
            v = o.var[name]
            (s.setReal if v.type == "Real" else s.setInteger)([v.valueReference], [value])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.exitInitializationMode()
        return log.last()
    finally:
        s.freeInstance()
        o.cleanup()


@pytest.mark.parametrize("values, words", [
    ({"vehicle.cg_to_front_axle": 1.2}, ["vehicle.cg_to_front_axle = 1.2", "wheelbase"]),
    ({"vehicle.drive_mode": SPEED}, ["vehicle.drive_mode = speed", "vehicle.forces = seed"]),
])
def test_non_physical_combinations_are_refused_at_initialization_by_name(log, values, words):
    msg = init_error(log, values)
    for w in words:
        assert w in msg, msg


@pytest.mark.parametrize("name, value", [("vehicle.mass", -1.0), ("vehicle.rolling_resistance", 1.5),
                                         ("vehicle.lateral_coulomb", -0.1),
                                         # single-parameter rules are declared ranges: refused when set
                                         ("vehicle.mass", 0.0), ("contact.pacejka.C", 3.0)])
def test_out_of_range_parameters_are_refused_when_set(log, name, value):
    o = open_fmu("skid_steer")
    s = o.slave(callbacks=log.callbacks)
    with pytest.raises(FMICallException):
        s.setReal([o.vr[name]], [value])
    assert f"{name} = {value:g}" in log.last(), log.last()
    s.freeInstance()
    o.cleanup()
