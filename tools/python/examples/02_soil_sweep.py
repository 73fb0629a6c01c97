"""Getting started 2: a soil × slip sweep of the drawbar-pull coefficient on Dask.

The MER-class wheel (radius, width and mean wheel load of `rover_mer`, see `_wheel.py`)
on the wheel rig under `bekker_wong` (Bekker pressure–sinkage, Wong–Reece stresses;
seed 003 §5, Wong, Theory of Ground Vehicles) on every soil of the library
(`soil.name`, all items but `custom`: the 16 soils of `models/soils.toml`, sources
there) × imposed slips 0…1 (seed 000 convention). One `roverfmu.sweep` over the grid,
"initialize only" (the rig's outputs right after initialization are its steady values),
on a local Dask cluster by default, or `--scheduler tcp://…` on a running one, or
`--scheduler serial` in this process.

A soil that cannot carry the wheel's load (the FMU refuses at initialization) is a row
with status `error` and the FMU's message, never dropped; the map hatches it and
the script lists it.

    python 02_soil_sweep.py --out out/examples                 # 16 soils × 51 slips
    python 02_soil_sweep.py --out /tmp/x --slips 5 --scheduler serial   # quick

Writes `<out>/02_soil_sweep.parquet` (the sweep table: one row per run, columns `run`,
`status`, `message`, `contact.model`, `rig.*`, `cmd.reference_speed`, `soil.name`,
`cmd.slip`, `metric.dpw`, `metric.sinkage`, `metric.torque_coefficient`; units in the
metadata), `<out>/02_soil_sweep.csv` (same rows), the sweep report of
`roverfmu.report.sweep_report` — the map of DP/W over soil × slip, failed runs hatched —
as `<out>/02_dpw_soil_slip.png` (`write_report` with a `.html` path gives the HTML page
that also lists the failed runs), and
`<out>/02_dpw_curves.png` (one curve per soil); the CSV's units in `<csv>.meta.json`.
Everything is model output.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from roverfmu import report
from roverfmu import sweep as sw
from _cli import parser, pyplot, save, write_csv
from _wheel import REFERENCE_SPEED, SLIP, mer_wheel


def soil_sweep_spec(slips: np.ndarray) -> sw.Spec:
    """The sweep: every library soil × the given slips, MER wheel, bekker_wong, steady values."""
    wheel = mer_wheel()
    return sw.Spec(
        fmu="wheel_rig",
        fixed={"contact.model": "bekker_wong", **wheel.rig_parameters(), REFERENCE_SPEED: wheel.reference_speed},
        grid={"soil.name": sw.AllItems(exclude=["custom"]), SLIP: np.asarray(slips, dtype=float)},
        stop_time=None,  # initialize only
        metrics={"dpw": sw.Final("drawbar_pull_coefficient"), "sinkage": sw.Final("sinkage"),
                 "torque_coefficient": sw.Final("torque_coefficient")},
    )


def dpw_map(table: pd.DataFrame) -> pd.DataFrame:
    """DP/W as a soil (rows, library order) × slip (columns) frame; NaN where a run failed."""
    soils = list(dict.fromkeys(table["soil.name"]))
    return table.pivot(index="soil.name", columns=SLIP, values="metric.dpw").loc[soils]


def write_report(table: pd.DataFrame, path: Path) -> None:
    """The DP/W map over soil × slip, h7's sweep report (a `.html` path gives the
    self-contained page that also lists the failed runs with their messages)."""
    report.sweep_report(table, path, x=SLIP, y="soil.name", metric="metric.dpw",
                        title="DP/W of the MER wheel, bekker_wong, library soils (model output)")


def plot_curves(table: pd.DataFrame, path: Path) -> None:
    plt = pyplot()
    m = dpw_map(table)
    fig, ax = plt.subplots(figsize=(8.0, 5.0))
    for soil, row in m.iterrows():
        ax.plot(m.columns.to_numpy(dtype=float), row.to_numpy(), label=soil)
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel("imposed slip (seed 000 convention) [1]")
    ax.set_ylabel("drawbar-pull coefficient DP/W [1]")
    ax.set_title("DP/W per library soil (model output)")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    save(fig, path)


def main(argv: list[str] | None = None) -> dict[str, object]:
    ap = parser(__doc__, sweep=True)
    ap.add_argument("--slips", type=int, default=51, help="number of slips from 0 to 1")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    spec = soil_sweep_spec(np.linspace(0.0, 1.0, args.slips))
    paths = {"table": args.out / "02_soil_sweep.parquet", "csv": args.out / "02_soil_sweep.csv",
             "map": args.out / "02_dpw_soil_slip.png", "curves": args.out / "02_dpw_curves.png"}
    table = sw.run(spec, out=paths["table"], scheduler=args.scheduler, progress=not args.no_progress,
                   overwrite=True)
    write_csv(table, paths["csv"])
    write_report(table, paths["map"])
    plot_curves(table, paths["curves"])

    failed = table[table["status"] != "ok"]
    m = dpw_map(table)
    print(f"{len(table)} runs, {len(failed)} failed (model output)")
    for soil, group in failed.groupby("soil.name", sort=False):
        print(f"  {soil}: {len(group)} runs {group['status'].iloc[0]}: {group['message'].iloc[0]}")
    at = [s for s in (0.2, 0.5, 1.0) if np.isclose(m.columns.to_numpy(dtype=float), s).any()]
    if at:
        cols = [m.columns[np.isclose(m.columns.to_numpy(dtype=float), s)][0] for s in at]
        print("DP/W [1] at slip " + " / ".join(f"{s:g}" for s in at) + ":")
        print(m[cols].to_string(float_format=lambda x: f"{x:.3f}"))
    print(f"wrote {', '.join(str(p) for p in paths.values())}")
    return {**paths, "table_df": table}


if __name__ == "__main__":
    main(sys.argv[1:])
