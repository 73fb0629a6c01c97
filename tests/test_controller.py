"""The rover_controller FMU alone, driven through fmpy with synthetic
measurements, against closed forms computed here (never from its outputs):

* the double PID's step response (seed 000 "Control law", discrete form
  u_k = Kp e + Ki h sum e), the wheel-speed PI's step response;
* anti-windup (the integral stops at saturation, so the output leaves
  saturation at once when the error reverses) and the torque saturation
  |tau_i| <= tau_sat (seed 000 "Force analysis");
* the allocation: sum (tau_i / r) cos(alpha_i) = T, minimum norm
  (tau_i proportional to cos(alpha_i)), equal split T r / 6 on flat ground;
* Ackermann corner steering against seed 003 eq. 1 for a pure-pursuit
  curvature of a circle (kappa = 1/R, Coulter 1992), zero on a straight;
* the slip estimate of a given wheel speed and body speed (seed 004 eq. 1:
  negative when driving) and the feasibility flag flipping where the rule
  |T| <= min(mu_max sum N, sum tau_sat cos(alpha) / r) says;
* traction control: the torque limit scaled by (1 + s)/(1 - s_c) below
  s = -s_c, through a first-order lag, and in wheel-speed mode the setpoint
  limited to the spin rate of slip -s_c (our law);
* the vehicle presets read from models/rover/*.toml (level-pose wheel x
  computed here from the file's geometry);
* bad inputs (NaN measurement, out-of-range values, a missing course) refused
  with a message naming the variable.

Timing (the FMU's documented contract): the command read after
doStep(t_k) is computed from the inputs written before it.
"""
from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import ROOT, LogCapture, open_fmu

H = 0.01
WHEELS = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]
STEERED = ["left_front", "left_rear", "right_front", "right_rear"]
POSITION, WHEEL_SPEED, WAYPOINTS = 0, 1, 2
CUSTOM = 4
# a custom vehicle chosen here: r, B, front/middle/rear axle x, tau_sat
GEOMETRY = {"vehicle.wheel_radius": 0.1, "vehicle.track_width": 1.2, "vehicle.front_axle_x": 0.7,
            "vehicle.middle_axle_x": 0.0, "vehicle.rear_axle_x": -0.6, "pid.torque_limit": 1e4}


@pytest.fixture(scope="module")
def ctl():
    o = open_fmu("rover_controller")
    yield o
    o.cleanup()


class Run:
    """One initialized controller instance."""

    def __init__(self, o, params: dict, log: LogCapture | None = None):
        self.o = o
        self.s = o.slave(callbacks=log.callbacks if log else None)
        self.set(params)
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        self.s.exitInitializationMode()
        self.t = 0.0

    def set(self, values: dict):
        for name, x in values.items():
            v = self.o.var[name]
            if v.type == "Real":
                self.s.setReal([v.valueReference], [float(x)])
            elif v.type == "Boolean":
                self.s.setBoolean([v.valueReference], [bool(x)])
            else:
                self.s.setInteger([v.valueReference], [int(x)])

    def step(self, inputs: dict | None = None):
        if inputs:
            self.set(inputs)
        self.s.doStep(self.t, H)
        self.t += H

    def real(self, *names):
        return self.s.getReal([self.o.vr[n] for n in names])

    def boolean(self, *names):
        return self.s.getBoolean([self.o.vr[n] for n in names])

    def torques(self):
        return np.array(self.real(*[f"cmd.torque.{w}" for w in WHEELS]))

    def close(self):
        self.s.terminate()
        self.s.freeInstance()


def custom(**extra):
    # absolute moves (goal.start_x = 0), so that a measured x is the error
    return {"vehicle.preset": CUSTOM, **GEOMETRY, "goal.relative": False, **extra}


def test_double_pid_step_response_is_the_discrete_closed_form(ctl):
    # goal.distance = 0: x_ref = v_ref = 0; a constant position error e = 0.5 m
    kp1, ki1, kp2, ki2 = 1.0, 0.05, 400.0, 100.0
    r = GEOMETRY["vehicle.wheel_radius"]
    run = Run(ctl, custom(**{"goal.distance": 0.0}))
    assert np.all(run.torques() == 0.0), "no command before the first step"
    e = 0.5
    for k in range(100):
        run.step({"chassis.x": -e})
        u = [kp1 * e + ki1 * (j + 1) * H * e for j in range(k + 1)]   # PID1 outputs so far
        T = kp2 * u[-1] + ki2 * H * sum(u)                           # PID2 on eps = u
        tau = run.torques()
        np.testing.assert_allclose(tau, T * r / 6, rtol=1e-12)
        assert run.real("ctl.traction_demand")[0] == pytest.approx(T, rel=1e-12)
        assert run.real("ctl.position_error")[0] == pytest.approx(e, rel=1e-15)
    run.close()


def test_anti_windup_stops_the_integral_at_saturation_and_tau_sat_holds(ctl):
    # velocity loop only (PID1 zero): eps = -vx. tau_sat = 1 N m, r = 0.1 m:
    # T_max = 6 * 1 / 0.1 = 60 N; Kp2 eps = 10 N, Ki2 = 100: saturates once
    # the integral passes 0.5 (50 steps); 500 steps would wind it to 5.
    p = custom(**{"goal.distance": 0.0, "pid.position.kp": 0.0, "pid.position.ki": 0.0,
                  "pid.velocity.kp": 10.0, "pid.velocity.ki": 100.0, "pid.torque_limit": 1.0})
    run = Run(ctl, p)
    for _ in range(500):
        run.step({"chassis.vx": -1.0})
        assert np.all(run.torques() <= 1.0)
    np.testing.assert_array_equal(run.torques(), 1.0)
    # the held integral is within one step of 0.5: demand = 10 + 100 I <= 60 + Ki eps h
    demand = run.real("ctl.traction_demand")[0]
    assert 60.0 - 1.0 - 1e-9 <= demand <= 60.0 + 1.0 + 1e-9, demand
    # error reversed: -10 + 100 (I - 0.01) = demand - 21 ~ 39 N, out of
    # saturation at once (a wound-up integral of 5 would give 489 N and stay
    # saturated ~4.3 s)
    run.step({"chassis.vx": 1.0})
    tau = run.torques()
    assert np.all(tau < 1.0), tau
    np.testing.assert_allclose(tau, (demand - 21.0) * 0.1 / 6, rtol=1e-9)
    # negative saturation is symmetric
    for _ in range(300):
        run.step({"chassis.vx": 5.0})
    np.testing.assert_array_equal(run.torques(), -1.0)
    run.close()


def test_allocation_meets_the_traction_with_minimum_norm(ctl):
    alpha = np.array([0.3, -0.1, 0.0, 0.5, 0.2, -0.4])
    p = custom(**{"goal.distance": 0.0, "pid.position.kp": 0.0, "pid.position.ki": 0.0,
                  "pid.velocity.kp": 400.0, "pid.velocity.ki": 0.0})
    run = Run(ctl, p)
    inputs = {"chassis.vx": -0.25, **{f"wheel.{w}.contact_angle": a for w, a in zip(WHEELS, alpha)}}
    run.step(inputs)
    T = 400.0 * 0.25
    r = GEOMETRY["vehicle.wheel_radius"]
    tau = run.torques()
    assert np.sum(tau / r * np.cos(alpha)) == pytest.approx(T, rel=1e-12)
    np.testing.assert_allclose(tau, r * T * np.cos(alpha) / np.sum(np.cos(alpha) ** 2), rtol=1e-12)
    run.close()
    # flat ground: the equal split T r / 6
    run = Run(ctl, p)
    run.step({"chassis.vx": -0.25})
    np.testing.assert_allclose(run.torques(), T * r / 6, rtol=1e-12)
    run.close()


def seed003_eq1(R, L, W, B):
    S = math.sqrt(R * R - (L / 2) ** 2) - W
    return math.atan(L / S), math.atan(L / (B + S))


def test_ackermann_angles_follow_seed_003_eq_1_for_the_pursuit_curvature(ctl):
    # course: the vehicle's position (origin, heading +x) to a point of the
    # circle of radius R tangent there; the look-ahead reaches the end, so
    # pure pursuit gives kappa = 1/R (Coulter 1992)
    R, phi = 5.0, 0.5
    end = (R * math.sin(phi), R - R * math.cos(phi))
    lf, lr, B = 0.7, 0.6, 1.2
    for sign in (1.0, -1.0):
        p = custom(**{"controller.mode": WAYPOINTS, "goal.waypoint_count": 2,
                      "goal.waypoint[1].x": end[0], "goal.waypoint[1].y": sign * end[1],
                      "path.lookahead": 10.0, "steer.max_angle": 1.5})
        run = Run(ctl, p)
        run.step({})
        assert run.real("ctl.curvature")[0] == pytest.approx(sign / R, rel=1e-12)
        # eq. 1 per steered axle: R_eq = sqrt(R^2 + (L/2)^2) puts O on the middle axle
        f_in, f_out = seed003_eq1(math.hypot(R, lf / 2), lf, B / 2, B)
        r_in, r_out = seed003_eq1(math.hypot(R, lr / 2), lr, B / 2, B)
        if sign > 0:   # left turn: left wheels inner, rear wheels steer the other way
            want = [f_in, -r_in, f_out, -r_out]
        else:
            want = [-f_out, r_out, -f_in, r_in]
        got = run.real(*[f"cmd.steer.{w}" for w in STEERED])
        np.testing.assert_allclose(got, want, rtol=1e-12)
        # independent of eq. 1: every steered wheel's axle line passes
        # through the turn centre O = (middle axle x, sign R), i.e. its
        # heading (cos d, sin d) is perpendicular to the line from the wheel
        # to O (wheel positions from the custom geometry, x from the middle axle)
        wheel_xy = {"left_front": (lf, B / 2), "left_rear": (-lr, B / 2),
                    "right_front": (lf, -B / 2), "right_rear": (-lr, -B / 2)}
        for w, d in zip(STEERED, got):
            x, y = wheel_xy[w]
            ox, oy = 0.0 - x, sign * R - y
            assert abs(math.cos(d) * ox + math.sin(d) * oy) < 1e-12 * math.hypot(ox, oy), w
        run.close()
    # a straight course gives zero steering
    p = custom(**{"controller.mode": WAYPOINTS, "goal.waypoint_count": 2, "goal.waypoint[1].x": 10.0})
    run = Run(ctl, p)
    for _ in range(5):
        run.step({})
    assert run.real(*[f"cmd.steer.{w}" for w in STEERED], "ctl.curvature", "ctl.path_error") == [0.0] * 6
    run.close()


def test_slip_estimate_follows_seed_004_eq_1(ctl):
    r = GEOMETRY["vehicle.wheel_radius"]
    run = Run(ctl, custom())
    # driving: v = 0.2 m/s, r w = 0.25 m/s -> s = (0.2 - 0.25) / 0.25 = -0.2
    run.step({"chassis.vx": 0.2, **{f"wheel.{w}.spin_rate": 2.5 for w in WHEELS}})
    np.testing.assert_allclose(run.real(*[f"ctl.slip.{w}" for w in WHEELS]), -0.2, rtol=1e-12)
    # braking: r w = 0.15 m/s -> s = (0.2 - 0.15) / 0.2 = +0.25
    run.step({f"wheel.{w}.spin_rate": 1.5 for w in WHEELS})
    np.testing.assert_allclose(run.real(*[f"ctl.slip.{w}" for w in WHEELS]), 0.25, rtol=1e-12)
    # spinning in place: -1
    run.step({"chassis.vx": 0.0, **{f"wheel.{w}.spin_rate": 3.0 for w in WHEELS}})
    np.testing.assert_allclose(run.real(*[f"ctl.slip.{w}" for w in WHEELS]), -1.0)
    # heading 90 deg, moving along +y at 0.3 m/s, turning at 0.5 rad/s: the
    # left middle wheel (0.6 m left of the centre) travels at 0.3 - 0.5 * 0.6
    run.step({"chassis.yaw": math.pi / 2, "chassis.vy": 0.3, "chassis.wz": 0.5,
              "wheel.left_middle.spin_rate": 0.2 / r, "wheel.right_middle.spin_rate": 0.5 / r})
    sl, sr = run.real("ctl.slip.left_middle", "ctl.slip.right_middle")
    assert sl == pytest.approx((0.0 - 0.2) / 0.2, abs=1e-12)   # v = 0.3 - 0.3 = 0
    assert sr == pytest.approx((0.6 - 0.5) / 0.6, rel=1e-12)   # v = 0.3 + 0.3 = 0.6: braking
    run.close()


def test_feasibility_flag_flips_at_the_friction_limit(ctl):
    # N_i = 100 N, mu_max = 0.5: T_avail = min(300 N, 6 * 1e4 / 0.1) = 300 N;
    # the demand is Kp2 eps with Kp2 = 100 (no integral)
    p = custom(**{"goal.distance": 0.0, "pid.position.kp": 0.0, "pid.position.ki": 0.0,
                  "pid.velocity.kp": 100.0, "pid.velocity.ki": 0.0, "traction.peak_friction": 0.5})
    loads = {f"wheel.{w}.normal_force": 100.0 for w in WHEELS}
    run = Run(ctl, p)
    assert run.boolean("ctl.feasible") == [True]
    run.step({**loads, "chassis.vx": -2.99})
    assert run.real("ctl.traction_available")[0] == pytest.approx(300.0, rel=1e-12)
    assert run.boolean("ctl.feasible") == [True]
    run.step({"chassis.vx": -3.01})
    assert run.boolean("ctl.feasible") == [False]
    run.step({"chassis.vx": 3.01})
    assert run.boolean("ctl.feasible") == [False]
    # the motor limit binds when it is the smaller: tau_sat = 4 N m -> 240 N
    run.close()
    run = Run(ctl, {**p, "pid.torque_limit": 4.0})
    run.step({**loads, "chassis.vx": -2.0})
    assert run.real("ctl.traction_available")[0] == pytest.approx(240.0, rel=1e-12)
    assert run.boolean("ctl.feasible") == [True]
    run.step({"chassis.vx": -2.5})
    assert run.boolean("ctl.feasible") == [False]
    run.close()


def test_wheel_speed_pi_step_response_and_traction_control(ctl):
    kp, ki, w_goal = 2.0, 10.0, 3.0
    p = custom(**{"controller.mode": WHEEL_SPEED, "goal.wheel_speed": w_goal,
                  "pid.wheel.kp": kp, "pid.wheel.ki": ki})
    run = Run(ctl, p)
    for k in range(20):
        run.step({f"wheel.{w}.spin_rate": 1.0 for w in WHEELS})   # error 2 rad/s
        np.testing.assert_allclose(run.torques(), kp * 2.0 + ki * (k + 1) * H * 2.0, rtol=1e-12)
    run.close()
    # traction control: tau_sat = 1 N m, s_c = 0.3, a goal of 50 rad/s that
    # saturates every wheel PI. (a) body at rest, wheels spinning: s = -1,
    # target factor 0. (b) body at v = r * 1 rad/s = 0.1 m/s, wheels rolling
    # (s = 0) but the right rear at v / (1 - 0.65): s = -0.65, target
    # (1 - 0.65)/0.7 = 0.5. The factor follows its target through the lag:
    # after n steps f = f* + (1 - f*) exp(-n h / T_tc)
    r = GEOMETRY["vehicle.wheel_radius"]
    cases = [(0.0, {w: 1.0 for w in WHEELS}),
             (0.1, {**{w: 1.0 for w in WHEELS}, "right_rear": 0.1 / (1 - 0.65) / r})]
    for enabled in (False, True):
        for vx, spin in cases:
            t_tc, n = 0.2, 40
            run = Run(ctl, {**p, "goal.wheel_speed": 50.0, "pid.torque_limit": 1.0, "traction.enabled": enabled,
                            "traction.critical_slip": 0.3, "traction.time_constant": t_tc})
            for _ in range(n):
                run.step({"chassis.vx": vx, **{f"wheel.{w}.spin_rate": x for w, x in spin.items()}})
            tau = dict(zip(WHEELS, run.torques()))
            limited = dict(zip(WHEELS, run.boolean(*[f"ctl.traction_limited.{w}" for w in WHEELS])))
            lag = math.exp(-n * H / t_tc)
            if not enabled:
                assert all(x == 1.0 for x in tau.values()) and not any(limited.values())
            elif vx == 0.0:
                # spinning (s = -1): the setpoint stays at 0 (below), so the
                # PIs brake, within the lagged limit
                assert all(x == pytest.approx(-lag, rel=1e-9) for x in tau.values()) and all(limited.values())
            else:
                # the setpoint has ramped from 0 to n h a / r = 0.8 rad/s < 1
                # (below): every PI brakes; the right rear (setpoint 0) at its
                # lagged limit, the others within their full limit
                assert tau["right_rear"] == pytest.approx(-(0.5 + 0.5 * lag), rel=1e-9) and limited["right_rear"]
                assert all(-1.0 <= tau[w] < 0.0 and not limited[w] for w in WHEELS[:5]), (tau, limited)
            run.close()
    # the setpoint rule alone (ours): tau_sat large, goal.accel a = 0.2 m/s2,
    # s_c = 0.3. The setpoint magnitude starts at 0 and moves at
    # (a / r) clamp((s + s_c) / s_c, -1, 1): left wheels rolling (s = 0): +a/r;
    # right front at s = -0.15: +a/(2r); right middle spinning (s = -1): stays
    # at 0; right rear at s = -0.45: falls, stays at 0.
    a, n, vx = 0.2, 30, 0.1
    spin = {**{w: vx / r for w in WHEELS[:3]}, "right_front": vx / (1 - 0.15) / r, "right_middle": 5.0,
            "right_rear": vx / (1 - 0.45) / r}
    rate = {**{w: a / r for w in WHEELS[:3]}, "right_front": 0.5 * a / r, "right_middle": 0.0, "right_rear": 0.0}
    run = Run(ctl, {**p, "goal.wheel_speed": 50.0, "goal.accel": a, "traction.enabled": True,
                    "traction.critical_slip": 0.3, "traction.time_constant": 1e-3})
    for k in range(1, n + 1):
        run.step({"chassis.vx": vx, **{f"wheel.{w}.spin_rate": x for w, x in spin.items()}})
    for w, tau in zip(WHEELS, run.torques()):
        e = [rate[w] * j * H - spin[w] for j in range(1, n + 1)]
        assert tau == pytest.approx(kp * e[-1] + ki * H * sum(e), rel=1e-9), w
    run.close()


def level_pose_axles(path):
    """Front, middle, rear wheel x of a models/rover file (seed 000 rocker/bogie, level pose)."""
    g = tomllib.loads(path.read_text())["geometry"]
    sigma = 1.0 if g["rocker_wheel"] == "front" else -1.0
    rocker = g["pivot_x"] + sigma * g["l1"] * math.sin(g["gamma"] / 2)
    bogie = g["pivot_x"] - sigma * g["lb"] * math.sin(g["gamma"] / 2)
    xs = sorted([rocker, bogie + g["l2"] * math.sin(g["beta"] / 2), bogie - g["l2"] * math.sin(g["beta"] / 2)], reverse=True)
    return xs, g


@pytest.mark.parametrize("preset,item", [("mer", 1), ("tohoku", 2), ("ed4060", 3)])
def test_presets_come_from_the_rover_files_and_survive_writing_every_start_value(ctl, preset, item):
    path = ROOT / "models" / "rover" / f"{preset}.toml"
    xs, g = level_pose_axles(path)
    tau_sat = tomllib.loads(path.read_text())["motor"]["torque_limit"]
    every = {v.name: v.start for v in ctl.md.modelVariables if v.causality == "parameter"}
    every = {k: (v in ("true", "1") if ctl.var[k].type == "Boolean" else float(v)) for k, v in every.items()}
    run = Run(ctl, {**every, "vehicle.preset": item})
    used = run.real("vehicle.used.wheel_radius", "vehicle.used.track_width", "vehicle.used.front_axle_x",
                    "vehicle.used.middle_axle_x", "vehicle.used.rear_axle_x", "vehicle.used.torque_limit")
    np.testing.assert_allclose(used, [g["wheel_radius"], g["track_width"], *xs, tau_sat], rtol=1e-12, atol=1e-15)
    run.close()


def test_bad_inputs_are_refused_naming_the_variable(ctl):
    log = LogCapture()
    run = Run(ctl, {}, log)
    with pytest.raises(FMICallException):
        run.set({"chassis.vx": float("nan")})
    assert "chassis.vx" in log.last() and "finite" in log.last(), log.text()
    with pytest.raises(FMICallException):
        run.set({"wheel.left_rear.normal_force": -5.0})
    assert "wheel.left_rear.normal_force" in log.last(), log.text()
    run.step({})  # still usable
    run.close()
    # a waypoints run without a course
    log = LogCapture()
    s = ctl.slave(callbacks=log.callbacks)
    s.setInteger([ctl.vr["controller.mode"]], [WAYPOINTS])
    s.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        s.enterInitializationMode()
        s.exitInitializationMode()
    assert "goal.waypoint_count = 0" in log.text() and "at least 2" in log.text(), log.text()
    s.freeInstance()
    # a custom vehicle whose axles are out of order
    log = LogCapture()
    s = ctl.slave(callbacks=log.callbacks)
    for name, x in {"vehicle.front_axle_x": -1.0}.items():
        s.setReal([ctl.vr[name]], [x])
    s.setInteger([ctl.vr["vehicle.preset"]], [CUSTOM])
    s.setupExperiment(startTime=0.0)
    with pytest.raises(FMICallException):
        s.enterInitializationMode()
        s.exitInitializationMode()
    assert "vehicle.front_axle_x" in log.text() and "front > middle > rear" in log.text(), log.text()
    s.freeInstance()
    # a parameter outside its range
    log = LogCapture()
    s = ctl.slave(callbacks=log.callbacks)
    with pytest.raises(FMICallException):
        s.setReal([ctl.vr["traction.critical_slip"]], [1.5])
    assert "traction.critical_slip" in log.last(), log.text()
    s.freeInstance()


def test_feasibility_uses_the_slip_estimate_with_a_hold_time(ctl):
    # our rule: infeasible once the wheels on the ground have had a mean
    # estimated slip below -feasibility.slip_limit (0.25) with the body slower than |v_ref| for
    # feasibility.hold_time; the force rule alone passes here (mu_max large)
    hold, r, w_goal = 0.3, GEOMETRY["vehicle.wheel_radius"], 2.0
    p = custom(**{"controller.mode": WHEEL_SPEED, "goal.wheel_speed": w_goal, "feasibility.hold_time": hold,
                  "traction.peak_friction": 5.0})
    loads = {f"wheel.{w}.normal_force": 100.0 for w in WHEELS}
    run = Run(ctl, p)
    # a spinning wheel set: body at rest, wheels at the goal speed (slip -1)
    flags = []
    for _ in range(60):
        run.step({**loads, **{f"wheel.{w}.spin_rate": w_goal for w in WHEELS}})
        flags.append(run.boolean("ctl.feasible")[0])
    first = flags.index(False)
    assert first + 1 in (round(hold / H), round(hold / H) + 1), first   # after the hold time (+- rounding)
    assert all(flags[:first]) and not any(flags[first:])
    # rolling at the reference speed r w: slip 0 -> feasible at once
    run.step({"chassis.vx": w_goal * r})
    assert run.boolean("ctl.feasible") == [True]
    run.close()
    # slipping at -0.2 (above -feasibility.slip_limit, 0.25) with the body
    # slower than r w: feasible; at -0.28 (a wheel the traction control holds
    # near -s_c = -0.3): infeasible after the hold time
    for slip, ok in ((-0.2, True), (-0.28, False)):
        run = Run(ctl, p)
        flags = []
        for _ in range(60):
            run.step({**loads, "chassis.vx": (1 + slip) * w_goal * r,
                      **{f"wheel.{w}.spin_rate": w_goal for w in WHEELS}})
            assert run.real("ctl.slip.left_front")[0] == pytest.approx(slip, rel=1e-12)
            flags.append(run.boolean("ctl.feasible")[0])
        assert all(flags) if ok else (all(flags[:28]) and not any(flags[31:])), flags
        run.close()


def test_slip_estimate_holds_below_min_speed_and_uses_the_contact_angle(ctl):
    r = GEOMETRY["vehicle.wheel_radius"]
    run = Run(ctl, custom(**{"slip.min_speed": 1e-3}))
    # creeping: v = 4 mm/s, r w = 6 mm/s -> s = (4 - 6) / 6
    run.step({"chassis.vx": 0.004, **{f"wheel.{w}.spin_rate": 0.006 / r for w in WHEELS}})
    np.testing.assert_allclose(run.real(*[f"ctl.slip.{w}" for w in WHEELS]), -2 / 6, rtol=1e-12)
    # both speeds below 1 mm/s: the last estimate is held (not snapped to 0)
    run.step({"chassis.vx": 0.0004, **{f"wheel.{w}.spin_rate": 0.0005 / r for w in WHEELS}})
    np.testing.assert_allclose(run.real(*[f"ctl.slip.{w}" for w in WHEELS]), -2 / 6, rtol=1e-12)
    # a wheel on the ground on a 20 deg contact angle travels at v / cos(20 deg)
    a = math.radians(20.0)
    run.step({"chassis.vx": 0.2, "wheel.left_front.normal_force": 50.0, "wheel.left_front.contact_angle": a,
              **{f"wheel.{w}.spin_rate": 0.25 / r for w in WHEELS}})
    v = 0.2 / math.cos(a)
    assert run.real("ctl.slip.left_front")[0] == pytest.approx((v - 0.25) / max(v, 0.25), rel=1e-12)
    assert run.real("ctl.slip.left_middle")[0] == pytest.approx((0.2 - 0.25) / 0.25, rel=1e-12)
    run.close()
    # pitching nose up at 0.1 rad/s (chassis.wy = -0.1, +y left): a wheel
    # centre 0.4 m below the reference point moves forward by 0.04 m/s
    # (w x p = (wy z, 0, -wy x)); v = 0.1 + 0.04, r w = 0.2 -> s = (0.14 - 0.2) / 0.2
    run = Run(ctl, custom(**{"vehicle.wheel_centre_z": -0.4}))
    run.step({"chassis.vx": 0.1, "chassis.wy": -0.1, **{f"wheel.{w}.spin_rate": 0.2 / r for w in WHEELS}})
    np.testing.assert_allclose(run.real(*[f"ctl.slip.{w}" for w in WHEELS]), (0.14 - 0.2) / 0.2, rtol=1e-12)
    run.close()


def test_moves_start_where_the_rover_is_unless_absolute(ctl):
    # default goal.relative: a rover at x = 6 m starts the 5 m move there (no
    # reverse command); absolute with goal.start_x = 0 it is 6 m past x_ref
    p = {"vehicle.preset": CUSTOM, **GEOMETRY}
    run = Run(ctl, p)
    for _ in range(10):
        run.step({"chassis.x": 6.0})
    x_ref = run.real("ctl.x_ref")[0]
    assert run.real("ctl.position_error")[0] == pytest.approx(x_ref, abs=1e-12)
    assert np.all(run.torques() > 0.0)
    run.close()
    run = Run(ctl, {**p, "goal.relative": False, "goal.start_x": 0.0})
    run.step({"chassis.x": 6.0})
    assert run.real("ctl.position_error")[0] == pytest.approx(-6.0, abs=1e-12)
    assert np.all(run.torques() < 0.0)
    run.close()
    # absolute move from goal.start_x = 6: the same as the relative one
    run = Run(ctl, {**p, "goal.relative": False, "goal.start_x": 6.0})
    for _ in range(10):
        run.step({"chassis.x": 6.0})
    assert run.real("ctl.position_error")[0] == pytest.approx(x_ref, abs=1e-12)
    run.close()


def test_backwards_moves_and_the_derivative_terms(ctl):
    # goal.distance = -2 m: x_ref(t) = -a t^2 / 2 in the acceleration phase
    # (trapezoid closed form); the rover held at its start: e = x_ref
    kp1, kd1, kp2, kd2, a = 1.0, 0.5, 400.0, 20.0, 0.2
    r = GEOMETRY["vehicle.wheel_radius"]
    p = custom(**{"goal.distance": -2.0, "goal.accel": a, "pid.position.kp": kp1, "pid.position.ki": 0.0,
                  "pid.position.kd": kd1, "pid.velocity.kp": kp2, "pid.velocity.ki": 0.0, "pid.velocity.kd": kd2})
    run = Run(ctl, p)
    eps_last = e_last = None
    for k in range(20):
        t = k * H
        run.step({})
        x_ref, v_ref = -0.5 * a * t * t, -a * t
        e = x_ref
        u = kp1 * e + (kd1 * (e - e_last) / H if e_last is not None else 0.0)
        eps = v_ref + u
        T = kp2 * eps + (kd2 * (eps - eps_last) / H if eps_last is not None else 0.0)
        assert run.real("ctl.x_ref")[0] == pytest.approx(x_ref, abs=1e-15)
        np.testing.assert_allclose(run.torques(), T * r / 6, rtol=1e-9, atol=1e-12)
        if k > 0:
            assert np.all(run.torques() < 0.0), "backwards"
        e_last, eps_last = e, eps
    run.close()


def test_per_side_wheel_speed_goals_and_backwards_wheel_speed(ctl):
    # P-only first step (zero step h is not allowed by fmpy, so ki = 0):
    # torque = kp (w_side - w_measured); left = w - d/2, right = w + d/2
    kp = 2.0
    for w_goal, diff in ((2.0, 2.0), (0.0, 4.0), (-1.5, 0.0)):
        run = Run(ctl, custom(**{"controller.mode": WHEEL_SPEED, "goal.wheel_speed": w_goal,
                                 "goal.wheel_speed_difference": diff, "pid.wheel.kp": kp, "pid.wheel.ki": 0.0}))
        run.step({})
        want = [kp * (w_goal - diff / 2)] * 3 + [kp * (w_goal + diff / 2)] * 3
        np.testing.assert_allclose(run.torques(), want, rtol=1e-12)
        run.close()
