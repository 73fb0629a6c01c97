"""Seeing runs (issue 13 item 3): an animation and a run report of the
MER-class rover crossing the rock garden in LETE sand, and a sweep report
(DP/W over soil x slip from the wheel rig, through roverfmu.sweep). Every
number drawn is model output of the FMUs."""
from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

from common import ROOT, fmu, scenario

#: The animated run: MER-class rover, 10 s at a 3 rad/s wheel-speed command
#: over models/terrain/rock_garden.csv (bundled in the FMU's resources/) in LETE sand.
MER_RUN = {
    "contact.model": "bekker_wong",
    "soil.name": "lete_sand",
    "terrain.profile": "csv",
    "terrain.csv": "terrain/rock_garden.csv",
}
MER_STOP, MER_STEP, MER_SPEED = 10.0, 0.02, 3.0


def _roverfmu():
    try:
        import roverfmu
    except ImportError:  # not pip-installed: the package's source tree
        sys.path.insert(0, str(ROOT / "tools" / "python"))
        import roverfmu
    return roverfmu


def _show(path: Path) -> str:
    return str(path.relative_to(ROOT) if path.is_relative_to(ROOT) else path)


@scenario
def viz_rover_animation(out: Path) -> None:
    """Animation (MP4, GIF without ffmpeg) and one-page HTML report of the MER-class rover on the rock garden in LETE sand."""
    rf = _roverfmu()
    from roverfmu.animate import animate
    from roverfmu.report import run_report

    path = fmu("rover_mer")
    with rf.Model(path) as m:
        df = m.run(MER_STOP, step_size=MER_STEP, parameters=MER_RUN, inputs={"cmd.speed.all": MER_SPEED})
    csv = out / "viz_rover_mer.csv"
    df.to_csv(csv, index=False)
    print(f"  wrote {_show(csv)} ({len(df)} rows; chassis x {df['chassis.x'].iloc[0]:.2f} -> {df['chassis.x'].iloc[-1]:.2f} m)")
    t0 = time.perf_counter()
    info = animate(df, out / "viz_rover_mer.mp4", fmu=path, fps=10.0, speed=1.0, max_frames=300)
    print(f"  animation: {info.frames} frames at {info.fps:g} fps ({info.writer}) in {time.perf_counter() - t0:.1f} s")
    rep = run_report(df, out / "viz_rover_mer_report.html", fmu=path,
                     title="MER-class rover, rock garden, LETE sand, Bekker/Wong-Reece (model output)")
    print(f"  wrote {_show(rep.path)} ({len(rep.panels)} panels)")


@scenario
def viz_sweep_report(out: Path) -> None:
    """Sweep report: wheel-rig DP/W and sinkage over every library soil x slip (roverfmu.sweep on a local Dask cluster), HTML and PNG."""
    _roverfmu()
    from roverfmu import sweep as sw
    from roverfmu.report import sweep_report

    spec = sw.Spec(
        fmu=fmu("wheel_rig"),
        fixed={"contact.model": "bekker_wong"},
        grid={"soil.name": sw.AllItems(exclude=["custom"]), "cmd.slip": np.round(np.linspace(-0.2, 0.8, 21), 3)},
        stop_time=None,  # steady state: the rig's outputs right after initialization
        metrics={"dp_w": sw.Final("drawbar_pull_coefficient"), "sinkage": sw.Final("sinkage")},
    )
    table_path = out / "viz_dpw_sweep.parquet"
    t0 = time.perf_counter()
    # the sweep's default engine: a local Dask cluster (2 worker processes), with its progress bar;
    # the time printed includes starting and closing the cluster (~15 s cold on a loaded 2-core machine)
    table = sw.run(spec, out=table_path, n_workers=2, progress=True, overwrite=True)
    ok = int((table["status"] == "ok").sum())
    print(f"  wrote {_show(table_path)}: {len(table)} runs ({ok} ok, {len(table) - ok} not) on a local Dask cluster "
          f"(2 workers) in {time.perf_counter() - t0:.1f} s, cluster start included")
    for suffix in (".html", ".png"):
        rep = sweep_report(table_path, out / f"viz_dpw_sweep{suffix}", x="cmd.slip", y="soil.name",
                           metric=["dp_w", "sinkage"],
                           title="Wheel rig (100 N, Bekker/Wong-Reece): steady DP/W and sinkage over soil x slip (model output)")
        print(f"  wrote {_show(rep.path)}")
