"""The tracked_vehicle FMU through fmpy, against closed forms evaluated here
independently of the Rust code: seed 003 (Alexa et al., Mathematics 2023,
11, 3735) eq. 21 (Bekker compaction resistance, Janosi-Hanamoto thrust) in
straight running, eqs. 22 (load factor) and 35 (transverse resistance
coefficient) plus the force and moment balance in a steady turn, the energy
balance, and non-physical parameters refused by name.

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
            "left.load", "left.sinkage", "drawbar_pull", "u", "yaw_rate"]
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
    # power = dissipation in a steady turn: sum of belt speed x thrust
    rs = par("vehicle.sprocket_radius")
    assert t["drive_power"] == pytest.approx(rs * (t["left.sprocket_speed"] * t["left.thrust"]
                                                   + t["right.sprocket_speed"] * t["right.thrust"]), rel=1e-12)

    # the dynamic FMU, started at rest and driven at those sprocket speeds, settles into that turn
    outs = ["yaw_rate", "speed", "u", "v", "drive_power", "left.thrust", "right.thrust", "turning_radius"]
    d = run({"soil.name": SOIL[soil_key], "cmd.left_speed": t["left.sprocket_speed"],
             "cmd.right_speed": t["right.sprocket_speed"]}, 6.0, outs)[-1]
    assert float(d["yaw_rate"]) == pytest.approx(wz, rel=1e-4)
    assert float(d["speed"]) == pytest.approx(speed, rel=1e-4)
    assert float(d["turning_radius"]) == pytest.approx(radius, rel=1e-4)
    assert float(d["drive_power"]) == pytest.approx(t["drive_power"], rel=1e-3)


@pytest.mark.parametrize("start", [
    {"cmd.left_speed": 4.0, "cmd.right_speed": 6.0, "cmd.drawbar_force": 80.0},
    {"vehicle.drive_mode": 2, "cmd.left_torque": 25.0, "cmd.right_torque": 12.0, "cmd.drawbar_force": 40.0},
])
def test_drive_energy_is_kinetic_energy_plus_dissipation_plus_drawbar_work(start):
    """Energy balance over a 3 s manoeuvre from rest: the drive energy equals
    the kinetic energy plus the shear and compaction dissipation plus the
    work against the drawbar load, to 0.2 % of the drive energy (first-order
    implicit velocity update with 1 ms sub-steps, trapezoidal energy sums)."""
    outs = ["drive_energy", "kinetic_energy", "dissipated_energy", "drawbar_work", "drive_power",
            "shear_dissipation", "compaction_dissipation", "drawbar_power", "kinetic_energy_rate"]
    r = run({"soil.name": SOIL["dry_sand"], **start}, 3.0, outs, interval=0.001)
    e_in = float(r["drive_energy"][-1])
    assert e_in > 50.0
    out = float(r["kinetic_energy"][-1] + r["dissipated_energy"][-1] + r["drawbar_work"][-1])
    assert out == pytest.approx(e_in, rel=2e-3)
    # the accumulators are the integrals of the reported powers
    t = r["time"]
    assert np.trapezoid(r["drive_power"], t) == pytest.approx(e_in, rel=1e-2)
    diss = np.trapezoid(r["shear_dissipation"] + r["compaction_dissipation"], t)
    assert diss == pytest.approx(float(r["dissipated_energy"][-1]), rel=1e-2)
    # instantaneous balance: P_drive = dT/dt + dissipation + drawbar power
    k = len(t) // 2
    assert float(r["drive_power"][k]) == pytest.approx(float(
        r["kinetic_energy_rate"][k] + r["shear_dissipation"][k] + r["compaction_dissipation"][k]
        + r["drawbar_power"][k]), rel=1e-6)


def init_error(log, values: dict) -> str:
    o = open_fmu("tracked_vehicle")
    s = o.slave(callbacks=log.callbacks)
    try:
        for name, value in values.items():
            v = o.var[name]
            if v.type == "Real":
                s.setReal([v.valueReference], [value])
            else:
                s.setInteger([v.valueReference], [value])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.exitInitializationMode()
        return log.last()
    finally:
        s.freeInstance()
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
