"""Closed-loop scenarios of issue 11 (item 3), plotted by the demo and
asserted by tests/test_closed_loop_scenarios.py:

a. seed 000: the 5 m position move of the double-PID controller FMU
   (rover_controller) closed around the MER-class rover, on flat ground and
   on seed 000's rough profile (the Gaussian-filtered DEM profile of
   tools/terrain/dem_profile.py, as scenario_terrain.py builds it);
b. seed 004 EXP-1 on soft soil, the controller's traction control off and on;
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
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu

from common import fmu, plt, save, scenario, write_csv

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
