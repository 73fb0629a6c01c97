#!/usr/bin/env python3
"""fmpy.simulate_fmu against a bare fmpy step loop on a 10 s rover_mer run
(issue 10, target 3: simulate_fmu within 1.3x of the bare step loop).

Cases, each 10 s at a 10 ms step from rest with cmd.speed.all = 2 rad/s
given as a start value (simulate_fmu's start_values; the loop sets it the
same way, once, before initialization), flat ground, Pacejka and
Bekker-Wong (the FMU's default soil):

* ``loop``: FMU2Slave on a directory extracted once (untimed): instantiate,
  set the start values, setupExperiment, enter/exit initialization (timed as
  "init"), then doStep + read every output simulate_fmu records by default
  (all Real and Boolean outputs, appended to a list) per step ("stepping").
* ``simulate_fmu``: fmpy.simulate_fmu(path, stop_time=10, output_interval=
  0.01, start_values=...) with its defaults (validate=True: schema check of
  modelDescription.xml; unzips the FMU to a temporary directory, records
  every output, builds the result array, deletes the directory).
* ``simulate_fmu, pre-extracted``: the same on the directory extracted once,
  with the parsed model description and validate=False.
* ``... + output=[3 outputs]``: recording chassis.x/y/z only.

"init" of the simulate_fmu cases is the wall time until the first
step_finished callback (instantiation, start values, initialization, the
first 10 ms step); for the default case no callback is given (total only).
Runs interleaved, --repeats times; medians with min-max.

With ``--before-dir DIR`` (an older build's FMU directory, e.g. one made before a change) it
instead alternates the two rover_mer.fmu, each repeat running the bare loop then simulate_fmu with
its defaults on each, and prints the ratio before and after side by side (the interleaved
before/after of the README).

usage: .venv/bin/python tools/bench/simulate_vs_loop.py [--repeats 5] [--fmu-dir DIR] [--before-dir DIR]
"""
from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import peers  # noqa: E402

CONTACTS = ["pacejka", "bekker_wong"]
FEW = ["chassis.x", "chassis.y", "chassis.z"]


def loop(fmu: peers.FmpyRover, contact: str) -> tuple[float, float, float]:
    """(init, stepping, final chassis.x)."""
    md = fmu.md
    reals = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    bools = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Boolean"]
    ix = reals.index(fmu.vr["chassis.x"])
    t0 = time.perf_counter()
    s = fmu.slave(
        {"contact.model": peers.CONTACT[contact], "terrain.profile": 1, "motor.mode": 2},
        {"cmd.speed.all": peers.WHEEL_SPEED},
    )
    t1 = time.perf_counter()
    rows = [(0.0, s.getReal(reals), s.getBoolean(bools))]
    n = int(round(peers.STOP / peers.STEP))
    for k in range(n):
        s.doStep(k * peers.STEP, peers.STEP)
        rows.append(((k + 1) * peers.STEP, s.getReal(reals), s.getBoolean(bools)))
    t2 = time.perf_counter()
    s.terminate()
    s.freeInstance()
    return t1 - t0, t2 - t1, rows[-1][1][ix]


def simulate(fmu: peers.FmpyRover, contact: str, mode: str) -> tuple[float, float, float]:
    """(init or nan, total, final chassis.x)."""
    from fmpy import simulate_fmu

    start = {
        "contact.model": peers.CONTACT[contact],
        "terrain.profile": 1,
        "motor.mode": 2,
        "cmd.speed.all": peers.WHEEL_SPEED,
    }
    first = []
    kw = dict(stop_time=peers.STOP, output_interval=peers.STEP, start_values=start)
    if mode == "default":
        t0 = time.perf_counter()
        res = simulate_fmu(str(fmu.path), **kw)
    else:
        kw.update(validate=False, model_description=fmu.md)
        if mode == "few":
            kw["output"] = FEW

        def step_finished(t, recorder):
            if not first:
                first.append(time.perf_counter())
            return True

        t0 = time.perf_counter()
        res = simulate_fmu(fmu.dir, step_finished=step_finished, **kw)
    t1 = time.perf_counter()
    init = first[0] - t0 if first else float("nan")
    if len(res) != int(round(peers.STOP / peers.STEP)) + 1:
        raise RuntimeError(f"simulate_fmu recorded {len(res)} rows")
    return init, t1 - t0, float(res["chassis.x"][-1])


def breakdown(fmu: peers.FmpyRover, repeats: int) -> None:
    """Where simulate_fmu's extra time goes, each part timed apart (median of
    ``repeats``): per call, reading (and schema-validating) the model
    description, unzipping to a temporary directory and deleting it, building
    the result array; per step, fmpy's Recorder.sample against the loop's
    getReal + getBoolean of every output, and against the FMU's fmi2GetReal of
    the Real outputs called through raw ctypes."""
    import ctypes
    import shutil

    from fmpy import extract, read_model_description
    from fmpy.simulation import Recorder

    def med(fn, n=1):
        xs = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            xs.append((time.perf_counter() - t0) / n)
        return statistics.median(xs)

    path = str(fmu.path)
    print("where simulate_fmu's time goes (each part timed apart):")
    print(f"  read_model_description, validate=True:  {med(lambda: read_model_description(path, validate=True)) * 1e3:.1f} ms")
    print(f"  read_model_description, validate=False: {med(lambda: read_model_description(path, validate=False)) * 1e3:.1f} ms")
    print(f"  extract to a temporary directory + delete it: {med(lambda: shutil.rmtree(extract(path))) * 1e3:.1f} ms")
    s = fmu.slave({"contact.model": peers.CONTACT["pacejka"], "terrain.profile": 1, "motor.mode": 2})
    s.doStep(0.0, peers.STEP)
    md = fmu.md
    reals = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    bools = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Boolean"]
    n = 1000
    rec = Recorder(fmu=s, modelDescription=md, variableNames=None, interval=peers.STEP)
    per = med(lambda: rec.sample(0.0, force=True), n)
    rec.rows = rec.rows[: n + 1]
    print(f"  Recorder.sample (every output): {per * 1e6:.0f} us/step; Recorder.result() of {len(rec.rows)} rows: {med(rec.result) * 1e3:.1f} ms")
    print(f"  the loop's getReal({len(reals)}) + getBoolean({len(bools)}): {med(lambda: (s.getReal(reals), s.getBoolean(bools)), n) * 1e6:.0f} us/step")
    print(f"  fmpy getReal of 3 outputs: {med(lambda: s.getReal(reals[:3]), n) * 1e6:.0f} us/step")
    vr = (ctypes.c_uint * len(reals))(*reals)
    val = (ctypes.c_double * len(reals))()
    raw = s.dll.fmi2GetReal
    print(f"  the FMU's fmi2GetReal({len(reals)}) through raw ctypes: {med(lambda: raw(s.component, vr, len(reals), val), n) * 1e6:.0f} us/step")
    s.terminate()
    s.freeInstance()


def before_after(before: Path, after: Path, repeats: int) -> None:
    """simulate_fmu (defaults) / bare loop stepping for two builds, interleaved."""
    fmus = {}
    for name, d in [("before", before), ("after", after)]:
        peers.FMU_DIR = d
        fmus[name] = peers.FmpyRover("rover_mer")
    res: dict[tuple, list[float]] = {}
    for r in range(repeats):
        for name in (["before", "after"] if r % 2 == 0 else ["after", "before"]):
            for c in CONTACTS:
                res.setdefault((name, c, "loop"), []).append(loop(fmus[name], c)[1])
                res.setdefault((name, c, "sim"), []).append(simulate(fmus[name], c, "default")[1])
        print(f"repeat {r + 1}/{repeats} done", flush=True)
    print(f"simulate_fmu (defaults) against the bare loop's stepping, {before} vs {after}, "
          f"{repeats} interleaved repeats, median (min-max)")
    print("| contact | build | loop stepping [s] | simulate_fmu [s] | ratio of medians | per-repeat ratio |")
    print("|---|---|---|---|---|---|")
    for c in CONTACTS:
        for name in ["before", "after"]:
            lp, sm = res[(name, c, "loop")], res[(name, c, "sim")]
            per = [s_ / l_ for s_, l_ in zip(sm, lp)]
            print(f"| {c} | {name} | {peers.summary(lp, '{:.3f}')} | {peers.summary(sm, '{:.3f}')} "
                  f"| {statistics.median(sm) / statistics.median(lp):.2f} | {peers.summary(per, '{:.2f}')} |")


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--fmu-dir", type=Path, default=peers.FMU_DIR,
                    help="where rover_mer.fmu is (default target/fmu), e.g. an older build to compare")
    ap.add_argument("--before-dir", type=Path,
                    help="an older build's FMU directory: print simulate_fmu's ratio before and after, interleaved")
    args = ap.parse_args()
    if args.before_dir:
        print(peers.machine())
        before_after(args.before_dir, args.fmu_dir, args.repeats)
        print("at the end: " + peers.machine())
        return 0
    peers.FMU_DIR = args.fmu_dir
    print(peers.machine())
    print(f"FMU: {args.fmu_dir / 'rover_mer.fmu'}")
    fmu = peers.FmpyRover("rover_mer")
    modes = ["default", "extracted", "few"]
    names = {
        "default": "simulate_fmu (defaults)",
        "extracted": "simulate_fmu, pre-extracted, validate=False",
        "few": "simulate_fmu, pre-extracted, validate=False, output=3",
    }
    cases = [(c, m) for c in CONTACTS for m in ["loop"] + modes]
    res: dict[tuple, list] = {k: [] for k in cases}
    for r in range(args.repeats):
        for i in range(len(cases)):
            c, m = cases[(i + r) % len(cases)]
            res[(c, m)].append(loop(fmu, c) if m == "loop" else simulate(fmu, c, m))
        print(f"repeat {r + 1}/{args.repeats} done", flush=True)
    print()
    print(f"10 s rover_mer run, 10 ms step, flat ground; wall times median (min-max) of {args.repeats}")
    print("| contact | case | init [ms] | total [s] | RTF (total) | total / loop stepping | total / loop total | chassis.x at 10 s |")
    print("|---|---|---|---|---|---|---|---|")
    worst = 0.0
    for c in CONTACTS:
        lp = res[(c, "loop")]
        stepping = statistics.median(x[1] for x in lp)
        loop_total = statistics.median(x[0] + x[1] for x in lp)
        x_ref = lp[0][2]
        print(
            f"| {c} | bare fmpy step loop (all outputs) | {peers.summary([x[0] * 1e3 for x in lp])} "
            f"| {peers.summary([x[0] + x[1] for x in lp], '{:.3f}')} (stepping {peers.summary([x[1] for x in lp], '{:.3f}')}) "
            f"| {peers.STOP / loop_total:.0f} (stepping {peers.STOP / stepping:.0f}) | 1 | 1 | {x_ref:.4f} |"
        )
        for m in modes:
            xs = res[(c, m)]
            tot = statistics.median(x[1] for x in xs)
            init = [x[0] * 1e3 for x in xs if x[0] == x[0]]
            for x in xs:
                if abs(x[2] - x_ref) > 1e-9 * max(1.0, abs(x_ref)):
                    print(f"FAIL: {c} {m}: chassis.x {x[2]} differs from the loop's {x_ref}", file=sys.stderr)
                    return 1
            ratio = tot / stepping
            if m == "default":
                worst = max(worst, ratio)
            print(
                f"| {c} | {names[m]} | {peers.summary(init) if init else '-'} "
                f"| {peers.summary([x[1] for x in xs], '{:.3f}')} | {peers.STOP / tot:.0f} "
                f"| {ratio:.2f} | {tot / loop_total:.2f} | {xs[0][2]:.4f} |"
            )
    breakdown(fmu, args.repeats)
    print(f"target: simulate_fmu within 1.3x of the bare step loop; worst default-case ratio to the loop's stepping: {worst:.2f}")
    print("at the end: " + peers.machine())
    return 0


if __name__ == "__main__":
    sys.exit(main())
