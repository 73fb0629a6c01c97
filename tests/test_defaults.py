"""Defaults that make a sensible run (issue 9 item 11).

For EVERY built FMU (target/fmu/*.fmu) its default experiment (the
modelDescription's start, stop and step) is run through fmpy with every
parameter at its start value plus a nonzero value on its main command input,
and the motion is compared with what a user would expect — a closed form
where there is one, computed here from the FMU's declared start values, never
from its outputs:

* the rovers (rover_tohoku, rover_ed4060, rover_mer), in BOTH drive modes:
  - speed mode, ``cmd.speed.all = 2 rad/s``: the chassis travels r·ω·T
    within 2 % (the spin-up lag and the rolling slip only shorten it) and
    stays on a straight line;
  - torque mode, ``cmd.torque.all = τ`` chosen for an acceleration of 0.05 g:
    the distance of a rigid rolling vehicle, (m + 6J/r²)·v̇ = 6(τ − d·v/r)/r
    (m the total mass, J the wheel spin inertia, d the wheel damping), within
    3 %. ``rover_ed4060`` drove in speed mode with kp = ki = 0 before (a speed
    command did not move it); its gains are now derived in
    ``models/rover/ed4060.toml``.
* wheel_rig, imposed slip 0.2 under the default contact law (Pacejka, dry
  tarmac preset): drawbar pull positive (forward) and DP/W = the magic
  formula with the FMU's default B, C, D, E, within 1e-9; T/(W·r) = DP/W on
  rigid ground (no rolling resistance).
* skid_steer (torque drive, seed forces; its default commands are 30 N·m a
  side): accelerates at a0 = (4τ/r − f_r·m·g)/(m + 4J/r²) (τ = 15 N·m a
  wheel) until the motor's speed limit, then runs at r·ω_max less the 5 % fade
  band; the distance within 1 % of that closed form; straight.
* tracked_vehicle (speed drive, 5 rad/s a side by default): the belt speed
  r_s·ω, distance within 2 % of r_s·ω·T; straight.
* wall_climb (the seed's torques by default): wheel 1 climbs the wall from
  y = r and leaves it before the stop time (the run ends with fmi2Discard by
  design, at the seed's 2.73 s, see tests/test_wall_climb.py), the motors'
  work equals the gain in mechanical energy.
* rover_quasi_static (seed 000's analysis; MER preset, flat ground by
  default), ``position = 1 m``: chassis.x = position + sweep.speed·t (1e-9 m),
  the same pose along the sweep, Σ N = the preset's weight m·g read from
  models/rover/<preset>.toml (1e-9), every wheel loaded, feasible.

An FMU without an expectation here FAILS (add one), as does an ``fmu/*``
crate that was not built.
"""
from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import ALL_FMUS, ROOT

SPEED, TORQUE = 2, 1  # motor.mode items (DriveMode)


def start_values(path) -> dict:
    md = read_model_description(str(path))
    out = {}
    for v in md.modelVariables:
        if v.start is None:
            continue
        out[v.name] = float(v.start) if v.type in ("Real", "Integer") else v.start
    return out


def default_run(path, commands: dict, outputs: list[str]):
    md = read_model_description(str(path))
    de = md.defaultExperiment
    assert de is not None and de.stopTime is not None, f"{path.name} declares no default experiment"
    # fmpy keeps the attributes as strings
    start, stop, step = float(de.startTime), float(de.stopTime), float(de.stepSize)
    return simulate_fmu(str(path), start_time=start, stop_time=stop, output_interval=step,
                        start_values=commands, output=outputs), stop


def rover(path):
    p = start_values(path)
    g, r = p["gravity"], p["geometry.wheel_radius"]
    m = p["chassis.mass"] + 2 * p["rocker.mass"] + 2 * p["bogie.mass"] + 6 * p["wheel.mass"]
    j, d = p["wheel.spin_inertia"], p["damping.wheel"]
    outs = ["chassis.x", "chassis.y", "chassis.yaw"]
    # speed mode
    omega = 2.0
    res, T = default_run(path, {"motor.mode": SPEED, "cmd.speed.all": omega}, outs)
    dist = res["chassis.x"][-1] - res["chassis.x"][0]
    expected = r * omega * T
    print(f"{path.stem} speed mode {omega} rad/s: {dist:.4f} m in {T} s, r*omega*T = {expected:.4f} m "
          f"({100 * (dist - expected) / expected:+.2f} %)")
    assert 0.98 * expected <= dist <= expected * (1 + 1e-6), "speed mode: travels r*omega*T (less lag and slip)"
    assert abs(res["chassis.y"][-1]) < 1e-6 and abs(res["chassis.yaw"][-1]) < 1e-6, "straight"
    # torque mode, 0.05 g
    m_eff = m + 6 * j / r**2
    tau = 0.05 * g * r * m_eff / 6
    assert tau < p["motor.torque_limit"]
    res, T = default_run(path, {"motor.mode": TORQUE, "cmd.torque.all": tau}, outs)
    dist = res["chassis.x"][-1] - res["chassis.x"][0]
    a, k = 6 * tau / (r * m_eff), 6 * d / (r**2 * m_eff)
    expected = 0.5 * a * T**2 if k == 0 else (a / k) * (T - (1 - math.exp(-k * T)) / k)
    print(f"{path.stem} torque mode {tau:.4f} N.m: {dist:.4f} m in {T} s, rolling closed form {expected:.4f} m "
          f"({100 * (dist - expected) / expected:+.2f} %)")
    assert dist == pytest.approx(expected, rel=0.03), "torque mode: the rigid rolling closed form"
    assert abs(res["chassis.y"][-1]) < 1e-6 and abs(res["chassis.yaw"][-1]) < 1e-6, "straight"


def wheel_rig(path):
    p = start_values(path)
    slip = 0.2
    assert p["contact.model"] == 2, "the expectation below is the default contact law, pacejka"
    res, _ = default_run(path, {"cmd.slip": slip}, ["drawbar_pull", "drawbar_pull_coefficient",
                                                     "torque_coefficient", "normal_force"])
    B, C, D, E = (p[f"contact.pacejka.{k}"] for k in "BCDE")
    bx = B * slip
    mu = D * math.sin(C * math.atan(bx - E * (bx - math.atan(bx))))
    dpw = res["drawbar_pull_coefficient"][-1]
    print(f"wheel_rig slip {slip}: DP = {res['drawbar_pull'][-1]:.4f} N, DP/W = {dpw:.6f}, magic formula {mu:.6f}")
    assert res["drawbar_pull"][-1] > 0, "a driven wheel is pushed forward"
    assert dpw == pytest.approx(mu, abs=1e-9)
    assert res["torque_coefficient"][-1] == pytest.approx(dpw, abs=1e-9), "rigid ground: T = DP*r"
    assert res["normal_force"][-1] == pytest.approx(p["rig.load"], rel=1e-9)


def skid_steer(path):
    p = start_values(path)
    assert p["vehicle.drive_mode"] == 1 and p["vehicle.forces"] == 1, "torque drive, seed forces"
    res, T = default_run(path, {}, ["x", "y", "heading", "speed"])
    m, r, j = p["vehicle.mass"], p["vehicle.wheel_radius"], p["vehicle.wheel_inertia"]
    tau = 0.5 * p["cmd.left_torque"]
    assert p["cmd.left_torque"] == p["cmd.right_torque"] > 0
    a0 = (4 * tau / r - p["vehicle.rolling_resistance"] * m * p["vehicle.gravity"]) / (m + 4 * j / r**2)
    v_max = r * p["vehicle.max_wheel_speed"]
    v_end = res["speed"][-1]
    expected = v_end * T - v_end**2 / (2 * a0)  # constant a0 up to v_end, then v_end
    print(f"skid_steer: a0 = {a0:.3f} m/s^2, final speed {v_end:.4f} m/s (limit r*omega_max {v_max:.4f}), "
          f"{res['x'][-1]:.4f} m, closed form {expected:.4f} m")
    assert 0.95 * v_max <= v_end <= v_max, "runs at the motor speed limit, less the 5 % fade band"
    assert res["x"][-1] == pytest.approx(expected, rel=0.01)
    assert abs(res["y"][-1]) < 1e-6 and abs(res["heading"][-1]) < 1e-6, "straight"


def tracked_vehicle(path):
    p = start_values(path)
    assert p["vehicle.drive_mode"] == 1, "speed drive"
    omega = p["cmd.left_speed"]
    assert omega == p["cmd.right_speed"] > 0
    res, T = default_run(path, {}, ["x", "y", "heading"])
    expected = p["vehicle.sprocket_radius"] * omega * T
    print(f"tracked_vehicle {omega} rad/s: {res['x'][-1]:.4f} m, r_s*omega*T = {expected:.4f} m")
    assert 0.98 * expected <= res["x"][-1] <= expected, "travels the belt speed times T, less slip and spin-up"
    assert abs(res["y"][-1]) < 1e-6 and abs(res["heading"][-1]) < 1e-6, "straight"


def wall_climb(path):
    p = start_values(path)
    res, T = default_run(path, {}, ["wheel1_height", "lambda_1", "energy", "drive_work", "leave_time"])
    h = res["wheel1_height"]
    print(f"wall_climb: wheel 1 from {h[0]:.4f} m to {h[-1]:.4f} m, leaves the wall at {res['leave_time'][-1]:.4f} s "
          f"(stop time {T} s)")
    assert h[0] == pytest.approx(p["r"], abs=1e-9), "wheel 1 starts on the floor"
    assert np.all(np.diff(h) > 0), "and climbs all the way"
    assert h[-1] > p["r"] + 0.5
    assert 0 < res["leave_time"][-1] < T, "it leaves the wall before the stop time"
    assert res["energy"][-1] - res["energy"][0] == pytest.approx(res["drive_work"][-1], rel=1e-4)


def rover_quasi_static(path):
    """Seed 000's quasi-static analysis: the analysed position sweeps at
    sweep.speed from the `position` input; on the default flat ground the pose
    stays the same, the six normal forces carry the rover's weight (masses and
    g read from the preset's models/rover/*.toml, not from the FMU), every
    wheel stays loaded and the pose is feasible."""
    import tomllib

    p = start_values(path)
    assert p["terrain.profile"] == 1, "flat ground by default"
    md = read_model_description(str(path))
    # rover.preset is an Integer; its items are the SimpleType RoverPreset
    preset_type = next(t for t in md.typeDefinitions if t.name == "RoverPreset")
    items = {int(it.value): it.name for it in preset_type.items}
    toml = tomllib.loads((ROOT / "models" / "rover" / f"{items[int(p['rover.preset'])]}.toml").read_text())
    weight = toml["gravity"] * (toml["chassis"]["mass"] + 2 * toml["rocker"]["mass"] + 2 * toml["bogie"]["mass"]
                                + 6 * toml["wheel"]["mass"])
    x0 = 1.0
    wheels = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]
    res, T = default_run(path, {"position": x0}, ["chassis.x", "chassis.z", "chassis.pitch", "chassis.roll",
                                                   "feasible"] + [f"wheel.{w}.normal_force" for w in wheels])
    total = sum(res[f"wheel.{w}.normal_force"] for w in wheels)
    print(f"rover_quasi_static ({items[int(p['rover.preset'])]}): chassis.x {res['chassis.x'][0]} -> "
          f"{res['chassis.x'][-1]} m, sum N {total[-1]:.6f} N vs weight {weight:.6f} N")
    assert res["chassis.x"] == pytest.approx(x0 + p["sweep.speed"] * res["time"], abs=1e-9), "sweeps as commanded"
    assert p["sweep.speed"] * T > 0.5, "and far enough to call it a sweep"
    for k in ("chassis.z", "chassis.pitch", "chassis.roll"):
        assert np.ptp(res[k]) < 1e-9, f"{k}: flat ground, the same pose everywhere"
    assert np.all(np.abs(total - weight) <= 1e-9 * weight), "the wheels carry the weight"
    assert min(np.min(res[f"wheel.{w}.normal_force"]) for w in wheels) > 0
    assert np.all(res["feasible"])


def rover_controller(path):
    """The controller alone on its default experiment (seed 000's 5 m move at
    0.3 m/s, 0.2 m/s², MER preset), fed a measured chassis.x: ctl.x_ref is the
    trapezoid closed form one communication step late (the FMU's sampled-data
    timing); with the rover measured stuck at x = 0 the six torques saturate at
    the motor limit read from models/rover/mer.toml; measured on the reference
    (perfect tracking) the goal is reached and the torques stay far below it."""
    import tomllib

    md = read_model_description(str(path))
    de = md.defaultExperiment
    start, stop, h = float(de.startTime), float(de.stopTime), float(de.stepSize)
    tau_sat = tomllib.loads((ROOT / "models" / "rover" / "mer.toml").read_text())["motor"]["torque_limit"]
    d, v, a = 5.0, 0.3, 0.2
    t_acc, t_end = v / a, 2 * v / a + (d - v * v / a) / v

    def x_ref(t):
        t = np.clip(t, 0.0, None)
        return np.where(t < t_acc, 0.5 * a * t**2, np.where(t < t_end - t_acc, 0.5 * v * t_acc + v * (t - t_acc),
                        np.where(t < t_end, d - 0.5 * a * (t_end - t) ** 2, d)))

    assert t_end < stop, "the default experiment holds the whole move"
    wheels = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]
    outs = ["ctl.x_ref", "ctl.goal_reached"] + [f"cmd.torque.{w}" for w in wheels] + \
        [f"cmd.steer.{w}" for w in ("left_front", "left_rear", "right_front", "right_rear")]
    t = np.arange(start, stop + h / 2, h)
    for tracking in (False, True):
        sig = np.zeros(len(t), dtype=[("time", np.float64), ("chassis.x", np.float64), ("chassis.vx", np.float64)])
        sig["time"] = t
        if tracking:
            sig["chassis.x"] = x_ref(t)
            sig["chassis.vx"] = np.gradient(x_ref(t), t)
        res = simulate_fmu(str(path), start_time=start, stop_time=stop, output_interval=h, input=sig, output=outs)
        late = res["time"] >= h - 1e-12
        assert res["ctl.x_ref"][late] == pytest.approx(x_ref(res["time"][late] - h), abs=1e-12)
        tau = np.array([res[f"cmd.torque.{w}"] for w in wheels])
        assert np.all(tau == tau[0]), "flat ground: the equal split"
        assert np.all(np.abs(tau) <= tau_sat)
        for w in ("left_front", "left_rear", "right_front", "right_rear"):
            assert np.all(res[f"cmd.steer.{w}"] == 0.0), "position mode does not steer"
        print(f"rover_controller (tracking={tracking}): x_ref(T) {res['ctl.x_ref'][-1]:.4f} m, "
              f"max torque {tau.max():.3f} N m (tau_sat {tau_sat}), goal reached {bool(res['ctl.goal_reached'][-1])}")
        if tracking:
            assert res["ctl.goal_reached"][-1] and np.max(np.abs(tau)) < 0.1 * tau_sat
        else:
            assert not res["ctl.goal_reached"][-1] and np.all(tau[:, -1] == tau_sat)


EXPECTATIONS = {
    "rover_tohoku": rover,
    "rover_ed4060": rover,
    "rover_mer": rover,
    "wheel_rig": wheel_rig,
    "skid_steer": skid_steer,
    "tracked_vehicle": tracked_vehicle,
    "wall_climb": wall_climb,
    "rover_quasi_static": rover_quasi_static,
    "rover_controller": rover_controller,
}


@pytest.mark.parametrize("path", ALL_FMUS, ids=[p.stem for p in ALL_FMUS])
def test_default_experiment_with_a_command_moves_as_expected(path):
    if path.stem not in EXPECTATIONS:
        pytest.fail(f"{path.name} has no expectation in tests/test_defaults.py: say what its default "
                    "experiment with a nonzero command must do, and add it to EXPECTATIONS")
    EXPECTATIONS[path.stem](path)


def test_every_fmu_crate_was_built_and_is_covered():
    crates = sorted(d.name for d in (ROOT / "fmu").iterdir() if (d / "Cargo.toml").exists())
    built = {p.stem for p in ALL_FMUS}
    assert [c for c in crates if c not in built] == [], "fmu/* crates without a built FMU in target/fmu"
    assert [c for c in crates if c not in EXPECTATIONS] == [], "fmu/* crates without an expectation here"
