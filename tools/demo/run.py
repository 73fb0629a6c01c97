#!/usr/bin/env python3
"""The demo: drives the bundled FMUs through fmpy and writes CSV results and
PNG plots to an output directory (default out/).

Scenarios live in tools/demo/scenario_*.py, each a function registered with
@scenario; run one with --only NAME. Nothing here computes physics: every
number comes out of the FMUs.
"""
from __future__ import annotations

import argparse
import importlib
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from common import ROOT, SCENARIOS  # noqa: E402

for module in sorted(HERE.glob("scenario_*.py")):
    importlib.import_module(module.stem)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--out", default="out", help="output directory (created)")
    ap.add_argument("--only", choices=sorted(SCENARIOS), action="append", help="run only this scenario (repeatable)")
    args = ap.parse_args()
    out = Path(args.out)
    if not out.is_absolute():
        out = ROOT / out
    out.mkdir(parents=True, exist_ok=True)
    names = args.only or list(SCENARIOS)
    for i, name in enumerate(names, 1):
        print(f"[{i}/{len(names)}] {name}: {SCENARIOS[name].__doc__.strip().splitlines()[0]}")
        t0 = time.perf_counter()
        SCENARIOS[name](out)
        print(f"  done in {time.perf_counter() - t0:.1f} s")


if __name__ == "__main__":
    main()
