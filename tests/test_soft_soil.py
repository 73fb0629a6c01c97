"""Terramechanics through the FMUs (issue: soft soil).

* The wheel rig on Bekker-Wong soil: drawbar-pull coefficient and torque
  against slip on several library soils, with the physical trends the
  Wong-Reece model must show.
* The rover on soft soil: the slope climb of seed 004 EXP-1 - on an
  increasing slope the body slows and stops while the wheels keep turning
  and the seed-004 slip goes to -1; the stall inclination per soil.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import fmu_path

RIG = str(fmu_path("wheel_rig"))
SOIL = {i.name: int(i.value) for i in next(t for t in read_model_description(RIG).typeDefinitions if t.name == "Soil").items}
BEKKER, YOSHIDA, COULOMB = 4, 3, 1
SOILS = ["dry_sand", "lete_sand", "lunar_nominal"]


def rig_sweep(soil: str, lo: float = 0.0, hi: float = 0.9, n: int = 46, load: float = 107.6):
    t = np.linspace(0.0, 1.0, n)
    sig = np.zeros(n, dtype=[("time", float), ("cmd.slip", float)])
    sig["time"], sig["cmd.slip"] = t, np.linspace(lo, hi, n)
    return simulate_fmu(RIG, stop_time=1.0, output_interval=1.0 / (n - 1), input=sig,
                        start_values={"contact.model": BEKKER, "soil.name": SOIL[soil], "rig.radius": 0.13,
                                      "rig.width": 0.16, "rig.load": load},
                        output=["slip_ratio_drive_positive", "drawbar_pull_coefficient", "torque_coefficient", "sinkage"])


@pytest.mark.parametrize("soil", SOILS + ["sandy_loam_lll_15", "clayey_soil_thailand_38"])
def test_drawbar_pull_and_torque_rise_with_slip_on_every_soil(soil):
    r = rig_sweep(soil)
    s = np.asarray(r["slip_ratio_drive_positive"][1:])
    dp = np.asarray(r["drawbar_pull_coefficient"][1:])
    tq = np.asarray(r["torque_coefficient"][1:])
    assert np.all(np.diff(s) > 0)
    assert np.all(np.diff(dp) > -1e-9), "drawbar pull rises with slip"
    assert np.all(np.diff(tq) > -1e-9), "driving torque rises with slip"
    assert np.all(tq > dp), "the torque also pays the compaction and bulldozing-free rolling resistance"
    print(f"{soil}: DP/W at slip 0.1 / 0.3 / 0.6 = {np.interp([0.1, 0.3, 0.6], s, dp).round(3)}")


def test_on_loose_sand_drawbar_pull_is_negative_at_low_slip_and_positive_at_high_slip():
    r = rig_sweep("dry_sand")
    s, dp = np.asarray(r["slip_ratio_drive_positive"]), np.asarray(r["drawbar_pull_coefficient"])
    assert np.interp(0.05, s, dp) < 0
    assert np.interp(0.8, s, dp) > 0


def test_sinkage_rises_with_load():
    z = [rig_sweep("dry_sand", 0.2, 0.2, 2, load)["sinkage"][-1] for load in (50.0, 100.0, 200.0, 400.0)]
    assert np.all(np.diff(z) > 0), z


def slope_climb(contact: dict, stop: float = 40.0):
    """Tohoku test bed climbing an increasing slope (seed 004 EXP-1): flat for
    0.3 m, then 0.35 rad more inclination per metre; wheels at a constant
    commanded speed."""
    sv = {"terrain.profile": 7, "terrain.x": START, "terrain.rate": RATE, "terrain.max_angle": 0.9,
          "cmd.speed.all": 2.0, **contact}
    wheels = ["left_front", "left_middle", "left_rear"]
    out = ["chassis.x", "chassis.vx", "chassis.pitch"] + [f"wheel.{w}.{q}" for w in wheels for q in ("slip_ratio_drive_negative", "spin_rate")]
    return simulate_fmu(str(fmu_path("rover_tohoku")), stop_time=stop, output_interval=0.05, start_values=sv, output=out)


RATE, START = 0.35, 0.3


def stall(r) -> tuple[float, float]:
    """Inclination of the ground under the chassis centre (rad) and time at
    which the body stops."""
    v = np.asarray(r["chassis.vx"])
    t = np.asarray(r["time"])
    moving = np.nonzero(v > 0.05 * v.max())[0]
    i = moving[-1] + 1
    assert i < len(t) - 20, "the rover stalls before the end of the run"
    return RATE * (float(r["chassis.x"][-1]) - START), float(t[i])


@pytest.mark.parametrize("contact, limit", [({"contact.model": YOSHIDA}, 0.22)], ids=["yoshida"])
def test_slope_climb_body_stops_while_the_wheels_turn_and_slip_goes_to_minus_one(contact, limit):
    """Stall where the traction limit equals the slope: tan(theta) = f(-1)
    (the traction coefficient at slip -1) for a slip-based law."""
    r = slope_climb(contact)
    inclination, t_stop = stall(r)
    slips = [np.asarray(r[f"wheel.{w}.slip_ratio_drive_negative"]) for w in ("left_front", "left_middle", "left_rear")]
    spins = [np.asarray(r[f"wheel.{w}.spin_rate"]) for w in ("left_front", "left_middle", "left_rear")]
    t = np.asarray(r["time"])
    early = (t > 2.0) & (t < 4.0)
    print(f"{contact}: stalls at {math.degrees(inclination):.1f} deg after {t_stop:.1f} s; "
          f"final slips {[round(float(s[-1]), 3) for s in slips]}")
    assert np.all(np.abs(np.concatenate([s[early] for s in slips])) < 0.6), "moderate slip on the gentle part"
    for s, w in zip(slips, spins):
        assert s[-1] < -0.95, "slip goes to -1 (seed 004 convention)"
        assert w[-1] > 1.5, "the wheels keep turning"
    assert inclination == pytest.approx(math.atan(limit), abs=math.radians(1.5))


def wheel_dp_max_over_w(soil: str, radius: float, width: float, load: float) -> float:
    """The wheel rig's drawbar-pull coefficient at slip 1 (wheel spinning on a
    stalled carriage) for the rover's wheel and per-wheel load."""
    r = simulate_fmu(RIG, stop_time=0.01, output_interval=0.01, output=["drawbar_pull_coefficient"],
                     start_values={"contact.model": BEKKER, "soil.name": SOIL[soil], "rig.radius": radius,
                                   "rig.width": width, "rig.load": load, "cmd.slip": 1.0, "cmd.reference_speed": 2.0 * radius})
    return float(r["drawbar_pull_coefficient"][-1])


@pytest.mark.parametrize("soil", SOILS)
def test_mer_slope_climb_on_bekker_wong_soil_stalls_where_the_wheel_runs_out_of_drawbar_pull(soil):
    """Seed 004 EXP-1 on soft soil: the MER-class rover on an increasing slope
    stalls (body at rest, wheels turning, slip -> -1) at the inclination whose
    tangent is the wheel's drawbar-pull coefficient at slip 1, from the
    wheel rig FMU under the rover's mean wheel load."""
    md = read_model_description(str(fmu_path("rover_mer")))
    p = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}
    mass = p["chassis.mass"] + 2 * (p["rocker.mass"] + p["bogie.mass"]) + 6 * p["wheel.mass"]
    dpw = wheel_dp_max_over_w(soil, p["geometry.wheel_radius"], p["geometry.wheel_width"], mass * p["gravity"] / 6)
    wheels = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]
    out = ["chassis.vx", "chassis.x"] + [f"wheel.{w}.{q}" for w in wheels for q in ("normal_force", "contact_angle", "slip_ratio_drive_negative", "spin_rate")]
    r = simulate_fmu(str(fmu_path("rover_mer")), stop_time=25.0, output_interval=0.05, output=out, start_values={
        "terrain.profile": 7, "terrain.x": 0.5, "terrain.rate": 0.25, "terrain.max_angle": 1.0,
        "cmd.speed.all": 2.0, "contact.model": BEKKER, "soil.name": SOIL[soil]})
    last = r[-1]
    sn = sum(last[f"wheel.{w}.normal_force"] * math.sin(last[f"wheel.{w}.contact_angle"]) for w in wheels)
    cn = sum(last[f"wheel.{w}.normal_force"] * math.cos(last[f"wheel.{w}.contact_angle"]) for w in wheels)
    stall = math.atan2(sn, cn)
    print(f"MER on {soil}: stalls on a {math.degrees(stall):.2f} deg slope (load-weighted contact angle); "
          f"wheel rig atan(DP/W at slip 1) = {math.degrees(math.atan(dpw)):.2f} deg (DP/W = {dpw:.3f})")
    assert last["chassis.x"] > 0.5, "it climbed onto the slope"
    assert abs(last["chassis.vx"]) < 2e-3, "the body stopped"
    for w in wheels:
        assert last[f"wheel.{w}.spin_rate"] > 1.9, "the wheels keep turning"
        assert last[f"wheel.{w}.slip_ratio_drive_negative"] < -0.95, "slip -> -1 (seed 004 convention)"
    assert stall == pytest.approx(math.atan(dpw), abs=math.radians(3.0))
