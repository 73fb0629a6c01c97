#!/usr/bin/env python3
"""Wall time of fmi2ExitInitializationMode (the rover's static solve,
rover::equilibrium) of every rover FMU on every contact model and terrain:
the README "Initialization" table, with issue 10's target (<= 5 ms) beside it.

Cells: rover_mer, rover_tohoku, rover_ed4060 x coulomb, pacejka, yoshida,
bekker_wong (on the FMU's default soil) x flat, sinusoid (2 cm amplitude,
1.5 m wavelength), split (the same sinusoid under the left wheels only) and
slope (10 deg). Each repeat instantiates a fresh instance, sets the start
values, enters initialization and times exitInitializationMode alone
(time.perf_counter); the repeats of all cells are interleaved (repeat k of
every cell before repeat k+1 of any), so machine load shifts all cells alike.
Prints the median and min-max over the repeats, ms, and the load average.
Speed is measured here, never asserted in a test.

usage: .venv/bin/python tools/bench/init_table.py [--repeats 5] [--fmu-dir DIR]
       [--rovers rover_mer,...] [--contacts bekker_wong,...]
"""
from __future__ import annotations

import argparse
import os
import statistics
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[2]
ROVERS = ["rover_mer", "rover_tohoku", "rover_ed4060"]
CONTACTS = {"coulomb": 1, "pacejka": 2, "yoshida": 3, "bekker_wong": 4}
SINUSOID = {"terrain.profile": 6, "terrain.amplitude": 0.02, "terrain.wavelength": 1.5}
TERRAINS: dict[str, dict[str, float]] = {
    "flat": {},
    "sinusoid": SINUSOID,
    "split": {**SINUSOID, "terrain.side": 2},
    "slope": {"terrain.profile": 2, "terrain.angle": 0.17453292519943295},
}
TARGET_MS = 5.0


def fmu_dir(arg: str | None) -> Path:
    if arg:
        return Path(arg)
    if os.environ.get("CARGO_TARGET_DIR"):
        return Path(os.environ["CARGO_TARGET_DIR"]) / "fmu"
    return ROOT / "target" / "fmu"


class Rover:
    """One rover FMU, read and unzipped once."""

    def __init__(self, path: Path) -> None:
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.vars = {v.name: v for v in self.md.modelVariables}

    def init_ms(self, values: dict[str, float]) -> float:
        s = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                      modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="init")
        s.instantiate()
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        for name, value in values.items():
            v = self.vars[name]
            if v.type == "Integer":
                s.setInteger([v.valueReference], [int(value)])
            else:
                s.setReal([v.valueReference], [float(value)])
        t0 = time.perf_counter()
        s.exitInitializationMode()
        dt = time.perf_counter() - t0
        s.terminate()
        s.freeInstance()
        return dt * 1e3


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--fmu-dir", default=None, help="directory of the bundled FMUs")
    ap.add_argument("--rovers", default=",".join(ROVERS))
    ap.add_argument("--contacts", default=",".join(CONTACTS))
    args = ap.parse_args()
    d = fmu_dir(args.fmu_dir)
    rovers = {name: Rover(d / f"{name}.fmu") for name in args.rovers.split(",")}
    cells = [(r, c, t) for r in rovers for c in args.contacts.split(",") for t in TERRAINS]
    times: dict[tuple[str, str, str], list[float]] = {cell: [] for cell in cells}
    load0 = os.getloadavg()[0]
    for cell in cells:  # warm-up: first call loads the library
        r, c, t = cell
        rovers[r].init_ms({"contact.model": CONTACTS[c], **TERRAINS[t]})
    for _ in range(args.repeats):
        for cell in cells:
            r, c, t = cell
            times[cell].append(rovers[r].init_ms({"contact.model": CONTACTS[c], **TERRAINS[t]}))
    load1 = os.getloadavg()[0]
    print(f"fmi2ExitInitializationMode, ms: median (min-max) of {args.repeats} interleaved repeats; "
          f"FMUs from {d}; load average {load0:.1f} -> {load1:.1f} on {os.cpu_count()} cores")
    print(f"target: <= {TARGET_MS} ms in every cell\n")
    print("| rover | contact | " + " | ".join(TERRAINS) + " |")
    print("|---|---|" + "---|" * len(TERRAINS))
    worst = 0.0
    for r in rovers:
        for c in args.contacts.split(","):
            row = []
            for t in TERRAINS:
                v = times[(r, c, t)]
                med = statistics.median(v)
                worst = max(worst, med)
                row.append(f"{med:.2f} ({min(v):.2f}–{max(v):.2f})")
            print(f"| {r} | {c} | " + " | ".join(row) + " |")
    print(f"\nworst median {worst:.2f} ms (target {TARGET_MS} ms): "
          f"{'met' if worst <= TARGET_MS else 'NOT met'}")


if __name__ == "__main__":
    main()
