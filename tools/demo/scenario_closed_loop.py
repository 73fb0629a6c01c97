"""Closed-loop scenarios of issue 11 (item 3), plotted by the demo and
asserted by tests/test_closed_loop_scenarios.py:

a. seed 000: the 5 m position move of the double-PID controller FMU
   (rover_controller) closed around the MER-class rover, on flat ground and
   on seed 000's rough profile (the Gaussian-filtered DEM profile of
   tools/terrain/dem_profile.py, as scenario_terrain.py builds it);
b. seed 004 EXP-1 on soft soil (LETE sand), the controller's traction control
   off and on;
c. a waypoint course on a slope with corner (Ackermann) steering;
d. seed 004 EXP-2: skid steering of the rover alone (speed mode, left and
   right wheels at different speeds, no steering) next to the skid_steer
   FMU (seed 003's four-wheel model) with the same track, wheelbase, mass,
   gravity, wheels and contact law.

Closed loops are the systems written by tools/systems/closed_loop.py (SSP +
OSP, never by hand) and run through its run(master, ...) on fmpy here; the
tests run them on libcosim and ecos too. Every number is FMU output; the
functions here set the scenarios up and return the results, the demo
functions plot them and write CSVs.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

from common import ROOT, fmu, plt, save, scenario, write_csv

WHEELS = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]
SKID_WHEELS = ["fl", "fr", "rl", "rr"]
COULOMB, PACEJKA, YOSHIDA, BEKKER = 1, 2, 3, 4
SPEED_MODE = 2

# ---------------------------------------------------------------------------
# d. seed 004 EXP-2: skid steering, rover alone vs the skid_steer FMU
# ---------------------------------------------------------------------------

# (left, right) wheel spin rates, rad/s: a wide and a gentle turn, one side
# stopped, and a turn on the spot.
EXP2_SPEEDS = [(1.0, 3.0), (2.0, 3.0), (0.0, 3.0), (-2.0, 2.0)]
# The contact laws both FMUs share: Coulomb at the rover's mu (the skid_steer
# default 0.3 is raised to it) and Bekker-Wong on dry sand (seed 004's test
# field is dry sand; the library's Wong dry sand is the closest soil).
EXP2_CONTACTS = {
    "coulomb": ({"contact.model": COULOMB}, {"contact.model": COULOMB}),
    "bekker_dry_sand": ({"contact.model": BEKKER, "soil.name": 1}, {"contact.model": BEKKER, "soil.name": 1}),
}
EXP2_STOP = 6.0  # s: every case is steady after ~2 s (checked by the tests)


def _parameters(path: str) -> dict[str, float]:
    md = read_model_description(path)
    return {v.name: float(v.start) for v in md.modelVariables if v.causality == "parameter" and v.type in ("Real", "Integer")}


def skid_geometry(rover: str) -> dict[str, float]:
    """The skid_steer parameters that give it the rover's geometry and mass.

    Track and wheel size are the rover's parameters; the wheelbase and the
    centre of gravity position are the rover's front and rear wheel centres
    in the chassis frame at the start (FMU outputs at t = 0: the rover stands
    at its static equilibrium); the mass is the sum of the rover's bodies.
    The skid_steer's yaw inertia keeps its default (49 kg m^2): it shapes the
    transient only, the steady turn compared here does not depend on it."""
    p = _parameters(rover)
    r0 = simulate_fmu(rover, stop_time=0.0, output_interval=1.0,
                      output=["chassis.x"] + [f"wheel.{w}.centre_x" for w in ("left_front", "left_rear")])[0]
    front = float(r0["wheel.left_front.centre_x"] - r0["chassis.x"])
    rear = float(r0["wheel.left_rear.centre_x"] - r0["chassis.x"])
    mass = p["chassis.mass"] + 2 * (p["rocker.mass"] + p["bogie.mass"]) + 6 * p["wheel.mass"]
    return {"vehicle.mass": mass, "vehicle.gravity": p["gravity"], "vehicle.wheelbase": front - rear,
            "vehicle.cg_to_front_axle": front, "vehicle.half_tread": p["geometry.track_width"] / 2,
            "vehicle.wheel_radius": p["geometry.wheel_radius"], "vehicle.wheel_width": p["geometry.wheel_width"],
            "vehicle.wheel_inertia": p["wheel.spin_inertia"],
            "contact.coulomb.friction": p["contact.coulomb.friction"],
            "contact.coulomb.regularisation_velocity": p["contact.coulomb.regularisation_velocity"]}


ROVER_EXP2_OUT = (["chassis.x", "chassis.y", "chassis.yaw", "chassis.vx", "chassis.vy", "chassis.wz"]
                  + [f"wheel.{w}.{q}" for w in WHEELS for q in ("centre_x", "centre_y", "normal_force", "spin_rate",
                                                                "slip_ratio_drive_positive")])
SKID_EXP2_OUT = ["x", "y", "heading", "v_x", "v_y", "yaw_rate"] + [
    f"wheel.{w}.{q}" for w in SKID_WHEELS for q in ("normal_load", "spin_rate", "slip")]


def skid_steer_pair(rover: str, skid: str, left: float, right: float, contact: str, stop: float = EXP2_STOP) -> dict:
    """The rover in speed mode with its left wheels at `left` and its right
    wheels at `right` rad/s (no steering, flat ground) and the skid_steer FMU
    in speed drive at the same side speeds, with skid_geometry(rover).
    Returns both results, the geometry and the steady values (last sample):
    yaw rate, body-frame velocities, per-side slip (drive positive) and the
    kinematic yaw rate r (w_R - w_L) / B of wheels rolling without slip."""
    rover_contact, skid_contact = EXP2_CONTACTS[contact]
    sv = {"motor.mode": SPEED_MODE, **rover_contact,
          **{f"cmd.speed.{w}": left if w.startswith("left") else right for w in WHEELS}}
    r = simulate_fmu(rover, stop_time=stop, output_interval=0.05, start_values=sv, output=ROVER_EXP2_OUT)
    geo = skid_geometry(rover)
    if contact != "coulomb":
        geo = {k: v for k, v in geo.items() if not k.startswith("contact.coulomb")}
    s = simulate_fmu(skid, stop_time=stop, output_interval=0.05, output=SKID_EXP2_OUT, start_values={
        **geo, "vehicle.forces": 2, "vehicle.drive_mode": 2, **skid_contact, "cmd.left_speed": left, "cmd.right_speed": right})
    e, k = r[-1], s[-1]
    c, sn = math.cos(float(e["chassis.yaw"])), math.sin(float(e["chassis.yaw"]))
    radius, track = geo["vehicle.wheel_radius"], 2 * geo["vehicle.half_tread"]
    return {
        "rover": r, "skid": s, "geometry": geo, "left": left, "right": right, "contact": contact,
        "kinematic_yaw_rate": radius * (right - left) / track,
        "rover_yaw_rate": float(e["chassis.wz"]),
        "rover_v_forward": c * float(e["chassis.vx"]) + sn * float(e["chassis.vy"]),
        "rover_v_lateral": -sn * float(e["chassis.vx"]) + c * float(e["chassis.vy"]),
        "rover_slip": {w: float(e[f"wheel.{w}.slip_ratio_drive_positive"]) for w in WHEELS},
        "skid_yaw_rate": float(k["yaw_rate"]), "skid_v_forward": float(k["v_x"]), "skid_v_lateral": float(k["v_y"]),
        "skid_slip": {w: float(k[f"wheel.{w}.slip"]) for w in SKID_WHEELS},
    }


@scenario
def closed_loop_skid_steer(out: Path) -> None:
    """Seed 004 EXP-2: skid steering of the MER-class rover (speed mode) next to the skid_steer FMU (seed 003), same geometry."""
    rover, skid = fmu("rover_mer"), fmu("skid_steer")
    fig, ax = plt.subplots(1, 3, figsize=(17, 4.6))
    rows, hist = [], []
    markers = {"coulomb": "o", "bekker_dry_sand": "s"}
    for contact in EXP2_CONTACTS:
        for left, right in EXP2_SPEEDS:
            p = skid_steer_pair(rover, skid, left, right, contact)
            label = f"{contact}, {left:+.0f}/{right:+.0f} rad/s"
            ax[0].plot(p["rover"]["time"], p["rover"]["chassis.wz"], label=f"rover, {label}")
            ax[0].plot(p["skid"]["time"], p["skid"]["yaw_rate"], "--", color=ax[0].lines[-1].get_color())
            kin = p["kinematic_yaw_rate"]
            ax[1].plot(kin, p["rover_yaw_rate"], markers[contact], color="C0")
            ax[1].plot(kin, p["skid_yaw_rate"], markers[contact], color="C1", mfc="none")
            ax[2].plot(p["rover_slip"]["left_front"], p["rover_slip"]["right_front"], markers[contact], color="C0")
            ax[2].plot(p["skid_slip"]["fl"], p["skid_slip"]["fr"], markers[contact], color="C1", mfc="none")
            rows.append([contact, left, right, kin, p["rover_yaw_rate"], p["skid_yaw_rate"],
                         p["skid_yaw_rate"] / p["rover_yaw_rate"], p["rover_v_forward"], p["skid_v_forward"],
                         p["rover_slip"]["left_front"], p["rover_slip"]["right_front"], p["skid_slip"]["fl"], p["skid_slip"]["fr"]])
            hist += [[contact, left, right, float(a["time"]), float(a["chassis.wz"]), float(b["yaw_rate"])]
                     for a, b in zip(p["rover"], p["skid"])]
            print(f"  {label:28s}: yaw rate rover {p['rover_yaw_rate']:.4f}, skid_steer {p['skid_yaw_rate']:.4f}, "
                  f"kinematic {kin:.4f} rad/s; slip L/R rover {p['rover_slip']['left_front']:+.3f}/"
                  f"{p['rover_slip']['right_front']:+.3f}, skid_steer {p['skid_slip']['fl']:+.3f}/{p['skid_slip']['fr']:+.3f}")
    lim = max(r[3] for r in rows) * 1.05
    ax[1].plot([0, lim], [0, lim], "k:", label="kinematic r(w_R - w_L)/B (upper bound)")
    ax[1].plot([], [], "o", color="C0", label="rover (6 wheels), Coulomb")
    ax[1].plot([], [], "o", color="C1", mfc="none", label="skid_steer (4 wheels), Coulomb")
    ax[1].plot([], [], "s", color="k", mfc="none", label="square: Bekker-Wong, dry sand")
    ax[0].set(xlabel="time (s)", ylabel="yaw rate (rad/s)", title="Yaw rate: rover (solid), skid_steer (dashed)")
    ax[0].legend(fontsize=6)
    ax[1].set(xlabel="kinematic yaw rate (rad/s)", ylabel="steady yaw rate (rad/s)", title="Steady yaw rate vs the kinematic bound")
    ax[1].legend(fontsize=7)
    ax[2].set(xlabel="left-side slip (drive positive)", ylabel="right-side slip (drive positive)",
              title="Steady side slips (filled: rover, open: skid_steer)")
    for a in ax:
        a.grid(alpha=0.3)
    fig.suptitle("Seed 004 EXP-2, skid steering on flat ground, MER-class geometry (track 1.2 m, wheelbase 1.4 m, 174 kg, Mars g)")
    save(fig, out / "closed_loop_skid_steer.png")
    write_csv(out / "closed_loop_skid_steer.csv",
              ["contact", "left_rad_s", "right_rad_s", "kinematic_yaw_rate", "rover_yaw_rate", "skid_steer_yaw_rate",
               "skid_over_rover", "rover_v_forward", "skid_v_forward", "rover_slip_left", "rover_slip_right",
               "skid_slip_left", "skid_slip_right"], rows)
    write_csv(out / "closed_loop_skid_steer_history.csv",
              ["contact", "left_rad_s", "right_rad_s", "time", "rover_yaw_rate", "skid_steer_yaw_rate"], hist)


# ---------------------------------------------------------------------------
# The closed loops: rover + rover_controller, systems written by
# tools/systems/closed_loop.py and run by its run(master, ...)
# ---------------------------------------------------------------------------

def _closed_loop_module():
    sys.path.insert(0, str(ROOT / "tools" / "systems"))
    import closed_loop  # noqa: E402  (tools/systems is not a package)

    return closed_loop


def closed_loop(work: Path, rover: str, controller: str, *, rover_params: dict, controller_params: dict,
                stop: float, rover_outputs: list[str], controller_outputs: list[str], step: float = 0.01,
                master: str = "fmpy", grid: str = "constant") -> dict[str, np.ndarray]:
    """Writes the rover + controller system in `work` (SSP + OSP, by
    tools/systems/closed_loop.py) and runs it on `master`; returns
    {"time", "rover.<name>", "controller.<name>"} after each step."""
    cl = _closed_loop_module()
    paths = cl.write_closed_loop(work, rover, controller, rover_params=rover_params, controller_params=controller_params,
                                 stop_time=stop, step_size=step)
    return cl.run(master, paths, [f"rover.{n}" for n in rover_outputs] + [f"controller.{n}" for n in controller_outputs],
                  **({"grid": grid} if master == "fmpy" else {}))


# ---- d. EXP-2 as a closed loop: per-side wheel-speed goals -----------------

EXP2_CLOSED_OUT = ["chassis.x", "chassis.y", "chassis.yaw", "chassis.vx", "chassis.vy", "chassis.wz"] + [
    f"wheel.{w}.spin_rate" for w in WHEELS]


def skid_steer_closed_loop(work: Path, rover: str, controller: str, left: float, right: float, contact: str = "coulomb",
                           *, stop: float = 4.0, master: str = "fmpy") -> dict:
    """Seed 004 EXP-2 closed around the rover: the controller's wheel_speed mode with per-side goals
    (goal.wheel_speed = (left + right) / 2, goal.wheel_speed_difference = right - left: left wheels at `left`,
    right wheels at `right` rad/s), no steering, flat ground, the rover in torque mode. Returns the run and
    the last sample's yaw rate."""
    rover_contact, _ = EXP2_CONTACTS[contact]
    ctl = {"controller.mode": 1, "goal.wheel_speed": (left + right) / 2, "goal.wheel_speed_difference": right - left}
    r = closed_loop(Path(work) / f"exp2_{contact}_{left:g}_{right:g}", rover, controller, rover_params=dict(rover_contact),
                    controller_params=ctl, stop=stop, rover_outputs=EXP2_CLOSED_OUT,
                    controller_outputs=[f"cmd.steer.{w}" for w in ("left_front", "left_rear", "right_front", "right_rear")],
                    master=master)
    return {"run": r, "yaw_rate": float(r["rover.chassis.wz"][-1]), "left": left, "right": right}


# ---- a. seed 000: the 5 m position move, flat and rough ----------------------

MOVE = {"goal.distance": 5.0, "goal.speed": 0.3, "goal.accel": 0.2}  # seed 000's move, as the Python demo ran it
ROUGH_START = 6.0  # m along the profile: the move crosses the first crater (down ~0.19 m, slopes to ~7 deg)


def rough_profile(work: Path) -> Path:
    """Seed 000's rough-terrain profile as scenario_terrain.py builds it: the
    synthetic crater field DEM, Gaussian pre-filter sigma = 2 px, the line
    y = 25 m (tools/terrain/dem_profile.py)."""
    sys.path.insert(0, str(ROOT / "tools" / "terrain"))
    import dem_profile  # noqa: E402

    pixel, sigma = 0.25, 2.0
    dem = dem_profile.synthetic_crater_field(pixel=pixel)
    s, z, up, lo = dem_profile.profile(dem, pixel, sigma, (2.0, 25.0), (48.0, 25.0))
    path = Path(work) / "rough_profile.csv"
    dem_profile.write(path, s, z, up, lo, f"# synthetic crater field, sigma = {sigma} px\n")
    return path


MOVE_ROVER_OUT = ["chassis.x", "chassis.z", "chassis.vx", "chassis.pitch", "drive_power"] + [
    f"wheel.{w}.{q}" for w in WHEELS for q in ("motor_torque", "slip_ratio_drive_negative", "normal_force")]
MOVE_CTL_OUT = ["ctl.x_ref", "ctl.v_ref", "ctl.position_error", "ctl.traction_demand", "ctl.traction_available",
                "ctl.feasible", "traction.peak_friction"] + [
    f"ctl.slip.{w}" for w in WHEELS]


def position_move(work: Path, rover: str, controller: str, terrain: str, *, stop: float = 25.0,
                  controller_params: dict | None = None, master: str = "fmpy") -> dict:
    """Seed 000's double-PID 5 m move (controller.mode = position) closed
    around the rover on `terrain` ("flat" or "rough"). Returns the run and
    the figures: final position error x_end - (x_0 + d) and overshoot
    max(x) - (x_0 + d) (m, from the rover's chassis.x), the time the
    feasibility flag was false."""
    work = Path(work)
    work.mkdir(parents=True, exist_ok=True)
    x0 = 0.0 if terrain == "flat" else ROUGH_START
    rover_params = {"contact.model": PACEJKA}
    if terrain == "rough":
        rover_params.update({"terrain.profile": 8, "terrain.csv": str(rough_profile(work)), "init.x": x0})
    ctl = {"controller.mode": 0, **MOVE, "goal.start_x": x0, **(controller_params or {})}
    r = closed_loop(work / f"move_{terrain}", rover, controller, rover_params=rover_params, controller_params=ctl,
                    stop=stop, rover_outputs=MOVE_ROVER_OUT, controller_outputs=MOVE_CTL_OUT, master=master)
    x, goal = r["rover.chassis.x"], x0 + ctl["goal.distance"]
    t = r["time"]
    h = float(t[1] - t[0])
    return {"run": r, "x0": x0, "goal": goal, "final_error": float(x[-1] - goal), "overshoot": float(np.max(x) - goal),
            "infeasible_time": float(h * np.count_nonzero(~r["controller.ctl.feasible"])),
            "drive_energy": float(np.sum(r["rover.drive_power"]) * h)}


# The feasibility flag (ctl.feasible) is a status output: the controller does
# not act on it. The seed's move is feasible throughout on both terrains (the
# writer gives traction.peak_friction the rover's Pacejka D = 1). The flag's
# case is the flag with a WRONG mu_max: the flat move again with the
# controller told that the ground gives at most mu_max = 0.05, so that the
# accelerations ask more than mu_max * m * g and the flag must drop there
# although the move succeeds. The flag catching a real failure is EXP-1's
# stall (b, traction control off: the slip part of the rule).
FLAG_CASE = {"traction.peak_friction": 0.05}


@scenario
def closed_loop_position_move(out: Path) -> None:
    """Seed 000: the 5 m double-PID move of the rover_controller FMU around the MER-class rover, flat and on the rough profile, and the feasibility flag (fmpy)."""
    rover, controller = fmu("rover_mer"), fmu("rover_controller")
    fig, ax = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    rows = []
    cases = [("flat", "flat", None), ("rough", "rough", None), ("flat, wrong mu_max 0.05", "flat", FLAG_CASE)]
    for label, terrain, params in cases:
        p = position_move(out / "closed_loop_systems" / label.replace(" ", "_").replace(",", ""), rover, controller, terrain,
                          controller_params=params)
        r, t = p["run"], p["run"]["time"]
        if params is None:
            ax[0].plot(t, r["rover.chassis.x"] - p["x0"], label=f"x - x0, {label}")
            ax[1].plot(t, r["rover.chassis.vx"], label=f"v, {label}")
            ax[2].plot(t, r["controller.ctl.traction_demand"], label=f"traction demand, {label}")
        ax[3].step(t, r["controller.ctl.feasible"].astype(float), where="post", label=label)
        rows.append([label, p["final_error"], p["overshoot"], p["infeasible_time"], p["drive_energy"]])
        print(f"  {label}: final position error {1000 * p['final_error']:+.1f} mm, overshoot {1000 * p['overshoot']:+.1f} mm, "
              f"infeasible {p['infeasible_time']:.2f} s, drive energy {p['drive_energy']:.1f} J")
        write_csv(out / f"closed_loop_move_{label.replace(' ', '_').replace(',', '')}.csv", list(r),
                  np.column_stack([r[k].astype(float) for k in r]).tolist())
    ax[0].plot(t, r["controller.ctl.x_ref"], "k--", label="reference (from the start)")
    ax[1].plot(t, r["controller.ctl.v_ref"], "k--", label="reference")
    geo = skid_geometry(rover)
    limit = FLAG_CASE["traction.peak_friction"] * geo["vehicle.mass"] * geo["vehicle.gravity"]
    ax[2].axhline(limit, color="gray", ls=":", label="mu_max m g, wrong mu_max = 0.05 (the flag's case)")
    ax[2].axhline(-limit, color="gray", ls=":")
    ax[0].set(ylabel="position from the start (m)", title="Seed 000 double-PID move, rover_controller FMU + MER-class rover (fmpy)")
    ax[1].set(ylabel="velocity (m/s)")
    ax[2].set(ylabel="traction demand (N)")
    ax[3].set(ylabel="ctl.feasible", xlabel="time (s)", ylim=(-0.1, 1.1))
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    save(fig, out / "closed_loop_position_move.png")
    write_csv(out / "closed_loop_position_move.csv", ["case", "final_error_m", "overshoot_m", "infeasible_s", "drive_energy_J"], rows)


# ---- b. seed 004 EXP-1 on soft soil, traction control off and on -------------

# The increasing slope of tests/test_soft_soil.py's MER case (flat to 0.5 m,
# then 0.25 rad more inclination per metre), Bekker-Wong on LETE sand; the
# wheels commanded at 2 rad/s by the controller's wheel-speed mode (its inner
# PI gives the torques). Not dry sand (seed 004's field): there the MER wheel
# pulls nothing below slip ~0.35 (DP/W -0.015 at 0.3, README table), so
# traction control holding the slip at s_c = 0.3 cannot drive it up a slope
# (with the earlier setpoint law it crept at 8 mm/s and never reached the
# slope; not re-measured with the current one).
EXP1_ROVER = {"terrain.profile": 7, "terrain.x": 0.5, "terrain.rate": 0.25, "terrain.max_angle": 1.0,
              "contact.model": BEKKER, "soil.name": 12}
EXP1_WHEEL_SPEED = 2.0
EXP1_ROVER_OUT = ["chassis.x", "chassis.vx", "drive_power"] + [
    f"wheel.{w}.{q}" for w in WHEELS for q in ("slip_ratio_drive_negative", "spin_rate", "motor_torque", "sinkage")]
EXP1_CTL_OUT = [f"ctl.slip.{w}" for w in WHEELS] + [f"ctl.traction_limited.{w}" for w in WHEELS] + ["ctl.feasible"]


def slope_climb(work: Path, rover: str, controller: str, traction: bool, *, stop: float = 20.0,
                controller_params: dict | None = None, master: str = "fmpy") -> dict:
    """Seed 004 EXP-1 in closed loop: the controller's wheel-speed mode at
    EXP1_WHEEL_SPEED, traction control off or on. Returns the run and the
    figures: how far the rover got (chassis x), its final speed, the final
    slips (the rover's own, seed 004 convention), the time any wheel was
    traction-limited."""
    work = Path(work)
    ctl = {"controller.mode": 1, "goal.wheel_speed": EXP1_WHEEL_SPEED, "traction.enabled": traction,
           **(controller_params or {})}
    r = closed_loop(work / f"exp1_traction_{'on' if traction else 'off'}", rover, controller, rover_params=EXP1_ROVER,
                    controller_params=ctl, stop=stop, rover_outputs=EXP1_ROVER_OUT, controller_outputs=EXP1_CTL_OUT,
                    master=master)
    t = r["time"]
    h = float(t[1] - t[0])
    limited = np.any([r[f"controller.ctl.traction_limited.{w}"] for w in WHEELS], axis=0)
    return {"run": r, "x_final": float(r["rover.chassis.x"][-1]), "v_final": float(r["rover.chassis.vx"][-1]),
            "slip_final": {w: float(r[f"rover.wheel.{w}.slip_ratio_drive_negative"][-1]) for w in WHEELS},
            "limited_time": float(h * np.count_nonzero(limited)),
            "drive_energy": float(np.sum(r["rover.drive_power"]) * h)}


@scenario
def closed_loop_traction_control(out: Path) -> None:
    """Seed 004 EXP-1 on soft soil (MER-class, Bekker-Wong LETE sand, increasing slope): the controller's traction control off and on (fmpy)."""
    rover, controller = fmu("rover_mer"), fmu("rover_controller")
    fig, ax = plt.subplots(4, 1, figsize=(10, 11), sharex=True)
    rows = []
    for traction in (False, True):
        p = slope_climb(out / "closed_loop_systems", rover, controller, traction)
        r, t = p["run"], p["run"]["time"]
        label = f"traction control {'on' if traction else 'off'}"
        ax[0].plot(t, r["rover.chassis.x"], label=label)
        ax[1].plot(t, r["rover.wheel.left_middle.slip_ratio_drive_negative"], label=f"{label}: rover's slip, left middle")
        ax[1].plot(t, r["controller.ctl.slip.left_middle"], ":", color=ax[1].lines[-1].get_color(), label=f"{label}: estimate")
        ax[2].plot(t, r["rover.wheel.left_middle.motor_torque"], label=label)
        ax[3].plot(t, 1000 * r["rover.wheel.left_middle.sinkage"], label=label)
        rows.append([label, p["x_final"], p["v_final"], p["slip_final"]["left_middle"], p["limited_time"], p["drive_energy"]])
        print(f"  {label}: reached x = {p['x_final']:.3f} m (inclination there {math.degrees(0.25 * (p['x_final'] - 0.5)):.1f} deg), "
              f"final speed {1000 * p['v_final']:.1f} mm/s, final slips "
              f"{[round(v, 3) for v in p['slip_final'].values()]}, traction-limited {p['limited_time']:.1f} s, "
              f"drive energy {p['drive_energy']:.0f} J")
        write_csv(out / f"closed_loop_exp1_{'on' if traction else 'off'}.csv", list(r),
                  np.column_stack([r[k].astype(float) for k in r]).tolist())
    ax[0].set(ylabel="chassis x (m)", title="Seed 004 EXP-1 in closed loop: MER-class rover, LETE sand, increasing slope, wheels at 2 rad/s")
    ax[1].set(ylabel="slip (seed 004: -1 spinning)")
    ax[2].set(ylabel="motor torque, left middle (N m)")
    ax[3].set(ylabel="sinkage, left middle (mm)", xlabel="time (s)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    save(fig, out / "closed_loop_traction_control.png")
    write_csv(out / "closed_loop_traction_control.csv",
              ["case", "x_final_m", "v_final_m_s", "slip_final_left_middle", "traction_limited_s", "drive_energy_J"], rows)


# ---- c. a waypoint course on a slope, corner steering ------------------------

# A 10 deg slope rising along +x from x = 1 m; the course climbs straight up,
# turns left by 45 deg twice and ends across the slope.
COURSE = [(0.0, 0.0), (3.0, 0.0), (5.0, 2.0), (5.0, 4.5)]
COURSE_ROVER = {"terrain.profile": 2, "terrain.x": 1.0, "terrain.angle": math.radians(10.0), "contact.model": PACEJKA}
COURSE_ROVER_OUT = ["chassis.x", "chassis.y", "chassis.z", "chassis.yaw", "chassis.vx", "chassis.vy", "drive_power",
                    "energy.kinetic", "energy.potential"] + [f"wheel.{w}.motor_torque" for w in WHEELS]
STEERED = ["left_front", "left_rear", "right_front", "right_rear"]
COURSE_CTL_OUT = ["ctl.path_error", "ctl.goal_reached", "ctl.curvature"] + [f"cmd.steer.{w}" for w in STEERED]


def course_params(course=COURSE) -> dict:
    p = {"controller.mode": 2, "goal.waypoint_count": len(course)}
    for k, (x, y) in enumerate(course):
        p[f"goal.waypoint[{k}].x"], p[f"goal.waypoint[{k}].y"] = x, y
    return p


def cross_track(x: np.ndarray, y: np.ndarray, course=COURSE) -> np.ndarray:
    """Distance of each point (x, y) to the polyline through the course (m)."""
    pts = np.asarray(course, float)
    best = np.full(len(x), np.inf)
    for a, b in zip(pts[:-1], pts[1:]):
        d = b - a
        u = np.clip(((x - a[0]) * d[0] + (y - a[1]) * d[1]) / float(d @ d), 0.0, 1.0)
        best = np.minimum(best, np.hypot(x - a[0] - u * d[0], y - a[1] - u * d[1]))
    return best


def waypoint_course(work: Path, rover: str, controller: str, *, stop: float = 32.0, controller_params: dict | None = None,
                    master: str = "fmpy", grid: str = "constant") -> dict:
    """The COURSE on the slope with the controller's path following
    (controller.mode = waypoints). Returns the run and the figures: the
    chassis' distance to the course (max, RMS; from the rover's x, y), the
    controller's own path error, the distance from the last waypoint at the
    end, whether and when the goal was reached, the drive energy (the
    integral of the rover's drive power) and the gain of potential and
    kinetic energy."""
    ctl = {**course_params(), **MOVE, **(controller_params or {})}
    ctl.pop("goal.distance")
    r = closed_loop(Path(work) / "course", rover, controller, rover_params=COURSE_ROVER, controller_params=ctl, stop=stop,
                    rover_outputs=COURSE_ROVER_OUT, controller_outputs=COURSE_CTL_OUT, master=master, grid=grid)
    t = r["time"]
    h = float(t[1] - t[0])
    e = cross_track(r["rover.chassis.x"], r["rover.chassis.y"])
    reached = r["controller.ctl.goal_reached"]
    return {"run": r, "path_error_max": float(e.max()), "path_error_rms": float(np.sqrt(np.mean(e ** 2))),
            "ctl_path_error_max": float(np.max(np.abs(r["controller.ctl.path_error"]))),
            "end_distance": float(math.hypot(r["rover.chassis.x"][-1] - COURSE[-1][0], r["rover.chassis.y"][-1] - COURSE[-1][1])),
            "goal_time": float(t[np.argmax(reached)]) if reached.any() else math.nan,
            "drive_energy": float(np.sum(r["rover.drive_power"]) * h),
            "energy_gain": float(r["rover.energy.potential"][-1] + r["rover.energy.kinetic"][-1]
                                 - r["rover.energy.potential"][0] - r["rover.energy.kinetic"][0])}


@scenario
def closed_loop_waypoints(out: Path) -> None:
    """A waypoint course on a 10 deg slope with corner (Ackermann) steering: path error and energy (fmpy)."""
    rover, controller = fmu("rover_mer"), fmu("rover_controller")
    p = waypoint_course(out / "closed_loop_systems", rover, controller)
    r, t = p["run"], p["run"]["time"]
    fig, ax = plt.subplots(1, 3, figsize=(17, 5))
    c = np.asarray(COURSE)
    ax[0].plot(c[:, 0], c[:, 1], "ko--", label="waypoints")
    ax[0].plot(r["rover.chassis.x"], r["rover.chassis.y"], label="chassis centre of mass")
    ax[0].axvline(COURSE_ROVER["terrain.x"], color="gray", ls=":", label="slope starts (10 deg, rising along +x)")
    ax[0].set(xlabel="x (m)", ylabel="y (m)", title="Waypoint course on a slope", aspect="equal")
    ax[1].plot(t, 100 * cross_track(r["rover.chassis.x"], r["rover.chassis.y"]), label="chassis distance to the course")
    ax[1].plot(t, 100 * r["controller.ctl.path_error"], ":", label="controller's ctl.path_error")
    ax[1].set(xlabel="time (s)", ylabel="path error (cm)")
    for w in STEERED:
        ax[2].plot(t, np.degrees(r[f"controller.cmd.steer.{w}"]), label=w)
    ax[2].set(xlabel="time (s)", ylabel="steering angle (deg)", title="Corner steering (seed 003 eq. 1)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    save(fig, out / "closed_loop_waypoints.png")
    write_csv(out / "closed_loop_waypoints.csv", list(r), np.column_stack([r[k].astype(float) for k in r]).tolist())
    print(f"  path error max {100 * p['path_error_max']:.1f} cm, RMS {100 * p['path_error_rms']:.1f} cm; goal reached at "
          f"{p['goal_time']:.1f} s, {100 * p['end_distance']:.1f} cm from the last waypoint at the end; drive energy "
          f"{p['drive_energy']:.0f} J for {p['energy_gain']:.0f} J of potential + kinetic energy")


# ---- the scenario figures on each master -----------------------------------

MASTERS = ("fmpy", "libcosim", "ecos")
#: the short EXP-1 run with traction control on (wheel_speed mode) that the tests run on every master
EXP1_SHORT_STOP = 4.0


def _move_row(terrain):
    def row(work, rover, controller, master):
        p = position_move(work, rover, controller, terrain, master=master)
        return f"{1000 * p['final_error']:+.1f} / {1000 * p['overshoot']:+.1f}", p
    return f"a. 5 m move, {terrain}", "final error / overshoot (mm)", row


def _climb_row(traction, stop=20.0):
    def row(work, rover, controller, master):
        p = slope_climb(work, rover, controller, traction, stop=stop, master=master)
        return f"{p['x_final']:.4f} / {np.mean(list(p['slip_final'].values())):+.3f} / {p['drive_energy']:.1f}", p
    return (f"b. EXP-1 LETE sand, traction control {'on' if traction else 'off'}, {stop:g} s",
            f"x at {stop:g} s (m) / mean final slip / drive energy (J)", row)


def _course_row():
    def row(work, rover, controller, master):
        p = waypoint_course(work, rover, controller, master=master)
        return f"{100 * p['path_error_max']:.1f} / {100 * p['end_distance']:.1f} / {p['drive_energy']:.0f}", p
    return "c. waypoint course, 10 deg slope", "max path error (cm) / stop past goal (cm) / drive energy (J)", row


def _skid_row(left=1.0, right=3.0):
    def row(work, rover, controller, master):
        p = skid_steer_closed_loop(work, rover, controller, left, right, master=master)
        return f"{p['yaw_rate']:.5f}", p
    return (f"d. EXP-2 closed loop, Coulomb, wheels {left:+g}/{right:+g} rad/s, 4 s", "yaw rate (rad/s)", row)


#: the demo's per-master table: every row is one scenario run on each master, its figures as printed
MASTER_ROWS = [_move_row("flat"), _move_row("rough"), _climb_row(False), _climb_row(True),
               _climb_row(True, EXP1_SHORT_STOP), _course_row(), _skid_row()]


def masters_table(work: Path, rover: str, controller: str, rows=MASTER_ROWS, masters=MASTERS):
    """([master, scenario, figures, value] for each row of `rows` on each master (the same SSP on each;
    fmpy = tools/systems' own master on FMU2Slave), {(master, scenario): the scenario's result})."""
    out, results = [], {}
    for master in masters:
        for label, figures, row in rows:
            text, results[master, label] = row(Path(work) / master, rover, controller, master)
            out.append([master, label, figures, text])
    return out, results


def markdown_table(rows: list[list[str]], masters=MASTERS) -> list[str]:
    lines = ["| scenario | figures | " + " | ".join(masters) + " |", "|---|---|" + "---|" * len(masters)]
    for s in dict.fromkeys(r[1] for r in rows):
        vals = {r[0]: r[3] for r in rows if r[1] == s}
        fig = next(r[2] for r in rows if r[1] == s)
        lines.append(f"| {s} | {fig} | " + " | ".join(vals[m] for m in masters) + " |")
    return lines


@scenario
def closed_loop_masters(out: Path) -> None:
    """Scenarios a-c on fmpy, libcosim and ecos (the same SSP): their figures side by side (README table)."""
    rows, _ = masters_table(out / "closed_loop_systems", fmu("rover_mer"), fmu("rover_controller"))
    write_csv(out / "closed_loop_masters.csv", ["master", "scenario", "figures", "value"], rows)
    for line in markdown_table(rows):
        print("  " + line)
