"""The skid_steer FMU through fmpy: ICR kinematics of seed 003 (Alexa et
al., Mathematics 2023, 11, 3735) eqs. 5-8 and static loads (eq. 11) checked
on the outputs, the steady straight speed of the seed forces against its
closed form, the steady-turn force and moment balance (eqs. 14-16) at the
default sub-step, the energy balance with the dissipation computed from the
contact laws, the contact-model mode against the wheel_rig FMU, and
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


SEED_TURN = {"cmd.left_torque": -40.0, "cmd.right_torque": 80.0}
BEKKER_TURN = {"vehicle.forces": CONTACT_MODELS, "contact.model": CONTACT["bekker_wong"], "soil.name": SOIL["lete_sand"],
               "vehicle.drive_mode": SPEED, "cmd.left_speed": 3.0, "cmd.right_speed": 6.0}


def seed_dissipation(row) -> float:
    """The seed 003 §4 contact dissipation evaluated here from the wheel
    outputs (rolling without longitudinal slip): rolling resistance
    f_r N sat(v_x/eps) over the rolling speed v_x, lateral friction
    mu_c N sat(v_y/eps) + mu_v v_y over the lateral sliding speed v_y."""
    fr, mc, mv, eps = (par(f"vehicle.{k}") for k in ("rolling_resistance", "lateral_coulomb", "lateral_viscous",
                                                      "sign_velocity"))
    sat = lambda v: max(-1.0, min(1.0, v / eps))  # noqa: E731
    total = 0.0
    for k in WHEELS:
        n, vx, vy = (float(row[f"wheel.{k}.{q}"]) for q in ("normal_load", "v_x", "v_y"))
        total += fr * n * sat(vx) * vx + (mc * n * sat(vy) + mv * vy) * vy
    return total


@pytest.mark.parametrize("name, start", [("seed-forces", SEED_TURN), ("bekker-wong", BEKKER_TURN)])
def test_steady_turn_balances_forces_and_yaw_moment_at_the_defaults(validation, name, start):
    """At the default 1 ms sub-step the wheel forces the FMU reports in a
    steady turn satisfy Newton-Euler in the body frame (eqs. 14-16 with the
    CG moment arms): sum Fx = -m v_y w, sum Fy = m v_x w, sum Mz = 0, to 1e-9
    of m |v| |w| (measured ~1e-13). The FMU of commit 2b35352 (heading held
    over the sub-step) missed sum Fy by 199 % with the seed forces and 1.7 %
    with Bekker-Wong wheels."""
    assert par("vehicle.max_substep") == 1e-3 and int(START["vehicle.forces"]) == SEED, "the defaults"
    r = run(start, 10.0, BODY + WHEEL_OUTS, interval=0.5)
    a, b = r[-2], r[-1]
    assert float(b["yaw_rate"]) == pytest.approx(float(a["yaw_rate"]), rel=1e-9), "not steady"
    check_kinematics(b)
    vx, vy, w = float(b["v_x"]), float(b["v_y"]), float(b["yaw_rate"])
    fx = sum(float(b[f"wheel.{k}.longitudinal_force"]) for k in WHEELS)
    fy = sum(float(b[f"wheel.{k}.lateral_force"]) for k in WHEELS)
    mz = sum(x * float(b[f"wheel.{k}.lateral_force"]) - y * float(b[f"wheel.{k}.longitudinal_force"])
             for k, (x, y) in POS.items())
    assert float(b["drawbar_pull"]) == pytest.approx(fx, rel=1e-12)
    f_c = M * math.hypot(vx, vy) * abs(w)
    assert abs(w) > 0.1 and f_c > 5.0, "a real turn"
    validation.record(
        id=f"skid-steer-steady-turn-lateral-force-{name}",
        scenario=f"skid_steer steady turn, {name}, default 1 ms sub-step (seed 003 §4 eqs. 14-16)",
        quantity="sum of lateral wheel forces vs m·v_x·ω (Newton-Euler, body frame)",
        seed="m·v_x·ω (closed form)",
        ours=f"{fy:.4f} N vs {M * vx * w:.4f} N",
        tolerance="±1e-9 of the centripetal force m·v·ω (also ΣF_x + m·v_y·ω and ΣM_z/L)",
    )
    residuals = np.array([fx + M * vy * w, fy - M * vx * w, mz / L]) / f_c
    assert np.max(np.abs(residuals)) < 1e-9, residuals


def test_steady_seed_turn_drive_power_is_the_independently_computed_dissipation():
    """Kinetic energy constant, so the drive power sum tau_i v_ix / r must be
    the contact dissipation, here evaluated from the seed's laws and the wheel
    velocities and loads. The FMU of commit 2b35352 reported 396.73 W of
    drive power against 390.99 W of dissipation (1.4 % apart)."""
    outs = WHEEL_OUTS + [f"wheel.{k}.torque" for k in WHEELS] + [f"wheel.{k}.dissipation" for k in WHEELS] + [
        "drive_power", "dissipation", "kinetic_energy_rate", "yaw_rate"]
    b = run(SEED_TURN, 10.0, outs, interval=0.5)[-1]
    d = seed_dissipation(b)
    drive = sum(float(b[f"wheel.{k}.torque"]) * float(b[f"wheel.{k}.v_x"]) / R for k in WHEELS)
    assert float(b["drive_power"]) == pytest.approx(drive, rel=1e-12)
    assert float(b["dissipation"]) == pytest.approx(d, rel=1e-12)
    assert float(b["dissipation"]) == pytest.approx(sum(float(b[f"wheel.{k}.dissipation"]) for k in WHEELS), rel=1e-12)
    assert drive == pytest.approx(d, rel=1e-9)
    assert abs(float(b["kinetic_energy_rate"])) < 1e-9 * drive


ENERGY_OUTS = ["drive_energy", "kinetic_energy", "dissipated_energy", "drive_power", "dissipation",
               "kinetic_energy_rate"] + WHEEL_OUTS


def energy_residual(start: dict, max_substep: float, check_dissipation: bool):
    """3 s from rest with 10 ms steps, the instantaneous checks at every
    step. Returns the drive energy, the residual drive - kinetic energy -
    dissipated energy, and the leading error term of implicit Euler for that
    residual, h_s/2 * integral of w'^T M w' dt over the body velocities
    (v_x, v_y, omega; M = m, m, I), estimated from the 10 ms samples as
    h_s/2 * sum(dw^T M dw)/dt (J)."""
    dt = 0.01
    r = run({**start, "vehicle.max_substep": max_substep}, 3.0, ENERGY_OUTS + ["v_x", "v_y", "yaw_rate"], interval=dt)
    for row in r[1:]:
        p, d = float(row["drive_power"]), float(row["dissipation"])
        scale = abs(p) + abs(d) + 1.0
        if check_dissipation:
            assert d == pytest.approx(seed_dissipation(row), abs=1e-9 * scale)
        # dT/dt from the integrator's accelerations
        assert p == pytest.approx(float(row["kinetic_energy_rate"]) + d, abs=1e-9 * scale)
    dw = np.diff(np.c_[r["v_x"], r["v_y"], r["yaw_rate"]], axis=0)
    estimate = 0.5 * max_substep * float(np.sum(M * dw[:, 0] ** 2 + M * dw[:, 1] ** 2
                                                 + par("vehicle.yaw_inertia") * dw[:, 2] ** 2)) / dt
    e_in = float(r["drive_energy"][-1])
    return e_in, e_in - float(r["kinetic_energy"][-1]) - float(r["dissipated_energy"][-1]), estimate


@pytest.mark.parametrize("name, start, independent", [("seed-forces", SEED_TURN, True), ("bekker-wong", BEKKER_TURN, False)])
def test_drive_energy_is_kinetic_energy_plus_dissipation(validation, name, start, independent):
    """From rest into a skid turn (3 s): drive work = kinetic energy +
    dissipated energy. The dissipation is each contact's force times its slip
    velocity (seed forces: checked at every step against the seed laws
    evaluated here; contact models: from the forces and torque the contact
    reports). The step is first order (linearly implicit Euler, trapezoidal
    energy sums); the residual it leaves is, to leading order,
    h_s/2 * integral of w'^T M w' dt, computed here from the velocities.
    Asserted: |residual| <= 2 x that estimate at the default 1 ms (where the
    stiff friction band of the seed forces still disturbs it: measured 0.38 x)
    and residual = estimate to 10 % at 0.1 ms (measured 1.006 and 0.996). A
    dissipation that missed or added anything would show up as a residual
    the integrator does not explain. The FMU of commit 2b35352 missed by
    13.3 J (1.1e-2 of the drive work) in the seed-force turn."""
    e_in, res, est = energy_residual(start, 1e-3, independent)
    e_fine, res_fine, est_fine = energy_residual(start, 1e-4, independent)
    assert e_in > 20.0
    validation.record(
        id=f"skid-steer-energy-balance-{name}",
        scenario=f"skid_steer from rest into a skid turn, 3 s, {name}, default 1 ms sub-step",
        quantity="drive work - kinetic energy - ∫ dissipation, vs the integrator's first-order error h_s/2·∫ẇᵀMẇ dt",
        seed="0 up to the integration error",
        ours=f"{res:.4f} J of {e_in:.1f} J (estimate {est:.4f} J); at 0.1 ms {res_fine:.5f} J (estimate {est_fine:.5f} J)",
        tolerance="≤ 2 × estimate at 1 ms; = estimate ±10 % at 0.1 ms",
    )
    assert abs(res) <= 2.0 * est, (res, est)
    assert res_fine == pytest.approx(est_fine, rel=0.1)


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
    """The FMU's last message after exitInitializationMode refused ``values``."""
    o = open_fmu("skid_steer")
    try:
        o.refused_at_initialization(values, log)
        return log.last()
    finally:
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
