"""The tracked_vehicle FMU through fmpy, against closed forms evaluated here
independently of the Rust code: seed 003 (Alexa et al., Mathematics 2023,
11, 3735) eq. 21 (Bekker compaction resistance, Janosi-Hanamoto thrust) in
straight running, eqs. 22 (load factor) and 35 (transverse resistance
coefficient) plus the force and moment balance in a steady turn, the
dissipation against the closed forms, the energy balance against the
integrator's own error, and non-physical parameters refused by name.

The soil values used in every closed form are the ones the FMU reports in
soil.used.*, so an override or a library change cannot make the test pass
by accident.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import fmu_path, open_fmu

TV = str(fmu_path("tracked_vehicle"))
MD = read_model_description(TV)
SOIL = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "Soil").items}
START = {v.name: v.start for v in MD.modelVariables}
USED = ["soil.used.n", "soil.used.kc", "soil.used.kphi", "soil.used.cohesion",
        "soil.used.friction_angle", "soil.used.shear_modulus"]


def par(name: str) -> float:
    return float(START[name])


def run(start: dict, stop: float, outputs: list[str], interval: float = 0.05):
    return simulate_fmu(TV, start_values=start, stop_time=stop, output_interval=interval,
                        output=outputs + USED)


# --- independent closed forms of seed 003 eq. 21 (typos corrected as documented) ---

def bekker_k(soil: dict, b: float) -> float:
    return soil["kc"] / b + soil["kphi"]


def sinkage(soil: dict, b: float, l: float, w: float) -> float:
    """z0 = (p/k)^(1/n), p = W/(b l)."""
    return (w / (b * l) / bekker_k(soil, b)) ** (1.0 / soil["n"])


def compaction_resistance(soil: dict, b: float, l: float, w: float) -> float:
    """Eq. 21, first line (divided by l): Rc = b (W/(b l))^((n+1)/n) / ((n+1) k^(1/n))."""
    n = soil["n"]
    return b * (w / (b * l)) ** ((n + 1) / n) / ((n + 1) * bekker_k(soil, b) ** (1.0 / n))


def jh_thrust(soil: dict, b: float, l: float, w: float, i: float) -> float:
    """Eq. 21, second line with the bracket 1 - K/(i l)(1 - exp(-i l/K))."""
    k = soil["shear_modulus"]
    x = i * l / k
    return (b * l * soil["cohesion"] + w * math.tan(soil["friction_angle"])) * (1.0 - (1.0 - math.exp(-x)) / x)


def used_soil(row) -> dict:
    return {k.removeprefix("soil.used."): float(row[k]) for k in USED}


GEOM = dict(b=par("vehicle.track_width"), l=par("vehicle.contact_length"))
WEIGHT = par("vehicle.mass") * par("vehicle.gravity")


@pytest.mark.parametrize("soil_key", ["dry_sand", "lete_sand", "clayey_soil_thailand_38"])
def test_straight_running_matches_compaction_resistance_and_janosi_hanamoto_thrust(soil_key):
    """Driven at a constant sprocket speed against a drawbar load, the
    vehicle settles at a slip where the track thrust is the Janosi-Hanamoto
    value of that slip and the resistance is Bekker's; at several loads
    (hence several slips)."""
    outs = ["left.slip", "right.slip", "left.thrust", "right.thrust", "left.compaction_resistance",
            "left.load", "left.sinkage", "drawbar_pull", "u", "yaw_rate", "left.belt_speed", "right.belt_speed",
            "shear_dissipation", "compaction_dissipation", "drive_power", "drawbar_power"]
    b, l = GEOM["b"], GEOM["l"]
    slips = []
    for fraction in (0.15, 0.35, 0.55, 0.75):
        probe = run({"soil.name": SOIL[soil_key]}, 0.01, [], 0.01)[-1]
        soil = used_soil(probe)
        strength = 2 * (b * l * soil["cohesion"] + 0.5 * WEIGHT * math.tan(soil["friction_angle"]))
        drawbar = fraction * strength
        r = run({"soil.name": SOIL[soil_key], "cmd.drawbar_force": drawbar}, 3.0, outs)[-1]
        i = float(r["left.slip"])
        assert 0.0 < i < 1.0
        assert float(r["right.slip"]) == pytest.approx(i, abs=1e-9)
        assert abs(float(r["yaw_rate"])) < 1e-9
        w = 0.5 * WEIGHT
        assert float(r["left.load"]) == pytest.approx(w, rel=1e-12)
        assert float(r["left.sinkage"]) == pytest.approx(sinkage(soil, b, l, w), rel=1e-9)
        rc = compaction_resistance(soil, b, l, w)
        assert float(r["left.compaction_resistance"]) == pytest.approx(rc, rel=1e-9)
        # the shear field is integrated by 24-point Gauss-Legendre quadrature
        # along the track; the exponential shear front is resolved to ~1e-8
        assert float(r["left.thrust"]) == pytest.approx(jh_thrust(soil, b, l, w, i), rel=1e-6)
        # steady: thrust = resistance + drawbar load (eq. 21 force balance)
        assert 2 * float(r["left.thrust"]) - 2 * rc == pytest.approx(drawbar, rel=1e-6)
        assert float(r["drawbar_pull"]) == pytest.approx(drawbar, rel=1e-6)
        # dissipation from the closed forms: every shear stress acts along the
        # sliding velocity V_t - u, so the shear dissipation is the
        # Janosi-Hanamoto thrust times the sliding speed; the compaction
        # resistance dissipates Rc u per track
        u = float(r["u"])
        slide = float(r["left.belt_speed"]) - u
        assert slide == pytest.approx(i * float(r["left.belt_speed"]), rel=1e-9)
        assert float(r["shear_dissipation"]) == pytest.approx(2 * jh_thrust(soil, b, l, w, i) * slide, rel=1e-6)
        assert float(r["compaction_dissipation"]) == pytest.approx(2 * rc * u, rel=1e-9)
        # steady: the drive power goes into dissipation and the drawbar load
        assert float(r["drive_power"]) == pytest.approx(
            float(r["shear_dissipation"]) + float(r["compaction_dissipation"]) + drawbar * u, rel=1e-6)
        slips.append(i)
    assert slips == sorted(slips) and slips[-1] > 3 * slips[0], slips


TURN = [f"turn.{k}" for k in (
    "yaw_rate", "u", "v", "lateral_acceleration", "left.sprocket_speed", "right.sprocket_speed",
    "left.thrust", "right.thrust", "left.lateral_force", "right.lateral_force", "left.load", "right.load",
    "left.compaction_resistance", "right.compaction_resistance", "resisting_moment", "thrust_moment",
    "mu_t", "drive_power", "left.slip", "right.slip")]


@pytest.mark.parametrize("soil_key, speed, radius", [("dry_sand", 0.5, 2.0), ("lete_sand", 0.4, -3.0),
                                                     ("clayey_soil_thailand_38", 0.3, 1.5)])
def test_steady_turn_satisfies_eq35_and_the_force_balance_and_the_fmu_settles_into_it(soil_key, speed, radius):
    r = run({"soil.name": SOIL[soil_key], "turn.speed": speed, "turn.radius": radius}, 0.01, TURN, 0.01)[-1]
    t = {k.removeprefix("turn."): float(r[k]) for k in TURN}
    soil = used_soil(r)
    m, g, h = par("vehicle.mass"), par("vehicle.gravity"), par("vehicle.cg_height")
    c, l, b = 0.5 * par("vehicle.tread"), GEOM["l"], GEOM["b"]
    wz = speed / radius
    assert t["yaw_rate"] == pytest.approx(wz, rel=1e-12)
    assert math.hypot(t["u"], t["v"]) == pytest.approx(speed, rel=1e-12)
    a_y = speed ** 2 / radius
    # eq. 22 load factor W/2 (1 -/+ h a_y/(c g)): a left turn loads the right (outer) track
    assert t["left.load"] == pytest.approx(0.5 * WEIGHT * (1 - h * t["u"] * wz / (c * g)), rel=1e-9)
    assert t["right.load"] == pytest.approx(0.5 * WEIGHT * (1 + h * t["u"] * wz / (c * g)), rel=1e-9)
    for side in ("left", "right"):
        assert t[f"{side}.compaction_resistance"] == pytest.approx(
            compaction_resistance(soil, b, l, t[f"{side}.load"]), rel=1e-9)
    # Newton-Euler in the body frame, steady: sum Fx = -m v r, sum Fy = m u r, sum Mz = 0
    fx = t["left.thrust"] + t["right.thrust"] - t["left.compaction_resistance"] - t["right.compaction_resistance"]
    fy = t["left.lateral_force"] + t["right.lateral_force"]
    scale = WEIGHT * 1e-8
    assert fx == pytest.approx(-m * t["v"] * wz, abs=scale)
    assert fy == pytest.approx(m * t["u"] * wz, abs=scale)
    # yaw: thrust moment - resisting moment + compaction moments (left at y = +c, right at -c)
    mz = t["thrust_moment"] - t["resisting_moment"] + c * (t["left.compaction_resistance"] - t["right.compaction_resistance"])
    assert mz == pytest.approx(0.0, abs=scale * c)
    # the outer track pushes, the inner brakes or pushes less
    outer, inner = ("right", "left") if radius > 0 else ("left", "right")
    assert t[f"{outer}.thrust"] > t[f"{inner}.thrust"]
    assert t[f"{outer}.sprocket_speed"] > t[f"{inner}.sprocket_speed"]
    # eq. 35: mu_t = 2 Mr/(W l) + sqrt((2 Mr/(W l))^2 + (a_y/g)^2), Mr taken along the turn
    half = 2 * t["resisting_moment"] * math.copysign(1.0, wz) / (WEIGHT * l)
    mu_t = half + math.sqrt(half ** 2 + (a_y / g) ** 2)
    assert t["mu_t"] == pytest.approx(mu_t, rel=1e-12)
    assert 0.0 < mu_t < 2.0
    # speed drive: the sprocket torque is r_s x thrust, so the drive power is
    # the sum of belt speed x thrust (the dynamic run below checks that it is
    # dissipated)
    rs = par("vehicle.sprocket_radius")
    assert t["drive_power"] == pytest.approx(rs * (t["left.sprocket_speed"] * t["left.thrust"]
                                                   + t["right.sprocket_speed"] * t["right.thrust"]), rel=1e-12)

    # the dynamic FMU, started at rest and driven at those sprocket speeds, settles into that turn
    outs = ["yaw_rate", "speed", "u", "v", "drive_power", "left.thrust", "right.thrust", "turning_radius",
            "shear_dissipation", "compaction_dissipation", "kinetic_energy_rate"]
    d = run({"soil.name": SOIL[soil_key], "cmd.left_speed": t["left.sprocket_speed"],
             "cmd.right_speed": t["right.sprocket_speed"]}, 6.0, outs)[-1]
    assert float(d["yaw_rate"]) == pytest.approx(wz, rel=1e-4)
    assert float(d["speed"]) == pytest.approx(speed, rel=1e-4)
    assert float(d["turning_radius"]) == pytest.approx(radius, rel=1e-4)
    assert float(d["drive_power"]) == pytest.approx(t["drive_power"], rel=1e-3)
    # settled: the drive power is dissipated (shear stress x sliding speed
    # over the patches + compaction resistance x track speed)
    diss = float(d["shear_dissipation"]) + float(d["compaction_dissipation"])
    assert abs(float(d["kinetic_energy_rate"])) < 1e-4 * float(d["drive_power"])
    assert float(d["drive_power"]) == pytest.approx(diss, rel=1e-4)


ENERGY_OUTS = ["drive_energy", "kinetic_energy", "dissipated_energy", "drawbar_work", "drive_power",
               "shear_dissipation", "compaction_dissipation", "drawbar_power", "kinetic_energy_rate",
               "u", "v", "yaw_rate", "left.sprocket_speed", "right.sprocket_speed"]


def energy_residual(start: dict, max_substep: float):
    """3 s from rest on dry sand, 1 ms outputs. Returns the run, the drive
    energy, the residual drive - kinetic energy - dissipated energy -
    drawbar work, and the leading error term of implicit Euler for that
    residual, h_s/2 * integral of w'^T M w' dt over w = (u, v, r, omega_L,
    omega_R), M = (m, m, I, J, J) (J = 0 under speed drive: the sprockets
    have no dynamics), estimated from the samples as h_s/2 * sum(dw^T M dw)/dt."""
    dt = 0.001
    r = run({"soil.name": SOIL["dry_sand"], **start, "vehicle.max_substep": max_substep}, 3.0, ENERGY_OUTS, interval=dt)
    j = par("vehicle.drive_inertia") if start.get("vehicle.drive_mode") == 2 else 0.0
    masses = np.array([par("vehicle.mass"), par("vehicle.mass"), par("vehicle.yaw_inertia"), j, j])
    dw = np.diff(np.c_[r["u"], r["v"], r["yaw_rate"], r["left.sprocket_speed"], r["right.sprocket_speed"]], axis=0)
    estimate = 0.5 * max_substep * float(np.sum(dw ** 2 * masses)) / dt
    e_in = float(r["drive_energy"][-1])
    res = e_in - float(r["kinetic_energy"][-1] + r["dissipated_energy"][-1] + r["drawbar_work"][-1])
    return r, e_in, res, estimate


@pytest.mark.parametrize("name, start", [
    ("speed-drive", {"cmd.left_speed": 4.0, "cmd.right_speed": 6.0, "cmd.drawbar_force": 80.0}),
    ("torque-drive", {"vehicle.drive_mode": 2, "cmd.left_torque": 25.0, "cmd.right_torque": 12.0,
                      "cmd.drawbar_force": 40.0}),
])
def test_drive_energy_is_kinetic_energy_plus_dissipation_plus_drawbar_work(validation, name, start):
    """Energy balance over a 3 s manoeuvre from rest: drive energy = kinetic
    energy + shear and compaction dissipation + work against the drawbar
    load. The dissipation is computed from the stresses (shear stress times
    the sliding speed, integrated over each patch; compaction resistance
    times the track speed), not as a difference of the other powers. The
    step is first order (linearly implicit Euler, trapezoidal energy sums);
    the residual it leaves is, to leading order, h_s/2 * integral of
    w'^T M w' dt, computed here from the velocities. Asserted: residual =
    that estimate to 10 % at the default 1 ms and at 0.1 ms (measured 0.956
    to 0.964 of it). A dissipation that missed a term (the compaction work
    alone is 98 and 237 times the estimate here) would leave a residual the
    integrator does not explain."""
    r, e_in, res, est = energy_residual(start, 1e-3)
    _, e_fine, res_fine, est_fine = energy_residual(start, 1e-4)
    assert e_in > 50.0
    validation.record(
        id=f"tracked-energy-balance-{name}",
        scenario=f"tracked_vehicle from rest on dry sand, 3 s, {name}, drawbar load, default 1 ms sub-step",
        quantity="drive work - kinetic energy - ∫ dissipation - drawbar work, vs the integrator's first-order error h_s/2·∫ẇᵀMẇ dt",
        seed="0 up to the integration error",
        ours=f"{res:.4f} J of {e_in:.1f} J (estimate {est:.4f} J); at 0.1 ms {res_fine:.5f} J (estimate {est_fine:.5f} J)",
        tolerance="= estimate ±10 % at 1 ms and at 0.1 ms",
    )
    assert res == pytest.approx(est, rel=0.1)
    assert res_fine == pytest.approx(est_fine, rel=0.1)
    # the accumulators are the integrals of the reported powers (speed drive:
    # the sprockets jump to the command inside the first step, which the
    # t = 0 sample does not show: 1e-3 and 2e-3 of the totals)
    t = r["time"]
    assert np.trapezoid(r["drive_power"], t) == pytest.approx(e_in, rel=2e-3)
    diss = np.trapezoid(r["shear_dissipation"] + r["compaction_dissipation"], t)
    assert diss == pytest.approx(float(r["dissipated_energy"][-1]), rel=3e-3)
    # instantaneous: P_drive = dT/dt (from the integrator's accelerations) +
    # dissipation + drawbar power, at every sample
    lhs = r["drive_power"]
    rhs = r["kinetic_energy_rate"] + r["shear_dissipation"] + r["compaction_dissipation"] + r["drawbar_power"]
    assert np.max(np.abs(lhs - rhs)) < 1e-9 * (np.max(np.abs(lhs)) + 1.0)


def init_error(log, values: dict) -> str:
    """The FMU's last message after exitInitializationMode refused ``values``."""
    o = open_fmu("tracked_vehicle")
    try:
        o.refused_at_initialization(values, log)
        return log.last()
    finally:
        o.cleanup()


@pytest.mark.parametrize("name, value", [("vehicle.mass", -1.0), ("vehicle.contact_length", -0.5),
                                         ("vehicle.max_substep", 0.5), ("vehicle.quadrature_points_length", 1),
                                         # single-parameter rules are declared ranges: refused when set
                                         ("vehicle.mass", 0.0), ("soil.friction_angle", 2.0)])
def test_out_of_range_parameters_are_refused_when_set(log, name, value):
    o = open_fmu("tracked_vehicle")
    s = o.slave(callbacks=log.callbacks)
    v = o.var[name]
    with pytest.raises(FMICallException):
        (s.setReal if v.type == "Real" else s.setInteger)([v.valueReference], [value])
    assert name in log.last() and str(value).rstrip("0").rstrip(".") in log.last(), log.last()
    s.freeInstance()
    o.cleanup()


@pytest.mark.parametrize("values, words", [
    ({"vehicle.tread": 0.1}, ["vehicle.tread = 0.1", "track_width"]),
    ({"vehicle.cg_longitudinal_offset": 0.2}, ["vehicle.cg_longitudinal_offset = 0.2", "contact_length/6"]),
    ({"turn.radius": 0.2}, ["turn.radius = 0.2", "tread/2"]),
    ({"turn.radius": 2.0, "turn.speed": 0.0}, ["turn.speed = 0"]),
])
def test_non_physical_combinations_are_refused_at_initialization_by_name(log, values, words):
    msg = init_error(log, values)
    for w in words:
        assert w in msg, msg
