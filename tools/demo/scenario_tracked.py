"""Tracked against wheeled: the tracked_vehicle FMU, the skid_steer FMU
(Bekker-Wong contact models) and the wheel_rig FMU as a six-wheel
rocker-bogie proxy, all of MER-class mass (174 kg) under Mars gravity, on
several library soils: drawbar pull against slip, the steepest climbable
slope and the power to turn at a given radius.

Method (documented in models/tracked/README.md):
* Drawbar pull against slip. The track shear field (seed 003 eqs. 24-33)
  and the Bekker-Wong wheel under a static load are algebraic in the
  current velocities, so a vehicle started from rest with its drives at a
  constant speed traces its DP(slip) curve exactly while it accelerates:
  DP = m*du/dt is the pull it could exert at that slip (slip 1 at rest down
  to the self-propelled slip). The wheel rig imposes the slip directly.
* Slope: theta = atan(DP_max/W) from the largest drawbar-pull coefficient
  (the usual approximation: no load transfer, no change of sinkage on the
  slope, soil values of flat ground).
* Turning power at radius R and speed v: tracked - the FMU's steady-turn
  calculator (turn.*) gives the sprocket speeds, the dynamic FMU is driven
  at them until steady and its drive_power read; skid-steer - side wheel
  speeds found by Newton iteration on the FMU until it runs at v on R;
  rocker-bogie proxy - steered wheels do not skid, so 6x the wheel's
  self-propelled rolling power at v (no scrubbing).

The rocker-bogie rover itself (the rover_mer FMU) runs next to the proxy:
its DP/W from its own acceleration from rest at constant wheel speed, its
steepest slope measured on an increasing slope (the stall of seed 004
EXP-1), its turning power with Ackermann corner steering.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

from common import fmu, input_table, plt, save, scenario, write_csv

SOILS = ["dry_sand", "lete_sand", "clayey_soil_thailand_38"]
MASS = 174.0          # kg, MER-class rover (models/tracked/default.toml, models/skid_steer/default.toml)
GRAVITY = 3.71        # m/s^2, Mars (as in the wheel_rig terramechanics scenario)
WEIGHT = MASS * GRAVITY
MER_WHEEL = {"radius": 0.13, "width": 0.16}   # m (wheel_rig_terramechanics)
TURN_RADIUS = 2.0     # m, CG path
TURN_SPEED = 0.1      # m/s (the skid-steer cannot turn this tightly much faster on dry sand)


def soil_values(path: str) -> dict[str, int]:
    md = read_model_description(path)
    return {i.name: int(i.value) for i in next(t for t in md.typeDefinitions if t.name == "Soil").items}


# --- tracked vehicle -------------------------------------------------------------

def tracked_drawbar_curve(soil: str):
    """(slip, DP/W) of the tracked vehicle accelerating from rest, sprockets at 5 rad/s."""
    path = fmu("tracked_vehicle")
    r = simulate_fmu(path, stop_time=8.0, output_interval=0.002,
                     start_values={"soil.name": soil_values(path)[soil], "vehicle.gravity": GRAVITY,
                                   "cmd.left_speed": 5.0, "cmd.right_speed": 5.0},
                     output=["left.slip", "drawbar_pull_coefficient"])
    return np.asarray(r["left.slip"][1:]), np.asarray(r["drawbar_pull_coefficient"][1:])


def tracked_turn_power(soil: str, radius: float, speed: float) -> dict:
    """Steady turn through the FMU: turn.* sprocket speeds, then the dynamic FMU driven at them."""
    path = fmu("tracked_vehicle")
    start = {"soil.name": soil_values(path)[soil], "vehicle.gravity": GRAVITY}
    calc = simulate_fmu(path, stop_time=0.01, output_interval=0.01,
                        start_values={**start, "turn.radius": radius, "turn.speed": speed},
                        output=["turn.left.sprocket_speed", "turn.right.sprocket_speed", "turn.drive_power"])[-1]
    run = simulate_fmu(path, stop_time=8.0, output_interval=0.5,
                       start_values={**start, "cmd.left_speed": float(calc["turn.left.sprocket_speed"]),
                                     "cmd.right_speed": float(calc["turn.right.sprocket_speed"])},
                       output=["drive_power", "turning_radius", "speed"])[-1]
    return {"power": float(run["drive_power"]), "radius": float(run["turning_radius"]), "speed": float(run["speed"]),
            "calculator_power": float(calc["turn.drive_power"])}


# --- skid-steer vehicle (Bekker-Wong wheels) -------------------------------------

def skid_start(soil: str) -> dict:
    path = fmu("skid_steer")
    return {"vehicle.forces": 2, "contact.model": 4, "soil.name": soil_values(path)[soil],
            "vehicle.gravity": GRAVITY, "vehicle.drive_mode": 2, "vehicle.max_wheel_speed": 40.0}


def skid_drawbar_curve(soil: str):
    """(slip, DP/W) of the skid-steer accelerating from rest, wheels at 6 rad/s."""
    r = simulate_fmu(fmu("skid_steer"), stop_time=8.0, output_interval=0.002,
                     start_values={**skid_start(soil), "cmd.left_speed": 6.0, "cmd.right_speed": 6.0},
                     output=["wheel.fl.slip", "drawbar_pull_coefficient", "v_x"])
    keep = np.asarray(r["v_x"][1:]) >= 0.0   # a soil that cannot self-propel pushes it back: not a DP point
    return np.asarray(r["wheel.fl.slip"][1:])[keep], np.asarray(r["drawbar_pull_coefficient"][1:])[keep]


def skid_turn(soil: str, left: float, right: float) -> tuple[float, float, float]:
    x = simulate_fmu(fmu("skid_steer"), stop_time=6.0, output_interval=0.5,
                     start_values={**skid_start(soil), "cmd.left_speed": left, "cmd.right_speed": right},
                     output=["speed", "yaw_rate", "drive_power"])[-1]
    return float(x["speed"]), float(x["yaw_rate"]), float(x["drive_power"])


def skid_turn_power(soil: str, radius: float, speed: float) -> dict:
    """Side wheel speeds that make the skid-steer FMU run at `speed` on `radius`
    (damped Newton with a finite-difference Jacobian on the FMU itself), and
    its drive power there. NaN when no such wheel speeds are found."""
    z = np.array([1.0, 8.0]) * speed / 0.12   # start: a pair that turns on every soil tried
    target = np.array([speed, speed / radius])
    scale = np.array([speed, abs(speed / radius)])
    converged = False
    for _ in range(14):
        f0 = (np.array(skid_turn(soil, *z)[:2]) - target) / scale
        if np.max(np.abs(f0)) < 2e-3:
            converged = True
            break
        jac = np.zeros((2, 2))
        for k in range(2):
            dz = np.zeros(2)
            dz[k] = 0.02 * max(abs(z[k]), 0.5)
            jac[:, k] = ((np.array(skid_turn(soil, *(z + dz))[:2]) - target) / scale - f0) / dz[k]
        step = np.linalg.lstsq(jac, -f0, rcond=None)[0]
        limit = 0.5 * (np.abs(z) + 1.0)
        z = z + np.clip(step, -limit, limit)
    v, w, p = skid_turn(soil, *z)
    if not converged:
        return {"power": math.nan, "radius": v / w if w else math.inf, "speed": v}
    return {"power": p, "radius": v / w, "speed": v, "omega_left": z[0], "omega_right": z[1]}


# --- rocker-bogie proxy: six wheel_rig wheels ------------------------------------

def proxy_rig(soil: str, reference_speed: float = 0.1):
    path = fmu("wheel_rig")
    t = np.linspace(0.0, 10.0, 201)
    r = simulate_fmu(path, stop_time=10.0, output_interval=0.05,
                     start_values={"contact.model": 4, "soil.name": soil_values(path)[soil],
                                   "rig.radius": MER_WHEEL["radius"], "rig.width": MER_WHEEL["width"],
                                   "rig.load": WEIGHT / 6},
                     input=input_table(path, t, cmd__slip=np.linspace(-0.3, 1.0, len(t)),
                                       cmd__reference_speed=np.full(len(t), reference_speed)),
                     output=["slip_ratio_drive_positive", "drawbar_pull_coefficient", "drive_torque"])
    return r


def proxy_drawbar_curve(soil: str):
    """(slip, DP/W) of the six-wheel proxy: every wheel carries W/6, so DP/W of the vehicle is the wheel's."""
    r = proxy_rig(soil)
    return np.asarray(r["slip_ratio_drive_positive"]), np.asarray(r["drawbar_pull_coefficient"])


def proxy_turn_power(soil: str, radius: float, speed: float) -> dict:
    """Steered wheels, no skid: six wheels rolling at the self-propelled slip s0 (DP = 0) at `speed`."""
    r = proxy_rig(soil)
    s, dp, torque = (np.asarray(r[k]) for k in ("slip_ratio_drive_positive", "drawbar_pull_coefficient", "drive_torque"))
    up = np.where((dp[:-1] < 0) & (dp[1:] >= 0))[0]
    if len(up) == 0:
        return {"power": math.nan, "radius": radius, "speed": speed}
    i = up[0]
    s0 = float(np.interp(0.0, dp[i:i + 2], s[i:i + 2]))
    t0 = float(np.interp(s0, s, torque))
    omega = speed / (MER_WHEEL["radius"] * (1.0 - s0))
    return {"power": 6 * t0 * omega, "radius": radius, "speed": speed, "self_propelled_slip": s0}


# --- the rocker-bogie rover itself: the rover_mer FMU -----------------------------

ROVER_WHEELS = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]


def rover_start(soil: str) -> dict:
    path = fmu("rover_mer")
    return {"contact.model": 4, "soil.name": soil_values(path)[soil]}


def rover_wheel_positions() -> dict[str, tuple[float, float]]:
    """Wheel centres (x, y) in the chassis frame, level pose, from the FMU's geometry parameters."""
    md = read_model_description(fmu("rover_mer"))
    p = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}
    g = lambda k: p[f"geometry.{k}"]  # noqa: E731
    front = g("pivot_x") + g("l1") * math.sin(g("gamma") / 2)
    bogie = g("pivot_x") - g("lb") * math.sin(g("gamma") / 2)
    arm = g("l2") * math.sin(g("beta") / 2)
    xs = {"front": front, "middle": bogie + arm, "rear": bogie - arm}
    half = g("track_width") / 2
    return {f"{side}_{pos}": (x, half if side == "left" else -half) for side in ("left", "right") for pos, x in xs.items()}


def rover_drawbar_curve(soil: str):
    """(slip, DP/W) of the MER-class rover accelerating from rest with its wheels at 2 rad/s:
    DP = m du/dt (the chassis speed's rate times the rover's mass), slip of the middle wheel."""
    path = fmu("rover_mer")
    md = read_model_description(path)
    p = {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type == "Real"}
    mass = p["chassis.mass"] + 2 * (p["rocker.mass"] + p["bogie.mass"]) + 6 * p["wheel.mass"]
    weight = mass * p["gravity"]
    r = simulate_fmu(path, stop_time=6.0, output_interval=0.01, start_values={**rover_start(soil), "cmd.speed.all": 2.0},
                     output=["chassis.vx", "wheel.left_middle.slip_ratio_drive_positive", "wheel.left_middle.spin_rate"])
    t, v = np.asarray(r["time"]), np.asarray(r["chassis.vx"])
    spun_up = np.asarray(r["wheel.left_middle.spin_rate"]) > 1.95
    dpw = np.gradient(v, t) * mass / weight
    return np.asarray(r["wheel.left_middle.slip_ratio_drive_positive"])[spun_up], dpw[spun_up]


def rover_turn_power(soil: str, radius: float, speed: float) -> dict:
    """Corner steering for a turn about the point (0, R) of the chassis frame, each wheel at the
    speed of its own circle (Ackermann, no scrub), until steady; the mean drive power."""
    path = fmu("rover_mer")
    md = read_model_description(path)
    r0 = next(float(v.start) for v in md.modelVariables if v.name == "geometry.wheel_radius")
    yaw_rate = speed / radius
    sv = rover_start(soil)
    for w, (x, y) in rover_wheel_positions().items():
        sv[f"cmd.speed.{w}"] = yaw_rate * math.hypot(x, radius - y) / r0
        if not w.endswith("middle"):
            sv[f"cmd.steer.{w}"] = math.atan2(x, radius - y)
    def run(scale: float):
        cmd = {k: (x * scale if k.startswith("cmd.speed") else x) for k, x in sv.items()}
        r = simulate_fmu(path, stop_time=40.0, output_interval=0.05, start_values=cmd,
                         output=["drive_power", "chassis.wz", "chassis.vx", "chassis.vy"])
        steady = np.asarray(r["time"]) > 20.0
        v = float(np.mean(np.hypot(np.asarray(r["chassis.vx"])[steady], np.asarray(r["chassis.vy"])[steady])))
        w = float(np.mean(np.asarray(r["chassis.wz"])[steady]))
        return v, w, float(np.mean(np.asarray(r["drive_power"])[steady]))

    # the wheels slip: scale the commands once so the rover runs at `speed`
    v, w, _ = run(1.0)
    v, w, power = run(speed / v)
    return {"power": power, "radius": v / w if w else math.inf, "speed": v}


def rover_stall_slope(soil: str) -> float:
    """The steepest slope the rover climbs, measured: the load-weighted contact
    slope at which it stalls on an increasing slope (seed 004 EXP-1), deg."""
    r = simulate_fmu(fmu("rover_mer"), stop_time=25.0, output_interval=0.5, start_values={
        **rover_start(soil), "terrain.profile": 7, "terrain.x": 0.5, "terrain.rate": 0.25, "terrain.max_angle": 1.0,
        "cmd.speed.all": 2.0}, output=[f"wheel.{w}.{q}" for w in ROVER_WHEELS for q in ("normal_force", "contact_angle")])
    last = r[-1]
    sn = sum(last[f"wheel.{w}.normal_force"] * math.sin(last[f"wheel.{w}.contact_angle"]) for w in ROVER_WHEELS)
    cn = sum(last[f"wheel.{w}.normal_force"] * math.cos(last[f"wheel.{w}.contact_angle"]) for w in ROVER_WHEELS)
    return math.degrees(math.atan2(sn, cn))


VEHICLES = {
    "tracked": (tracked_drawbar_curve, tracked_turn_power),
    "skid-steer (bekker_wong)": (skid_drawbar_curve, skid_turn_power),
    "rocker-bogie rover (rover_mer)": (rover_drawbar_curve, rover_turn_power),
    "rocker-bogie proxy (6 x wheel_rig)": (proxy_drawbar_curve, proxy_turn_power),
}


# Vehicles whose steepest slope is measured on an increasing slope instead of
# estimated from DP_max/W.
MEASURED_SLOPE = {"rocker-bogie rover (rover_mer)": rover_stall_slope}


def at_slip(slip, dp, target: float) -> float:
    order = np.argsort(slip)
    s, d = slip[order], dp[order]
    if target < s[0] or target > s[-1]:
        return math.nan
    return float(np.interp(target, s, d))


@scenario
def tracked_vs_wheeled(out: Path) -> None:
    """Tracked vs skid-steer vs the rocker-bogie rover and its wheel proxy (174 kg, Mars g): DP/W(slip), slope, turning power."""
    fig, axes = plt.subplots(1, len(SOILS), figsize=(5 * len(SOILS), 4.2), sharey=True)
    dp_rows, table = [], []
    for ax, soil in zip(axes, SOILS):
        for name, (curve, turn) in VEHICLES.items():
            slip, dp = curve(soil)
            mask = (slip >= 0.0) & (slip <= 1.0)
            slip, dp = slip[mask], dp[mask]
            dp_rows += [[name, soil, float(a), float(b)] for a, b in zip(slip, dp)]
            dp_max = float(np.max(dp)) if len(dp) else math.nan
            slope = math.degrees(math.atan(dp_max)) if dp_max > 0 else 0.0
            if name in MEASURED_SLOPE:
                slope = MEASURED_SLOPE[name](soil)
            p = turn(soil, TURN_RADIUS, TURN_SPEED)
            table.append({"soil": soil, "vehicle": name, "dp20": at_slip(slip, dp, 0.2), "dp_max": dp_max,
                          "slope": slope, "power": p["power"], "radius": p["radius"], "speed": p["speed"]})
            print(f"  {soil:24s} {name:36s} DP/W(0.2) {table[-1]['dp20']:+.3f}  DP_max/W {dp_max:+.3f}  "
                  f"slope {slope:4.1f} deg  turn power {p['power']:.1f} W (R {p['radius']:.2f} m, v {p['speed']:.3f} m/s)")
            order = np.argsort(slip)
            ax.plot(slip[order], dp[order], label=name)
        ax.set_title(soil)
        ax.set_xlabel("slip (drive-positive)")
        ax.axhline(0, color="k", lw=0.5)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("drawbar-pull coefficient DP/W")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"174 kg vehicles under Mars gravity (W = {WEIGHT:.1f} N): tracked vs wheeled")
    save(fig, out / "tracked_vs_wheeled_drawbar.png")
    write_csv(out / "tracked_vs_wheeled_drawbar.csv", ["vehicle", "soil", "slip", "drawbar_pull_coefficient"], dp_rows)
    write_csv(out / "tracked_vs_wheeled_summary.csv",
              ["soil", "vehicle", "dp_coefficient_at_slip_0.2", "dp_max_coefficient", "max_slope_deg",
               "turn_power_W", "turn_radius_m", "turn_speed_m_s"],
              [[r["soil"], r["vehicle"], r["dp20"], r["dp_max"], r["slope"], r["power"], r["radius"], r["speed"]] for r in table])
    lines = [f"Vehicles of 174 kg, g = {GRAVITY} m/s^2 (W = {WEIGHT:.1f} N); slope = atan(DP_max/W) (approximation), "
             "for the rover FMU the measured stall on an increasing slope; "
             f"turning power at R = {TURN_RADIUS} m, v = {TURN_SPEED} m/s.",
             "",
             "| soil | vehicle | DP/W at slip 0.2 | DP_max/W | max slope (deg) | turning power (W) |",
             "|---|---|---|---|---|---|"]
    for r in table:
        dp20 = f"{r['dp20']:+.3f}" if math.isfinite(r["dp20"]) else "n/a (runs above slip 0.2 only)"
        power = (f"{r['power']:.1f}" if math.isfinite(r["power"])
                 else f"not reached (closest: R = {r['radius']:.2f} m at {r['speed']:.3f} m/s)")
        lines.append(f"| {r['soil']} | {r['vehicle']} | {dp20} | {r['dp_max']:+.3f} | {r['slope']:.1f} | {power} |")
    text = "\n".join(lines) + "\n"
    (out / "comparison.md").write_text(text)
    print(text)
