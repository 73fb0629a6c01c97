"""Helpers shared by the demo scenarios: locating the bundled FMUs, input
tables, CSV and PNG output, and the @scenario registry."""
from __future__ import annotations

import csv
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"
SCENARIOS = {}


def scenario(fn):
    SCENARIOS[fn.__name__] = fn
    return fn


def fmu(name: str) -> str:
    p = FMU_DIR / f"{name}.fmu"
    if not p.exists():
        sys.exit(f"{p} is missing: run `cargo run --release -p fmu-bundler -- --all` first")
    return str(p)


def write_csv(path: Path, header: list[str], rows) -> None:
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        w.writerows(rows)
    print(f"  wrote {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")


def save(fig, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    print(f"  wrote {path.relative_to(ROOT) if path.is_relative_to(ROOT) else path}")


def input_table(path: str, times, **signals):
    """An fmpy input table holding every Real input of the FMU: the given
    signals (name with '.' written as '__'), the others at their start value."""
    from fmpy import read_model_description

    md = read_model_description(path)
    ins = [v for v in md.modelVariables if v.causality == "input" and v.type == "Real"]
    table = np.zeros(len(times), dtype=[("time", np.float64)] + [(v.name, np.float64) for v in ins])
    table["time"] = times
    given = {k.replace("__", "."): v for k, v in signals.items()}
    for v in ins:
        table[v.name] = given.pop(v.name, float(v.start))
    if given:
        raise KeyError(f"not inputs of {path}: {sorted(given)}")
    return table


