"""Seed 000's double-PID position and velocity controller, closed around a
rover FMU in co-simulation (the controller in Python, the rover an FMU
stepped at the communication step).

Control law (seed 000, "Control law"):
  e   = x_ref - x,                       u = Kp1 e + Ki1 int(e) + Kd1 de/dt
  eps = v_ref - v + u,                   T = Kp2 eps + Ki2 int(eps) + Kd2 deps/dt
T is the traction force asked of the ground; the rover gets it as equal
motor torques tau = T r / 6 on its six wheels (torque mode), which the FMU
clips at its torque limit.
"""
from __future__ import annotations

import shutil
import tempfile
from dataclasses import dataclass, field

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


@dataclass
class PID:
    kp: float
    ki: float
    kd: float
    integral: float = 0.0
    last: float | None = None

    def __call__(self, error: float, h: float) -> float:
        self.integral += error * h
        derivative = 0.0 if self.last is None else (error - self.last) / h
        self.last = error
        return self.kp * error + self.ki * self.integral + self.kd * derivative


@dataclass
class DoublePID:
    position: PID = field(default_factory=lambda: PID(1.0, 0.05, 0.0))
    velocity: PID = field(default_factory=lambda: PID(400.0, 100.0, 0.0))

    def traction(self, x_ref: float, v_ref: float, x: float, v: float, h: float) -> float:
        u = self.position(x_ref - x, h)
        return self.velocity(v_ref - v + u, h)


def trapezoid(t: np.ndarray, distance: float, v_max: float, accel: float):
    """Position and velocity references of a trapezoidal move."""
    t_acc = v_max / accel
    d_acc = 0.5 * accel * t_acc**2
    if 2 * d_acc > distance:
        t_acc = (distance / accel) ** 0.5
        v_max, d_acc = accel * t_acc, distance / 2
    t_cruise = (distance - 2 * d_acc) / v_max
    t_end = 2 * t_acc + t_cruise
    x = np.where(t < t_acc, 0.5 * accel * t**2,
        np.where(t < t_acc + t_cruise, d_acc + v_max * (t - t_acc),
        np.where(t < t_end, distance - 0.5 * accel * (t_end - t) ** 2, distance)))
    v = np.where(t < t_acc, accel * t, np.where(t < t_acc + t_cruise, v_max, np.where(t < t_end, accel * (t_end - t), 0.0)))
    return x, v


def run(fmu_path: str, t_end: float = 30.0, h: float = 0.01, distance: float = 5.0, v_max: float = 0.3,
        accel: float = 0.2, start_values: dict | None = None, controller: DoublePID | None = None):
    """Closed-loop run; returns arrays t, x_ref, v_ref, x, v, traction."""
    md = read_model_description(fmu_path)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    d = extract(fmu_path, unzipdir=tempfile.mkdtemp(prefix="pid-"))
    s = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier, instanceName="pid")
    s.instantiate()
    s.setInteger([vr["motor.mode"]], [1])  # torque
    for name, value in (start_values or {}).items():
        (s.setInteger if isinstance(value, int) else s.setReal)([vr[name]], [value])
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    radius = next(float(v.start) for v in md.modelVariables if v.name == "geometry.wheel_radius")
    ctl = controller or DoublePID()
    t = np.arange(0.0, t_end + h / 2, h)
    x_ref, v_ref = trapezoid(t, distance, v_max, accel)
    x0 = s.getReal([vr["chassis.x"]])[0]
    xs, vs, ts = [], [], []
    for k, tk in enumerate(t):
        x, v = s.getReal([vr["chassis.x"], vr["chassis.vx"]])
        x -= x0
        T = ctl.traction(float(x_ref[k]), float(v_ref[k]), x, v, h)
        s.setReal([vr["cmd.torque.all"]], [T * radius / 6])
        xs.append(x)
        vs.append(v)
        ts.append(T)
        if k + 1 < len(t):
            s.doStep(tk, h)
    s.terminate()
    s.freeInstance()
    shutil.rmtree(d, ignore_errors=True)
    return t, x_ref, v_ref, np.array(xs), np.array(vs), np.array(ts)
