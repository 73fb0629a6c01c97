"""One-page reports: of a rover run (:func:`run_report`) and of a sweep
(:func:`sweep_report`), written as PNG or as a self-contained HTML page (the
figure embedded as a base64 PNG, no script, nothing fetched from the network).

Everything plotted is model output read from the result; the only number
computed here is the drive energy ``E(t) = integral of drive_power dt``
(trapezoidal rule over the result rows), labelled as computed.
Units come from the result's metadata (``df.attrs["units"]``, Parquet
metadata), else from the FMU's modelDescription when ``fmu=`` is given.
"""
from __future__ import annotations

import base64
import html
import io
import os
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np
import pandas as pd

from ._geometry import WHEELS
from ._result import Result, load_result

#: Panel titles of the run report, in page order (tests check the page has each).
RUN_PANELS: tuple[str, ...] = (
    "Trajectory, top view (x-y)",
    "Trajectory, side view (x-z)",
    "Chassis speeds",
    "Slip ratio per wheel",
    "Normal force per wheel",
    "Tangential forces per wheel",
    "Motor torque per wheel",
    "Energy",
)

#: characters per line of the run report's page title (the title and the parameters
#: are wrapped to it so that no line runs off the 12-inch page)
TITLE_WIDTH = 110


def _save(fig: Any, out: Path, title: str, extra_html: str = "", dpi: int = 100) -> Path:
    out.parent.mkdir(parents=True, exist_ok=True)
    if out.suffix.lower() in (".html", ".htm"):
        buf = io.BytesIO()
        fig.savefig(buf, format="png", dpi=dpi)
        png = base64.b64encode(buf.getvalue()).decode("ascii")
        out.write_text(
            "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + html.escape(title) + "</title>"
            "<style>body{font-family:sans-serif;margin:1em}table{border-collapse:collapse;font-size:12px}"
            "td,th{border:1px solid #bbb;padding:2px 6px;text-align:left}</style></head><body>\n"
            f"<h1>{html.escape(title)}</h1>\n<img alt=\"{html.escape(title)}\" src=\"data:image/png;base64,{png}\">\n"
            f"{extra_html}</body></html>\n",
            encoding="utf-8",
        )
    elif out.suffix.lower() == ".png":
        fig.savefig(out, dpi=dpi)
    else:
        raise ValueError(f"report: {out.name}: the page is written as .png or .html")
    return out


def _table(rows: Sequence[Sequence[Any]], header: Sequence[str]) -> str:
    head = "".join(f"<th>{html.escape(str(h))}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{html.escape(str(c))}</td>" for c in r) + "</tr>" for r in rows)
    return f"<table><tr>{head}</tr>{body}</table>\n"


def _wheel_lines(ax: Any, res: Result, quantity: str, text: str, style: str = "-") -> bool:
    df = res.df
    cols = [f"wheel.{w}.{quantity}" for w in WHEELS if f"wheel.{w}.{quantity}" in df.columns]
    for c in cols:
        w = c.split(".")[1]
        ax.plot(df["time"], df[c], style, lw=1.0, label=w if style == "-" else None)
    if cols:
        ax.set_ylabel(res.label(cols[0], text))
    return bool(cols)


def drive_energy(res: Result) -> np.ndarray:
    """``integral of drive_power dt`` from the first row (J), trapezoidal rule."""
    t = res.df["time"].to_numpy(float)
    p = res.df["drive_power"].to_numpy(float)
    e = np.zeros_like(t)
    e[1:] = np.cumsum(0.5 * (p[1:] + p[:-1]) * np.diff(t))
    return e


def run_figure(result: Any, *, fmu: str | os.PathLike[str] | None = None,
               parameters: Mapping[str, Any] | None = None, title: str | None = None) -> Any:
    """The run report's matplotlib Figure (panels :data:`RUN_PANELS`); a panel whose
    outputs the result lacks says so in its place."""
    from matplotlib.figure import Figure

    res = load_result(result, fmu=fmu, parameters=parameters)
    df = res.df
    has = df.columns.__contains__
    fig = Figure(figsize=(12, 14), layout="constrained")  # no pyplot: no backend switched, nothing global kept
    axes = fig.subplots(4, 2)
    ax = dict(zip(RUN_PANELS, axes.ravel()))
    t_label = res.label("time", "time")

    def missing(a: Any, names: Sequence[str]) -> None:
        a.text(0.5, 0.5, "not in the result:\n" + "\n".join(names), ha="center", va="center", transform=a.transAxes)

    a = ax["Trajectory, top view (x-y)"]
    if has("chassis.x") and has("chassis.y"):
        a.plot(df["chassis.x"], df["chassis.y"], label="chassis centre of mass")
        for w in WHEELS:
            if has(f"wheel.{w}.centre_x"):
                a.plot(df[f"wheel.{w}.centre_x"], df[f"wheel.{w}.centre_y"], lw=0.6, alpha=0.6)
        a.set(xlabel=res.label("chassis.x", "x"), ylabel=res.label("chassis.y", "y"))
        a.set_aspect("equal", adjustable="datalim")
    else:
        missing(a, ["chassis.x", "chassis.y"])
    a = ax["Trajectory, side view (x-z)"]
    if has("chassis.x") and has("chassis.z"):
        a.plot(df["chassis.x"], df["chassis.z"], label="chassis centre of mass")
        for w in WHEELS[:3]:
            if has(f"wheel.{w}.centre_z"):
                a.plot(df[f"wheel.{w}.centre_x"], df[f"wheel.{w}.centre_z"], lw=0.8, label=f"{w} wheel centre")
        a.set(xlabel=res.label("chassis.x", "x"), ylabel=res.label("chassis.z", "z"))
    else:
        missing(a, ["chassis.x", "chassis.z"])
    a = ax["Chassis speeds"]
    speeds = [c for c in ("chassis.vx", "chassis.vy", "chassis.vz") if has(c)]
    for c in speeds:
        a.plot(df["time"], df[c], label=c)
    if speeds:
        a.set_ylabel(res.label(speeds[0], "speed"))
    else:
        missing(a, ["chassis.vx", "chassis.vy", "chassis.vz"])
    a = ax["Slip ratio per wheel"]
    if not _wheel_lines(a, res, "slip_ratio_drive_positive", "slip, seed 000 convention (+ driving)"):
        missing(a, ["wheel.*.slip_ratio_drive_positive"])
    a = ax["Normal force per wheel"]
    if not _wheel_lines(a, res, "normal_force", "normal force"):
        missing(a, ["wheel.*.normal_force"])
    a = ax["Tangential forces per wheel"]
    if _wheel_lines(a, res, "longitudinal_force", "force; solid longitudinal, dashed lateral"):
        _wheel_lines(a, res, "lateral_force", "", "--")
        a.set_ylabel(res.label("wheel.left_front.longitudinal_force", "force; solid longitudinal, dashed lateral"))
    else:
        missing(a, ["wheel.*.longitudinal_force"])
    a = ax["Motor torque per wheel"]
    if not _wheel_lines(a, res, "motor_torque", "motor torque"):
        missing(a, ["wheel.*.motor_torque"])
    a = ax["Energy"]
    energies = [c for c in ("energy.kinetic", "energy.potential", "energy.elastic", "energy.total") if has(c)]
    for c in energies:
        a.plot(df["time"], df[c], label=c)
    if has("drive_power"):
        a.plot(df["time"], drive_energy(res), "k--", label="drive energy, integral of drive_power dt (computed here)")
    if energies:
        a.set_ylabel(res.label(energies[0], "energy"))
    elif not has("drive_power"):
        missing(a, ["energy.*", "drive_power"])
    for name, a in ax.items():
        a.set_title(name)
        if not name.startswith("Trajectory"):
            a.set_xlabel(t_label)
        a.grid(alpha=0.3)
        if a.get_legend_handles_labels()[0]:
            a.legend(fontsize=7)
    page = title or f"Rover run{': ' + Path(res.source).name if res.source else ''} (model output)"
    shown = {k: res.parameters[k] for k in ("contact.model", "soil.name", "terrain.profile") if k in res.parameters}
    # the title and the parameters on lines of their own, wrapped to the page width
    # (12 in at the suptitle's 12 pt: about 130 characters; TITLE_WIDTH leaves a margin)
    lines = textwrap.wrap(page, TITLE_WIDTH)
    if shown:
        lines += textwrap.wrap(", ".join(f"{k} = {v}" for k, v in shown.items()), TITLE_WIDTH)
    fig.suptitle("\n".join(lines))
    fig._roverfmu_title = page  # type: ignore[attr-defined]
    fig._roverfmu_result = res  # type: ignore[attr-defined]
    return fig


@dataclass
class ReportInfo:
    """What a report wrote."""

    path: Path
    panels: tuple[str, ...]


def run_report(result: Any, out: str | os.PathLike[str], *, fmu: str | os.PathLike[str] | None = None,
               parameters: Mapping[str, Any] | None = None, title: str | None = None, dpi: int = 100) -> ReportInfo:
    """Writes the one-page report of a rover run (``.png`` or ``.html``): trajectory
    (x-y and x-z), chassis speeds, slip per wheel, normal and tangential forces,
    motor torques, energies. ``result``: a ``Model.run`` DataFrame, an fmpy result
    array or a CSV path; ``fmu`` gives the units when the result carries none."""
    fig = run_figure(result, fmu=fmu, parameters=parameters, title=title)
    res: Result = fig._roverfmu_result
    df = res.df
    extra = ""
    if Path(out).suffix.lower() in (".html", ".htm"):
        rows: list[list[Any]] = [["duration", f"{df['time'].iloc[-1] - df['time'].iloc[0]:.4g}", res.unit("time")]]
        if "chassis.x" in df.columns:
            dx = np.hypot(np.diff(df["chassis.x"]), np.diff(df["chassis.y"])) if "chassis.y" in df.columns else np.abs(np.diff(df["chassis.x"]))
            rows.append(["path length of the chassis centre of mass", f"{float(np.sum(dx)):.4g}", res.unit("chassis.x")])
        if "drive_power" in df.columns:
            rows.append(["drive energy (integral of drive_power dt, computed here)", f"{drive_energy(res)[-1]:.4g}", "J"])
        extra += "<h2>Summary (model output)</h2>\n" + _table(rows, ["quantity", "value", "unit"])
        if res.parameters:
            extra += "<h2>Parameters set</h2>\n" + _table([[k, v] for k, v in res.parameters.items()], ["variable", "value"])
    path = _save(fig, Path(out), fig._roverfmu_title, extra, dpi)
    panels = tuple(a.get_title() for a in fig.axes)
    return ReportInfo(path=path, panels=panels)


# ---------------------------------------------------------------- sweeps


def load_table(table: Any) -> tuple[pd.DataFrame, dict[str, str]]:
    """A sweep result table (DataFrame, or a ``.parquet`` / ``.csv`` file read by
    :func:`roverfmu.sweep.read_table`, the one reader of the sweep files) and its
    units (``attrs["units"]``)."""
    if isinstance(table, pd.DataFrame):
        return table, dict(table.attrs.get("units") or {})
    from .sweep import read_table

    df = read_table(table)
    return df, dict(df.attrs.get("units") or {})


def _levels(s: pd.Series) -> list[Any]:
    vals = s.dropna()
    if pd.api.types.is_numeric_dtype(vals):
        return sorted(vals.unique().tolist())
    return list(dict.fromkeys(vals.tolist()))  # first-appearance order (e.g. the soils as swept)


@dataclass
class MetricMap:
    """One map of a sweep report: ``values[i, j]`` at ``y_levels[i]``, ``x_levels[j]``
    is the mean of the metric over the runs with status ``ok`` there (NaN where none);
    ``failed[i, j]`` counts the other runs."""

    metric: str
    x_levels: list[Any]
    y_levels: list[Any]
    values: np.ndarray
    runs: np.ndarray
    failed: np.ndarray


def metric_map(df: pd.DataFrame, x: str, y: str, metric: str, status: str = "status") -> MetricMap:
    """The grid of ``metric`` over ``x`` and ``y`` (see :class:`MetricMap`)."""
    col = metric if metric in df.columns else f"metric.{metric}"
    for c in (x, y, col):
        if c not in df.columns:
            raise ValueError(f"sweep_report: no column {c!r} in the table (columns: {list(df.columns)})")
    xs, ys = _levels(df[x]), _levels(df[y])
    ok = df[status].eq("ok") if status in df.columns else pd.Series(True, index=df.index)
    g_ok = df[ok].groupby([y, x], sort=False)[col].agg(["mean", "count"])
    g_bad = df[~ok].groupby([y, x], sort=False).size()
    values = np.full((len(ys), len(xs)), np.nan)
    runs = np.zeros((len(ys), len(xs)), int)
    failed = np.zeros((len(ys), len(xs)), int)
    yi = {v: i for i, v in enumerate(ys)}
    xi = {v: j for j, v in enumerate(xs)}
    for (yv, xv), r in g_ok.iterrows():
        values[yi[yv], xi[xv]] = r["mean"]
        runs[yi[yv], xi[xv]] = r["count"]
    for (yv, xv), n in g_bad.items():
        failed[yi[yv], xi[xv]] = n
    return MetricMap(col, xs, ys, values, runs, failed)


def _ticks(ax: Any, axis: str, levels: list[Any]) -> None:
    """Tick labels of a map axis: every level of a category (soil names), about a dozen
    of a number grid."""
    n = len(levels)
    numeric = all(isinstance(v, (int, float, np.number)) for v in levels)
    step = max(1, int(np.ceil(n / 12))) if numeric else 1
    idx = list(range(0, n, step))
    labels = [f"{levels[i]:.3g}" if numeric else str(levels[i]) for i in idx]
    if axis == "x":
        ax.set_xticks(idx, labels, rotation=0 if numeric else 45, ha="center" if numeric else "right")
    else:
        ax.set_yticks(idx, labels)


def sweep_figure(table: Any, *, x: str, y: str, metric: str | Sequence[str], status: str = "status",
                 units: Mapping[str, str] | None = None, title: str | None = None) -> tuple[Any, list[MetricMap]]:
    """The sweep report's Figure: one map per metric (``imshow``, cell ``[i, j]`` =
    :class:`MetricMap` ``values``), failed cells hatched, and the maps."""
    from matplotlib.figure import Figure
    from matplotlib.patches import Rectangle

    df, u = load_table(table)
    u.update(units or {})
    metrics = [metric] if isinstance(metric, str) else list(metric)
    maps = [metric_map(df, x, y, m, status) for m in metrics]
    ncol = min(2, len(maps))
    nrow = int(np.ceil(len(maps) / ncol))
    height = max(5.5, 0.3 * max(len(m.y_levels) for m in maps) + 2.0)
    fig = Figure(figsize=(7.5 * ncol, height * nrow), layout="constrained")
    axes = fig.subplots(nrow, ncol, squeeze=False)
    for a, mm in zip(axes.ravel(), maps):
        masked = np.ma.masked_invalid(mm.values)
        im = a.imshow(masked, origin="lower", aspect="auto", cmap="viridis", interpolation="nearest")
        bad = np.argwhere(mm.failed > 0)
        for i, j in bad:
            a.add_patch(Rectangle((j - 0.5, i - 0.5), 1, 1, fill=False, hatch="xx",
                                                     ec="tab:red", lw=0))
        unit = u.get(mm.metric)
        cb = fig.colorbar(im, ax=a)
        cb.set_label(mm.metric if unit == "" else f"{mm.metric} ({unit or 'unit not in the table'})")
        _ticks(a, "x", mm.x_levels)
        _ticks(a, "y", mm.y_levels)
        ux, uy = u.get(x), u.get(y)
        a.set_xlabel(f"{x} ({ux})" if ux else x)
        a.set_ylabel(f"{y} ({uy})" if uy else y)
        nfail = int(mm.failed.sum())
        a.set_title(f"{mm.metric} over {y} x {x}" + (f"  (hatched: {nfail} runs not ok)" if nfail else ""))
        if masked.size <= 80:
            for (i, j), v in np.ndenumerate(mm.values):
                if np.isfinite(v):
                    light = im.norm(v) > 0.6  # viridis is light at the top
                    a.text(j, i, f"{v:.3g}", ha="center", va="center", fontsize=7, color="k" if light else "w")
    for a in axes.ravel()[len(maps):]:
        a.set_visible(False)
    fig.suptitle(title or f"Sweep: {len(df)} runs (model output; mean over the ok runs of each cell)")
    return fig, maps


def sweep_report(table: Any, out: str | os.PathLike[str], *, x: str, y: str, metric: str | Sequence[str],
                 status: str = "status", units: Mapping[str, str] | None = None,
                 title: str | None = None, dpi: int = 100) -> ReportInfo:
    """Writes the one-page report of a sweep (``.png`` or ``.html``): a map of each
    ``metric`` (``"metric.dp_w"`` or ``"dp_w"``) over the parameters ``x`` and ``y``
    (columns of the sweep table, e.g. ``"rig.slip"``, ``"soil.name"``). Cells hold the
    mean over their ``ok`` runs; cells with failed runs are hatched; the HTML page
    also lists the failed runs with their status and message."""
    fig, maps = sweep_figure(table, x=x, y=y, metric=metric, status=status, units=units, title=title)
    extra = ""
    if Path(out).suffix.lower() in (".html", ".htm"):
        df, _ = load_table(table)
        if status in df.columns:
            bad = df[~df[status].eq("ok")]
            extra += f"<h2>Runs not ok: {len(bad)} of {len(df)}</h2>\n"
            if len(bad):
                cols = [c for c in ("run", status, "message", x, y) if c in bad.columns]
                extra += _table(bad[cols].head(100).values.tolist(), cols)
    path = _save(fig, Path(out), fig._suptitle.get_text() if fig._suptitle else "Sweep", extra, dpi)
    panels = tuple(a.get_title() for a in fig.axes if a.get_visible() and a.get_title())
    return ReportInfo(path=path, panels=panels)


def main(argv: Sequence[str] | None = None) -> None:
    """``python -m roverfmu.report run RESULT.csv OUT.html --fmu rover_mer`` or
    ``python -m roverfmu.report sweep TABLE.parquet OUT.html --x cmd.slip --y soil.name --metric dp_w``"""
    import argparse

    ap = argparse.ArgumentParser(prog="python -m roverfmu.report", description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="kind", required=True)
    r = sub.add_parser("run", help="one-page report of a rover run")
    r.add_argument("result", help="result CSV (fmu-run's, fmpy's or written from a Model.run DataFrame)")
    r.add_argument("out", help="output .html or .png")
    r.add_argument("--fmu", help="the FMU of the run (identifier or path), for the units")
    r.add_argument("--title")
    s = sub.add_parser("sweep", help="maps of sweep metrics over two parameters")
    s.add_argument("table", help="sweep table (.parquet or .csv of roverfmu.sweep)")
    s.add_argument("out", help="output .html or .png")
    s.add_argument("--x", required=True, help="column on the horizontal axis, e.g. cmd.slip")
    s.add_argument("--y", required=True, help="column on the vertical axis, e.g. soil.name")
    s.add_argument("--metric", required=True, action="append", help="metric (repeatable), e.g. dp_w")
    s.add_argument("--title")
    a = ap.parse_args(argv)
    if a.kind == "run":
        info = run_report(a.result, a.out, fmu=a.fmu, title=a.title)
    else:
        info = sweep_report(a.table, a.out, x=a.x, y=a.y, metric=a.metric, title=a.title)
    print(f"wrote {info.path} ({len(info.panels)} panels)")


if __name__ == "__main__":
    main()
