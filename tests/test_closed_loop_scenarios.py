"""The closed-loop scenarios of issue 11 (tools/demo/scenario_closed_loop.py)
asserted against closed forms and the seeds' statements.

d. seed 004 EXP-2, skid steering on flat ground (the rover alone, speed
   mode, no steering) next to the skid_steer FMU (seed 003's four-wheel
   model) with the rover's track, wheelbase, mass, gravity and wheels:
   * the kinematic yaw rate r (w_R - w_L) / B of wheels rolling without
     slip is an upper bound of both (skidding only loses yaw rate);
   * Coulomb contact: each FMU's steady yaw rate, forward speed and side
     slips are the steady-turn balance of isotropic regularised Coulomb
     wheels computed here (scipy, no FMU): sum Fx = -m v_y w,
     sum Fy = m v_x w, sum Mz = 0, each wheel's ground force
     mu N tanh(|v_s|/v_reg) v_s/|v_s| along its sliding velocity
     v_s = (r w_i - v_ix, -v_iy) (crates/contact-coulomb's law). The rover
     enters with its six wheels and the normal forces it reports, the
     skid_steer with four wheels and the static loads of seed 003 eq. 11.
     This also explains why the two differ: the rover's middle wheels drive
     at x = 0 and resist no yaw, so the same side speeds turn it faster.
   * Bekker-Wong on dry sand (no closed form): the bound, and the ratio of
     the two FMUs' yaw rates within the stated band (model output).

Test time (D11 of the issue 11 review): each long run is made once per
session and shared (the seed move, the two 20 s EXP-1 runs, the fmpy
course); the other masters run shortened copies compared with the fmpy
run (EXP-1 with traction control on: 4 s; the course: its first 14 s,
through the first corner), because the claims are asserted on fmpy and
what the other masters must show is the same run. EXP-2 runs 4 s (steady
after ~2 s, asserted).
"""
from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from scipy.optimize import fsolve

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "tools" / "demo"))
import scenario_closed_loop as scl  # noqa: E402

ROVER = str(fmu_path("rover_mer"))
SKID = str(fmu_path("skid_steer"))


# ---------------------------------------------------------------------------
# d. seed 004 EXP-2
# ---------------------------------------------------------------------------

def coulomb_turn(pos, loads, rim_speeds, mu: float, v_reg: float, mass: float):
    """Steady skid turn of rigid wheels under isotropic regularised Coulomb
    friction (see the module docstring). pos: (x_i, y_i) of each wheel
    centre from the centre of gravity, body frame (x forward, y left);
    loads N_i; rim_speeds r w_i. Returns (v_x, v_y, w) and the slip of each
    wheel, drive positive: (r w_i - v_ix) / max(|r w_i|, |v_ix|)."""
    pos, loads, rim = np.asarray(pos, float), np.asarray(loads, float), np.asarray(rim_speeds, float)

    def residual(q):
        vx, vy, w = q
        sx = rim - (vx - w * pos[:, 1])
        sy = -(vy + w * pos[:, 0])
        s = np.hypot(sx, sy)
        g = mu * loads * np.tanh(s / v_reg) / np.maximum(s, 1e-300)
        fx, fy = g * sx, g * sy
        return [fx.sum() + mass * w * vy, fy.sum() - mass * w * vx, float(np.sum(pos[:, 0] * fy - pos[:, 1] * fx))]

    left, right = pos[:, 1] > 0, pos[:, 1] < 0
    guess = [rim.mean(), 0.0, 0.5 * (rim[right].mean() - rim[left].mean()) / (pos[left, 1].mean() - pos[right, 1].mean())]
    q, _, ier, msg = fsolve(residual, guess, full_output=True, xtol=1e-13)
    assert ier == 1, msg
    assert np.max(np.abs(residual(q))) < 1e-8 * mass
    vx_i = q[0] - q[2] * pos[:, 1]
    return q, (rim - vx_i) / np.maximum(np.abs(rim), np.abs(vx_i))


def rover_wheels(last, radius: float) -> tuple[list, list, list]:
    """Body-frame wheel centres (from the chassis centre of mass), normal
    forces and rim speeds of the rover's six wheels at one output sample."""
    c, s = math.cos(float(last["chassis.yaw"])), math.sin(float(last["chassis.yaw"]))
    pos, loads, rim = [], [], []
    for w in scl.WHEELS:
        dx = float(last[f"wheel.{w}.centre_x"] - last["chassis.x"])
        dy = float(last[f"wheel.{w}.centre_y"] - last["chassis.y"])
        pos.append((c * dx + s * dy, -s * dx + c * dy))
        loads.append(float(last[f"wheel.{w}.normal_force"]))
        rim.append(radius * float(last[f"wheel.{w}.spin_rate"]))
    return pos, loads, rim


def steady(series) -> bool:
    """Last sample equals the one 1 s earlier to 1e-4 relative."""
    return abs(float(series[-1]) - float(series[-21])) <= 1e-4 * max(abs(float(series[-1])), 1e-3)


def speed_id(v: float) -> str:
    return f"m{-v:g}" if v < 0 else f"{v:g}"


EXP2_STOP = 4.0  # s: shortened from the demo's 6 s; every case is steady after ~2 s (asserted)


@pytest.mark.parametrize("left, right", [(1.0, 3.0), (-2.0, 2.0), (0.0, 3.0)])
def test_exp2_coulomb_skid_turn_is_the_coulomb_balance_for_both_fmus(left, right, validation):
    """Rover (6 wheels, its reported loads) and skid_steer (4 wheels, eq. 11
    loads) against the steady-turn Coulomb balance of their own wheels:
    yaw rate and forward speed within 0.5 %, side slips within 0.005
    (measured: 1e-4 relative and 3e-4). The kinematic yaw rate bounds both;
    the skid_steer/rover ratio is the balance's 4-wheel/6-wheel ratio within 1 %."""
    p = scl.skid_steer_pair(ROVER, SKID, left, right, "coulomb", stop=EXP2_STOP)
    geo = p["geometry"]
    assert steady(p["rover"]["chassis.wz"]) and steady(p["skid"]["yaw_rate"]), "not a steady turn"
    mu, v_reg, m = geo["contact.coulomb.friction"], geo["contact.coulomb.regularisation_velocity"], geo["vehicle.mass"]
    pos, loads, rim = rover_wheels(p["rover"][-1], geo["vehicle.wheel_radius"])
    assert sum(loads) == pytest.approx(m * geo["vehicle.gravity"], rel=1e-6), "the rover's loads carry its weight"
    (rvx, _, rw), rslip = coulomb_turn(pos, loads, rim, mu, v_reg, m)
    a, L, c, r = geo["vehicle.cg_to_front_axle"], geo["vehicle.wheelbase"], geo["vehicle.half_tread"], geo["vehicle.wheel_radius"]
    pos4 = [(a, c), (a, -c), (a - L, c), (a - L, -c)]  # fl, fr, rl, rr
    g = m * geo["vehicle.gravity"]
    loads4 = [(L - a) / (2 * L) * g] * 2 + [a / (2 * L) * g] * 2  # seed 003 eq. 11
    (svx, _, sw), sslip = coulomb_turn(pos4, loads4, [r * left, r * right] * 2, mu, v_reg, m)
    kin = p["kinematic_yaw_rate"]
    print(f"EXP-2 Coulomb {left:+.0f}/{right:+.0f} rad/s: yaw rate rover {p['rover_yaw_rate']:.5f} (balance {rw:.5f}), "
          f"skid_steer {p['skid_yaw_rate']:.5f} (balance {sw:.5f}), kinematic {kin:.5f}; "
          f"ratio {p['skid_yaw_rate'] / p['rover_yaw_rate']:.4f} (balances {sw / rw:.4f})")
    assert 0 < p["rover_yaw_rate"] < kin and 0 < p["skid_yaw_rate"] < kin
    assert p["rover_yaw_rate"] == pytest.approx(rw, rel=5e-3)
    assert p["skid_yaw_rate"] == pytest.approx(sw, rel=5e-3)
    assert p["rover_v_forward"] == pytest.approx(rvx, rel=5e-3, abs=1e-4)
    assert p["skid_v_forward"] == pytest.approx(svx, rel=5e-3, abs=1e-4)
    for w, s in zip(scl.WHEELS, rslip):
        assert p["rover_slip"][w] == pytest.approx(s, abs=5e-3), w
    for w, s in zip(scl.SKID_WHEELS, sslip):
        assert p["skid_slip"][w] == pytest.approx(s, abs=5e-3), w
    ratio = p["skid_yaw_rate"] / p["rover_yaw_rate"]
    assert ratio == pytest.approx(sw / rw, rel=0.01)
    case = f"{left:+.0f}/{right:+.0f} rad/s"
    validation.record(
        id=f"seed004-exp2-coulomb-{speed_id(left)}-{speed_id(right)}",
        scenario=f"seed 004 EXP-2 skid steering, flat, Coulomb mu {mu:g}, wheels left/right {case}, "
                 "MER rover vs skid_steer (same track, wheelbase, mass)",
        quantity="steady yaw rate: rover; skid_steer; kinematic bound r(w_R - w_L)/B",
        seed="skid steering (values not given); Coulomb steady-turn balance (closed form)",
        ours=f"{p['rover_yaw_rate']:.4f}; {p['skid_yaw_rate']:.4f}; {kin:.4f} rad/s",
        tolerance="each ±0.5 % of its own wheels' Coulomb balance; both < kinematic")


# Bekker-Wong, dry sand: the skid_steer's yaw rate over the rover's, model
# output. Measured 0.478 (+1/+3 rad/s) and 0.446 (-2/+2 rad/s), below the
# Coulomb cases' 0.72 (the wheel layout alone); on soil the rover's uneven
# loads (it turns with a diagonal load transfer: the differential carries no
# twist) change each wheel's sinkage and pull as well. Not analysed further;
# the band is the measured pair +-0.05.
EXP2_BEKKER_RATIO = (0.40, 0.53)


@pytest.mark.parametrize("left, right", [(1.0, 3.0), (-2.0, 2.0)])
def test_exp2_bekker_dry_sand_yaw_rate_below_the_kinematic_bound_and_in_the_band(left, right):
    p = scl.skid_steer_pair(ROVER, SKID, left, right, "bekker_dry_sand", stop=EXP2_STOP)
    assert steady(p["rover"]["chassis.wz"]) and steady(p["skid"]["yaw_rate"]), "not a steady turn"
    kin, ratio = p["kinematic_yaw_rate"], p["skid_yaw_rate"] / p["rover_yaw_rate"]
    print(f"EXP-2 dry sand {left:+.0f}/{right:+.0f} rad/s: yaw rate rover {p['rover_yaw_rate']:.5f}, "
          f"skid_steer {p['skid_yaw_rate']:.5f}, kinematic {kin:.5f}; ratio {ratio:.3f}")
    assert 0 < p["rover_yaw_rate"] < kin and 0 < p["skid_yaw_rate"] < kin
    assert EXP2_BEKKER_RATIO[0] <= ratio <= EXP2_BEKKER_RATIO[1]
    # the faster side drives harder in both models
    assert p["rover_slip"]["right_front"] > p["rover_slip"]["left_front"]
    assert p["skid_slip"]["fr"] > p["skid_slip"]["fl"]


# ---------------------------------------------------------------------------
# The closed loops (rover_mer + rover_controller through tools/systems/closed_loop.py)
# ---------------------------------------------------------------------------

CONTROLLER = str(fmu_path("rover_controller"))


def trapezoid_end(distance: float, v_max: float, accel: float) -> float:
    """Duration of the trapezoidal move (closed form; triangular when short)."""
    t_acc = v_max / accel
    if accel * t_acc**2 > distance:
        return 2 * math.sqrt(distance / accel)
    return 2 * t_acc + (distance - accel * t_acc**2) / v_max


# a. Seed 000's move, as printed by the demo (model output, fmpy; asserted at
# the printed rounding, 0.1 mm, so the README figures cannot go stale).
MOVE_FIGURES = {"flat": (-5.8, 72.3), "rough": (-11.0, -11.0)}  # final error, overshoot (mm)


_MOVES: dict[str, dict] = {}


def seed_move(terrain: str, tmp_path) -> dict:
    """The seed's move on `terrain` (25 s, fmpy), run once per session: the
    flag test compares with the flat one."""
    if terrain not in _MOVES:
        _MOVES[terrain] = scl.position_move(tmp_path, ROVER, CONTROLLER, terrain)
    return _MOVES[terrain]


@pytest.mark.parametrize("terrain", ["flat", "rough"])
def test_a_seed000_position_move_reaches_the_goal_on_flat_and_rough_ground(terrain, tmp_path, validation):
    """The 5 m trapezoid move (0.3 m/s, 0.2 m/s^2) closed around the MER
    rover: the reference ends at the closed-form distance and time, the
    final error (from the rover's chassis x) is within 15 mm (the 25 s run
    ends 6.8 s after the move's end, the position PI still closing the
    gap), the controller's own position error is the same number, the
    feasibility flag stays true: the largest traction demand is below
    mu_max m g cos(7 deg) (7 deg: the steepest slope of the profile), and
    final error and overshoot are the printed figures."""
    p = seed_move(terrain, tmp_path)
    r = p["run"]
    t = r["time"]
    move = scl.MOVE
    t_end = trapezoid_end(move["goal.distance"], move["goal.speed"], move["goal.accel"])
    # the output recorded after the step to t is the controller's command of t - h (no feedthrough)
    after = t - (t[1] - t[0]) >= t_end + 1e-9
    assert np.allclose(r["controller.ctl.x_ref"][after], move["goal.distance"], rtol=0, atol=1e-12)
    assert abs(r["controller.ctl.x_ref"][np.argmax(t > t_end - 1.0)] - move["goal.distance"]) > 1e-3, "still moving 1 s earlier"
    err, over = p["final_error"], p["overshoot"]
    # the controller sees the rover's x of one exchange earlier (no feedthrough)
    assert -float(r["controller.ctl.position_error"][-1]) == pytest.approx(
        float(r["rover.chassis.x"][-2]) - p["goal"], abs=1e-9)
    print(f"move, {terrain}: final error {1000 * err:+.1f} mm, overshoot {1000 * over:+.1f} mm")
    assert abs(err) < 0.015
    geo = scl.skid_geometry(ROVER)
    weight = geo["vehicle.mass"] * geo["vehicle.gravity"]
    # traction.peak_friction: the writer gives it the rover's Pacejka peak D (tools/systems/closed_loop.py)
    mu = float(r["controller.traction.peak_friction"][0])
    assert mu == pytest.approx(scl._parameters(ROVER)["contact.pacejka.D"], abs=0)
    assert np.all(r["controller.ctl.feasible"])
    assert np.max(np.abs(r["controller.ctl.traction_demand"])) < mu * weight * math.cos(math.radians(7.0))
    validation.record(
        id=f"seed000-move-{terrain}",
        scenario=f"seed 000 double-PID 5 m move (0.3 m/s, 0.2 m/s²), rover_controller + MER rover, {terrain} "
                 f"{'(Pacejka)' if terrain == 'flat' else '(DEM profile, crater, Pacejka)'}, fmpy, 25 s",
        quantity="final position error; overshoot", seed="tracks the reference (values not given)",
        ours=f"{1000 * err:+.1f} mm; {1000 * over:+.1f} mm", tolerance="error within ±15 mm; both ±0.05 mm of the printed figure")
    assert 1000 * err == pytest.approx(MOVE_FIGURES[terrain][0], abs=0.05 + 1e-9)
    assert 1000 * over == pytest.approx(MOVE_FIGURES[terrain][1], abs=0.05 + 1e-9)


def test_a_feasibility_flag_drops_where_the_demand_exceeds_mu_max_m_g_and_changes_no_command(tmp_path):
    """The flag with a wrong mu_max: the flat move with the controller told
    mu_max = 0.05 (scl.FLAG_CASE) while the ground's Pacejka peak is D = 1.
    This shows the force rule of the flag, not a failing task (the move
    succeeds; the flag catching a real failure is the EXP-1 stall, test_b
    off). The flag is a status output, so the run
    is the seed move to the bit; on flat ground sum N = m g (the rover's
    weight, closed form), so the flag must be false exactly where |T| >
    0.05 m g (the acceleration and braking phases), apart from samples
    within 1e-6 of the threshold."""
    base = seed_move("flat", tmp_path / "base")
    flag = scl.position_move(tmp_path / "flag", ROVER, CONTROLLER, "flat", controller_params=scl.FLAG_CASE)
    assert np.array_equal(base["run"]["rover.chassis.x"], flag["run"]["rover.chassis.x"])
    assert np.all(base["run"]["controller.ctl.feasible"])
    geo = scl.skid_geometry(ROVER)
    limit = scl.FLAG_CASE["traction.peak_friction"] * geo["vehicle.mass"] * geo["vehicle.gravity"]
    demand = np.abs(flag["run"]["controller.ctl.traction_demand"])
    feasible = flag["run"]["controller.ctl.feasible"]
    clear = np.abs(demand - limit) > 1e-6 * limit
    assert np.array_equal(feasible[clear], demand[clear] <= limit)
    t = flag["run"]["time"]
    print(f"flag false for {flag['infeasible_time']:.2f} s: from {t[~feasible][0]:.2f} s to {t[~feasible][-1]:.2f} s")
    assert (~feasible[t < 3.0]).any() and (~feasible[(t > 16.0) & (t < 20.0)]).any(), "accelerating and braking"


# b. seed 004 EXP-1 on soft soil
def rig_dpw(soil: str, slip: float, radius: float, width: float, load: float, speed: float | None = None) -> float:
    """The wheel rig FMU's drawbar-pull coefficient at a driving slip (its
    drive-positive convention: the magnitude of seed 004's slip)."""
    from fmpy import read_model_description, simulate_fmu

    rig = str(fmu_path("wheel_rig"))
    soils = {i.name: int(i.value) for i in next(t for t in read_model_description(rig).typeDefinitions if t.name == "Soil").items}
    r = simulate_fmu(rig, stop_time=0.01, output_interval=0.01, output=["drawbar_pull_coefficient"], start_values={
        "contact.model": scl.BEKKER, "soil.name": soils[soil], "rig.radius": radius, "rig.width": width, "rig.load": load,
        "cmd.slip": slip, "cmd.reference_speed": 2.0 * radius if speed is None else speed})
    return float(r["drawbar_pull_coefficient"][-1])


#: model output, measured with rover_controller 73f3c76 (h8's fixes of the review's D1-D3): the inclination
#: where the rover with traction control on comes to rest, and when the feasibility flag drops in the
#: uncontrolled stall; asserted in the stated bands
EXP1_ON_FINAL_DEG = (8.06, 0.3)  # where it comes to rest, measured 8.06 deg, band +-0.3 deg
EXP1_OFF_FLAG_DROPS = (4.23, 0.05)  # s, measured 4.23 s
#: the slip estimate against the rover's own slip (below): measured largest difference 0.043 (both runs),
#: 0.0006 in the uncontrolled stall (rover_controller 73f3c76; 0.097 / 0.007 with 68376db's estimator)
SLIP_TOL, SLIP_TOL_STALL = 0.05, 0.005

_EXP1: dict[bool, dict] = {}


def exp1(tmp_path, traction: bool) -> dict:
    """The 20 s EXP-1 run with traction control off / on, once per session."""
    if traction not in _EXP1:
        _EXP1[traction] = scl.slope_climb(tmp_path, ROVER, CONTROLLER, traction)
    return _EXP1[traction]


def test_b_exp1_traction_control_off_stalls_on_as_the_rig_predicts_and_the_flag_sees_it(tmp_path, validation):
    """Seed 004 EXP-1 in closed loop, MER rover on LETE sand, wheels at 2 rad/s (controller wheel_speed
    mode), traction control off, 20 s: the seed's stall - body stopped (< 5 mm/s), every wheel spinning
    (> 1.9 rad/s) with slip < -0.95 - on the inclination atan(DP/W at slip 1) of the wheel rig under the
    mean wheel load, +-1 deg (tests/test_soft_soil.py's rule). The feasibility flag (seed 000: "slip
    estimator checks for task feasibility"; the rule is ours, feasibility.hold_time) goes false in the stall
    and stays false to the end: it drops one hold time (feasibility.hold_time, 1 s) after the mean
    estimated slip went below -feasibility.slip_limit (0.25) for good, computed here from ctl.slip.* (to
    one step), and at the measured EXP1_OFF_FLAG_DROPS time."""
    off = exp1(tmp_path, False)
    r, t = off["run"], off["run"]["time"]
    geo = scl.skid_geometry(ROVER)
    r_w, load = geo["vehicle.wheel_radius"], geo["vehicle.mass"] * geo["vehicle.gravity"] / 6
    dpw_1 = rig_dpw("lete_sand", 1.0, r_w, geo["vehicle.wheel_width"], load)
    rate, start = scl.EXP1_ROVER["terrain.rate"], scl.EXP1_ROVER["terrain.x"]
    incl_off = rate * (off["x_final"] - start)
    flag = r["controller.ctl.feasible"]
    drop = float(t[np.argmax(~flag)])
    est = np.mean([r[f"controller.ctl.slip.{w}"] for w in scl.WHEELS], axis=0)
    below_from = float(t[np.nonzero(est >= -0.25)[0][-1] + 1])  # feasibility.slip_limit 0.25, the default
    print(f"EXP-1 off: stalls on {math.degrees(incl_off):.2f} deg (rig atan(DP/W at slip 1) "
          f"{math.degrees(math.atan(dpw_1)):.2f} deg) at x = {off['x_final']:.3f} m; ctl.feasible false from {drop:.2f} s "
          f"(mean estimated slip below -0.25 from {below_from:.2f} s)")
    assert abs(off["v_final"]) < 5e-3, "stalled"
    for w in scl.WHEELS:
        assert off["slip_final"][w] < -0.95, "slip -> -1 without traction control (seed 004)"
        assert r[f"rover.wheel.{w}.spin_rate"][-1] > 1.9, "the wheels keep turning"
    assert incl_off == pytest.approx(math.atan(dpw_1), abs=math.radians(1.0))
    assert flag[t < 2.0].all(), "feasible while it drives on the run-up"
    assert not flag[t >= drop].any(), "infeasible from the drop to the end of the stall"
    assert drop == pytest.approx(below_from + 1.0, abs=0.011)
    assert drop == pytest.approx(EXP1_OFF_FLAG_DROPS[0], abs=EXP1_OFF_FLAG_DROPS[1])
    validation.record(
        id="seed004-exp1-closed-loop-tc-off-lete-sand",
        scenario="seed 004 EXP-1 increasing slope (0.25 rad/m), MER rover + rover_controller wheel_speed 2 rad/s, "
                 "Bekker-Wong LETE sand, traction control off, fmpy, 20 s",
        quantity="stall inclination vs atan(DP/W at slip 1) of the wheel rig; feasibility flag",
        seed="stalls with s = -1", ours=f"{math.degrees(incl_off):.1f}° vs {math.degrees(math.atan(dpw_1)):.1f}°; "
                                        f"flag false from {drop:.2f} s",
        tolerance="±1°, every slip < -0.95; flag false to the end, one hold time after the slip estimate passed -0.25")


def test_b_exp1_traction_control_on_stops_lower_without_digging_in(tmp_path, validation):
    """The same run with traction control on (s_c = 0.3; the law is ours: the wheel setpoint is a state that
    rises from 0 while the estimated slip is above -s_c and falls while it is below). Stated plainly: with
    traction control the rover climbs LESS far than without (model output: 1.063 m against 1.575 m, 8.1 deg
    against 15.4 deg). It does not dig in: it comes to rest (< 5 mm/s, wheels < 0.05 rad/s) with the
    rover's own slip held at -s_c +- 0.03 in the last 5 s and the controller's estimate at the law's fixed
    point -s_c (+-0.01), on the measured inclination EXP1_ON_FINAL_DEG. Where: the wheel rig at slip s_c
    gives atan(DP/W) = 4.5 deg at its usual 2 r/s reference speed but 8.3 deg at the rover's final rim
    speed r w (a few mm/s: the contact's pull at slip s_c grows at such speeds); the rover ends above the
    first and below the second. Less drive energy."""
    off, on = exp1(tmp_path, False), exp1(tmp_path, True)
    geo = scl.skid_geometry(ROVER)
    r_w, load = geo["vehicle.wheel_radius"], geo["vehicle.mass"] * geo["vehicle.gravity"] / 6
    s_c = 0.3  # traction.critical_slip, the default
    rate, start = scl.EXP1_ROVER["terrain.rate"], scl.EXP1_ROVER["terrain.x"]
    r, t = on["run"], on["run"]["time"]
    v_on = r["rover.chassis.vx"]
    incl_on = rate * (on["x_final"] - start)
    incl_off = rate * (off["x_final"] - start)
    last = t > t[-1] - 5.0
    slips = np.array([r[f"rover.wheel.{w}.slip_ratio_drive_negative"][last] for w in scl.WHEELS])
    spin_on = [float(r[f"rover.wheel.{w}.spin_rate"][-1]) for w in scl.WHEELS]
    creep = r_w * float(np.mean(spin_on))
    dpw_c = rig_dpw("lete_sand", s_c, r_w, geo["vehicle.wheel_width"], load)
    dpw_creep = rig_dpw("lete_sand", s_c, r_w, geo["vehicle.wheel_width"], load, speed=creep)
    est_end = float(np.mean([r[f"controller.ctl.slip.{w}"][-1] for w in scl.WHEELS]))
    flag = r["controller.ctl.feasible"]
    print(f"EXP-1 on: ends on {math.degrees(incl_on):.2f} deg at x(20 s) = {on['x_final']:.3f} m (off "
          f"{math.degrees(incl_off):.2f} deg, {off['x_final']:.3f} m); rig atan(DP/W at slip {s_c}) "
          f"{math.degrees(math.atan(dpw_c)):.2f} deg at 2 r/s, {math.degrees(math.atan(dpw_creep)):.2f} deg at the final "
          f"rim speed {1000 * creep:.1f} mm/s; final speed {1000 * float(v_on[-1]):.1f} mm/s, wheels {np.round(spin_on, 4)} "
          f"rad/s, rover slip of the last 5 s {slips.min():.3f}..{slips.max():.3f}, final estimate {est_end:.3f}; "
          f"flag false {0.01 * np.count_nonzero(~flag):.2f} s; drive energy {off['drive_energy']:.0f} / {on['drive_energy']:.0f} J")
    assert on["x_final"] < off["x_final"], "with traction control it climbs less far"
    assert incl_on < incl_off - math.radians(1.0)
    assert incl_on == pytest.approx(math.radians(EXP1_ON_FINAL_DEG[0]), abs=math.radians(EXP1_ON_FINAL_DEG[1]))
    assert math.atan(dpw_c) < incl_on < math.atan(dpw_creep)
    assert abs(float(v_on[-1])) < 5e-3 and max(spin_on) < 0.05, "comes to rest"
    assert np.all(np.abs(slips + s_c) < 0.03), "slip held at -s_c: it does not dig in"
    assert est_end == pytest.approx(-s_c, abs=0.01)
    assert on["drive_energy"] < off["drive_energy"]
    validation.record(
        id="seed004-exp1-closed-loop-traction-control-lete-sand",
        scenario="seed 004 EXP-1 increasing slope (0.25 rad/m), MER rover + rover_controller wheel_speed 2 rad/s, "
                 "Bekker-Wong LETE sand, traction control on (s_c 0.3), fmpy, 20 s",
        quantity="inclination where it comes to rest vs atan(DP/W at slip s_c) of the wheel rig and vs the stall without it",
        seed="stalls with s = -1; traction control is future work",
        ours=f"{math.degrees(incl_on):.1f}° (off: {math.degrees(incl_off):.1f}°); rig {math.degrees(math.atan(dpw_c)):.1f}° "
             f"at 2 r/s, {math.degrees(math.atan(dpw_creep)):.1f}° at the final rim speed",
        tolerance=f"±{EXP1_ON_FINAL_DEG[1]}° of the measured {EXP1_ON_FINAL_DEG[0]}°, between the two rig values; "
                  "comes to rest with slip -s_c ± 0.03")


def test_b_the_slip_estimate_against_the_rovers_own_slip(tmp_path):
    """ctl.slip.<id> (seed 004 eq. 1 from the measured spin rate and the wheel's horizontal speed / cos of its
    contact angle) against the rover's own slip_ratio_drive_negative (from each contact's travel speed), both
    seed 004's convention (negative when driving), in both EXP-1 runs from 0.5 s on. The estimate at step k
    uses the measurements of step k - 1 (no feedthrough). Stated tolerance: within SLIP_TOL = 0.05 on every
    wheel (measured 0.043), within SLIP_TOL_STALL = 0.005 in the uncontrolled stall (last 2 s; measured
    0.0006); before 0.5 s (start from rest, both ratios 0/0-like) not
    compared;
    what remains is reported as it is."""
    worst = {}
    for traction in (False, True):
        r = exp1(tmp_path, traction)["run"]
        t = r["time"][1:]
        d = np.array([r[f"controller.ctl.slip.{w}"][1:] - r[f"rover.wheel.{w}.slip_ratio_drive_negative"][:-1]
                      for w in scl.WHEELS])
        use = t > 0.5
        worst[traction] = float(np.max(np.abs(d[:, use])))
        assert worst[traction] < SLIP_TOL, traction
        if not traction:
            stall = float(np.max(np.abs(d[:, t > t[-1] - 2.0])))
            assert stall < SLIP_TOL_STALL
    print(f"slip estimate - rover's slip: largest |difference| off {worst[False]:.3f}, on {worst[True]:.3f}; "
          f"in the stall {stall:.4f}")


# c. the waypoint course on the slope
def check_course(p: dict, master: str) -> None:
    """The course's claims, on any master: the goal is reached; until then
    the chassis stays within 0.16 m of the course (measured 0.147 m at the
    corners) and the controller's path error (middle axle) agrees with the
    chassis' distance computed here to 1 cm; the rover stops within
    goal.tolerance + v^2/(2a) of the last waypoint (it brakes at goal.accel
    from goal.speed once within the tolerance: 0.275 m; measured 0.203 m);
    steering is zero on the straight first leg; the potential-energy gain is
    m g tan(10 deg) (x_end - x_slope) to 2 % (closed form, the rover's
    weight) and the drive energy exceeds the gain of potential and kinetic
    energy (the contacts and joints dissipate)."""
    r = p["run"]
    t, reached = r["time"], r["controller.ctl.goal_reached"]
    assert reached.any(), f"{master}: goal not reached"
    before = t < t[np.argmax(reached)]
    e = scl.cross_track(r["rover.chassis.x"], r["rover.chassis.y"])
    assert e[before].max() < 0.16, master
    assert np.max(np.abs(np.abs(r["controller.ctl.path_error"][before]) - e[before])) < 0.01, master
    move = scl.MOVE
    assert p["end_distance"] < 0.05 + move["goal.speed"] ** 2 / (2 * move["goal.accel"]), master
    first_leg = r["rover.chassis.x"] < scl.COURSE[1][0] - 1.5  # before the pure-pursuit look-ahead reaches the corner
    for w in scl.STEERED:
        assert np.all(np.abs(r[f"controller.cmd.steer.{w}"][first_leg]) < 1e-12), (master, w)
        assert np.max(np.abs(r[f"controller.cmd.steer.{w}"])) > math.radians(10.0), (master, w)
    geo = scl.skid_geometry(ROVER)
    slope = scl.COURSE_ROVER
    rise = math.tan(slope["terrain.angle"]) * (float(r["rover.chassis.x"][-1]) - slope["terrain.x"])
    gain_pot = float(r["rover.energy.potential"][-1] - r["rover.energy.potential"][0])
    assert gain_pot == pytest.approx(geo["vehicle.mass"] * geo["vehicle.gravity"] * rise, rel=0.02), master
    assert p["drive_energy"] > p["energy_gain"] > 0, master


_FMPY: dict[str, dict] = {}


def fmpy_course(tmp_path) -> dict:
    """The course on the fmpy master, run once per session (the other masters compare with it)."""
    if "course" not in _FMPY:
        _FMPY["course"] = scl.waypoint_course(tmp_path, ROVER, CONTROLLER)
    return _FMPY["course"]


def test_c_waypoint_course_on_a_slope_with_corner_steering(tmp_path, validation):
    p = fmpy_course(tmp_path)
    print(f"course (fmpy): path error max {100 * p['path_error_max']:.1f} cm, RMS {100 * p['path_error_rms']:.1f} cm, "
          f"goal at {p['goal_time']:.2f} s, stop {100 * p['end_distance']:.1f} cm past, drive energy {p['drive_energy']:.0f} J, "
          f"potential + kinetic gain {p['energy_gain']:.0f} J")
    check_course(p, "fmpy")
    validation.record(
        id="closed-loop-waypoint-course-slope",
        scenario="waypoint course (0,0)-(3,0)-(5,2)-(5,4.5) m on a 10° slope, MER rover + rover_controller "
                 "pure pursuit + Ackermann corner steering, Pacejka, fmpy, 32 s",
        quantity="largest distance to the course before the goal; stop past the last waypoint; drive energy vs energy gain",
        seed="— (model output; stop bound: goal.tolerance + v²/2a)",
        ours=f"{100 * p['path_error_max']:.1f} cm; {100 * p['end_distance']:.1f} cm; {p['drive_energy']:.0f} J vs {p['energy_gain']:.0f} J",
        tolerance="< 16 cm; < 27.5 cm; drive > gain, potential gain = m g Δz ±2 %")


#: the course on libcosim and ecos is shortened to its first 14 s: the straight leg and the first corner,
#: steered (the corner at (3, 0) is passed at ~11 s), half the 32 s run (D11 of the review: test time)
COURSE_SHORT_STOP = 14.0

#: the rover's outputs that follow its inputs as soon as they are set: libcosim's observer samples them before the
#: output -> input transfer, our fmpy master after it (tests/test_closed_loop_masters.py, INPUT_FOLLOWERS): the motor
#: torques and the drive power follow cmd.torque; energy.kinetic follows cmd.steer (the steering joints move with it:
#: on the course it differs from the first steered sample on, ~10 s, while every state is bit-equal)
INPUT_FOLLOWERS = {f"rover.wheel.{w}.motor_torque" for w in scl.WHEELS} | {"rover.drive_power", "rover.energy.kinetic"}


def assert_same_run(a: dict, b: dict, master: str) -> None:
    """b (libcosim or ecos) against the fmpy master's a on b's length: ecos bit for bit; libcosim within 1e-9
    (relative to the signal's size, at least 1; its nanosecond clock), its INPUT_FOLLOWERS one sample late."""
    n = len(b["time"])
    assert np.allclose(a["time"][:n], b["time"], rtol=0, atol=1e-9)  # ecos accumulates its time (ulps)
    for k in a:
        x, y = a[k][:n], b[k]
        if k == "time":
            continue
        if master == "ecos" or x.dtype == bool:
            assert np.array_equal(x, y), (master, k)
        elif k in INPUT_FOLLOWERS:
            if k.endswith("motor_torque"):  # the drive power (torque x spin rate) mixes the two samples
                assert y[0] == 0.0 and np.max(np.abs(y[1:] - x[:-1])) <= 1e-9 * max(1.0, float(np.max(np.abs(x)))), k
        else:
            assert np.max(np.abs(x - y)) <= 1e-9 * max(1.0, float(np.max(np.abs(x)))), (master, k)


@pytest.mark.parametrize("master", ["libcosim", "ecos"])
def test_c_waypoint_course_on_libcosim_and_ecos(tmp_path, master):
    """The same course (the same SSP) on the other two masters, its first COURSE_SHORT_STOP s: the fmpy
    master's run (on which test_c asserts the course's claims) - ecos bit for bit, libcosim within 1e-9
    (assert_same_run; measured 6e-15 m on x, y) - and the corner is steered in it."""
    full = fmpy_course(tmp_path / "fmpy")
    p = scl.waypoint_course(tmp_path, ROVER, CONTROLLER, master=master, stop=COURSE_SHORT_STOP)
    r = p["run"]
    assert len(r["time"]) == round(COURSE_SHORT_STOP / 0.01)
    steer = max(float(np.max(np.abs(r[f"controller.cmd.steer.{w}"]))) for w in scl.STEERED)
    print(f"course ({master}), first {COURSE_SHORT_STOP:g} s: largest steering angle {np.degrees(steer):.1f} deg, "
          f"path error max {100 * p['path_error_max']:.2f} cm")
    assert steer > math.radians(10.0), "the first corner is steered"
    assert_same_run(full["run"], r, master)


# b on every master: a short run (D7 of the review)
@pytest.mark.parametrize("master", ["libcosim", "ecos"])
def test_b_exp1_traction_control_on_libcosim_and_ecos_is_the_fmpy_run(tmp_path, master):
    """Seed 004 EXP-1 with traction control on (wheel_speed mode, LETE sand), shortened to
    scl.EXP1_SHORT_STOP = 4 s (D11: test time): the start from rest on the sand of the run-up (model
    output: x = 0.33 m at 4 s; the slope starts at 0.5 m), where the slip-regulating wheel setpoint of the
    traction control holds the wheels back (asserted below). That is the wheel_speed mode and the traction
    control running on each master; the 20 s claims are test_b's, on fmpy. ecos gives the fmpy master's
    run bit for bit, libcosim within 1e-9 (assert_same_run); the row of the demo's per-master table
    (scl.masters_table, the README's figures) is the same text (libcosim: x and slip; the drive energy
    to 1 %)."""
    row = [scl._climb_row(True, scl.EXP1_SHORT_STOP)]
    if "exp1" not in _FMPY:
        _FMPY["exp1"] = scl.masters_table(tmp_path / "fmpy", ROVER, CONTROLLER, rows=row, masters=("fmpy",))
    (mine,), res = scl.masters_table(tmp_path, ROVER, CONTROLLER, rows=row, masters=(master,))
    (fmpy_row,), fmpy_res = _FMPY["exp1"]
    label = row[0][0]
    a, b = fmpy_res["fmpy", label]["run"], res[master, label]["run"]
    assert len(a["time"]) == len(b["time"]) == round(scl.EXP1_SHORT_STOP / 0.01)
    t = a["time"]
    spin = np.mean([a[f"rover.wheel.{w}.spin_rate"] for w in scl.WHEELS], axis=0)
    print(f"EXP-1 on {master}, {scl.EXP1_SHORT_STOP:g} s: {fmpy_row[3]} (fmpy) / {mine[3]} ({master}); "
          f"mean wheel spin at 0.5 s {float(spin[int(np.argmax(t >= 0.5 - 1e-9))]):.3f} rad/s")
    # traction control acts in the short run: its setpoint starts at 0 and rises at most at goal.accel / r
    # (0.2 m/s^2 / r = 1.5 rad/s^2), so at 0.5 s the wheels turn below 1 rad/s (without it: 2.16 rad/s)
    k = int(np.argmax(t >= 0.5 - 1e-9))
    assert spin[k] < 0.5 * scl.EXP1_WHEEL_SPEED, "traction control acts in the short run"
    assert_same_run(a, b, master)
    if master == "ecos":
        assert mine[3] == fmpy_row[3]
    else:
        # the drive power mixes two samples on libcosim (assert_same_run): energy to 1 % (measured 0.1 %)
        e_a, e_b = fmpy_res["fmpy", label]["drive_energy"], res[master, label]["drive_energy"]
        print(f"drive energy fmpy {e_a:.4f} J, libcosim {e_b:.4f} J")
        assert e_b == pytest.approx(e_a, rel=0.01)
        assert mine[3].split(" / ")[:2] == fmpy_row[3].split(" / ")[:2]


# d. EXP-2 as a closed loop on the three masters (D6 of the review)
@pytest.mark.parametrize("master", ["fmpy", "libcosim", "ecos"])
def test_d_exp2_skid_steering_closed_loop_on_every_master(tmp_path, master):
    """Seed 004 EXP-2 closed around the rover: the controller's wheel_speed mode with per-side goals
    (goal.wheel_speed 2, goal.wheel_speed_difference 2: left wheels 1, right wheels 3 rad/s), no steering,
    Coulomb, 4 s. The wheels reach their side's goal (within 0.005 rad/s; measured 1.2e-3), the steering
    commands are exactly 0, the turn is steady (yaw rate within 0.1 % of 1 s earlier), and the yaw rate is the rover-alone speed-mode run's
    (scl.skid_steer_pair, which test_exp2 checks against the Coulomb balance) within 0.1 % (measured
    4e-5), below the kinematic bound. On libcosim and ecos it is the fmpy master's run (assert_same_run)."""
    left, right = 1.0, 3.0
    if "exp2" not in _FMPY:
        _FMPY["exp2"] = scl.skid_steer_closed_loop(tmp_path / "fmpy", ROVER, CONTROLLER, left, right)
    p = _FMPY["exp2"] if master == "fmpy" else scl.skid_steer_closed_loop(tmp_path, ROVER, CONTROLLER, left, right,
                                                                         master=master)
    r = p["run"]
    alone = scl.skid_steer_pair(ROVER, SKID, left, right, "coulomb", stop=EXP2_STOP)
    print(f"EXP-2 closed loop ({master}) {left:+g}/{right:+g} rad/s: yaw rate {p['yaw_rate']:.5f} rad/s, rover alone "
          f"{alone['rover_yaw_rate']:.5f}, kinematic {alone['kinematic_yaw_rate']:.5f}")
    for w in scl.WHEELS:
        goal = left if w.startswith("left") else right
        assert r[f"rover.wheel.{w}.spin_rate"][-1] == pytest.approx(goal, abs=5e-3), w
    for w in scl.STEERED:
        assert np.all(r[f"controller.cmd.steer.{w}"] == 0.0), w
    wz = r["rover.chassis.wz"]
    assert abs(float(wz[-1] - wz[-101])) <= 1e-3 * abs(float(wz[-1])), "steady: within 0.1 % of 1 s earlier"
    assert p["yaw_rate"] == pytest.approx(alone["rover_yaw_rate"], rel=1e-3)
    assert 0 < p["yaw_rate"] < alone["kinematic_yaw_rate"]
    if master != "fmpy":
        assert_same_run(_FMPY["exp2"]["run"], r, master)
