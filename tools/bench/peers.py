"""Shared helpers of the side-by-side benchmarks in tools/bench/ (issue 10):
run the rover FMU through a bare fmpy step loop or through the Rust runner
(fmu-run), run the MuJoCo rover of ``mujoco_rover.py``, and summarise
repeated timings (median, min-max). Timings are reported, never asserted.
"""
from __future__ import annotations

import math
import re
import statistics
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
FMU_DIR = ROOT / "target" / "fmu"
RUNNER = ROOT / "target" / "release" / "fmu-run"

#: The scenario of the side-by-side runs: 10 s from rest, every wheel
#: commanded at 2 rad/s (0.25 m/s at r = 0.125 m), 10 ms communication step.
STOP = 10.0
STEP = 0.01
WHEEL_SPEED = 2.0
#: terrain.profile items of the rover FMUs (crates/fmu-common terrain block).
PROFILE = {"flat": 1, "sinusoid": 6}
#: contact.model items.
CONTACT = {"coulomb": 1, "pacejka": 2, "yoshida": 3, "bekker_wong": 4}


@dataclass
class Run:
    """One timed run: simulated distance along x, initialization and
    stepping wall times [s]."""

    distance: float
    init: float
    stepping: float
    extra: dict = field(default_factory=dict)
    #: simulated seconds stepped
    simulated: float = STOP

    @property
    def rtf(self) -> float:
        return self.simulated / self.stepping


def machine() -> str:
    """One line on the machine and the peers' versions (the benchmarks run on
    a shared 2-core VM: say how loaded it was)."""
    import os
    import platform

    import fmpy

    try:
        import mujoco

        mj = mujoco.__version__
    except ImportError:
        mj = "-"
    cpu = "?"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    load = " ".join(f"{x:.1f}" for x in os.getloadavg())
    return (
        f"machine: {os.cpu_count()} CPUs, {cpu}; load average {load}; Python {platform.python_version()}, "
        f"fmpy {fmpy.__version__}, MuJoCo {mj}"
    )


def summary(xs: list[float], fmt: str = "{:.0f}") -> str:
    """median (min-max)."""
    return f"{fmt.format(statistics.median(xs))} ({fmt.format(min(xs))}-{fmt.format(max(xs))})"


class FmpyRover:
    """The rover FMU through fmpy's FMU2Slave, extracted once."""

    def __init__(self, fmu_id: str = "rover_mer"):
        from fmpy import extract, read_model_description

        self.path = FMU_DIR / f"{fmu_id}.fmu"
        if not self.path.exists():
            raise FileNotFoundError(
                f"{self.path} missing: cargo run --release -q -p fmu-bundler -- --no-win64 {fmu_id}"
            )
        self.md = read_model_description(str(self.path))
        self.dir = extract(str(self.path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}

    def slave(self, integers: dict[str, int], reals: dict[str, float] | None = None):
        """Instantiated, set up and initialized (timed by the caller)."""
        from fmpy.fmi2 import FMU2Slave

        s = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName="bench",
        )
        s.instantiate()
        for k, v in integers.items():
            s.setInteger([self.vr[k]], [int(v)])
        for k, v in (reals or {}).items():
            s.setReal([self.vr[k]], [float(v)])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        return s

    def run(
        self,
        contact: str,
        terrain: str,
        stop: float = STOP,
        outputs: tuple[str, ...] = ("chassis.x", "chassis.y", "chassis.z"),
        extra_integers: dict[str, int] | None = None,
        extra_reals: dict[str, float] | None = None,
        step: float = STEP,
    ) -> Run:
        """Step loop at the communication step ``step`` (10 ms): set
        cmd.speed.all, fmi2DoStep, read ``outputs``."""
        ints = {"contact.model": CONTACT[contact], "terrain.profile": PROFILE[terrain], "motor.mode": 2}
        ints.update(extra_integers or {})
        t0 = time.perf_counter()
        s = self.slave(ints, extra_reals)
        t1 = time.perf_counter()
        vrs = [self.vr[o] for o in outputs]
        u = [self.vr["cmd.speed.all"]]
        x0 = s.getReal([self.vr["chassis.x"]])[0]
        n = int(round(stop / step))
        t2 = time.perf_counter()
        for k in range(n):
            s.setReal(u, [WHEEL_SPEED])
            s.doStep(k * step, step)
            y = s.getReal(vrs)
        t3 = time.perf_counter()
        x1 = s.getReal([self.vr["chassis.x"]])[0]
        s.terminate()
        s.freeInstance()
        return Run(distance=x1 - x0, init=t1 - t0, stepping=t3 - t2, extra={"last": y}, simulated=n * step)


_RTF = re.compile(r"real-time factor\s*([0-9.eE+-]+|inf)")
# fmu-run's summary (issue 10 item 3): "real-time factor R (stepping; ...)" and
# "wall time: load L s, initialization I s, stepping S s, total T s"
_STEP_RTF = re.compile(r"real-time factor\s*([0-9.eE+-]+|inf)\s*\(stepping")
_INIT = re.compile(r"initiali[sz]ation\s*([0-9.eE+-]+)\s*s\b")
_STEPPING = re.compile(r"stepping\s*([0-9.eE+-]+)\s*s\b")


def runner(contact: str, terrain: str, stop: float = STOP, quiet: bool = False,
           extra_reals: dict[str, float] | None = None, step: float = STEP) -> Run:
    """The Rust runner (fmu-run) over the same scenario, recording chassis.x,
    at the communication step ``step`` (10 ms).
    Its printed summary (stderr) is parsed: the stepping real-time factor and
    the initialization time when it prints them (issue 10 item 3), else its
    whole-run real-time factor (initialization included)."""
    if not RUNNER.exists():
        raise FileNotFoundError(f"{RUNNER} missing: cargo build --release -p fmu-runner")
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "out.csv"
        cmd = [
            str(RUNNER),
            str(FMU_DIR / "rover_mer.fmu"),
            "--stop", str(stop), "--step", str(step),
            "--set", f"contact.model={CONTACT[contact]}",
            "--set", f"terrain.profile={PROFILE[terrain]}",
            "--set", "motor.mode=2",
            "--set", f"cmd.speed.all={WHEEL_SPEED}",
            *[a for k, v in (extra_reals or {}).items() for a in ("--set", f"{k}={v}")],
            "--outputs", "chassis.x",
            "--output", str(out),
        ] + (["--quiet"] if quiet else [])
        t0 = time.perf_counter()
        p = subprocess.run(cmd, capture_output=True, text=True)
        wall = time.perf_counter() - t0
        if p.returncode != 0:
            raise RuntimeError(f"fmu-run failed ({p.returncode}): {p.stderr}")
        rows = out.read_text().split()
        x0 = float(rows[1].split(",")[1])
        x1 = float(rows[-1].split(",")[1])
    text = p.stderr + p.stdout
    init = _INIT.search(text)
    init_s = float(init.group(1)) if init else float("nan")
    stepping = _STEPPING.search(text)
    m = _STEP_RTF.search(text)
    if stepping:
        stepping_s, kind = float(stepping.group(1)), "stepping"
    elif m:
        stepping_s, kind = stop / float(m.group(1)), "stepping"
    else:
        m = _RTF.search(text)
        if not m:
            raise RuntimeError(f"no real-time factor in fmu-run's output: {text!r}")
        stepping_s, kind = stop / float(m.group(1)), "whole run"
    return Run(distance=x1 - x0, init=init_s, stepping=stepping_s, extra={"kind": kind, "process_wall": wall, "text": text},
               simulated=stop)


def mujoco_run(
    terrain: str,
    timestep: float,
    batched: bool = True,
    stop: float = STOP,
    friction: float | None = None,
    hfield_dx: float = 0.01,
    interval: float = STEP,
) -> Run:
    """The MuJoCo rover: settle 1 s (untimed, the "initialization"), then
    ``stop`` seconds at the wheel-speed command. ``batched``: one
    ``mj_step(m, d, nstep)`` per communication interval ``interval`` (10 ms)
    reading the chassis position (the fair counterpart of an FMU step); else
    one Python ``mj_step`` call per time step. ``hfield_dx``: the sinusoid's
    height-field sample spacing along x."""
    import mujoco

    from mujoco_rover import Rover, Sinusoid

    t0 = time.perf_counter()
    r = Rover(terrain, timestep, friction=friction, sinusoid=Sinusoid(dx=hfield_dx))
    r.settle(1.0)
    t1 = time.perf_counter()
    m, d = r.model, r.data
    x0 = r.chassis_x()
    r.command(WHEEL_SPEED)
    n = int(round(stop / interval))
    # time steps per interval: a fixed nstep when h divides it, else as many
    # as keep MuJoCo's clock at or just past each communication point (4 ms
    # in 10 ms: 3, 2, 3, 2, ...)
    counts, t_mj = [], 0.0
    for k in range(n):
        c = max(0, math.ceil(((k + 1) * interval - t_mj) / timestep - 1e-9))
        counts.append(c)
        t_mj += c * timestep
    qa = r.chassis_qpos
    if batched:
        t2 = time.perf_counter()
        for c in counts:
            mujoco.mj_step(m, d, c)
            xyz = d.qpos[qa : qa + 3].copy()
        t3 = time.perf_counter()
    else:
        total = sum(counts)
        t2 = time.perf_counter()
        for _ in range(total):
            mujoco.mj_step(m, d)
        xyz = d.qpos[qa : qa + 3].copy()
        t3 = time.perf_counter()
    if abs(d.time - t_mj) > 1e-9 or t_mj < stop - 1e-9:
        raise RuntimeError(f"MuJoCo's clock {d.time} s, expected {t_mj} s")
    return Run(distance=float(xyz[0]) - x0, init=t1 - t0, stepping=t3 - t2, extra={"ncon": int(d.ncon)}, simulated=n * interval)
