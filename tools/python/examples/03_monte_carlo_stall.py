"""Getting started 3: Monte Carlo over soil uncertainty — the distribution of the stall slope.

**Stall slope.** Seed 004 EXP-1: a rover climbing an increasing slope slows and stops
while its wheels keep turning (slip → −1 in seed 004's convention, +1 in seed 000's).
It stops where the drawbar pull the wheels can still develop at that limiting slip
balances the downhill weight component: with the wheel's drawbar-pull coefficient
DP/W at slip 1 (seed 000 convention, wheel spinning on a stalled carriage),

    stall slope  theta_s = atan(DP/W at slip 1).

This is the estimate the README's terramechanics section compares the rover with
("the wheel rig's atan(DP/W at slip 1)": 15.7° for the MER-class rover on LETE sand,
where the 3D rover FMU stalls at 15.4° in closed loop, 15.7° open loop; seed 004 itself
gives no angle). It is evaluated on the wheel rig with the MER-class wheel under the
rover's mean wheel load on level ground (`_wheel.py`); on the slope the load is
W·cos(theta), 3.7 % less at 15.7°, and the loads are unequal: the README's rover tests
find the 3D rover's stall within 1° of this estimate (measured 0.06–0.6°). The summary
also gives the nominal stall with the on-slope load, theta solving tan(theta) = DP/N at
N = W·cos(theta) (fixed-point iteration).

**Soil uncertainty.** Nominal values: LETE sand of `models/soils.toml` (read from the
file; source: Wong, Theory of Ground Vehicles, terrain-value table, Wong's own
measurements — n, kc, kphi, c, phi; K = 0.012 m and the Wong–Reece a0, a1 and
rear-angle ratio are project defaults, see the file). The table gives single values, no
spread. **The spreads below are chosen for this example**, not taken from a source;
the four parameters are sampled independently by `roverfmu.sweep` (numpy
`default_rng(seed)`, inverse CDF, reproducible):

* cohesion c           normal, mean = nominal, sd = 30 % of nominal, truncated to [0, 10 c]
* friction angle phi   normal, mean = nominal, sd = 1.5°
* kphi                 lognormal, median = nominal, sd of ln = 0.25
* sinkage exponent n   normal, mean = nominal, sd = 0.05, truncated to [0.5, 1.2]

The other soil parameters stay at the nominal values; the
samples run as `soil.name = custom` with every `soil.*` set.

The runs are one `roverfmu.sweep` (the samples drawn by the sweep, seeded; "initialize
only": the rig's outputs right after initialization are its steady values) on a local
Dask cluster by default, `--scheduler tcp://…` on a running one, `--scheduler serial` in
this process. The nominal soil is evaluated once more directly with `roverfmu.Model`.
A sampled soil the FMU refuses is a row with status `error` and the FMU's message.
Writes `<out>/03_samples.parquet` (the sweep's table as `sw.run` wrote it, one row per
run: `run`, `status`, `message`, the fixed and sampled `soil.*`, `metric.dpw_slip1`),
`<out>/03_samples.csv` (the same rows plus `metric.stall_slope_deg`, computed here), `<out>/03_summary.csv` (nominal and percentiles) and
`<out>/03_monte_carlo_stall.png` (histogram with percentiles); each CSV's units in
`<csv>.meta.json`. All numbers are model
output over chosen input distributions.

**Stall slope over soil × load.** A second sweep (unless `--load-factors` is given
empty): every library soil × wheel loads of 0.5…2 times the MER mean wheel load, DP/W
at slip 1 and the stall slope, drawn as a map by `roverfmu.report.sweep_report`
(`<out>/03_stall_soil_load.parquet` as the sweep wrote it, `.csv` with the stall
column added, `.png`); a soil
that cannot carry a load is an `error` cell (hatched).

    python 03_monte_carlo_stall.py --out out/examples            # N = 300
    python 03_monte_carlo_stall.py --out /tmp/x -n 20 --load-factors 1 --scheduler serial   # quick
"""
from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pandas as pd

import roverfmu
from roverfmu import report
from roverfmu import sweep as sw
from _cli import parser, pyplot, save, write_csv
from _wheel import REFERENCE_SPEED, SLIP, mer_wheel, rig_point

REPO = Path(__file__).resolve().parents[3]
SOILS_TOML = REPO / "models" / "soils.toml"
NOMINAL_SOIL = "lete_sand"
#: The README's stall estimate for the MER-class rover on LETE sand (wheel rig, model output).
README_STALL_DEG = 15.7
#: Percentiles reported.
PERCENTILES = (5, 25, 50, 75, 95)
#: Map from the soils.toml keys to the FMU's custom-soil parameters (SI; phi in rad).
TOML_TO_FMU = {"n": "soil.n", "kc": "soil.kc", "kphi": "soil.kphi", "cohesion": "soil.cohesion",
               "friction_angle_deg": "soil.friction_angle", "shear_modulus": "soil.shear_modulus",
               "a0": "soil.a0", "a1": "soil.a1", "rear_angle_ratio": "soil.rear_angle_ratio"}
SAMPLED = ("soil.cohesion", "soil.friction_angle", "soil.kphi", "soil.n")
OUT = ["drawbar_pull_coefficient"]
NOMINAL_ROW = "nominal (LETE sand, models/soils.toml)"


def nominal_soil(key: str = NOMINAL_SOIL) -> tuple[dict[str, float], str]:
    """The library soil's parameters as the FMU's custom-soil values (SI), and its source."""
    entry = next(s for s in tomllib.loads(SOILS_TOML.read_text())["soil"] if s["key"] == key)
    values = {fmu: float(entry[toml]) for toml, fmu in TOML_TO_FMU.items()}
    values["soil.friction_angle"] = math.radians(values["soil.friction_angle"])
    return values, entry["source"]


def soil_distributions(nominal: dict[str, float]) -> dict[str, object]:
    """The sampled soil parameters and their CHOSEN distributions (module docstring)."""
    c, phi, kphi, n = (nominal[k] for k in SAMPLED)
    return {
        "soil.cohesion": sw.TruncNormal(mean=c, sd=0.30 * c, low=0.0, high=10.0 * c),
        "soil.friction_angle": sw.Normal(mean=phi, sd=math.radians(1.5)),
        "soil.kphi": sw.LogNormal(median=kphi, sigma=0.25),
        "soil.n": sw.TruncNormal(mean=n, sd=0.05, low=0.5, high=1.2),
    }


def monte_carlo_spec(nominal: dict[str, float], n: int, seed: int) -> sw.Spec:
    """The Monte Carlo as a sweep: n sampled soils, DP/W at slip 1, steady values."""
    wheel = mer_wheel()
    fixed = {"contact.model": "bekker_wong", "soil.name": "custom", **wheel.rig_parameters(),
             **{k: v for k, v in nominal.items() if k not in SAMPLED},
             SLIP: 1.0, REFERENCE_SPEED: wheel.reference_speed}
    return sw.Spec(fmu="wheel_rig", fixed=fixed,
                   samples=sw.Samples(n=n, seed=seed, method="random", dists=soil_distributions(nominal)),
                   stop_time=None, metrics={"dpw_slip1": sw.Final("drawbar_pull_coefficient")})


def stall_slope_deg(dpw_slip1: np.ndarray | float) -> np.ndarray | float:
    """theta_s = atan(DP/W at slip 1), degrees (scalar or array)."""
    return np.degrees(np.arctan(dpw_slip1))


def nominal_stall_deg(nominal: dict[str, float]) -> float:
    """One direct evaluation of the nominal soil (custom soil = the soils.toml values)."""
    wheel = mer_wheel()
    with roverfmu.Model("wheel_rig") as rig:
        parameters = {"contact.model": "bekker_wong", "soil.name": "custom", **wheel.rig_parameters(), **nominal}
        dpw = rig_point(rig, parameters, 1.0, wheel.reference_speed, OUT)["drawbar_pull_coefficient"]
    return float(stall_slope_deg(dpw))


def on_slope_stall_deg(nominal: dict[str, float], iterations: int = 6) -> float:
    """The nominal stall with the load a slope leaves on the wheel: theta solving
    tan(theta) = DP/N at N = W cos(theta) (W the mean wheel load), by fixed-point
    iteration from the level-ground value (contracts fast: DP/N changes little with N)."""
    wheel = mer_wheel()
    theta = 0.0
    with roverfmu.Model("wheel_rig") as rig:
        for _ in range(iterations):
            parameters = {"contact.model": "bekker_wong", "soil.name": "custom", **nominal,
                          **wheel.rig_parameters(), "rig.load": wheel.load * math.cos(theta)}
            dpn = rig_point(rig, parameters, 1.0, wheel.reference_speed, OUT)["drawbar_pull_coefficient"]
            theta = math.atan(dpn)
    return math.degrees(theta)


#: Wheel loads of the soil × load map, as multiples of the MER mean wheel load.
LOAD_FACTORS = (0.5, 0.75, 1.0, 1.5, 2.0)


def soil_load_spec(load_factors: tuple[float, ...]) -> sw.Spec:
    """Every library soil × wheel loads: DP/W at slip 1 (the stall-slope map)."""
    wheel = mer_wheel()
    loads = [round(f * wheel.load, 6) for f in load_factors]
    fixed = {"contact.model": "bekker_wong", "rig.radius": wheel.radius, "rig.width": wheel.width,
             SLIP: 1.0, REFERENCE_SPEED: wheel.reference_speed}
    return sw.Spec(fmu="wheel_rig", fixed=fixed,
                   grid={"soil.name": sw.AllItems(exclude=["custom"]), "rig.load": np.asarray(loads)},
                   stop_time=None, metrics={"dpw_slip1": sw.Final("drawbar_pull_coefficient")})


def summarise(table: pd.DataFrame, nominal_deg: float, on_slope_deg: float) -> pd.DataFrame:
    """Nominal value, mean, sd and percentiles of the stall slope over the ok runs."""
    ok = table.loc[table["status"] == "ok", "metric.stall_slope_deg"].to_numpy()
    deg = [(NOMINAL_ROW, nominal_deg), ("nominal, on-slope load W cos(theta)", on_slope_deg),
           ("mean", float(ok.mean())), ("sd", float(ok.std(ddof=1)) if ok.size > 1 else float("nan")),
           ("min", float(ok.min())), ("max", float(ok.max()))]
    deg += [(f"p{p}", float(np.percentile(ok, p))) for p in PERCENTILES]
    rows = [(name, value, "deg") for name, value in deg]
    rows += [("runs ok", ok.size, "1"), ("runs failed", int((table["status"] != "ok").sum()), "1")]
    summary = pd.DataFrame(rows, columns=["statistic", "value", "unit"])
    return summary


def plot(table: pd.DataFrame, summary: pd.DataFrame, path: Path) -> None:
    plt = pyplot()
    s = dict(zip(summary["statistic"], summary["value"]))
    nominal = s[NOMINAL_ROW]
    ok = table.loc[table["status"] == "ok", "metric.stall_slope_deg"]
    fig, ax = plt.subplots(figsize=(7.0, 4.5))
    ax.hist(ok, bins=max(10, int(np.sqrt(ok.size))), color="tab:blue", alpha=0.7,
            label=f"N = {ok.size} sampled soils")
    ax.axvline(nominal, color="k", lw=2, label=f"nominal LETE sand {nominal:.2f}°")
    ax.axvline(README_STALL_DEG, color="tab:red", ls=":", lw=2, label=f"README rig estimate {README_STALL_DEG}°")
    for p, ls in ((5, "--"), (50, "-"), (95, "--")):
        ax.axvline(s[f"p{p}"], color="tab:orange", ls=ls, lw=1.2, label=f"p{p} = {s[f'p{p}']:.1f}°")
    ax.set_xlabel("stall slope atan(DP/W at slip 1) [deg]")
    ax.set_ylabel("runs [1]")
    ax.set_title("MER wheel on LETE sand, chosen soil spreads (model output)")
    ax.legend(fontsize=8)
    save(fig, path)


def main(argv: list[str] | None = None) -> dict[str, object]:
    ap = parser(__doc__, sweep=True)
    ap.add_argument("-n", "--samples", type=int, default=300, help="number of Monte Carlo runs")
    ap.add_argument("--seed", type=int, default=13, help="seed of numpy's default_rng")
    ap.add_argument("--load-factors", type=float, nargs="*", default=list(LOAD_FACTORS),
                    help="wheel loads of the soil x load map, in MER mean wheel loads (none: no map)")
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    nominal, source = nominal_soil()
    nominal_deg = nominal_stall_deg(nominal)
    table = sw.run(monte_carlo_spec(nominal, args.samples, args.seed), out=args.out / "03_samples.parquet",
                   scheduler=args.scheduler, progress=not args.no_progress, overwrite=True)
    table["metric.stall_slope_deg"] = stall_slope_deg(table["metric.dpw_slip1"].to_numpy())
    table.attrs["units"] = {**table.attrs.get("units", {}), "metric.stall_slope_deg": "deg"}
    summary = summarise(table, nominal_deg, on_slope_stall_deg(nominal))
    paths = {"table": args.out / "03_samples.parquet", "samples": args.out / "03_samples.csv",
             "summary": args.out / "03_summary.csv", "png": args.out / "03_monte_carlo_stall.png"}
    write_csv(table, paths["samples"])
    write_csv(summary, paths["summary"])
    plot(table, summary, paths["png"])
    print(f"nominal soil: {NOMINAL_SOIL} ({source})")
    print(f"stall slope atan(DP/W at slip 1), MER wheel, model output over chosen spreads (N = {args.samples}):")
    print(summary.to_string(index=False, formatters={"value": lambda x: f"{x:.2f}" if x % 1 else f"{x:.0f}"}))
    result: dict[str, object] = {"nominal_deg": nominal_deg, "table_df": table, "summary_df": summary}
    if args.load_factors:
        paths.update(soil_load=args.out / "03_stall_soil_load.parquet", soil_load_csv=args.out / "03_stall_soil_load.csv",
                     soil_load_png=args.out / "03_stall_soil_load.png")
        grid = sw.run(soil_load_spec(tuple(args.load_factors)), out=paths["soil_load"], scheduler=args.scheduler,
                      progress=not args.no_progress, overwrite=True)
        grid["metric.stall_slope_deg"] = stall_slope_deg(grid["metric.dpw_slip1"].to_numpy())
        grid.attrs["units"] = {**grid.attrs.get("units", {}), "metric.stall_slope_deg": "deg"}
        write_csv(grid, paths["soil_load_csv"])
        report.sweep_report(grid, paths["soil_load_png"], x="rig.load", y="soil.name", metric="metric.stall_slope_deg",
                            title="stall slope atan(DP/W at slip 1), MER wheel, library soils (model output)")
        result["soil_load_df"] = grid
        stall = grid.pivot(index="soil.name", columns="rig.load", values="metric.stall_slope_deg")
        print("stall slope [deg] over soil x wheel load [N] (model output; NaN: the soil cannot carry the load):")
        print(stall.loc[list(dict.fromkeys(grid["soil.name"]))].to_string(float_format=lambda x: f"{x:.1f}"))
    print(f"wrote {', '.join(str(p) for p in paths.values())}")
    return {**paths, **result}


if __name__ == "__main__":
    main(sys.argv[1:])
