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
MOVE_FIGURES = {"flat": (-5.9, 73.1), "rough": (-11.0, -11.0)}  # final error, overshoot (mm)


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
    mu = 0.5  # traction.peak_friction, the controller's default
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
    """With and without the flag: the flat move with the controller told
    mu_max = 0.05 (scl.FLAG_CASE). The flag is a status output, so the run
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
def rig_dpw(soil: str, slip: float, radius: float, width: float, load: float) -> float:
    """The wheel rig FMU's drawbar-pull coefficient at a driving slip (its
    drive-positive convention: the magnitude of seed 004's slip)."""
    from fmpy import read_model_description, simulate_fmu

    rig = str(fmu_path("wheel_rig"))
    soils = {i.name: int(i.value) for i in next(t for t in read_model_description(rig).typeDefinitions if t.name == "Soil").items}
    r = simulate_fmu(rig, stop_time=0.01, output_interval=0.01, output=["drawbar_pull_coefficient"], start_values={
        "contact.model": scl.BEKKER, "soil.name": soils[soil], "rig.radius": radius, "rig.width": width, "rig.load": load,
        "cmd.slip": slip, "cmd.reference_speed": 2.0 * radius})
    return float(r["drawbar_pull_coefficient"][-1])


def test_b_exp1_traction_control_stops_before_digging_in_where_the_critical_slip_runs_out(tmp_path, validation):
    """Seed 004 EXP-1 in closed loop, MER rover on LETE sand, wheels at
    2 rad/s (controller wheel_speed mode), 20 s.

    Off: the seed's stall - body stopped (< 5 mm/s), every wheel spinning
    with slip < -0.95 - on the inclination atan(DP/W at slip 1) of the wheel
    rig under the mean wheel load, +-1 deg (tests/test_soft_soil.py's rule).
    On (s_c = 0.3): the climb stops being a climb no later than where the
    drawbar pull at the critical slip runs out - its speed falls below
    2 cm/s below the inclination atan(DP/W at slip s_c) of the rig (measured
    2.0 deg vs 4.5 deg: the wheel setpoint follows the body speed, so once
    the slope asks more slip than s_c the speed collapses to the floor
    before the static limit) - and it creeps on at the controller's setpoint
    floor slip.min_speed / (r (1 - s_c)) (every wheel's spin within 3 % of
    it), its slip held above -0.5 for the last 5 s: it does not dig in, and
    it is far slower (model output: 8 mm/s). Less drive energy."""
    off = scl.slope_climb(tmp_path, ROVER, CONTROLLER, False)
    on = scl.slope_climb(tmp_path, ROVER, CONTROLLER, True)
    geo = scl.skid_geometry(ROVER)
    r_w, load = geo["vehicle.wheel_radius"], geo["vehicle.mass"] * geo["vehicle.gravity"] / 6
    s_c, floor = 0.3, 0.01  # traction.critical_slip, slip.min_speed: the controller's defaults
    dpw_1 = rig_dpw("lete_sand", 1.0, r_w, geo["vehicle.wheel_width"], load)
    dpw_c = rig_dpw("lete_sand", s_c, r_w, geo["vehicle.wheel_width"], load)
    rate, start = scl.EXP1_ROVER["terrain.rate"], scl.EXP1_ROVER["terrain.x"]
    t = on["run"]["time"]
    x_on, v_on = on["run"]["rover.chassis.x"], on["run"]["rover.chassis.vx"]
    slowed = np.nonzero((t > 5.0) & (v_on < 0.02))[0]
    assert slowed.size, "the controlled rover slows down on the slope"
    incl_on = rate * (float(x_on[slowed[0]]) - start)
    incl_off = rate * (off["x_final"] - start)
    last = t > t[-1] - 5.0
    slip_on = min(float(np.min(on["run"][f"rover.wheel.{w}.slip_ratio_drive_negative"][last])) for w in scl.WHEELS)
    spin_on = [float(on["run"][f"rover.wheel.{w}.spin_rate"][-1]) for w in scl.WHEELS]
    print(f"EXP-1 closed loop, LETE sand: off stalls on {math.degrees(incl_off):.2f} deg (rig atan(DP/W at slip 1) "
          f"{math.degrees(math.atan(dpw_1)):.2f} deg); on slows on {math.degrees(incl_on):.2f} deg (rig atan(DP/W at "
          f"slip {s_c}) {math.degrees(math.atan(dpw_c)):.2f} deg), creeps at {1000 * float(v_on[-1]):.1f} mm/s, wheels "
          f"{np.round(spin_on, 4)} rad/s (floor {floor / (r_w * (1 - s_c)):.4f}), lowest slip of the last 5 s {slip_on:.3f}; "
          f"drive energy {off['drive_energy']:.0f} / {on['drive_energy']:.0f} J")
    assert abs(off["v_final"]) < 5e-3, "stalled"
    for w in scl.WHEELS:
        assert off["slip_final"][w] < -0.95, "slip -> -1 without traction control (seed 004)"
        assert off["run"][f"rover.wheel.{w}.spin_rate"][-1] > 1.9, "the wheels keep turning"
    assert incl_off == pytest.approx(math.atan(dpw_1), abs=math.radians(1.0))
    assert 0.0 < incl_on < math.atan(dpw_c)
    assert incl_on < incl_off - math.radians(1.0), "stops before the uncontrolled stall"
    assert slip_on > -0.5
    for w in spin_on:
        assert w == pytest.approx(floor / (r_w * (1 - s_c)), rel=0.03)
    assert on["drive_energy"] < off["drive_energy"]
    validation.record(
        id="seed004-exp1-closed-loop-traction-control-lete-sand",
        scenario="seed 004 EXP-1 increasing slope (0.25 rad/m), MER rover + rover_controller wheel_speed 2 rad/s, "
                 "Bekker-Wong LETE sand, traction control off / on (s_c 0.3), fmpy, 20 s",
        quantity="off: stall inclination vs atan(DP/W at slip 1); on: where it slows to a creep vs atan(DP/W at slip s_c) (wheel rig)",
        seed="stalls with s = -1; traction control is future work",
        ours=f"{math.degrees(incl_off):.1f}° vs {math.degrees(math.atan(dpw_1)):.1f}°; "
             f"{math.degrees(incl_on):.1f}° vs {math.degrees(math.atan(dpw_c)):.1f}°",
        tolerance="off ±1°, every slip < -0.95; on: below the bound, slip > -0.5, creep at the setpoint floor ±3 %")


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


def test_c_waypoint_course_on_a_slope_with_corner_steering(tmp_path, validation):
    p = scl.waypoint_course(tmp_path, ROVER, CONTROLLER)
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


@pytest.mark.parametrize("master", ["libcosim", "ecos"])
def test_c_waypoint_course_on_libcosim_and_ecos(tmp_path, master):
    """The same course on the other two masters (the same SSP): the same
    claims hold (the trajectories agreeing between masters is
    tests/test_closed_loop_masters.py's subject)."""
    p = scl.waypoint_course(tmp_path, ROVER, CONTROLLER, master=master)
    print(f"course ({master}): path error max {100 * p['path_error_max']:.2f} cm, stop {100 * p['end_distance']:.2f} cm past, "
          f"drive energy {p['drive_energy']:.1f} J")
    check_course(p, master)
