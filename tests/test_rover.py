"""The rocker-bogie rover FMUs through fmpy, against the seeds.

* seed 000: quasi-static normal-force distribution on flat ground;
* seed 002: the differential (rocker angles opposite, chassis pitch their
  mean), the one-sided obstacle (small chassis tilt), the 7 cm step
  (normal-force spikes front > middle > rear), the wall climb (planar
  Lagrange analysis: wheel 1 leaves the wall at 2.73 s; the 3D model jams
  at the seed's torque, see the docs);
* seed 004: the single bump (front wheel pushed back while it climbs,
  middle wheel pushed forward while the rear climbs), wheels losing contact
  at higher speed or lower gravity, symmetric terrain → no roll, no yaw;
* FMU behaviour: communication-step independence, tipping over ends the
  run with fmi2Discard at the time it happened.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import fmu_path, open_fmu

PRESETS = ["rover_tohoku", "rover_ed4060", "rover_mer"]
WHEELS = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]
PROFILE = {"flat": 1, "slope": 2, "step": 3, "bump": 4, "wall": 5, "sinusoid": 6, "increasing_slope": 7, "csv": 8}
SIDE = {"both": 1, "left": 2, "right": 3}
COULOMB, PACEJKA, YOSHIDA, BEKKER = 1, 2, 3, 4


def start(preset: str) -> dict[str, float]:
    md = read_model_description(str(fmu_path(preset)))
    return {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}


def run(preset: str, stop: float, start_values: dict, outputs=None, step: float = 0.01):
    return simulate_fmu(str(fmu_path(preset)), start_time=0.0, stop_time=stop, output_interval=step,
                        start_values=start_values, output=outputs)


def lever_rule(p: dict[str, float], rocker_wheel_front: bool = True) -> tuple[float, float, float]:
    """Static normal forces (rocker wheel, bogie front wheel, bogie rear
    wheel) of one side, from the lever rule with every body's weight at its
    centre of mass; seed 000's N1 = mg|bx|/(|ax|+|bx|), N_B, N2, N3 are the
    special case of massless links and wheels. Level pose, pivot above the
    chassis centre of mass."""
    g = p["gravity"]
    s = 1.0 if rocker_wheel_front else -1.0
    dA = s * p["geometry.l1"] * math.sin(p["geometry.gamma"] / 2)   # rocker wheel from the pivot
    dB = -s * p["geometry.lb"] * math.sin(p["geometry.gamma"] / 2)  # bogie pivot from the pivot
    half = p["geometry.l2"] * math.sin(p["geometry.beta"] / 2)
    dC, dD = half, -half                                              # bogie wheels from the bogie pivot
    Ww, Wr, Wb = p["wheel.mass"] * g, p["rocker.mass"] * g, p["bogie.mass"] * g
    W_side = (p["chassis.mass"] / 2 + p["rocker.mass"] + p["bogie.mass"] + 3 * p["wheel.mass"]) * g
    rcx, bcx = p["rocker.com_x"], p["bogie.com_x"]
    # S_B = N2 + N3 from the rocker's moment about its pivot and the side's vertical balance
    S_B = (Ww * dA + Wr * rcx - W_side * dA + (Wb + 2 * Ww) * dB) / (dB - dA)
    N1 = W_side - S_B
    N2 = (Ww * (dC + dD) + Wb * bcx - S_B * dD) / (dC - dD)
    N3 = S_B - N2
    # order along the rover: the bogie wheel nearer the pivot is the middle one
    return (N1, N2, N3) if rocker_wheel_front else (N1, N3, N2)


@pytest.mark.parametrize("preset", PRESETS)
def test_flat_ground_normal_forces_match_the_quasi_static_distribution(preset):
    p = start(preset)
    sv = {"geometry.pivot_x": 0.0, "contact.model": COULOMB}
    r = run(preset, 0.5, sv, outputs=[f"wheel.{w}.normal_force" for w in WHEELS])
    p.update(sv)
    expected = lever_rule(p)
    got_left = [r[f"wheel.{w}.normal_force"][-1] for w in WHEELS[:3]]
    got_right = [r[f"wheel.{w}.normal_force"][-1] for w in WHEELS[3:]]
    print(f"{preset}: FMU {np.round(got_left, 3)} N, lever rule {np.round(expected, 3)} N")
    for got, exp in zip(got_left, expected):
        assert got == pytest.approx(exp, rel=0.01)
    assert got_left == pytest.approx(got_right, rel=1e-6), "left and right carry the same load"


def test_seed_000_formula_is_the_massless_link_limit():
    # the seed's N1, N2, N3 with all weight in the chassis, for the MER geometry
    p = start("rover_mer")
    for k in ("rocker.mass", "bogie.mass", "wheel.mass"):
        p[k] = 0.0
    N1, N2, N3 = lever_rule(p)
    m = p["chassis.mass"] / 2 * p["gravity"]
    ax = p["geometry.l1"] * math.sin(p["geometry.gamma"] / 2)
    bx = p["geometry.lb"] * math.sin(p["geometry.gamma"] / 2)
    NB = m * ax / (ax + bx)
    assert N1 == pytest.approx(m * bx / (ax + bx), rel=1e-12)
    assert N2 + N3 == pytest.approx(NB, rel=1e-12)


def test_one_sided_obstacle_rockers_turn_opposite_and_the_chassis_tilts_little():
    p = start("rover_tohoku")
    h = 0.045
    sv = {"terrain.profile": PROFILE["bump"], "terrain.side": SIDE["left"], "terrain.height": h, "terrain.length": 0.2,
          "terrain.x": 0.35, "cmd.speed.all": 3.0, "contact.model": COULOMB}
    r = run("rover_tohoku", 8.0, sv, outputs=["rocker.left", "rocker.right", "chassis.roll", "chassis.pitch",
                                              "rocker.left_pitch_world", "rocker.right_pitch_world", "chassis.x"])
    assert r["chassis.x"][-1] > 0.35 + 0.3, "the whole left side crossed the bump"
    assert np.max(np.abs(r["rocker.left"])) > 0.02, "the obstacle moved the rockers"
    assert np.allclose(r["rocker.left"], -r["rocker.right"], atol=1e-12), "differential: rockers opposite"
    mean_pitch = 0.5 * (r["rocker.left_pitch_world"] + r["rocker.right_pitch_world"])
    assert np.allclose(r["chassis.pitch"], mean_pitch, atol=1e-6), "chassis pitch is the mean rocker pitch"
    rigid_roll = math.atan(h / p["geometry.track_width"])  # all left wheels lifted, rigid suspension
    max_roll = np.max(np.abs(r["chassis.roll"]))
    print(f"one-sided bump: max roll {max_roll:.4f} rad vs {rigid_roll:.4f} rad for a rigid rover")
    assert max_roll < 0.5 * rigid_roll


@pytest.mark.parametrize("preset", PRESETS)
def test_symmetric_terrain_gives_zero_roll_and_yaw(preset):
    p = start(preset)
    r0 = p["geometry.wheel_radius"]
    sv = {"terrain.profile": PROFILE["sinusoid"], "terrain.amplitude": 0.3 * r0, "terrain.wavelength": 20 * r0,
          "cmd.speed.all": 2.0, "contact.model": PACEJKA}
    r = run(preset, 3.0, sv, outputs=["chassis.roll", "chassis.yaw", "chassis.y", "chassis.x", "chassis.pitch"])
    assert np.max(np.abs(r["chassis.pitch"])) > 1e-3, "the terrain is not flat"
    for k in ("chassis.roll", "chassis.yaw", "chassis.y"):
        assert np.max(np.abs(r[k])) < 1e-8, k


def test_seven_centimetre_step_gives_normal_force_spikes_front_over_middle_over_rear():
    # seed 002 section 7.5: 7 cm step, friction 0.3, 3 N.m per wheel, contact 1e6 / 1e4;
    # the arrival speed is not in the seed: 1.5 m/s (3 N.m cannot bring the 358 kg rover up to speed)
    sv = {"terrain.profile": PROFILE["step"], "terrain.height": 0.07, "terrain.x": 2.5, "motor.mode": 1,
          "cmd.torque.all": 3.0, "init.speed": 1.5, "contact.model": COULOMB, "contact.coulomb.friction": 0.3,
          "contact.stiffness": 1e6, "contact.damping": 1e4}
    r = run("rover_ed4060", 4.0, sv, outputs=[f"wheel.{w}.normal_force" for w in WHEELS[:3]] + ["chassis.x"], step=0.002)
    static = [r[f"wheel.{w}.normal_force"][0] for w in WHEELS[:3]]
    peaks = [np.max(r[f"wheel.{w}.normal_force"]) for w in WHEELS[:3]]
    print(f"7 cm step: static {np.round(static, 1)} N, peaks front/middle/rear {np.round(peaks, 1)} N")
    assert r["chassis.x"][-1] > 2.5 + 1.5, "the rover crossed the step"
    assert peaks[0] > peaks[1] > peaks[2] > max(static)


def bump_run(contact: dict, speed: float = 3.0):
    sv = {"terrain.profile": PROFILE["bump"], "terrain.height": 0.045, "terrain.length": 0.2, "terrain.x": 0.5,
          "cmd.speed.all": speed, **contact}
    names = [f"wheel.{w}.{q}" for w in WHEELS[:3] for q in ("longitudinal_force", "contact_angle", "slip_ratio_drive_negative")]
    r = run("rover_tohoku", 1.2 / (speed * 0.045) + 0.5, sv, outputs=names + ["chassis.x"], step=0.005)
    assert r["chassis.x"][-1] > 0.5 + 0.45, "all wheels crossed the bump"
    front_climbs = r["wheel.left_front.contact_angle"] > 0.1
    rear_climbs = r["wheel.left_rear.contact_angle"] > 0.1
    assert front_climbs.sum() > 5 and rear_climbs.sum() > 5
    col = lambda k: np.asarray(r[k])  # noqa: E731
    return {
        "front_force": col("wheel.left_front.longitudinal_force")[front_climbs].mean(),
        "middle_force": col("wheel.left_middle.longitudinal_force")[rear_climbs].mean(),
        "front_slip": col("wheel.left_front.slip_ratio_drive_negative")[front_climbs].mean(),
        "angle": col("wheel.left_front.contact_angle"),
    }


# A steep-then-saturating Yoshida curve: same f(-1) = 0.22 as the default,
# initial slope 5 instead of 0.44.
STEEP_YOSHIDA = {"contact.model": YOSHIDA, "contact.yoshida.a1": 5.0, "contact.yoshida.a2": -4.78}


@pytest.mark.parametrize("contact", [{"contact.model": COULOMB}, STEEP_YOSHIDA], ids=["coulomb", "yoshida_steep"])
def test_single_bump_front_pushed_back_climbing_middle_pushed_forward_while_rear_climbs(contact):
    # seed 004 section 5, Fig. 11: a rock of half the wheel diameter (EXP-3), speed-controlled wheels
    b = bump_run(contact)
    print(f"single bump {contact}: front wheel while climbing {b['front_force']:+.2f} N, "
          f"middle wheel while the rear climbs {b['middle_force']:+.2f} N")
    assert b["front_force"] < 0, "front wheel pushed back while it climbs"
    assert b["middle_force"] > 0, "middle wheel pushed forward while the rear climbs"
    # contact angle positive climbing then negative descending (seed 000)
    angle = b["angle"]
    assert angle.max() > 0.3 and angle.min() < -0.3
    assert np.argmax(angle) < np.argmin(angle)


def test_single_bump_with_the_default_shallow_yoshida_curve_the_front_wheel_pulls():
    """Deviation, documented: with the default load-traction factor (initial
    slope 0.44, shaped like seed 004 Fig. 10) traction grows so slowly with
    slip that the climb is traction-limited: the front wheel runs at a large
    driving slip and pulls instead of being pushed back."""
    b = bump_run({"contact.model": YOSHIDA})
    print(f"single bump, default Yoshida: front force {b['front_force']:+.2f} N at slip {b['front_slip']:+.2f}")
    assert b["front_slip"] < -0.2
    assert b["front_force"] > 0


def airborne_samples(speed: float, gravity: float) -> int:
    sv = {"terrain.profile": PROFILE["bump"], "terrain.height": 0.045, "terrain.length": 0.2, "terrain.x": 0.4,
          "cmd.speed.all": speed, "gravity": gravity, "contact.model": YOSHIDA}
    r = run("rover_tohoku", 0.4 + 0.9 / (speed * 0.045) + 0.5, sv,
            outputs=[f"wheel.{w}.in_contact" for w in WHEELS], step=0.005)
    return int(sum((~r[f"wheel.{w}.in_contact"].astype(bool)).sum() for w in WHEELS))


def test_wheels_leave_the_ground_at_higher_speed_or_lower_gravity():
    slow = airborne_samples(2.0, 9.81)
    fast = airborne_samples(25.0, 9.81)
    moon = airborne_samples(6.0, 1.62)
    earth = airborne_samples(6.0, 9.81)
    print(f"airborne wheel samples: slow {slow}, fast {fast}, 6 rad/s Earth {earth}, Moon {moon}")
    assert slow == 0, "at the test bed's speed every wheel stays on the ground"
    assert fast > 0
    assert moon > earth


def test_result_does_not_depend_on_the_communication_step():
    sv = {"terrain.profile": PROFILE["sinusoid"], "terrain.amplitude": 0.01, "terrain.wavelength": 0.5,
          "cmd.speed.all": 2.0, "contact.model": PACEJKA}
    coarse = run("rover_tohoku", 2.0, sv, outputs=["chassis.x", "chassis.z"], step=0.01)
    fine = run("rover_tohoku", 2.0, sv, outputs=["chassis.x", "chassis.z"], step=0.0025)
    dx = abs(coarse["chassis.x"][-1] - fine["chassis.x"][-1])
    dz = abs(coarse["chassis.z"][-1] - fine["chassis.z"][-1])
    print(f"10 ms vs 2.5 ms communication step after 2 s: dx = {dx:.2e} m, dz = {dz:.2e} m")
    assert dx < 1e-3 and dz < 1e-3


def test_tipping_over_ends_the_run_with_discard_and_the_time(log):
    o = open_fmu("rover_tohoku")
    s = o.slave(callbacks=log.callbacks)
    s.setReal([o.vr["limits.max_tilt"], o.vr["terrain.height"], o.vr["terrain.length"], o.vr["terrain.x"]], [0.05, 0.045, 0.2, 0.3])
    s.setInteger([o.vr["terrain.profile"], o.vr["terrain.side"]], [PROFILE["bump"], SIDE["left"]])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    s.setReal([o.vr["cmd.speed.all"]], [4.0])
    t, h = 0.0, 0.01
    with pytest.raises(FMICallException) as e:
        while t < 20:
            s.doStep(t, h)
            t += h
    assert e.value.status == 2, "fmi2Discard"
    assert "tipped over" in log.text(), log.text()
    assert s.getBooleanStatus(3)
    last = s.getRealStatus(2)
    assert t <= last <= t + h
    roll, pitch = s.getReal([o.vr["chassis.roll"], o.vr["chassis.pitch"]])
    assert max(abs(roll), abs(pitch)) > 0.045, "outputs hold the last good state, just before the tilt limit"
    s.freeInstance()
    o.cleanup()


def test_wall_climb_planar_analysis_wheel_1_leaves_the_wall_at_2_73_s(log):
    o = open_fmu("wall_climb")
    s = o.slave(callbacks=log.callbacks)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    names = ["lambda_1", "lambda_2", "lambda_3", "energy", "drive_work", "wheel1_height"]
    vrs = [o.vr[n] for n in names]
    rows, t, h = [], 0.0, 0.01
    e0 = s.getReal([o.vr["energy"]])[0]
    with pytest.raises(FMICallException) as e:
        while t < 5.0:
            s.doStep(t, h)
            t += h
            rows.append(s.getReal(vrs))
    assert e.value.status == 2, "fmi2Discard when wheel 1 leaves the wall"
    leave = s.getReal([o.vr["leave_time"]])[0]
    print(f"wall climb: wheel 1 leaves the wall at {leave:.4f} s (seed 002: 2.73 s)")
    assert leave == pytest.approx(2.73, abs=0.01)
    assert "leaves the wall" in log.last()
    a = np.array(rows)
    assert np.all(a[:-1, 1] > 0) and np.all(a[:-1, 2] > 0), "the floor carries wheels 2 and 3 throughout"
    assert np.all(a[:-1, 0] > 0), "the wall pushes wheel 1 until it leaves"
    assert a[-2, 5] > a[0, 5], "wheel 1 climbs"
    # motor work equals the energy gained
    assert a[-1, 3] - e0 == pytest.approx(a[-1, 4], rel=1e-4)
    s.freeInstance()
    o.cleanup()


def wall_run(torque_rocker_wheel: float):
    p = start("rover_ed4060")
    r0 = p["geometry.wheel_radius"]
    front_x = p["geometry.l1"] * math.sin(p["geometry.gamma"] / 2) + p["geometry.pivot_x"]
    # the planar analysis assumes rolling without slip: friction 3 (the rigid
    # solution needs 2.7); wheel 1 starts 1 mm from the wall
    sv = {"terrain.profile": PROFILE["wall"], "terrain.height": 3.0, "terrain.x": 2.0, "init.x": 2.0 - front_x - r0 - 1e-3,
          "motor.mode": 1, "contact.model": COULOMB, "contact.coulomb.friction": 3.0,
          "cmd.torque.left_front": torque_rocker_wheel, "cmd.torque.right_front": torque_rocker_wheel,
          "cmd.torque.left_middle": 25.0, "cmd.torque.right_middle": 25.0,
          "cmd.torque.left_rear": 25.0, "cmd.torque.right_rear": 25.0}
    return run("rover_ed4060", 4.0, sv, outputs=["wheel.left_front.normal_force_secondary", "chassis.z", "chassis.pitch"], step=0.01)


def test_3d_wall_climb_at_the_seed_torque_jams_and_climbs_with_more():
    """The planar analysis has no floor under wheel 1; the 3D model does, and
    the floor friction takes part of the wheel torque (docs: 'the wall climb
    in 3D'). At the seed's 140 N.m per rocker wheel (T_u = 280 N.m per pair)
    wheel 1 stays jammed in the corner; about 7 % more torque climbs."""
    jam = wall_run(140.0)
    climb = wall_run(150.0)
    rise_jam = jam["chassis.z"].max() - jam["chassis.z"][0]
    rise_climb = climb["chassis.z"].max() - climb["chassis.z"][0]
    print(f"3D wall: chassis rise {rise_jam:.3f} m at 140 N.m, {rise_climb:.3f} m at 150 N.m")
    assert rise_jam < 0.01
    assert rise_climb > 0.05


def test_csv_terrain_from_the_fmu_resources_and_from_an_absolute_path(tmp_path):
    """A piecewise-linear z = g(x) from a CSV file: the profile shipped in the
    FMU's resources/ (relative path) and one written by the user (absolute)."""
    shipped = run("rover_mer", 20.0, {"terrain.profile": PROFILE["csv"], "terrain.csv": "terrain/rock_garden.csv",
                                      "cmd.speed.all": 3.0, "contact.model": PACEJKA},
                  outputs=["chassis.x", "chassis.z", "wheel.left_front.contact_angle"])
    assert shipped["chassis.x"][-1] > 3.6, "crossed the three rocks"
    assert np.max(shipped["wheel.left_front.contact_angle"]) > 0.2, "the rocks were felt"
    ramp = tmp_path / "ramp.csv"
    ramp.write_text("x,z\n0,0\n1,0\n3,0.2\n")
    user = run("rover_mer", 10.0, {"terrain.profile": PROFILE["csv"], "terrain.csv": str(ramp),
                                   "cmd.speed.all": 3.0, "contact.model": PACEJKA}, outputs=["chassis.x", "chassis.z"])
    z0 = user["chassis.z"][0]
    x, z = user["chassis.x"][-1], user["chassis.z"][-1]
    assert x > 3.0 + 0.71, "even the rear wheels (0.70 m behind the centre) are past the ramp"
    assert z - z0 == pytest.approx(0.2, abs=0.005), "the chassis rose by the 0.2 m of the ramp"


def test_bad_csv_terrain_gives_an_error_with_the_line(log, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("x,z\n0,0\n1,oops\n")
    o = open_fmu("rover_mer")
    s = o.slave(callbacks=log.callbacks)
    s.setInteger([o.vr["terrain.profile"]], [PROFILE["csv"]])
    s.setString([o.vr["terrain.csv"]], [str(bad)])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    assert "line 3" in log.last() or "line" in log.last(), log.last()
    s.freeInstance()
    o.cleanup()
