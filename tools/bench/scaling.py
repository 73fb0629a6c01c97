#!/usr/bin/env python3
"""Scaling of the rover FMU (issue 10, item 6), MER rover, Pacejka, flat
ground, 10 ms communication step, wheel-speed command 1 rad/s, every default
output written to CSV through `fmu-run`:

1. cost linear in simulated time: runs of 50, 100 and 200 s (10, 20 and 40 s
   before 17 Dec 2026: at today's speed a 10 s run is ~15 ms of stepping,
   short enough for a cold cache to show); the stepping wall time per
   simulated second (from fmu-run's "wall time:" line) should not grow with
   the length;
2. N instances on N processes: 1 and 2 fmu-run processes started together
   (each --batch-stop simulated seconds, default 600 s: about a second of
   stepping at this FMU's speed, so process start-up and initialization do
   not dominate as they did with the 20 s runs of earlier passes, ~40 ms of
   stepping); throughput = simulated seconds of all processes /
   wall time until the last one ends (measured here, process start and
   initialization included) and from the stepping times alone; on a 2-core
   machine the ratio should be ~2. The same with the CSV written to
   /dev/null (no page cache to fill), and with one output (chassis.x) to
   /dev/null (almost no CSV to format), and every output to a file with
   `--csv-writer inline` (the stepping thread formats the CSV, so one process
   keeps one core busy; the absolute throughput of 2 processes is printed
   for both writers). The CPU time of the processes
   (user + system, from getrusage of the children) over the batch wall time
   says how many cores one fmu-run keeps busy: its CSV writer thread formats
   beside the stepping thread, so one process already uses more than one
   core and, at the same CPU time per run, the 2-core ceiling for two is 2 / that. Peer, same repeats: a CPU-bound
   pure-Python loop (no memory traffic, no output, ~1 s) run as 1 and 2
   processes, the ratio this machine gives a workload that shares nothing (about 1.8-1.95 on the 2-core VM of 17 Dec
   2026: the second vCPU is not a full core's worth either);
3. memory per instance: a host process (fmpy) with 1, 2 and 8 instances of
   rover_mer instantiated and initialized; resident set size (psutil) after
   the library is loaded and after the instances are initialized; the
   increment per instance is the slope between 1 and 8.

Runs are interleaved and repeated; medians with min-max are printed.

usage: .venv/bin/python tools/bench/scaling.py [--repeats 5] [--runner PATH] [--fmu PATH]
"""
from __future__ import annotations

import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from runner_rtf import PHASES, ROOT, arguments, fmt


def command(runner: Path, fmu: Path, stop: float, out: Path, outputs: str | None = None,
            inline: bool = False) -> list[str]:
    return [str(runner), str(fmu), "--start", "0", "--stop", str(stop), "--step", "0.01",
            "--set", "contact.model=pacejka", "--set", "terrain.profile=flat",
            "--set", "motor.mode=speed", "--set", "cmd.speed.all=1", "--output", str(out)] + (
                ["--outputs", outputs] if outputs else []) + (["--csv-writer", "inline"] if inline else [])


def children_cpu() -> float:
    """User + system CPU seconds of every waited-for child so far."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def stepping_time(stderr: str) -> float:
    m = PHASES.search(stderr)
    if not m:
        raise SystemExit(f"no 'wall time:' line (a current fmu-run is needed):\n{stderr}")
    return float(m.group(3))


BUSY = "s = 0\nfor i in range(5_000_000):\n    s += i * i\n"


def busy_batch(n: int) -> float:
    """Wall time of n CPU-bound Python loops started together."""
    t0 = time.perf_counter()
    procs = [subprocess.Popen([sys.executable, "-c", BUSY]) for _ in range(n)]
    for p in procs:
        p.wait()
    return time.perf_counter() - t0


def run_batch(runner: Path, fmu: Path, stop: float, n: int, tmp: Path | None,
              outputs: str | None = None, inline: bool = False) -> tuple[float, list[float], float]:
    """n processes started together: (wall time of the batch, stepping times, CPU seconds of
    the processes). Each writes its CSV (every default output, or ``outputs``) to a fresh file
    in tmp (a file left by an earlier run is deleted first, untimed: truncating tens of MB of
    dirty page cache showed as a slower next run), or to /dev/null when tmp is None. ``inline``:
    `--csv-writer inline` (the stepping thread formats the CSV: one core per process)."""
    outs = [Path("/dev/null") if tmp is None else tmp / f"out{i}.csv" for i in range(n)]
    if tmp is not None:
        for o in outs:
            o.unlink(missing_ok=True)
    cpu0 = children_cpu()
    t0 = time.perf_counter()
    procs = [subprocess.Popen(command(runner, fmu, stop, outs[i], outputs, inline),
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for i in range(n)]
    errs = [p.communicate()[1] for p in procs]
    wall = time.perf_counter() - t0
    cpu = children_cpu() - cpu0
    for p, e in zip(procs, errs):
        if p.returncode != 0:
            raise SystemExit(f"fmu-run failed ({p.returncode}):\n{e}")
    return wall, [stepping_time(e) for e in errs], cpu


MEMORY_CHILD = r"""
import json, sys, psutil
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
path, n = sys.argv[1], int(sys.argv[2])
md = read_model_description(path)
d = extract(path)
proc = psutil.Process()
slaves = []
rss = {}
for i in range(n):
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                  instanceName=f"i{i}")
    s.instantiate()
    if i == 0:
        rss["loaded"] = proc.memory_info().rss
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    slaves.append(s)
rss["initialized"] = proc.memory_info().rss
print(json.dumps(rss))
"""


def memory(fmu: Path, n: int) -> dict:
    p = subprocess.run([sys.executable, "-c", MEMORY_CHILD, str(fmu), str(n)],
                       capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"memory probe failed:\n{p.stderr}")
    return json.loads(p.stdout.strip().splitlines()[-1])


def main() -> None:
    ap = arguments(__doc__)
    ap.add_argument("--fmu", type=Path, default=ROOT / "target" / "fmu" / "rover_mer.fmu")
    ap.add_argument("--batch-stop", type=float, default=600.0,
                    help="simulated seconds of each process in item 2 (default 600)")
    args = ap.parse_args()
    batch_stop = args.batch_stop
    lengths = [50.0, 100.0, 200.0]
    per_second: dict[float, list[float]] = {s: [] for s in lengths}
    batch: dict[int, list[tuple[float, list[float], float]]] = {1: [], 2: []}
    nullb: dict[int, list[tuple[float, list[float], float]]] = {1: [], 2: []}
    oneb: dict[int, list[tuple[float, list[float], float]]] = {1: [], 2: []}
    inlb: dict[int, list[tuple[float, list[float], float]]] = {1: [], 2: []}
    busy: dict[int, list[float]] = {1: [], 2: []}
    mem: dict[int, list[dict]] = {1: [], 2: [], 8: []}
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        for rep in range(args.repeats):
            for stop in lengths:
                _, (step,), _ = run_batch(args.runner, args.fmu, stop, 1, tmp)
                per_second[stop].append(step / stop)
            for n in (1, 2):
                batch[n].append(run_batch(args.runner, args.fmu, batch_stop, n, tmp))
                nullb[n].append(run_batch(args.runner, args.fmu, batch_stop, n, None))
                oneb[n].append(run_batch(args.runner, args.fmu, batch_stop, n, None, "chassis.x"))
                inlb[n].append(run_batch(args.runner, args.fmu, batch_stop, n, tmp, inline=True))
                busy[n].append(busy_batch(n))
            for n in mem:
                mem[n].append(memory(args.fmu, n))
            print(f"repeat {rep + 1}/{args.repeats} done", file=sys.stderr)

    print(f"MER rover, Pacejka, flat, 10 ms step, all default outputs to CSV; "
          f"median (min-max) of {args.repeats} interleaved repeats")
    print("\n1. Cost against simulated time (fmu-run stepping wall time per simulated second)")
    for stop in lengths:
        v = [x * 1e3 for x in per_second[stop]]
        print(f"   {stop:4.0f} s run: {fmt(v, '.2f')} ms per simulated s")
    ratio = [a / b for a, b in zip(per_second[200.0], per_second[50.0])]
    print(f"   200 s / 50 s cost per simulated second: {fmt(ratio, '.2f')} (1 = linear)")

    print(f"\n2. N processes at once, {batch_stop:.0f} s simulated each")
    thr_wall = {n: [n * batch_stop / w for w, _, _ in batch[n]] for n in batch}
    def stepping_throughput(steps: list[float]) -> float:
        return sum(batch_stop / s for s in steps)

    thr_step = {n: [stepping_throughput(steps) for _, steps, _ in batch[n]] for n in batch}
    for n in batch:
        print(f"   {n} process{'es' if n > 1 else ''}: {fmt(thr_wall[n], '.0f')} simulated s per wall s "
              f"(batch wall time); {fmt(thr_step[n], '.0f')} from the stepping times")
    r_wall = [b / a for a, b in zip(thr_wall[1], thr_wall[2])]
    r_step = [b / a for a, b in zip(thr_step[1], thr_step[2])]
    print(f"   throughput ratio 2 : 1 processes: {fmt(r_wall, '.2f')} (batch wall), "
          f"{fmt(r_step, '.2f')} (stepping); target ~2")
    def ratio_and_cores(runs: dict) -> tuple[list[float], list[float]]:
        """The 2 : 1 stepping-throughput ratios, and the cores one process kept busy."""
        ratios = [stepping_throughput(b) / stepping_throughput(a) for (_, a, _), (_, b, _) in zip(runs[1], runs[2])]
        return ratios, [cpu / wall for wall, _, cpu in runs[1]]

    for label, runs in (("every output to a file", batch), ("every output to /dev/null", nullb),
                        ("one output (chassis.x) to /dev/null", oneb),
                        ("every output to a file, --csv-writer inline", inlb)):
        ratios, cores = ratio_and_cores(runs)
        ceiling = [2 / c for c in cores]
        print(f"   {label}: throughput ratio {fmt(ratios, '.2f')} (stepping); one process keeps "
              f"{fmt(cores, '.2f')} cores busy, so at the same CPU time per run 2 cores give at most {fmt(ceiling, '.2f')}")
    thr_inl = {n: [stepping_throughput(steps) for _, steps, _ in inlb[n]] for n in inlb}
    print(f"   every output to a file, 2 processes: {fmt(thr_inl[2], '.0f')} simulated s per wall s with "
          f"--csv-writer inline, {fmt(thr_step[2], '.0f')} with the writer thread (stepping times; "
          f"1 process: {fmt(thr_inl[1], '.0f')} inline, {fmt(thr_step[1], '.0f')} threaded)")
    r_busy = [2 * a / b for a, b in zip(busy[1], busy[2])]
    print(f"   peer, a CPU-bound Python loop: 2 : 1 processes {fmt(r_busy, '.2f')} "
          f"(1 process {fmt(busy[1], '.2f')} s, 2 processes {fmt(busy[2], '.2f')} s)")

    print("\n3. Memory of a host process (fmpy) with N instances of rover_mer initialized (RSS)")
    for n in mem:
        ini = [m["initialized"] / 2**20 for m in mem[n]]
        print(f"   {n} instance{'s' if n > 1 else ' '}: {fmt(ini, '.1f')} MiB")
    loaded = [m["loaded"] / 2**20 for m in mem[1]]
    first = [(m["initialized"] - m["loaded"]) / 2**20 for m in mem[1]]
    slope = [(b["initialized"] - a["initialized"]) / 7 / 2**10 for a, b in zip(mem[1], mem[8])]
    print(f"   after loading the library and instantiating one: {fmt(loaded, '.1f')} MiB; "
          f"initializing it adds {fmt(first, '.2f')} MiB")
    print(f"   increment per further instance (8 vs 1, / 7): {fmt(slope, '.0f')} KiB")


if __name__ == "__main__":
    main()
