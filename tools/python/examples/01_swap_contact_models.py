"""Getting started 1: swap the tire–soil contact model without rebuilding anything.

The same experiment runs under the four built-in contact laws of every vehicle
FMU (`contact.model`, set by item name):

* `coulomb`     regularised Coulomb friction, rigid ground (seed 002 §7, mu = 0.3)
* `pacejka`     Pacejka's magic formula of the slip ratio, rigid ground (seed 000)
* `yoshida`     Yoshida's load–traction factor f(s), compliant ground (seed 004 eqs. 1–3)
* `bekker_wong` Bekker pressure–sinkage + Wong–Reece stresses on a library soil
                (seed 003 §5; Wong, Theory of Ground Vehicles)

1. The wheel rig with the MER-class wheel and its mean wheel load (see `_wheel.py`)
   at imposed slips 0…1: the drawbar-pull coefficient DP/W per law (a table at a
   few slips is printed; the plot overlays the four curves).
2. A short rover run: `rover_mer` on flat ground, every wheel commanded at 2 rad/s,
   under each law: distance, final speed and the mean wheel slip.

Only `bekker_wong` reads the soil (`soil.name`, default `lete_sand`); the rigid-ground
laws run on their own parameters (start values of the FMU), so the soil is set for
`bekker_wong` only (setting it for the others makes the FMU warn that it is ignored).
Every number printed or written is model output.

    python 01_swap_contact_models.py --out out/examples          # full size
    python 01_swap_contact_models.py --out /tmp/x --slips 6 --rover-time 2   # quick

Writes `<out>/01_rig_dpw.csv` (one row per law × slip), `<out>/01_rover.csv` (one row per
law), `<out>/01_swap_contact_models.png`; each CSV's units in `<csv>.meta.json`.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

import roverfmu
from _cli import parser, pyplot, save, with_units, write_csv
from _wheel import SLIP, mer_wheel, rig_point

CONTACT_MODELS = ("coulomb", "pacejka", "yoshida", "bekker_wong")
#: Slips of the printed table (seed 000 convention, positive when driving).
TABLE_SLIPS = (0.1, 0.2, 0.3, 0.5, 1.0)
RIG_OUTPUTS = ["drawbar_pull_coefficient", "torque_coefficient", "sinkage", "slip_ratio_drive_positive"]
WHEELS = ("left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear")
#: Wheel-speed command of the rover run (seed 004 EXP-1's 2 rad/s).
ROVER_WHEEL_SPEED = 2.0  # rad/s


def contact_parameters(contact: str, soil: str) -> dict[str, str]:
    """The switches of one run: the law by name, the soil only where it is read."""
    p = {"contact.model": contact}
    if contact == "bekker_wong":
        p["soil.name"] = soil
    return p


def rig_curves(soil: str, slips: np.ndarray) -> pd.DataFrame:
    """DP/W, T/(W·r) and sinkage of the MER wheel on the rig, per law and slip."""
    wheel = mer_wheel()
    rows = []
    with roverfmu.Model("wheel_rig") as rig:
        for contact in CONTACT_MODELS:
            parameters = {**contact_parameters(contact, soil), **wheel.rig_parameters()}
            for slip in slips:
                out = rig_point(rig, parameters, float(slip), wheel.reference_speed, RIG_OUTPUTS)
                rows.append({"contact.model": contact, SLIP: float(slip), **out})
        units = {name: rig.variables[name].unit for name in [SLIP, *RIG_OUTPUTS]}
    df = pd.DataFrame(rows)
    df.attrs["units"] = {"contact.model": "", **units}
    df.attrs["wheel"] = {"radius_m": wheel.radius, "width_m": wheel.width, "load_N": wheel.load,
                         "reference_speed_m_per_s": wheel.reference_speed}
    return df


def rover_runs(soil: str, stop_time: float) -> tuple[pd.DataFrame, dict[str, pd.DataFrame]]:
    """`rover_mer` on flat ground at 2 rad/s per wheel under each law."""
    slips = [f"wheel.{w}.slip_ratio_drive_positive" for w in WHEELS]
    outputs = ["chassis.x", "chassis.vx", "drive_power"] + slips
    summary, series = [], {}
    with roverfmu.Model("rover_mer") as rover:
        radius = float(rover.variables["geometry.wheel_radius"].start)
        for contact in CONTACT_MODELS:
            df = rover.run(stop_time, step_size=0.01, parameters=contact_parameters(contact, soil),
                           inputs={"cmd.speed.all": ROVER_WHEEL_SPEED}, outputs=outputs)
            series[contact] = df
            last = df.iloc[-1]
            summary.append({"contact.model": contact, "distance": float(last["chassis.x"] - df["chassis.x"].iloc[0]),
                            "final_speed": float(last["chassis.vx"]),
                            "rim_speed": ROVER_WHEEL_SPEED * radius,
                            "mean_wheel_slip": float(np.mean([last[s] for s in slips])),
                            "final_drive_power": float(last["drive_power"])})
        unit = {name: rover.variables[name].unit for name in outputs}
    table = pd.DataFrame(summary)
    table.attrs["units"] = {"contact.model": "", "distance": unit["chassis.x"], "final_speed": unit["chassis.vx"],
                            "rim_speed": unit["chassis.vx"], "mean_wheel_slip": unit[slips[0]],
                            "final_drive_power": unit["drive_power"]}
    return table, series


def plot(curves: pd.DataFrame, series: dict[str, pd.DataFrame], soil: str, path: Path) -> None:
    plt = pyplot()
    ncols = 2 if series else 1
    fig, axes = plt.subplots(1, ncols, figsize=(6.0 * ncols, 4.5), squeeze=False)
    ax = axes[0, 0]
    for contact in CONTACT_MODELS:
        c = curves[curves["contact.model"] == contact]
        label = f"{contact} ({soil})" if contact == "bekker_wong" else contact
        ax.plot(c[SLIP], c["drawbar_pull_coefficient"], marker=".", label=label)
    w = curves.attrs["wheel"]
    ax.set_title(f"wheel rig: r = {w['radius_m']:.3f} m, b = {w['width_m']:.3f} m, W = {w['load_N']:.1f} N")
    ax.set_xlabel("imposed slip (seed 000 convention) [1]")
    ax.set_ylabel("drawbar-pull coefficient DP/W [1]")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.grid(True, alpha=0.3)
    ax.legend()
    if series:
        ax = axes[0, 1]
        for contact, df in series.items():
            ax.plot(df["time"], df["chassis.vx"], label=contact)
        ax.set_title(f"rover_mer on flat ground, wheels at {ROVER_WHEEL_SPEED:g} rad/s")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("chassis forward speed [m/s]")
        ax.grid(True, alpha=0.3)
        ax.legend()
    fig.suptitle("Swapping the contact model (model output)")
    save(fig, path)


def main(argv: list[str] | None = None) -> dict[str, Path]:
    ap = parser(__doc__)
    ap.add_argument("--soil", default="lete_sand", help="library soil for bekker_wong (item of soil.name)")
    ap.add_argument("--slips", type=int, default=21, help="number of slips from 0 to 1 on the rig")
    ap.add_argument("--rover-time", type=float, default=5.0, help="rover run length in s (0: no rover run)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    slips = np.union1d(np.linspace(0.0, 1.0, args.slips), TABLE_SLIPS)
    curves = rig_curves(args.soil, slips)
    table = curves[curves[SLIP].isin(TABLE_SLIPS)].pivot(index=SLIP, columns="contact.model",
                                                                values="drawbar_pull_coefficient")
    print("DP/W [1] of the MER wheel on the rig (model output):")
    print(table[list(CONTACT_MODELS)].to_string(float_format=lambda x: f"{x:.4f}"))
    paths = {"rig": args.out / "01_rig_dpw.csv", "png": args.out / "01_swap_contact_models.png"}
    write_csv(curves, paths["rig"])

    series: dict[str, pd.DataFrame] = {}
    if args.rover_time > 0:
        rover, series = rover_runs(args.soil, args.rover_time)
        print(f"\nrover_mer, flat ground, {ROVER_WHEEL_SPEED:g} rad/s per wheel, {args.rover_time:g} s (model output):")
        print(with_units(rover).to_string(index=False, float_format=lambda x: f"{x:.4f}"))
        paths["rover"] = args.out / "01_rover.csv"
        write_csv(rover, paths["rover"])
    plot(curves, series, args.soil, paths["png"])
    print(f"\nwrote {', '.join(str(p) for p in paths.values())}")
    return paths


if __name__ == "__main__":
    main(sys.argv[1:])
