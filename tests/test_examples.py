"""The getting-started examples (tools/python/examples/) run as tests.

Each script's main() runs with small sizes into tmp_path (02 and 03 on one
local Dask cluster, their default engine, passed as `--scheduler tcp://…`), and what it wrote is
checked against figures computed independently of the example and of the
roverfmu package: closed forms of the contact laws from the FMU's declared
start values, and direct runs of the same FMU through raw fmpy
(simulate_fmu, no roverfmu).
"""
from __future__ import annotations

import importlib.util
import math
import sys

import numpy as np
import pandas as pd
import pytest
from fmpy import read_model_description, simulate_fmu

from conftest import ROOT, fmu_path

EXAMPLES = ROOT / "tools" / "python" / "examples"
RIG = str(fmu_path("wheel_rig"))
MER = str(fmu_path("rover_mer"))


def load(script: str):
    """Import an example script (its file name starts with a digit) as a module."""
    if str(EXAMPLES) not in sys.path:
        sys.path.insert(0, str(EXAMPLES))
    spec = importlib.util.spec_from_file_location(f"example_{script[:2]}", EXAMPLES / script)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def starts(path: str) -> dict[str, float]:
    """Start values of the FMU's Real and Integer variables (from its modelDescription)."""
    md = read_model_description(path)
    return {v.name: float(v.start) for v in md.modelVariables
            if v.start not in (None, "") and v.type in ("Real", "Integer")}


def items(path: str, type_name: str) -> dict[str, int]:
    md = read_model_description(path)
    return {i.name: int(i.value) for i in next(t for t in md.typeDefinitions if t.name == type_name).items}


def mer_wheel_direct() -> tuple[float, float, float]:
    """The MER wheel's radius, width and mean wheel load m·g/6, from rover_mer's start values."""
    p = starts(MER)
    mass = p["chassis.mass"] + 2 * (p["rocker.mass"] + p["bogie.mass"]) + 6 * p["wheel.mass"]
    return p["geometry.wheel_radius"], p["geometry.wheel_width"], mass * p["gravity"] / 6


def rig_direct(start_values: dict, slip: float, output: str = "drawbar_pull_coefficient") -> float:
    """One wheel-rig evaluation through raw fmpy (MER wheel, 2 rad/s reference speed)."""
    radius, width, load = mer_wheel_direct()
    r = simulate_fmu(RIG, stop_time=0.01, output_interval=0.01, output=[output], start_values={
        "rig.radius": radius, "rig.width": width, "rig.load": load, "cmd.slip": slip,
        "cmd.reference_speed": 2.0 * radius, **start_values})
    return float(r[output][-1])


def test_swap_contact_models_reproduces_each_law_and_the_rover_agrees_with_the_rig(tmp_path):
    """01: DP/W of each law against its closed form (start values of the FMU):
    Coulomb mu*tanh(slip speed / v_reg) -> mu at full slip (1e-3, the brief's
    bound; also 1e-9 at every slip), Pacejka's magic formula, Yoshida's
    a1*s + a2*s|s| (1e-9); Bekker-Wong equal to a raw fmpy run of the rig. The
    rover: on the rigid laws it rolls at r*omega (1 %); on LETE sand its steady
    wheel slip is where the rig (raw fmpy, same wheel and mean load) has
    DP/W = 0 on level ground (|DP/W| < 0.002, measured < 1e-4): the wheels only overcome their
    own motion resistance."""
    paths = load("01_swap_contact_models.py").main(["--out", str(tmp_path), "--slips", "6", "--rover-time", "2"])
    for p in paths.values():
        assert p.exists() and p.stat().st_size > 0, p
    rig = pd.read_csv(paths["rig"])
    assert set(rig["contact.model"]) == {"coulomb", "pacejka", "yoshida", "bekker_wong"}
    p = starts(RIG)
    radius, _, _ = mer_wheel_direct()
    law = {m: rig[rig["contact.model"] == m].set_index("cmd.slip")["drawbar_pull_coefficient"] for m in set(rig["contact.model"])}
    s = law["coulomb"].index.to_numpy()
    assert 0.0 in s and 1.0 in s and len(s) >= 6

    mu, v_reg = p["contact.coulomb.friction"], p["contact.coulomb.regularisation_velocity"]
    assert law["coulomb"][1.0] == pytest.approx(mu, abs=1e-3)
    # slip speed r*omega - v = slip * r*omega when driving (seed 000 convention, r*omega the reference speed)
    np.testing.assert_allclose(law["coulomb"].to_numpy(), mu * np.tanh(s * 2.0 * radius / v_reg), atol=1e-9)

    B, C, D, E = (p[f"contact.pacejka.{k}"] for k in "BCDE")
    magic = D * np.sin(C * np.arctan(B * s - E * (B * s - np.arctan(B * s))))
    np.testing.assert_allclose(law["pacejka"].to_numpy(), magic, atol=1e-9)

    a1, a2 = p["contact.yoshida.a1"], p["contact.yoshida.a2"]
    np.testing.assert_allclose(law["yoshida"].to_numpy(), a1 * s + a2 * s * np.abs(s), atol=1e-9)

    lete = items(RIG, "Soil")["lete_sand"]
    assert law["bekker_wong"][0.5] == pytest.approx(rig_direct({"contact.model": 4, "soil.name": lete}, 0.5), abs=1e-12)
    assert law["bekker_wong"][0.0] < 0.0 < law["bekker_wong"][1.0], "loose-soil motion resistance at zero slip"

    rover = pd.read_csv(paths["rover"]).set_index("contact.model")
    rim = 2.0 * starts(MER)["geometry.wheel_radius"]
    for m in ("coulomb", "pacejka", "yoshida"):
        assert rover.loc[m, "final_speed"] == pytest.approx(rim, rel=0.01), m
    slip = rover.loc["bekker_wong", "mean_wheel_slip"]
    assert 0.05 < slip < 0.5
    dpw_at_rover_slip = rig_direct({"contact.model": 4, "soil.name": lete}, slip)
    print(f"rover on LETE sand: mean wheel slip {slip:.4f}; rig DP/W there {dpw_at_rover_slip:+.2e}")
    assert abs(dpw_at_rover_slip) < 0.002


@pytest.fixture(scope="module")
def local_cluster() -> str:
    """One local Dask cluster (two worker processes, one thread each: the sweep's
    default layout on this machine) shared by the example tests; its address is
    passed to the examples as `--scheduler tcp://…`."""
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster:
        yield cluster.scheduler_address


def same_as_serial(table: pd.DataFrame, spec) -> None:
    """The table a sweep wrote from the Dask cluster equals the same spec run serially in this process."""
    from roverfmu import sweep as sw

    serial = sw.run(spec, scheduler="serial", progress=False)
    pd.testing.assert_frame_equal(table.reset_index(drop=True), serial.reset_index(drop=True))


def test_soil_sweep_equals_direct_runs_and_keeps_the_failed_soil(tmp_path, local_cluster):
    """02 on a local Dask cluster: the table equals the same spec run serially
    in process; one row per soil x slip; a row equals a raw fmpy run of the
    rig (1e-12); snow under the MER wheel's load fails at initialization and is
    kept as error rows carrying the FMU's message."""
    module = load("02_soil_sweep.py")
    out = module.main(["--out", str(tmp_path), "--slips", "3", "--scheduler", local_cluster, "--no-progress"])
    from roverfmu import sweep as sw

    table = sw.read_table(out["table"])
    same_as_serial(table, module.soil_sweep_spec(np.linspace(0.0, 1.0, 3)))
    soils = {k: v for k, v in items(RIG, "Soil").items() if k != "custom"}
    assert len(soils) == 16
    assert len(table) == 16 * 3 and set(table["soil.name"]) == set(soils)
    assert sorted(set(table["cmd.slip"])) == [0.0, 0.5, 1.0]
    for soil, slip in (("lete_sand", 0.5), ("dry_sand", 1.0)):
        row = table[(table["soil.name"] == soil) & (table["cmd.slip"] == slip)]
        assert len(row) == 1 and row["status"].iloc[0] == "ok"
        assert row["metric.dpw"].iloc[0] == pytest.approx(
            rig_direct({"contact.model": 4, "soil.name": soils[soil]}, slip), abs=1e-12)
    snow = table[table["soil.name"] == "snow_us"]
    assert (snow["status"] == "error").all() and snow["metric.dpw"].isna().all()
    assert snow["message"].str.contains("cannot carry a load").all()
    ok = table[table["soil.name"] != "snow_us"]
    assert (ok["status"] == "ok").all() and ok["metric.dpw"].notna().all()
    assert out["map"].exists() and out["curves"].exists()


def linearised_stall_sd(module, nominal: dict[str, float]) -> tuple[float, float]:
    """First-order (delta-method) standard deviation of the stall slope, deg, and the
    nominal stall: central differences of atan(DP/W at slip 1) over +-1 sd of each
    sampled parameter (in ln x for the lognormal one; the truncations, >= 3 sd away,
    ignored), 2 raw fmpy runs per parameter, combined as independent."""
    def stall(values):
        return math.degrees(math.atan(rig_direct({"contact.model": 4, "soil.name": 0, **values}, 1.0)))
    parts = []
    for name, dist in module.soil_distributions(nominal).items():
        x = nominal[name]
        hi, lo = (x * math.exp(dist.sigma), x * math.exp(-dist.sigma)) if hasattr(dist, "sigma") else (x + dist.sd, x - dist.sd)
        parts.append((stall({**nominal, name: hi}) - stall({**nominal, name: lo})) / 2)
    return math.sqrt(sum(d * d for d in parts)), stall(nominal)


def test_monte_carlo_nominal_stall_equals_a_direct_evaluation_and_the_spread_the_linearisation(tmp_path, local_cluster):
    """03 on a local Dask cluster: both sweeps' tables equal the same specs run
    serially in process. The nominal stall slope (custom soil = the models/soils.toml LETE
    values) equals a raw fmpy run with the FMU's own library soil lete_sand
    (1e-9 deg) and the README's 15.7 deg at its rounding; a sampled row re-run
    through raw fmpy with its soil values gives the same DP/W (1e-12) and the
    stall slope is atan of it; the Monte Carlo's standard deviation agrees
    with the first-order propagation of the stated spreads (linearised_stall_sd)
    within 35 % (N = 40: the sd's own sampling error is about 11 %) and its mean
    is within 3 standard errors of the nominal stall."""
    n = 40
    module = load("03_monte_carlo_stall.py")
    out = module.main(["--out", str(tmp_path), "-n", str(n), "--scheduler", local_cluster, "--no-progress",
                       "--load-factors", "0.5", "1"])
    from roverfmu import sweep as sw

    nominal, _ = module.nominal_soil()
    same_as_serial(sw.read_table(out["table"]), module.monte_carlo_spec(nominal, n, 13))
    same_as_serial(sw.read_table(out["soil_load"]), module.soil_load_spec((0.5, 1.0)))
    lete = items(RIG, "Soil")["lete_sand"]
    direct = math.degrees(math.atan(rig_direct({"contact.model": 4, "soil.name": lete}, 1.0)))
    assert out["nominal_deg"] == pytest.approx(direct, abs=1e-9)
    assert round(direct, 1) == 15.7, "the README's wheel-rig stall estimate for the MER on LETE sand"

    table = pd.read_csv(out["samples"])
    assert len(table) == n and (table["status"] == "ok").all()
    soil_columns = [c for c in table.columns if c.startswith("soil.") and c != "soil.name"]
    assert {"soil.cohesion", "soil.friction_angle", "soil.kphi", "soil.n"} <= set(soil_columns)
    assert table["soil.friction_angle"].std() > 0 and table["soil.kc"].std() == 0
    row = table.iloc[n // 2]
    again = rig_direct({"contact.model": 4, "soil.name": 0, **{c: float(row[c]) for c in soil_columns}}, 1.0)
    assert row["metric.dpw_slip1"] == pytest.approx(again, abs=1e-12)
    assert row["metric.stall_slope_deg"] == pytest.approx(math.degrees(math.atan(again)), abs=1e-9)

    sd_lin, nominal_stall = linearised_stall_sd(module, nominal)
    assert nominal_stall == pytest.approx(direct, abs=1e-9)
    stall = table["metric.stall_slope_deg"]
    print(f"stall slope: Monte Carlo mean {stall.mean():.3f} deg, sd {stall.std(ddof=1):.3f} deg (N = {n}); "
          f"nominal {direct:.3f} deg, linearised sd {sd_lin:.3f} deg")
    assert stall.std(ddof=1) == pytest.approx(sd_lin, rel=0.35)
    assert abs(stall.mean() - direct) < 3 * sd_lin / math.sqrt(n)
    assert out["png"].exists()

    # the on-slope variant: a fixed point of tan(theta) = DP/N at N = W cos(theta), checked by raw fmpy
    summary = pd.read_csv(out["summary"]).set_index("statistic")
    assert summary.loc["nominal, on-slope load W cos(theta)", "unit"] == "deg"
    on_slope = float(summary.loc["nominal, on-slope load W cos(theta)", "value"])
    _, _, wheel_load = mer_wheel_direct()
    again = math.degrees(math.atan(rig_direct({"contact.model": 4, "soil.name": lete,
                                               "rig.load": wheel_load * math.cos(math.radians(on_slope))}, 1.0)))
    print(f"on-slope load: stall {on_slope:.4f} deg, atan(DP/N) there {again:.4f} deg (level ground {direct:.4f})")
    assert again == pytest.approx(on_slope, abs=0.01)
    assert abs(on_slope - direct) < 1.0

    # soil x load map: library soils at the MER load give the README's rig estimates, the nominal run's
    # value for LETE sand (library soil vs the custom soil from soils.toml), and snow fails above its capacity
    grid = pd.read_csv(out["soil_load_csv"])
    assert len(grid) == 16 * 2
    at_w = grid[np.isclose(grid["rig.load"], wheel_load, rtol=1e-6)].set_index("soil.name")
    assert at_w.loc["lete_sand", "metric.stall_slope_deg"] == pytest.approx(out["nominal_deg"], abs=1e-9)
    for soil, readme_deg in (("dry_sand", 7.6), ("lete_sand", 15.7), ("lunar_nominal", 12.4)):
        assert round(at_w.loc[soil, "metric.stall_slope_deg"], 1) == readme_deg, soil
    snow = grid[grid["soil.name"] == "snow_us"].set_index("rig.load")["status"]
    assert snow.loc[snow.index.min()] == "ok" and snow.loc[snow.index.max()] == "error"
    assert out["soil_load_png"].exists()

