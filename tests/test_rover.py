"""The rocker-bogie rover FMUs through fmpy, against the seeds.

* seed 000: quasi-static normal-force distribution on flat ground;
* seed 002: the differential (rocker angles opposite, chassis pitch their
  mean), the one-sided obstacle (small chassis tilt), the 7 cm step
  (normal-force spikes front > middle > rear); the wall climb is in
  tests/test_wall_climb.py;
* seed 004: wheels losing contact at higher speed or lower gravity,
  symmetric terrain → no roll, no yaw (the single bump of Fig. 11 is in
  tests/test_seed004.py);
* FMU behaviour: communication-step independence, tipping over ends the
  run with fmi2Discard at the time it happened.
"""
from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import ROOT, fmu_path, open_fmu

sys.path.insert(0, str(ROOT / "tools" / "demo"))
import rover_sets  # noqa: E402  (models/rover/*.toml as FMU start values)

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
def test_flat_ground_normal_forces_match_the_quasi_static_distribution(preset, validation):
    p = start(preset)
    sv = {"geometry.pivot_x": 0.0, "contact.model": COULOMB}
    r = run(preset, 0.5, sv, outputs=[f"wheel.{w}.normal_force" for w in WHEELS])
    p.update(sv)
    expected = lever_rule(p)
    got_left = [r[f"wheel.{w}.normal_force"][-1] for w in WHEELS[:3]]
    got_right = [r[f"wheel.{w}.normal_force"][-1] for w in WHEELS[3:]]
    print(f"{preset}: FMU {np.round(got_left, 3)} N, lever rule {np.round(expected, 3)} N")
    worst = max(abs(g / e - 1) for g, e in zip(got_left, expected))
    validation.record(
        id=f"seed000-flat-normal-forces-{preset.removeprefix('rover_')}",
        scenario=f"seed 000 quasi-static distribution on flat ground at rest, {preset} (lever rule with link and wheel weights)",
        quantity="N1 / N2 / N3 of one side",
        seed=" / ".join(f"{e:.5g}" for e in expected) + " N (lever rule)",
        ours=" / ".join(f"{g:.5g}" for g in got_left) + f" N (worst {100 * worst:.3f} %)",
        tolerance="±0.05 % each",
    )
    for got, exp in zip(got_left, expected):
        assert got == pytest.approx(exp, rel=5e-4)
    assert got_left == pytest.approx(got_right, rel=1e-6), "left and right carry the same load"


def test_seed_000_formula_is_the_massless_link_limit(validation):
    """The FMU with (nearly) massless links and wheels against seed 000's
    closed form N1 = mg|bx|/(|ax|+|bx|), N_B = mg|ax|/(|ax|+|bx|),
    N2 = N_B|dx|/(|cx|+|dx|), N3 = N_B|cx|/(|cx|+|dx|) (ED4060 geometry: pivot at the chassis centre of mass, wheel centres level). Links and wheels at the FMU's smallest
    mass, 1 g (1e-5 of the chassis), inertias at their smallest."""
    p = start("rover_ed4060")
    sv = {"geometry.pivot_x": 0.0, "contact.model": COULOMB}
    for body in ("rocker", "bogie"):
        sv[f"{body}.mass"] = 1e-3
        for ax in ("xx", "yy", "zz"):
            sv[f"{body}.inertia_{ax}"] = 1e-6
    sv.update({"wheel.mass": 1e-3, "wheel.spin_inertia": 1e-6, "wheel.transverse_inertia": 1e-6})
    r = run("rover_ed4060", 0.5, sv, outputs=[f"wheel.{w}.normal_force" for w in WHEELS[:3]])
    N1, N2, N3 = (r[f"wheel.{w}.normal_force"][-1] for w in WHEELS[:3])
    m_side = (p["chassis.mass"] / 2 + 2 * 1e-3 + 3 * 1e-3) * p["gravity"]  # half the rover, every body
    ax = p["geometry.l1"] * math.sin(p["geometry.gamma"] / 2)
    bx = p["geometry.lb"] * math.sin(p["geometry.gamma"] / 2)
    cx = dx = p["geometry.l2"] * math.sin(p["geometry.beta"] / 2)
    NB = m_side * ax / (ax + bx)
    seed = (m_side * bx / (ax + bx), NB * dx / (cx + dx), NB * cx / (cx + dx))
    print(f"massless links: FMU {N1:.4f} / {N2:.4f} / {N3:.4f} N, seed 000 {seed[0]:.4f} / {seed[1]:.4f} / {seed[2]:.4f} N")
    validation.record(
        id="seed000-massless-normal-forces-ed4060",
        scenario="seed 000 quasi-static normal forces, ED4060 geometry, links and wheels of 1 g",
        quantity="N1 / N2 / N3 of one side",
        seed=" / ".join(f"{v:.5g}" for v in seed) + " N (closed form)",
        ours=f"{N1:.5g} / {N2:.5g} / {N3:.5g} N",
        tolerance="±0.05 % each",
    )
    for got, exp in zip((N1, N2, N3), seed):
        assert got == pytest.approx(exp, rel=5e-4)


def rotation(roll, pitch, yaw):
    """Chassis -> world rotation from the Tait-Bryan z-y-x angles of the outputs."""
    cr, sr, cp, sp, cy, sy = np.cos(roll), np.sin(roll), np.cos(pitch), np.sin(pitch), np.cos(yaw), np.sin(yaw)
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    return rz @ ry @ rx


BUMP_H, BUMP_L, BUMP_X = 0.045, 0.2, 0.35


def one_sided_bump_run(mode: int):
    """Tohoku test bed at 3 rad/s over a 45 mm bump (half the wheel diameter)
    under the left wheels only; differential.mode 1 = coupled, 2 = locked."""
    sv = {"terrain.profile": PROFILE["bump"], "terrain.side": SIDE["left"], "terrain.height": BUMP_H,
          "terrain.length": BUMP_L, "terrain.x": BUMP_X, "cmd.speed.all": 3.0, "contact.model": COULOMB,
          "differential.mode": mode}
    out = ["chassis.x", "chassis.y", "chassis.z", "chassis.roll", "chassis.pitch", "chassis.yaw",
           "rocker.left", "rocker.right"]
    out += [f"wheel.{w}.{q}" for w in WHEELS for q in ("centre_x", "centre_y", "centre_z", "penetration", "normal_force")]
    return run("rover_tohoku", 8.0, sv, outputs=out, step=0.01)


@pytest.fixture(scope="module")
def bump_runs():
    return {mode: one_sided_bump_run(mode) for mode in (1, 2)}


def rocker_angles_from_positions(r, p):
    """Each rocker's angle relative to the chassis, recovered from the world
    positions of its wheel centre (FMU output) and its pivot (chassis pose +
    the pivot offset), not from the angle outputs: the pivot-to-wheel vector
    in chassis axes is the level-pose arm (l1 sin(gamma/2), 0, -l1 cos(gamma/2))
    turned about +y by the rocker angle. Returns (left, right, worst arm-length error)."""
    sg, cg = math.sin(p["geometry.gamma"] / 2), math.cos(p["geometry.gamma"] / 2)
    level = math.atan2(p["geometry.l1"] * sg, -p["geometry.l1"] * cg)
    angles, arm_err = [], 0.0
    for side, w in ((1.0, "left_front"), (-1.0, "right_front")):
        th = np.empty(len(r["time"]))
        for k in range(len(th)):
            rot = rotation(r["chassis.roll"][k], r["chassis.pitch"][k], r["chassis.yaw"][k])
            pos = np.array([r["chassis.x"][k], r["chassis.y"][k], r["chassis.z"][k]])
            pivot = pos + rot @ np.array([p["geometry.pivot_x"], side * p["geometry.track_width"] / 2, p["geometry.pivot_z"]])
            centre = np.array([r[f"wheel.{w}.centre_{c}"][k] for c in "xyz"])
            v = rot.T @ (centre - pivot)
            th[k] = math.atan2(v[0], v[2]) - level
            arm_err = max(arm_err, abs(np.linalg.norm(v) - p["geometry.l1"]), abs(v[1]))
        angles.append(th)
    return angles[0], angles[1], arm_err


def test_differential_recovered_from_wheel_and_pivot_positions(bump_runs):
    """Seed 002 section 5 from geometry: the rocker angles recovered from the
    wheel-centre and pivot positions turn opposite with the differential, and
    stay at zero with the rockers locked; the recovered angles are the
    reported ones, and the wheel centres lie one radius (less the reported
    penetration) from the analytic ground."""
    p = start("rover_tohoku")
    r0 = p["geometry.wheel_radius"]
    for mode, r in bump_runs.items():
        left, right, arm_err = rocker_angles_from_positions(r, p)
        assert arm_err < 1e-9, "the wheel sits on a rigid rocker arm"
        print(f"mode {mode}: max |rocker| from positions {np.max(np.abs(left)):.4f} rad, "
              f"max |left + right| {np.max(np.abs(left + right)):.2e} rad")
        if mode == 1:
            assert np.max(np.abs(left)) > 0.05, "the bump turned the rockers"
            assert np.max(np.abs(left + right)) < 1e-9, "differential: rockers turn opposite"
        else:
            assert np.max(np.abs(left)) < 1e-9 and np.max(np.abs(right)) < 1e-9, "locked rockers"
        assert np.max(np.abs(left - r["rocker.left"])) < 1e-9
        assert np.max(np.abs(right - r["rocker.right"])) < 1e-9
        # ground contact: right wheels on flat ground, left wheels over the bump
        xs = np.linspace(BUMP_X - BUMP_L / 2, BUMP_X + BUMP_L / 2, 4001)
        for w in WHEELS:
            cx, cz = np.asarray(r[f"wheel.{w}.centre_x"]), np.asarray(r[f"wheel.{w}.centre_z"])
            on = np.asarray(r[f"wheel.{w}.normal_force"]) > 0
            if w.startswith("left"):
                gx = np.concatenate([xs, [-1e3, 1e3]])
                gz = np.where(np.abs(gx - BUMP_X) < BUMP_L / 2, BUMP_H * (1 + np.cos(2 * np.pi * (gx - BUMP_X) / BUMP_L)) / 2, 0.0)
                # nearest ground point: the bump curve or the flat floor below
                dist = np.min(np.hypot(cx[:, None] - gx[None, :], cz[:, None] - gz[None, :]), axis=1)
                dist = np.minimum(dist, np.where(np.abs(cx - BUMP_X) >= BUMP_L / 2 - 1e-12, cz, np.inf))
                tol = 2e-4  # the grid spacing of the sampled curve (50 um) and its curvature
            else:
                dist, tol = cz, 1e-9
            gap = dist - (r0 - np.asarray(r[f"wheel.{w}.penetration"]))
            assert np.max(np.abs(gap[on])) < tol, f"{w}: wheel centre one radius from the ground"


def test_differential_shares_load_and_limits_roll_on_a_one_sided_obstacle(bump_runs, validation):
    """The physical effect of the differential (seed 002 section 7.5.1: without
    it the difference of the side loads grows and the vehicle may topple): the
    same test bed over the same one-sided bump with the rockers coupled and
    locked. Closed form for the coupled roll: the rocker wheel raised by h
    lifts its pivot by h*bx/(ax+bx) (lever rule of the rocker), the chassis
    rolls atan(h*bx/(ax+bx)/track)."""
    p = start("rover_tohoku")
    res = {}
    for mode, r in bump_runs.items():
        n = np.array([r[f"wheel.{w}.normal_force"] for w in WHEELS])
        weight = n[:, 0].sum()
        # largest left/right imbalance of the side loads per total weight,
        # averaged over 0.1 s (10 samples): the load transfer the seed speaks
        # of. The instantaneous peak is an impact spike as the wheels leave
        # the bump, sampled every 10 ms, and depends on the integrator, not on
        # the differential: with the differential it was 0.37 (fixed 1 ms and
        # 2 ms steps), 0.46 (the step control at rtol 1e-4) and 0.59 (rtol
        # 1e-5) of the weight, where the 0.1 s mean is 0.18-0.19 in all four.
        imbalance = np.abs(np.convolve(n[:3].sum(0) - n[3:].sum(0), np.ones(10) / 10, mode="valid"))
        res[mode] = dict(roll=float(np.max(np.abs(r["chassis.roll"]))),
                         share=float(np.max(imbalance)) / weight,
                         lifted=int(np.sum(n <= 0)))
    ax = p["geometry.l1"] * math.sin(p["geometry.gamma"] / 2)
    bx = p["geometry.lb"] * math.sin(p["geometry.gamma"] / 2)
    roll_cf = math.atan(BUMP_H * bx / (ax + bx) / p["geometry.track_width"])
    c, k = res[1], res[2]
    print(f"coupled: roll {c['roll']:.4f} rad (closed form {roll_cf:.4f}), max side imbalance {100 * c['share']:.0f} % W, "
          f"wheel-off samples {c['lifted']}; locked: roll {k['roll']:.4f} rad, imbalance {100 * k['share']:.0f} % W, "
          f"wheel-off samples {k['lifted']}")
    validation.record(
        id="seed002-5-differential-roll-coupled",
        scenario="seed 002 §5 differential, Tohoku test bed, 45 mm bump under the left wheels, 3 rad/s",
        quantity="max chassis roll with the differential",
        seed=f"{roll_cf:.4f} rad (closed form, rocker wheel raised)",
        ours=f"{c['roll']:.4f} rad",
        tolerance="−20 % .. +5 %",
    )
    validation.record(
        id="seed002-5-differential-vs-locked",
        scenario="seed 002 §7.5.1 'without the differential': same run, rockers locked to the chassis",
        quantity="max roll; max left − right side load per weight (0.1 s mean); wheel-off samples of 800 × 6 (coupled / locked)",
        seed="larger without the differential (no number)",
        ours=(f"roll {c['roll']:.4f} / {k['roll']:.4f} rad; imbalance {100 * c['share']:.0f} / {100 * k['share']:.0f} % W; "
              f"off {c['lifted']} / {k['lifted']}"),
        tolerance="locked > 1.3 × / 1.5 × / 3 × coupled",
    )
    assert roll_cf * 0.8 < c["roll"] < roll_cf * 1.05
    assert k["roll"] > 1.3 * c["roll"]
    assert k["share"] > 1.5 * c["share"]
    assert k["lifted"] > 3 * c["lifted"]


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


def mtv_start_values() -> dict[str, float]:
    """Seed 002 section 7.5's stainless-steel MTV (models/rover/mtv.toml, every
    value cited or marked an estimate there) as start values of the
    rover_ed4060 FMU, which exposes every parameter of the file."""
    return rover_sets.start_values("mtv")


# Seed 002 section 7.5.1 reads "the maximum height of the obstacle is 9.2 times
# the radius of the wheel": 2.3 m for the 0.25 m wheel, above the MTV's rocker
# pivot (1.31 m) and not climbable by any rocker-bogie of this size. We read it
# as 0.23 m (0.92 wheel radii; or 9.2 radii of a 2.5 cm wheel): an ASSUMPTION.
# The obstacle's shape and length are not in the text: a cosine bump 2 m long
# (steepest 20 deg). The arrival speed is not given either: from rest, 3 N.m
# per wheel accelerates the 982 kg MTV slowly (its six 94 kg rings
# add 565 kg of rolling inertia), it meets the obstacle at 0.3 m/s, cannot
# climb it and rolls back (asserted below); 1.5 m/s assumed, as for the step.
MTV_OBSTACLE = {"terrain.profile": PROFILE["bump"], "terrain.side": SIDE["left"], "terrain.height": 0.23,
                "terrain.length": 2.0, "terrain.x": 3.0, "motor.mode": 1, "cmd.torque.all": 3.0,
                "init.speed": 1.5, "contact.model": COULOMB}


def test_seed_002_one_sided_obstacle_with_the_stainless_steel_mtv(validation):
    """Seed 002 section 7.5.1 with the seed's vehicle (MTV, g = 9.8, mu = 0.3,
    3 N.m per wheel, Kw = 1e6, Dw = 1e4), 15 s sampled every 0.05 s as the
    seed did. The seed: mean normal force 1781 N on the obstacle (left) side,
    1357 N on the other, difference 424 N, difference of the maxima 510 N.
    DEVIATION, not tuned: our left and right means are equal within 1 %
    (a differential with a centred centre of mass shares the load equally up
    to the roll's lateral shift of the centre of mass, which favours the LOW
    side); the seed's 31 % excess of the high side over the low one would need the centre of
    mass 0.07 track widths (8 cm on the estimated 1.2 m track) towards the obstacle for the whole run, which no
    rocker-bogie statics gives. The seed's Simscape geometry (CAD model, not
    in the text), obstacle shape and contact are unknown. What does
    reproduce: the per-wheel mean over both sides, i.e. the MTV's weight.
    While the left wheels cross, the LOW (right) side carries 2 % more."""
    sv = {**mtv_start_values(), **MTV_OBSTACLE}
    r = run("rover_ed4060", 15.0, sv, outputs=[f"wheel.{w}.{q}" for w in WHEELS for q in ("normal_force", "centre_x")]
            + ["chassis.x"], step=0.05)
    left = np.array([r[f"wheel.{w}.normal_force"] for w in WHEELS[:3]])
    right = np.array([r[f"wheel.{w}.normal_force"] for w in WHEELS[3:]])
    # the passage: any left wheel over the obstacle's base (centre within L/2 + r of its middle)
    reach = MTV_OBSTACLE["terrain.length"] / 2 + sv["geometry.wheel_radius"]
    over = np.any([np.abs(np.asarray(r[f"wheel.{w}.centre_x"]) - MTV_OBSTACLE["terrain.x"]) < reach for w in WHEELS[:3]], axis=0)
    pass_l, pass_r = left[:, over].mean(), right[:, over].mean()
    assert r["chassis.x"][-1] > 3.0 + 1.0 + 1.2, "the whole left side crossed the obstacle"
    mean_l, mean_r = left.mean(), right.mean()
    diff, diff_max = mean_l - mean_r, left.max() - right.max()
    both = 0.5 * (mean_l + mean_r)
    print(f"MTV one-sided obstacle: mean left {mean_l:.0f} N, right {mean_r:.0f} N, difference {diff:.0f} N, "
          f"difference of the maxima {diff_max:.0f} N, both sides {both:.0f} N per wheel; during the passage "
          f"({over.sum()} samples) left {pass_l:.0f} N, right {pass_r:.0f} N")
    dev = "deviation: ours within ±1 % of the both-side mean"
    for key, quantity, seed, ours, tol in [
        ("mean-per-wheel", "mean normal force per wheel, both sides", "1569 N ((1781 + 1357)/2)", f"{both:.0f} N", "±3 %"),
        ("mean-left", "mean normal force per wheel, obstacle side", "1781 N",
         f"{mean_l:.0f} N (deviation {mean_l - 1781:+.0f} N)", dev),
        ("mean-right", "mean normal force per wheel, other side", "1357 N",
         f"{mean_r:.0f} N (deviation {mean_r - 1357:+.0f} N)", dev),
        ("mean-normal-diff", "mean normal force, obstacle side − other side", "424 N",
         f"{diff:.0f} N (deviation)", "deviation: magnitude < 1 % of the mean"),
        ("max-normal-diff", "largest normal force, obstacle side − other side", "510 N",
         f"{diff_max:.0f} N (deviation: impacts on the bump)", "deviation: > 0 (sign only)"),
        ("passage-sides", "mean normal force per wheel while the left wheels cross, obstacle side / other side",
         "1781 / 1357 N (whole run)", f"{pass_l:.0f} / {pass_r:.0f} N", "deviation: other side > obstacle side"),
    ]:
        validation.record(id=f"seed002-7.5.1-{key}", scenario="seed 002 §7.5.1 one-sided obstacle (MTV, 0.23 m assumed)",
                          quantity=quantity, seed=seed, ours=ours, tolerance=tol)
    assert both == pytest.approx(1569.0, rel=0.03), "the MTV's weight per wheel"
    assert abs(mean_l - mean_r) < 0.01 * both, "deviation from the seed's 424 N, documented above"
    assert diff_max > 0, "the obstacle side carries the largest load"
    assert over.sum() > 20 and pass_r > pass_l, "while it crosses, the low side carries more (roll shifts the weight)"
    rest = run("rover_ed4060", 15.0, {**sv, "init.speed": 0.0}, outputs=["chassis.x", "chassis.vx"], step=0.05)
    print(f"from rest: at most {rest['chassis.x'].max():.2f} m, {rest['chassis.vx'].max():.2f} m/s; "
          f"after 15 s at {rest['chassis.x'][-1]:.2f} m")
    assert rest["chassis.vx"].max() < 0.35 and rest["chassis.x"][-1] < 0.5, "from rest 3 N.m cannot climb it"


def test_seed_002_seven_centimetre_step_with_the_stainless_steel_mtv(validation):
    # seed 002 section 7.5.2: 7 cm step, the stainless-steel MTV, g = 9.8, friction 0.3,
    # 3 N.m per wheel, contact 1e6 / 1e4; the arrival speed is not in the seed: 1.5 m/s
    # (3 N.m cannot bring the 982 kg MTV up to speed)
    sv = {**mtv_start_values(), "terrain.profile": PROFILE["step"], "terrain.height": 0.07, "terrain.x": 2.5,
          "motor.mode": 1, "cmd.torque.all": 3.0, "init.speed": 1.5, "contact.model": COULOMB}
    r = run("rover_ed4060", 4.0, sv, outputs=[f"wheel.{w}.normal_force" for w in WHEELS[:3]] + ["chassis.x"], step=0.002)
    static = [r[f"wheel.{w}.normal_force"][0] for w in WHEELS[:3]]
    peaks = [float(np.max(r[f"wheel.{w}.normal_force"])) for w in WHEELS[:3]]
    print(f"7 cm step (MTV): static {np.round(static, 1)} N, peaks front/middle/rear {np.round(peaks, 1)} N")
    validation.record(id="seed002-7.5.2-step-peaks", scenario="seed 002 §7.5.2 7 cm step (MTV, arrival 1.5 m/s assumed)",
                      quantity="normal-force peaks front / middle / rear (left side)", seed="front > middle > rear (no numbers)",
                      ours=" / ".join(f"{v:.0f}" for v in peaks) + " N (static " + " / ".join(f"{v:.0f}" for v in static) + " N)",
                      tolerance="order front > middle > rear > static")
    assert r["chassis.x"][-1] > 2.5 + 1.5, "the rover crossed the step"
    assert peaks[0] > peaks[1] > peaks[2] > max(static)


def airborne_samples(speed: float, gravity: float) -> int:
    sv = {"terrain.profile": PROFILE["bump"], "terrain.height": 0.045, "terrain.length": 0.2, "terrain.x": 0.4,
          "cmd.speed.all": speed, "gravity": gravity, "contact.model": YOSHIDA}
    r = run("rover_tohoku", 0.4 + 0.9 / (speed * 0.045) + 0.5, sv,
            outputs=[f"wheel.{w}.in_contact" for w in WHEELS], step=0.005)
    return int(sum((~r[f"wheel.{w}.in_contact"].astype(bool)).sum() for w in WHEELS))


def test_wheels_leave_the_ground_at_higher_speed_or_lower_gravity(validation):
    slow = airborne_samples(2.0, 9.81)
    fast = airborne_samples(25.0, 9.81)
    moon = airborne_samples(6.0, 1.62)
    earth = airborne_samples(6.0, 9.81)
    print(f"airborne wheel samples: slow {slow}, fast {fast}, 6 rad/s Earth {earth}, Moon {moon}")
    validation.record(
        id="seed004-5-loss-of-contact",
        scenario="seed 004 §5 loss of contact, Tohoku test bed",
        quantity="airborne wheel samples: 2 / 25 rad/s on Earth; 6 rad/s Earth / Moon",
        seed="wheels leave the ground at higher speed or lower gravity",
        ours=f"{slow} / {fast}; {earth} / {moon}",
        tolerance="slow = 0, fast > 0, Moon > Earth",
    )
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


def soil_item(preset: str, name: str) -> int:
    md = read_model_description(str(fmu_path(preset)))
    return next(int(i.value) for t in md.typeDefinitions if t.name == "Soil" for i in t.items if i.name == name)


@pytest.mark.parametrize("soil", ["dry_sand", "lunar_nominal"])
def test_tohoku_test_bed_on_loose_soil_creeps_backwards_its_wheels_spinning(soil, validation):
    """The 8 kg test bed's 4 cm wheels sink about 0.4 r in dry sand and lunar
    soil, where the Wong-Reece drawbar pull is negative at every slip:
    commanded forward at 2 rad/s, the body creeps BACKWARDS (the compaction
    resistance of the spinning wheels) while the wheels turn: it neither
    drives nor stays put."""
    sv = {"contact.model": BEKKER, "soil.name": soil_item("rover_tohoku", soil), "cmd.speed.all": 2.0}
    r = run("rover_tohoku", 5.0, sv, outputs=["chassis.x", "wheel.left_middle.spin_rate", "wheel.left_middle.sinkage"], step=0.05)
    dx = r["chassis.x"][-1] - r["chassis.x"][0]
    spin = r["wheel.left_middle.spin_rate"][-1]
    sink = r["wheel.left_middle.sinkage"][-1]
    print(f"Tohoku on {soil}, 2 rad/s for 5 s: dx = {1e3 * dx:+.1f} mm, spin {spin:.2f} rad/s, sinkage {1e3 * sink:.1f} mm")
    validation.record(id=f"tohoku-{soil.replace('_', '-')}-creep",
                      scenario=f"Tohoku test bed on {soil} (Bekker-Wong), wheels at 2 rad/s, 5 s",
                      quantity="chassis displacement (model output; no source number)", seed="—",
                      ours=f"{1e3 * dx:+.1f} mm, wheels at {spin:.2f} rad/s, sinkage {1e3 * sink:.1f} mm",
                      tolerance="−20 .. −2 mm, spin > 1.9 rad/s")
    assert -0.020 < dx < -0.002, "creeps backwards, a few millimetres"
    assert spin > 1.9, "the wheels keep turning"


def test_elastic_energy_is_the_contact_springs_or_zero_on_soil():
    """energy.elastic is 1/2 Kw d^2 of the spring-damper laws: at rest, with
    Fn = Kw d, it must equal sum Fn^2 / (2 Kw) from the normal-force outputs
    (an independent route); under bekker_wong it is 0 (no elastic soil energy
    is modelled) and energy.total omits it."""
    outs = ["energy.elastic", "energy.total", "energy.kinetic", "energy.potential"] + [f"wheel.{w}.normal_force" for w in WHEELS]
    kw = start("rover_ed4060")["contact.stiffness"]
    spring = run("rover_ed4060", 0.2, {"contact.model": COULOMB}, outputs=outs)
    expect = sum(spring[f"wheel.{w}.normal_force"][-1] ** 2 for w in WHEELS) / (2 * kw)
    soil = run("rover_ed4060", 0.2, {"contact.model": BEKKER, "soil.name": soil_item("rover_ed4060", "lete_sand")}, outputs=outs)
    print(f"elastic energy at rest: {spring['energy.elastic'][-1]:.4f} J vs sum Fn^2/2Kw {expect:.4f} J; on soil {soil['energy.elastic'][-1]}")
    assert spring["energy.elastic"][-1] == pytest.approx(expect, rel=1e-6)
    assert np.all(soil["energy.elastic"] == 0.0)
    assert np.allclose(soil["energy.total"], soil["energy.kinetic"] + soil["energy.potential"], rtol=0, atol=1e-9)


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
    assert "line 3" in log.last(), log.last()  # "1,oops" is the file's third line
    s.freeInstance()
    o.cleanup()


@pytest.mark.parametrize("preset, inactive, active", [("rover_ed4060", "cmd.speed.all", "cmd.torque.all"),
                                                      ("rover_mer", "cmd.torque.all", "cmd.speed.all")])
def test_a_command_for_the_drive_mode_not_selected_is_named_in_a_warning(log, preset, inactive, active):
    def warnings(name):
        o = open_fmu(preset)
        s = o.slave(callbacks=log.callbacks, logging=True)
        log.messages.clear()
        s.setReal([o.vr[name]], [2.0])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.freeInstance()
        o.cleanup()
        return [m for (status, _, m) in log.messages if status == 1 and "motor.mode" in m]

    got = warnings(inactive)
    assert len(got) == 1 and f"{inactive} = 2" in got[0] and "ignored" in got[0], got
    assert warnings(active) == [], "the selected mode's input is not warned about"
