"""Seeing runs (issue 13 item 3): roverfmu.animate and roverfmu.report on
real runs of the built FMUs (rover_mer, wheel_rig) through roverfmu.Model.

The checks compare what was drawn (matplotlib artists, the written video's
frame count, the map's array) with the FMU's outputs and with independent
computations: the rocker-bogie links are drawn from the chassis pose, the
joint angles and models/rover/mer.toml, so their ends meeting the FMU's
wheel-centre outputs checks the geometry, the frame conventions and the
column mapping at once.
"""
from __future__ import annotations

import math
import shutil
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, fmu_path

try:
    import roverfmu  # noqa: F401  (pip install ./tools/python)
except ImportError:  # the source tree, as tests/test_roverfmu.py does
    sys.path.insert(0, str(ROOT / "tools" / "python"))

from roverfmu import Model  # noqa: E402
from roverfmu._geometry import WHEELS, RoverGeometry  # noqa: E402
from roverfmu.animate import RoverScene, animate, frame_rows  # noqa: E402
from roverfmu.report import RUN_PANELS, run_figure, run_report, sweep_figure, sweep_report  # noqa: E402

STOP, STEP = 2.0, 0.02
#: a bump under the left wheels only: the rover rolls and the differential turns
RUN = {"contact.model": "bekker_wong", "soil.name": "lete_sand", "terrain.profile": "bump",
       "terrain.side": "left", "terrain.x": 0.75, "terrain.height": 0.08}


@pytest.fixture(scope="module")
def rover_run():
    with Model(fmu_path("rover_mer")) as m:
        df = m.run(STOP, step_size=STEP, parameters=RUN, inputs={"cmd.speed.all": 3.0})
    assert len(df) == round(STOP / STEP) + 1
    return df


def _row(df, i):
    return {c: float(df[c].iloc[i]) for c in df.columns if df[c].dtype.kind in "fiub"}


def test_a_drawn_frame_puts_wheels_links_arrows_and_sinkage_where_the_outputs_say(rover_run):
    df = rover_run
    scene = RoverScene(df, fmu=fmu_path("rover_mer"))
    g = RoverGeometry.from_toml(ROOT / "models" / "rover" / "mer.toml")
    assert scene.geometry == g
    assert abs(df["chassis.roll"].iloc[0]) > 5e-3 and abs(df["differential"].iloc[0]) > 5e-3, \
        "precondition: the one-sided bump rolls the rover, so the 3D pose matters"
    bogie_wheels = ("middle", "rear")  # mer.toml: rocker_wheel = "front"
    for i in (0, 20, 37, len(df) - 1):
        scene.draw(i)
        r = _row(df, i)
        for k, w in enumerate(WHEELS):
            c = np.array([r[f"wheel.{w}.centre_{a}"] for a in "xyz"])
            assert scene.wheel_side[w].center == pytest.approx((c[0], c[2]), abs=1e-12)
            assert scene.wheel_top[w].get_xy()[:4].mean(axis=0) == pytest.approx(c[:2], abs=1e-12)
            # the arrows start at the contact point, r - penetration from the centre along the normal
            # n = -sin(a) h + cos(a) z (h the heading: cos(yaw) of it in the side view's x)
            a, hx = r[f"wheel.{w}.contact_angle"], math.cos(r["chassis.yaw"])
            d = g.wheel_radius - r[f"wheel.{w}.penetration"]
            off = scene.normal_arrows.get_offsets()[k]
            assert off == pytest.approx((c[0] + d * math.sin(a) * hx, c[2] - d * math.cos(a)), abs=1e-12)
            fn, fl = r[f"wheel.{w}.normal_force"], r[f"wheel.{w}.longitudinal_force"]
            assert (scene.normal_arrows.U[k], scene.normal_arrows.V[k]) == pytest.approx(
                (-fn * math.sin(a) * hx, fn * math.cos(a)), rel=1e-12, abs=1e-9)
            assert (scene.traction_arrows.U[k], scene.traction_arrows.V[k]) == pytest.approx(
                (fl * math.cos(a) * hx, fl * math.sin(a)), rel=1e-12, abs=1e-9)
            # sinkage: soil surface above the wheel bottom by the sinkage output, along the normal
            soil = np.mean(np.array(scene.soil_surface[w].get_data()), axis=1)
            bottom = np.mean(np.array(scene.wheel_bottom[w].get_data()), axis=1)
            assert math.dist(soil, bottom) == pytest.approx(r[f"wheel.{w}.sinkage"], abs=1e-12)
            assert math.dist(bottom, (c[0], c[2])) == pytest.approx(g.wheel_radius, abs=1e-12)
        for side in ("left", "right"):
            # links from pose + joint angles + mer.toml end in the FMU's wheel centres
            xs, zs = scene.rocker_side[side].get_data()
            assert (xs[0], zs[0]) == pytest.approx((r[f"wheel.{side}_front.centre_x"], r[f"wheel.{side}_front.centre_z"]), abs=1e-9)
            _, ys = scene.rocker_top[side].get_data()
            assert ys[0] == pytest.approx(r[f"wheel.{side}_front.centre_y"], abs=1e-9)
            xs, zs = scene.bogie_side[side].get_data()
            for end, wheel in ((0, bogie_wheels[0]), (2, bogie_wheels[1])):
                assert (xs[end], zs[end]) == pytest.approx((r[f"wheel.{side}_{wheel}.centre_x"], r[f"wheel.{side}_{wheel}.centre_z"]), abs=1e-9)


def test_a_result_csv_and_an_fmpy_result_draw_like_the_dataframe(rover_run, tmp_path):
    from fmpy import simulate_fmu

    path = tmp_path / "run.csv"
    rover_run.to_csv(path)  # with the index column, as pandas writes by default
    a = RoverScene(rover_run, fmu=fmu_path("rover_mer"))
    b = RoverScene(path, fmu=fmu_path("rover_mer"), parameters=rover_run.attrs["parameters"])
    a.draw(30)
    b.draw(30)
    for w in WHEELS:
        assert b.wheel_side[w].center == pytest.approx(a.wheel_side[w].center, abs=1e-12)
    assert b.ax_side.get_ylabel() == "z (m)"  # units from the FMU when the CSV carries none
    # fmpy's structured array (the same run, 0.2 s): the same wheel centres at t = 0.2 s
    params = {"contact.model": 4, "soil.name": 12, "terrain.profile": 4, "terrain.side": 2,
              "terrain.x": RUN["terrain.x"], "terrain.height": RUN["terrain.height"], "cmd.speed.all": 3.0}
    arr = simulate_fmu(str(fmu_path("rover_mer")), stop_time=0.2, step_size=STEP, output_interval=STEP,
                       start_values=params)
    c = RoverScene(arr, fmu=fmu_path("rover_mer"))
    c.draw(len(arr) - 1)
    a.draw(10)
    for w in WHEELS:
        assert c.wheel_side[w].center == pytest.approx(a.wheel_side[w].center, abs=1e-9)


def test_top_view_turns_the_corner_wheels_by_the_steering_the_run_gave():
    steer = {"cmd.steer.left_front": 0.3, "cmd.steer.right_front": 0.3,
             "cmd.steer.left_rear": -0.3, "cmd.steer.right_rear": -0.3}
    with Model(fmu_path("rover_mer")) as m:
        df = m.run(1.0, step_size=0.05, inputs={"cmd.speed.all": 3.0, **steer})
        scene = RoverScene(df, fmu=fmu_path("rover_mer"))
        i = len(df) - 1
        scene.draw(i)
        yaw = df["chassis.yaw"].iloc[i]
        assert abs(yaw) > 0.01, "precondition: the steered rover turns"
        for w in WHEELS:
            xy = scene.wheel_top[w].get_xy()
            front = 0.5 * (xy[0] + xy[1]) - xy[:4].mean(axis=0)  # from the centre to the leading edge
            assert math.atan2(front[1], front[0]) == pytest.approx(yaw + steer.get(f"cmd.steer.{w}", 0.0), abs=1e-12)
        swing = m.run(0.1, step_size=0.05, inputs={"cmd.steer.left_front": lambda t: 0.1 * t})
    with pytest.raises(ValueError, match="cmd.steer.left_front was given as 'function of time'"):
        RoverScene(swing, fmu=fmu_path("rover_mer"))


def _terrain_artist(scene):
    """The side view's ground line as drawn (its label starts 'terrain:' or names the touched ground)."""
    (line,) = [ln for ln in scene.ax_side.get_lines() if str(ln.get_label()).startswith(("terrain:", "ground touched"))]
    return line


def test_a_csv_terrain_is_drawn_from_the_bundled_file_and_the_profile_number_is_the_fmus(tmp_path):
    """terrain.profile given by number (read from the FMU's items, not written here), the
    CSV read from the FMU's resources/: the drawn line equals models/terrain/rock_garden.csv
    (the file the bundler packs) read with numpy. The run goes to a CSV whose parameters and
    units are in <csv>.meta.json; the scene and the report read them from there."""
    import json

    from roverfmu import ParameterError

    with Model(fmu_path("rover_mer")) as m:
        csv_item = m.variables["terrain.profile"].items["csv"]
        params = {"contact.model": "bekker_wong", "soil.name": "lete_sand",
                  "terrain.profile": csv_item, "terrain.csv": "terrain/rock_garden.csv"}
        df = m.run(0.2, step_size=STEP, parameters=params, inputs={"cmd.speed.all": 3.0})
    lines = [ln for ln in (ROOT / "models" / "terrain" / "rock_garden.csv").read_text().splitlines() if not ln.startswith("#")]
    assert lines[0].replace(" ", "") == "x,z"
    xz = np.loadtxt(lines[1:], delimiter=",")
    ref = {"x": xz[:, 0], "z": xz[:, 1]}
    assert len(xz) > 100
    for parameters in ({**params, "terrain.profile": csv_item}, {**params, "terrain.profile": "csv"},
                       {**params, "terrain.profile": float(csv_item)}):  # the CLI's --set gives 8.0
        scene = RoverScene(df, fmu=fmu_path("rover_mer"), parameters=parameters)
        assert not scene.terrain.touched
        assert np.array_equal(scene.terrain.x, ref["x"]) and np.array_equal(scene.terrain.z, ref["z"])
        line = _terrain_artist(scene)
        assert np.array_equal(line.get_xdata(), ref["x"]) and np.array_equal(line.get_ydata(), ref["z"])
    # any other profile number is not the CSV: the ground the wheels touched is drawn
    other = next(n for k, n in m.variables["terrain.profile"].items.items() if k == "flat")
    assert RoverScene(df, fmu=fmu_path("rover_mer"), parameters={**params, "terrain.profile": other}).terrain.touched
    with pytest.raises(ParameterError, match="terrain.profile"):
        RoverScene(df, fmu=fmu_path("rover_mer"), parameters={**params, "terrain.profile": 99})
    # without the FMU a number cannot be read (the FMU numbers the items)
    absolute = {**params, "terrain.csv": str(ROOT / "models" / "terrain" / "rock_garden.csv")}
    with pytest.raises(ValueError, match="terrain.profile = 8 is a number: give fmu="):
        RoverScene(df, geometry="mer", parameters={**absolute, "terrain.profile": csv_item})
    assert np.array_equal(RoverScene(df, geometry="mer", parameters={**absolute, "terrain.profile": "csv"}).terrain.z, ref["z"])

    # the <csv>.meta.json convention (roverfmu.sweep's CSV tables, the examples): units and parameters
    path = tmp_path / "run.csv"
    df.to_csv(path, index=False)
    units = dict(df.attrs["units"])
    path.with_name("run.csv.meta.json").write_text(json.dumps({"units": units, "parameters": dict(df.attrs["parameters"])}))
    from roverfmu._result import load_result

    res = load_result(path)  # no fmu=, no parameters=: all from the sidecar
    assert res.units == {**units, "time": "s"} and res.parameters == dict(df.attrs["parameters"])
    scene = RoverScene(path, fmu=fmu_path("rover_mer"))
    assert np.array_equal(scene.terrain.z, ref["z"])
    ax = {a.get_title(): a for a in run_figure(path).axes}  # no fmu=: the units are the sidecar's
    assert ax["Normal force per wheel"].get_ylabel() == f"normal force ({units['wheel.left_front.normal_force']})"
    assert units["wheel.left_front.normal_force"] == "N"


def test_the_ground_touched_on_a_bump_is_flat_away_from_the_bump(rover_run):
    """The bump run's reconstructed ground (contact points from centre, contact angle and
    penetration): every point farther than half the bump's base length from its centre lies
    on the flat ground z = 0; the bump under the left wheels is reached (points above 1 cm)."""
    from fmpy import read_model_description

    scene = RoverScene(rover_run, fmu=fmu_path("rover_mer"))
    tl = scene.terrain
    assert tl.touched and len(tl.x) > 6 * 50
    md = {v.name: v for v in read_model_description(str(fmu_path("rover_mer"))).modelVariables}
    length = float(RUN.get("terrain.length", md["terrain.length"].start))
    far = np.abs(tl.x - RUN["terrain.x"]) > 0.5 * length
    assert far.sum() > len(tl.x) // 2
    assert np.max(np.abs(tl.z[far])) <= 1e-9
    assert np.max(tl.z) > 0.01, "precondition: the wheels climbed the bump"
    assert np.max(tl.z) <= RUN["terrain.height"] + 1e-9
    line = _terrain_artist(scene)
    assert np.array_equal(line.get_xdata(), tl.x) and np.array_equal(line.get_ydata(), tl.z)


def test_gif_has_the_expected_frames(rover_run, tmp_path):
    fps = 2.0
    info = animate(rover_run, tmp_path / "run.gif", fmu=fmu_path("rover_mer"), fps=fps, dpi=40,
                   figsize=(9.0, 3.5), progress=False)
    expected = math.floor(STOP * fps) + 1  # frames every 1/fps s of simulated time, both ends
    from PIL import Image

    with Image.open(info.path) as im:
        assert im.n_frames == expected == info.frames
    assert info.writer == "pillow"
    assert info.rows[0] == 0 and info.rows[-1] == len(rover_run) - 1
    # each frame draws the result row nearest to its time k / fps
    assert np.all(np.abs(info.times - np.arange(expected) / fps) <= 0.5 * STEP + 1e-12)
    assert np.array_equal(info.times, rover_run["time"].to_numpy()[info.rows])


def test_mp4_through_ffmpeg_has_the_expected_frames(rover_run, tmp_path):
    assert shutil.which("ffmpeg") and shutil.which("ffprobe"), "Debian ffmpeg is part of the test setup"
    fps, speed = 4.0, 2.0
    info = animate(rover_run, tmp_path / "run.mp4", fmu=fmu_path("rover_mer"), fps=fps, speed=speed,
                   dpi=40, figsize=(9.0, 3.5), progress=False)
    assert info.writer == "ffmpeg" and info.path.suffix == ".mp4"
    probe = subprocess.run(["ffprobe", "-v", "error", "-count_frames", "-select_streams", "v:0",
                            "-show_entries", "stream=nb_read_frames,avg_frame_rate", "-of", "csv=p=0",
                            str(info.path)], capture_output=True, text=True, check=True).stdout.strip()
    rate, frames = probe.split(",")
    assert int(frames) == math.floor(STOP / speed * fps) + 1 == info.frames
    num, den = rate.split("/")
    assert float(num) / float(den) == pytest.approx(fps)


def test_the_command_line_animates_a_result_csv(rover_run, tmp_path, capsys):
    from PIL import Image

    from roverfmu import animate as animate_module

    csv = tmp_path / "run.csv"
    rover_run.to_csv(csv, index=False)
    animate_module.main([str(csv), str(tmp_path / "cli.gif"), "--fmu", str(fmu_path("rover_mer")),
                         "--set", "terrain.profile=bump", "--max-frames", "2", "--dpi", "30"])
    with Image.open(tmp_path / "cli.gif") as im:
        assert im.n_frames == 2
    assert "wrote" in capsys.readouterr().out


def test_frame_cap_lowers_the_rate_so_the_speed_holds():
    t = np.arange(0.0, 10.0 + 1e-9, 0.01)
    rows, fps = frame_rows(t, fps=30.0, speed=1.0, max_frames=300)
    assert len(rows) == 300
    assert fps == pytest.approx(299 / 10.0)  # 300 frames over 10 s of video
    rows, fps = frame_rows(t, fps=10.0, speed=2.0, max_frames=300)
    assert len(rows) == 51 and fps == 10.0 and t[rows[1]] == pytest.approx(0.2)
    with pytest.raises(ValueError, match="fps = 0"):
        frame_rows(t, fps=0.0, speed=1.0, max_frames=10)


def test_animate_names_what_is_missing(tmp_path):
    with Model(fmu_path("wheel_rig")) as rig:
        df = rig.run(0.1, step_size=0.05, parameters={"contact.model": "bekker_wong"}, inputs={"cmd.slip": 0.2})
    with pytest.raises(ValueError, match="chassis.x"):
        animate(df, tmp_path / "x.gif", geometry="mer", progress=False)
    with pytest.raises(ValueError, match="give fmu="):
        RoverScene(df)


def test_run_report_has_every_panel_with_the_outputs_and_units(rover_run, tmp_path):
    info = run_report(rover_run, tmp_path / "run.html", dpi=40)
    assert info.panels == RUN_PANELS
    page = info.path.read_text()
    assert "data:image/png;base64," in page and "<script" not in page and "src=\"http" not in page
    assert "lete_sand" in page  # the parameters set are listed

    fig = run_figure(rover_run)
    ax = {a.get_title(): a for a in fig.axes}
    assert tuple(ax) == RUN_PANELS
    units = rover_run.attrs["units"]
    for title, quantity in (("Normal force per wheel", "normal_force"), ("Motor torque per wheel", "motor_torque"),
                            ("Slip ratio per wheel", "slip_ratio_drive_positive")):
        lines = {ln.get_label(): ln for ln in ax[title].get_lines()}
        for w in WHEELS:
            assert np.array_equal(lines[w].get_ydata(), rover_run[f"wheel.{w}.{quantity}"].to_numpy())
        assert ax[title].get_ylabel().endswith(f"({units[f'wheel.left_front.{quantity}']})")
    xy = ax["Trajectory, top view (x-y)"].get_lines()[0]
    assert np.array_equal(xy.get_xdata(), rover_run["chassis.x"]) and np.array_equal(xy.get_ydata(), rover_run["chassis.y"])
    energy = {ln.get_label(): ln for ln in ax["Energy"].get_lines()}
    drive = next(v for k, v in energy.items() if k.startswith("drive energy"))
    expected = np.trapezoid(rover_run["drive_power"].to_numpy(), rover_run["time"].to_numpy())
    assert drive.get_ydata()[-1] == pytest.approx(expected, rel=1e-12)
    assert ax["Energy"].get_ylabel() == "energy (J)" and ax["Chassis speeds"].get_ylabel() == "speed (m/s)"


def test_the_run_report_title_and_parameters_stay_inside_the_page(rover_run):
    """The demo's long title and the parameters: wrapped, every line within TITLE_WIDTH
    characters and the drawn title inside the figure (window extents after drawing)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    from roverfmu.report import TITLE_WIDTH

    title = ("MER-class rover, rock garden, LETE sand, Bekker/Wong-Reece (model output) "
             "with a title long enough to need a second line on the page, as users write them")
    params = {**rover_run.attrs["parameters"], "terrain.profile": "csv"}
    fig = run_figure(rover_run, title=title, parameters=params)
    text = fig.get_suptitle()
    lines = text.split("\n")
    assert len(lines) >= 3 and all(len(ln) <= TITLE_WIDTH for ln in lines)
    assert " ".join(lines) == title + " " + "contact.model = bekker_wong, soil.name = lete_sand, terrain.profile = csv"
    fig.set_dpi(40)  # extents scale with the dpi; a low one draws faster
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    box, page = fig._suptitle.get_window_extent(canvas.get_renderer()), fig.bbox
    assert page.x0 <= box.x0 and box.x1 <= page.x1 and page.y0 <= box.y0 and box.y1 <= page.y1
    top = max(a.get_window_extent(canvas.get_renderer()).y1 for a in fig.axes)
    assert box.y0 >= top - 1.0, "the title does not overlap the panels"


SOILS = ["lete_sand", "dry_sand", "snow_us"]
SLIPS = [0.1, 0.2, 0.3, 0.4]


@pytest.fixture(scope="module")
def rig_table():
    """A soil x slip DP/W table from steady wheel-rig runs (snow cannot carry the 100 N load)."""
    import pandas as pd

    from roverfmu import FMUError

    rows = []
    with Model(fmu_path("wheel_rig")) as rig:
        for soil in SOILS:
            for slip in SLIPS:
                row = {"run": len(rows), "status": "ok", "message": "", "soil.name": soil, "cmd.slip": slip}
                try:
                    out = rig.initialize({"contact.model": "bekker_wong", "soil.name": soil}, inputs={"cmd.slip": slip})
                    row["metric.dp_w"] = out["drawbar_pull_coefficient"]
                except FMUError as e:
                    row.update(status=e.status, message=e.message, **{"metric.dp_w": float("nan")})
                rows.append(row)
    df = pd.DataFrame(rows)
    df.attrs["units"] = {"cmd.slip": "1", "metric.dp_w": "1"}
    return df


def test_sweep_map_holds_the_table_values(rig_table, tmp_path):
    df = rig_table
    bad = df[df.status != "ok"]
    assert set(bad["soil.name"]) == {"snow_us"} and len(bad) == len(SLIPS), "precondition: snow fails, the others run"
    fig, maps = sweep_figure(df, x="cmd.slip", y="soil.name", metric="dp_w")
    ax = fig.axes[0]
    arr = ax.images[0].get_array()
    assert arr.shape == (len(SOILS), len(SLIPS))
    for _, r in df.iterrows():
        i, j = SOILS.index(r["soil.name"]), SLIPS.index(r["cmd.slip"])
        if r["status"] == "ok":
            assert arr[i, j] == r["metric.dp_w"]
        else:
            assert np.ma.is_masked(arr[i, j])
    hatched = [p for p in ax.patches if p.get_hatch()]
    assert sorted((round(p.get_y() + 0.5), round(p.get_x() + 0.5)) for p in hatched) == [(2, j) for j in range(len(SLIPS))]
    assert [t.get_text() for t in ax.get_yticklabels()] == SOILS
    assert fig.axes[1].get_ylabel() == "metric.dp_w (1)"  # the colorbar, with the unit of the table

    # repeated runs of a cell (Monte Carlo): the map holds their mean over the ok runs
    import pandas as pd

    again = df.assign(**{"metric.dp_w": df["metric.dp_w"] + 0.1})
    _, (twice,) = sweep_figure(pd.concat([df, again], ignore_index=True), x="cmd.slip", y="soil.name", metric="dp_w")
    ok = np.isfinite(maps[0].values)
    assert np.allclose(twice.values[ok], maps[0].values[ok] + 0.05, rtol=0, atol=1e-15)
    assert (twice.runs[ok] == 2).all() and (twice.failed[~ok] == 2).all()

    info = sweep_report(df, tmp_path / "sweep.html", x="cmd.slip", y="soil.name", metric="metric.dp_w", dpi=40)
    page = info.path.read_text()
    assert "Runs not ok: 4 of 12" in page and "cannot carry" in page and "<script" not in page
    png = sweep_report(df, tmp_path / "sweep.png", x="cmd.slip", y="soil.name", metric="metric.dp_w", dpi=50)
    assert png.path.stat().st_size > 5_000
