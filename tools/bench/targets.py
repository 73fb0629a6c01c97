#!/usr/bin/env python3
"""Issue 10's targets in one table: "target | measured | peer | met".

Runs the quick variants of the side-by-side benchmarks in tools/bench/ (each
measures ours and the peer in the same run, interleaved, medians with
min-max) and parses what they print; or, with ``--from DIR``, parses the
tables ``tools/bench/all.sh`` kept in ``DIR`` (``out/bench``) without running
anything again. Nothing here times anything itself except the
initialization subset (fmi2ExitInitializationMode through fmpy, 12 of the
README's 36 cells). A benchmark, not a test: the figures depend on the
machine and its load (printed first and last).

    .venv/bin/python tools/bench/targets.py              # quick runs, ~6 min
    .venv/bin/python tools/bench/targets.py --from out/bench   # after all.sh

A benchmark that could not run (a missing FMU, MuJoCo not installed, a
failure) is listed as "not run" with the reason: never as met.
"""
from __future__ import annotations

import argparse
import os
import re
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
PY = sys.executable

#: name -> (command of the quick variant, the file all.sh writes)
RUNS = {
    "runner_rtf": ([PY, str(HERE / "runner_rtf.py"), "--repeats", "3"], "runner_rtf.txt"),
    "rover_vs_mujoco": ([PY, str(HERE / "rover_vs_mujoco.py"), "--repeats", "2"], "rover_vs_mujoco.txt"),
    "simulate_vs_loop": ([PY, str(HERE / "simulate_vs_loop.py"), "--repeats", "3"], "simulate_vs_loop.txt"),
    "wong_reece_vs_numpy": ([PY, str(HERE / "wong_reece_vs_numpy.py")], "wong_reece_vs_numpy.txt"),
    "wall_climb_vs_scipy": ([PY, str(HERE / "wall_climb_vs_scipy.py"), "--runs", "3"], "wall_climb_vs_scipy.txt"),
    "scaling": ([PY, str(HERE / "scaling.py"), "--repeats", "2"], "scaling.txt"),
    "step_split": (["cargo", "run", "--release", "--quiet", "-p", "fmu-bench", "--example", "step_split", "--",
                    "--steps", "500", "--repeats", "3"], "step_split.txt"),
}

Row = tuple[str, str, str, str]  # target, measured, peer, met


def run(name: str, source: Path | None, timeout: float) -> tuple[str, str]:
    """(stdout + stderr, '' or why it could not run)."""
    cmd, file = RUNS[name]
    if source is not None:
        p = source / file
        if not p.exists():
            return "", f"{p} missing"
        return p.read_text(), ""
    print(f"== {name}: {' '.join(cmd[1:])}", file=sys.stderr, flush=True)
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=ROOT)
    except subprocess.TimeoutExpired:
        return "", f"timed out after {timeout:.0f} s"
    text = p.stdout + p.stderr
    if p.returncode != 0:
        last = [line for line in text.splitlines() if line.strip()][-1:] or ["(no output)"]
        return text, f"exit {p.returncode}: {last[0][:160]}"
    return text, ""


def cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def runner_rows(text: str) -> list[Row]:
    pat = re.compile(r"^(mer|tohoku|ed4060)\s+(\w+)\s+(flat|bumpy)\s+([0-9.]+ \([0-9.]+-[0-9.]+\))\s+([0-9]+)x\s+(yes|no)")
    got: dict[tuple[str, str], list[tuple[str, str, str]]] = {}
    for line in text.splitlines():
        if m := pat.match(line.strip()):
            got.setdefault((m[1], m[2]), []).append((m[3], m[4], m[6]))
    rows = []
    for (rover, model), xs in got.items():
        target = "1000" if (rover, model) == ("mer", "pacejka") else "300"
        measured = "; ".join(f"{t} {v}" for t, v, _ in xs)
        met = "yes" if all(ok == "yes" for _, _, ok in xs) else "no"
        rows.append((f"runner: {rover} {model} ≥ {target}× (stepping RTF)", measured, "—", met))
    bw = [r for r in rows if "bekker_wong" in r[0]]
    if bw:
        met = [r[0].split()[1] for r in bw if r[3] == "yes"]
        verdict = "yes, every rover" if len(met) == len(bw) else (f"{', '.join(met)} only" if met else "no")
        rows.append(("runner: any rover on Bekker–Wong ≥ 300× (met per rover: both terrains)",
                     "; ".join(r[0].split()[1] + ": " + r[1] for r in bw), "—", verdict))
    return rows


def mujoco_rows(text: str) -> list[Row]:
    rows = []
    interval = own = None
    for line in text.splitlines():
        if re.match(r"\d+\. ", line):
            # a numbered table starts: only tables 5 and 6 are read here (7, the long run, is not a target)
            interval = own = None
        m = re.match(r"5\. at a ([0-9.]+) ms communication interval", line)
        if m:
            interval = m[1]
        m = re.match(r"6\. at a ([0-9.]+) ms communication interval, each side at its own largest step", line)
        if m:
            own = m[1]
        c = cells(line)
        if own and len(c) == 8 and re.match(r"(flat|sinusoid), \w+$", c[0]) and ">= 5" in c[6]:
            rows.append((
                f"rover ≥ 5× MuJoCo, {c[0]}, {own} ms communication interval, each at its largest step within 2 % "
                "(fmpy loop; runner)",
                f"{c[5]} (ours {c[1]} fmpy, {c[2]} runner, max_step {c[3]})",
                f"MuJoCo {c[4]}",
                "yes" if "NOT" not in c[6] and "met" in c[6] else "no",
            ))
        if interval and len(c) == 7 and re.match(r"(flat|sinusoid), \w+$", c[0]) and ">= 5" in c[5]:
            rows.append((
                f"rover ≥ 5× MuJoCo, {c[0]}, {interval} ms communication interval (fmpy loop; runner)",
                f"{c[4]} (ours {c[1]} fmpy, {c[2]} runner)",
                f"MuJoCo {c[3]}",
                "yes" if "NOT" not in c[5] and "met" in c[5] else "no",
            ))
        if len(c) >= 10 and re.match(r"(flat|sinusoid), \w+$", c[0]):
            rows.append((
                f"rover ≥ 5× MuJoCo, {c[0]} (fmpy loop; runner)",
                f"{c[6]} (ours {c[1]} fmpy, {c[2]} runner)",
                f"MuJoCo {c[5]}",
                "yes" if "NOT" not in c[7] and "met" in c[7] else "no",
            ))
    return rows


def simulate_rows(text: str) -> list[Row]:
    rows = []
    for line in text.splitlines():
        c = cells(line)
        if len(c) >= 8 and c[1] == "simulate_fmu (defaults)":
            ratio = float(c[5])
            rows.append((f"simulate_fmu within 1.3× of the bare step loop, {c[0]} (defaults)",
                         f"{ratio:.2f}× (total {c[3]} s)", "bare fmpy loop = 1", "yes" if ratio <= 1.3 else "no"))
    return rows


def wong_reece_rows(text: str) -> list[Row]:
    rows = []
    for line in text.splitlines():
        c = cells(line)
        if len(c) >= 4 and "target ≤" in c[0]:
            goal = float(re.search(r"≤ ([0-9.]+)", c[0])[1])
            ours = float(re.match(r"([0-9.]+)", c[1])[1])
            rows.append((f"Wong–Reece {c[0]}", f"{c[1]} µs", f"numpy {c[2]} µs ({c[3]})", "yes" if ours <= goal else "no"))
    return rows


def wall_climb_rows(text: str) -> list[Row]:
    m = re.search(r"speed ratio scipy / FMU: ([0-9.]+)x at rtol 1e-6 \(target >= ([0-9.]+)x", text)
    d = re.search(r"\|FMU - scipy\| = ([0-9.e+-]+) s", text)
    w = re.search(r"wall time: scipy ([^;]+);", text)
    if not m:
        return []
    ok = float(m[1]) >= float(m[2]) and d is not None and float(d[1]) <= 1e-3
    return [("wall climb ≥ 5× faster than scipy RK45 (rtol 1e-6), lift-off within 1 ms",
             f"{m[1]}× faster; |Δ lift-off| {d[1] if d else '?'} s", f"scipy {w[1] if w else '?'}", "yes" if ok else "no")]


def scaling_rows(text: str) -> list[Row]:
    rows = []
    if m := re.search(r"(?:200 s / 50 s|40 s / 10 s) cost per simulated second: ([0-9.]+) \(([0-9.]+)-([0-9.]+)\)", text):
        r = float(m[1])
        rows.append(("cost linear in simulated time (long / short run, per simulated s)", m[0].split(": ")[1], "linear = 1",
                     "yes" if 0.8 <= r <= 1.25 else "no"))
    if m := re.search(r"throughput ratio 2 : 1 processes: ([0-9.]+ \([0-9.]+-[0-9.]+\))", text):
        r = float(m[1].split()[0])
        peer = re.search(r"peer, a CPU-bound Python loop: 2 : 1 processes ([0-9.]+ \([0-9.]+-[0-9.]+\))", text)
        rows.append(("2 processes ≈ 2× the throughput of 1", m[1],
                     f"2 (a CPU-bound Python loop here: {peer[1]})" if peer else "2", "yes" if r >= 1.7 else "no"))
    if m := re.search(r"one output \(chassis\.x\) to /dev/null: throughput ratio ([0-9.]+ \([0-9.]+-[0-9.]+\)) "
                      r"\(stepping\); one process keeps ([0-9.]+ \([0-9.]+-[0-9.]+\)) cores busy", text):
        r = float(m[1].split()[0])
        rows.append(("2 processes ≈ 2× the throughput of 1, one output to /dev/null (almost no CSV thread)", m[1],
                     f"one process keeps {m[2]} cores busy", "yes" if r >= 1.7 else "no"))
    if m := re.search(r"every output to a file, --csv-writer inline: throughput ratio ([0-9.]+ \([0-9.]+-[0-9.]+\)) "
                      r"\(stepping\); one process keeps ([0-9.]+ \([0-9.]+-[0-9.]+\)) cores busy", text):
        r = float(m[1].split()[0])
        thr = re.search(r"2 processes: ([0-9.]+ \([0-9.]+-[0-9.]+\)) simulated s per wall s with --csv-writer inline, "
                        r"([0-9.]+ \([0-9.]+-[0-9.]+\)) with the writer thread", text)
        rows.append(("2 processes ≈ 2× the throughput of 1, every output to a file, `--csv-writer inline` (one core per run)",
                     f"{m[1]}; one process keeps {m[2]} cores busy",
                     f"2 processes: {thr[1]} simulated s per s inline, {thr[2]} with the writer thread" if thr else "—",
                     "yes" if r >= 1.7 else "no"))
    if m := re.search(r"increment per further instance \(8 vs 1, / 7\): ([0-9.]+ \([0-9.]+-[0-9.]+\)) KiB", text):
        rows.append(("memory per instance reported", f"{m[1]} KiB per further rover_mer instance", "—", "yes"))
    return rows


def step_split_rows(text: str) -> list[Row]:
    parts = {}
    for line in text.splitlines():
        c = cells(line)
        if len(c) == 3 and re.match(r"[0-9.]+ \(", c[1]):
            parts[c[0].split(" (")[0]] = c[1]
    if "total" not in parts:
        return []
    total = float(parts["total"].split()[0])
    measured = (f"{parts['total']} µs per step: physics {parts.get('physics', '?')}, outputs {parts.get('outputs', '?')}, "
                f"FMI layer {parts.get('FMI layer', '?')}, get {parts.get('FMU get', '?')}, CSV {parts.get('CSV row', '?')}")
    return [("1000× through the runner = 10 µs per 10 ms step in total (rover_mer Pacejka flat, step_split)",
             measured, "—", "yes" if total <= 10.0 else "no")]


def initialization_rows(repeats: int) -> list[Row]:
    """fmi2ExitInitializationMode through fmpy: 3 rovers x Pacejka, Bekker-Wong
    x flat, sinusoid (12 of the README's 36 cells), interleaved; the largest
    cell median against the 5 ms target."""
    from fmpy import extract, instantiate_fmu, read_model_description

    cases = []
    for rover in ["mer", "tohoku", "ed4060"]:
        path = ROOT / "target" / "fmu" / f"rover_{rover}.fmu"
        if not path.exists():
            return [("fmi2ExitInitializationMode ≤ 5 ms", "not run", "—", f"not run: {path} missing")]
        d = extract(str(path))
        md = read_model_description(d, validate=False)
        vr = {v.name: v.valueReference for v in md.modelVariables}
        for contact, item in [("pacejka", 2), ("bekker_wong", 4)]:
            for terrain, profile in [("flat", 1), ("sinusoid", 6)]:
                cases.append((rover, contact, terrain, d, md, vr, item, profile))
    times: dict[tuple, list[float]] = {}
    for _ in range(repeats):
        for rover, contact, terrain, d, md, vr, item, profile in cases:
            f = instantiate_fmu(d, md)
            f.setInteger([vr["contact.model"], vr["terrain.profile"]], [item, profile])
            f.setupExperiment(startTime=0.0)
            f.enterInitializationMode()
            t0 = time.perf_counter()
            f.exitInitializationMode()
            times.setdefault((rover, contact, terrain), []).append((time.perf_counter() - t0) * 1e3)
            f.terminate()
            f.freeInstance()
    med = {k: statistics.median(v) for k, v in times.items()}
    worst = max(med, key=med.get)
    over = [k for k, v in med.items() if v > 5.0]
    return [("fmi2ExitInitializationMode ≤ 5 ms (12 of 36 cells: 3 rovers × pacejka, bekker_wong × flat, sinusoid)",
             f"worst cell {med[worst]:.1f} ms ({'/'.join(worst)}); {len(med) - len(over)} of {len(med)} cells ≤ 5 ms",
             "the former dynamic settling: 20–320 ms rigid, 0.3–3 s soil (README)", "yes" if not over else "no")]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--from", dest="source", type=Path, help="parse all.sh's tables in this directory instead of running")
    ap.add_argument("--skip", default="", help="comma-separated benchmarks to leave out (" + ", ".join(RUNS) + ")")
    ap.add_argument("--timeout", type=float, default=900.0, help="per benchmark, s")
    args = ap.parse_args()
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    started = time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime())
    parsers = {
        "runner_rtf": runner_rows, "rover_vs_mujoco": mujoco_rows, "simulate_vs_loop": simulate_rows,
        "wong_reece_vs_numpy": wong_reece_rows, "wall_climb_vs_scipy": wall_climb_rows, "scaling": scaling_rows, "step_split": step_split_rows,
    }
    skip = {s for s in args.skip.split(",") if s}
    rows: list[Row] = []
    for name, parse in parsers.items():
        if name in skip:
            rows.append((name, "skipped (--skip)", "—", "not run"))
            continue
        text, why = run(name, args.source, args.timeout)
        got = parse(text) if text else []
        if why or not got:
            rows.append((name, f"not run: {why or 'nothing to parse in its output'}", "—", "not run"))
        rows.extend(got)
    if "initialization" not in skip:
        try:
            rows.extend(initialization_rows(3))
        except Exception as e:  # a missing FMU or fmpy: reported, not met
            rows.append(("fmi2ExitInitializationMode ≤ 5 ms", f"not run: {e}", "—", "not run"))
    rows.append(("runner prints the stepping RTF with initialization apart",
                 "yes (fmu-run's summary lines, parsed by runner_rtf.py)" if any(r[0].startswith("runner:") for r in rows)
                 else "not run", "—", "yes" if any(r[0].startswith("runner:") for r in rows) else "not run"))
    print(f"# issue 10 targets, {started}, load average at the start {load}, {os.cpu_count()} cores "
          f"({'parsed from ' + str(args.source) if args.source else 'quick variants run now'}); "
          "model output of the benchmarks, medians (min-max); the machine is shared: read the ratios")
    print("| target | measured | peer, same run | met |")
    print("|---|---|---|---|")
    for r in rows:
        print("| " + " | ".join(r) + " |")
    met = sum(r[3] == "yes" for r in rows)
    print(f"{met} of {len(rows)} rows met; load average at the end "
          + " ".join(f"{x:.1f}" for x in os.getloadavg()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
