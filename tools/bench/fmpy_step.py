#!/usr/bin/env python3
"""Cost of one communication step of a bundled FMU through fmpy
(FMU2Slave.setReal of one input + doStep + getReal of every Real output;
the input alternates so that every step does real work), median of repeated
timed batches; initialization (instantiate to exitInitializationMode) is
timed once and printed apart. Compare with `cargo bench -p fmu-bench` (the same step
through the Rust runner) to get fmpy's overhead per step.

usage: .venv/bin/python tools/bench/fmpy_step.py [fmu-identifier] [--steps N]
"""
from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("fmu", nargs="?", default="wheel_rig")
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--batches", type=int, default=7)
    ap.add_argument("--set-int", action="append", default=[], help="name=value Integer/Enumeration start value")
    ap.add_argument("--input", default="cmd.slip", help="Real input alternated between --values")
    ap.add_argument("--values", default="0.2,0.21")
    args = ap.parse_args()
    path = ROOT / "target" / "fmu" / f"{args.fmu}.fmu"
    md = read_model_description(str(path))
    d = extract(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    outs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    t_init = time.perf_counter()
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
    s.instantiate()
    for item in args.set_int:
        name, value = item.split("=")
        s.setInteger([vr[name]], [int(value)])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    t_init = time.perf_counter() - t_init
    h, t = 0.01, 0.0
    per_step = []
    u = [vr[args.input]]
    a, b = ([float(x)] for x in args.values.split(","))
    for _ in range(args.batches):
        t0 = time.perf_counter()
        for i in range(args.steps):
            s.setReal(u, a if i % 2 else b)
            s.doStep(t, h)
            t += h
            s.getReal(outs)
        per_step.append((time.perf_counter() - t0) / args.steps)
    med = statistics.median(per_step)
    print(f"fmpy {args.fmu} {' '.join(args.set_int)}: setReal + doStep + getReal({len(outs)} outputs) "
          f"median {med * 1e6:.2f} us/step over {args.batches} x {args.steps} steps "
          f"(min {min(per_step) * 1e6:.2f}, max {max(per_step) * 1e6:.2f}); real-time factor at h = 10 ms: {h / med:.0f}; "
          f"initialization (fmi2Instantiate .. fmi2ExitInitializationMode, untimed above) {t_init * 1e3:.1f} ms")
    s.terminate()
    s.freeInstance()


if __name__ == "__main__":
    main()
