#!/usr/bin/env python3
"""The wall climb of seed 002 §6.5.2 to lift-off: the wall_climb FMU against
scipy's adaptive RK45 on the same ODE (issue 10 item 5).

The ODE is written here independently of the Rust code, from the seed:
the body centres of §6.3 on the constraint manifold of §6.5.1 (wheel 1 at
x = r, y(θ) = r − 2l1 sin θ + 2l2 sin(γ+θ) + 2l3 cos(δ/2), the bogie angle
φ = 3π/2 − δ/2 fixed, the wheel angles from pure rolling), the lumped masses
and inertias of §6.5 (links thin rods, wheels rings), and Lagrange's
equation of the one remaining coordinate θ:
    m(θ) θ̈ + ½ m′(θ) θ̇² = −V′(θ) + Q_drive·q′(θ),
    m = Σ mᵢ|pᵢ′|² + Iᵢ aᵢ′²,  V′ = g Σ mᵢ yᵢ′,
derivatives in closed form. Lift-off is where the seed's own closed form
of λ1 (§6.5.1, as printed; the expression tests/test_wall_climb.py checks
the FMU against) turns negative: a terminal event with direction −1.

What each timing includes:
* scipy: one solve_ivp(method="RK45", rtol=1e-6, atol=1e-6 (its default),
  events=λ1) call from rest at θ0 = π/4 to the event (t_span up to 10 s):
  scipy's integrator, its event location (brentq on the dense output) and
  the Python right-hand side;
* FMU: one fmi2DoStep(0, 3 s) through fmpy (ctypes), which integrates to
  the lift-off and returns fmi2Discard there: the Rust Dormand–Prince 5(4)
  integrator, its event location on the dense output, the outputs at the
  end. Instantiation and initialization are outside the timing, as scipy's
  set-up is. Run at scipy's settings (numerics.rtol = numerics.atol = 1e-6,
  integration_step = 1 s, i.e. no step limit to speak of) and at the FMU's
  defaults.
Runs are interleaved (scipy, FMU like-for-like, FMU defaults) and repeated;
medians with min–max. Evaluation counts: scipy's nfev plus the right-hand
side calls its event function makes; the FMU's from its log message.

usage: .venv/bin/python tools/bench/wall_climb_vs_scipy.py [--runs 7]
"""
from __future__ import annotations

import argparse
import ctypes
import math
import re
import statistics
import time
from pathlib import Path

from scipy.integrate import solve_ivp

ROOT = Path(__file__).resolve().parents[2]
FMU = ROOT / "target" / "fmu" / "wall_climb.fmu"
TARGET_RATIO = 5.0


def seed_parameters() -> dict:
    """The §6.5.2 parameter script (g = 10, aluminium 2700 kg/m³, T_u = 280,
    T_v = T_w = 50 N·m, M = 40 kg, l1 = 0.75, l2 = l3 = 0.375 m half lengths,
    tube area π(0.06² − 0.04²), wheel ring r1 = 0.2575, r2 = 0.2425, h = 0.5)."""
    rho, area = 2700.0, math.pi * (0.06 ** 2 - 0.04 ** 2)
    l1, l2, l3 = 0.75, 0.375, 0.375
    r1, r2, h = 0.2575, 0.2425, 0.5
    M = 40.0
    return dict(g=10.0, torque_u=280.0, torque_v=50.0, torque_w=50.0, m_box=M, i_box=M * (l1 ** 2 + l2 ** 2) / 12,
                l_1=l1, l_2=l2, l_3=l3, r=0.5 * (r1 + r2), gamma=math.pi / 2, delta=math.pi / 2,
                m_1=rho * 2 * l1 * area, m_2=rho * 2 * l2 * area, m_3=rho * 2 * l3 * area,
                m_w=rho * math.pi * (r1 ** 2 - r2 ** 2) * h)


def reduced_equation(p: dict):
    """θ̈(θ, θ̇) of the reduced Lagrange equation, closed form (see the module doc)."""
    g, r, l1, l2, l3, gam = p["g"], p["r"], p["l_1"], p["l_2"], p["l_3"], p["gamma"]
    rod = lambda m, l: m * (2 * l) ** 2 / 12
    mw2, ring = 2 * p["m_w"], 2 * p["m_w"] * r ** 2
    # (mass, inertia, a, b, spin): centre = wheel 1 + a e(θ) + b e(γ+θ) + const; spin: 0 none, 1 θ, 2 u, 3 v, 4 w
    bodies = [(mw2, ring, 0.0, 0.0, 2), (2 * p["m_1"], 2 * rod(p["m_1"], l1), l1, 0.0, 1),
              (p["m_box"], p["i_box"], 2 * l1, 0.0, 1), (2 * p["m_2"], 2 * rod(p["m_2"], l2), 2 * l1, -l2, 1),
              (2 * p["m_3"], 2 * rod(p["m_3"], l3), 2 * l1, -2 * l2, 0), (mw2, ring, 2 * l1, -2 * l2, 3),
              (2 * p["m_3"], 2 * rod(p["m_3"], l3), 2 * l1, -2 * l2, 0), (mw2, ring, 2 * l1, -2 * l2, 4)]
    tu, tv, tw = p["torque_u"], p["torque_v"], p["torque_w"]

    def thdd(th: float, thd: float) -> float:
        s, c, sg, cg = math.sin(th), math.cos(th), math.sin(gam + th), math.cos(gam + th)
        dy, ddy = -2 * l1 * c + 2 * l2 * cg, 2 * l1 * s - 2 * l2 * sg  # y′, y″ of wheel 1 (§6.5.1)
        # bogie wheels: x′ = −2l1 sin θ + 2l2 sin(γ+θ) (φ fixed), rolling v = −x/r
        dxb, ddxb = -2 * l1 * s + 2 * l2 * sg, -2 * l1 * c + 2 * l2 * cg
        spin = {0: (0.0, 0.0), 1: (1.0, 0.0), 2: (dy / r, ddy / r), 3: (-dxb / r, -ddxb / r), 4: (-dxb / r, -ddxb / r)}
        m = half_dm = dv = 0.0
        for mass, inertia, a, b, k in bodies:
            px, py = -a * s - b * sg, dy + a * c + b * cg
            qx, qy = -a * c - b * cg, ddy - a * s - b * sg
            w1, w2 = spin[k]
            m += mass * (px * px + py * py) + inertia * w1 * w1
            half_dm += mass * (px * qx + py * qy) + inertia * w1 * w2
            dv += mass * g * py
        q_drive = -tu + tu * spin[2][0] + tv * spin[3][0] + tw * spin[4][0]
        return (q_drive - dv - half_dm * thd * thd) / m

    return thdd


def seed_lambda_1(p: dict, th: float, thd: float, thdd: float) -> float:
    """Seed 002 §6.5.1's expression for λ1, as printed."""
    l1, l2, r, gam = p["l_1"], p["l_2"], p["r"], p["gamma"]
    M, m1, m2, m3, mw = p["m_box"], p["m_1"], p["m_2"], p["m_3"], p["m_w"]
    a = 2 * l2 * m2 + 8 * l2 * m3 + 16 * l2 * mw
    c = -2 * M * l1 - 2 * l1 * m1 - 4 * l1 * m2 - 8 * l1 * m3 - 16 * l1 * mw
    return thd ** 2 * (a * math.cos(gam + th) + c * math.cos(th)) + p["torque_v"] / r + p["torque_w"] / r \
        + (a * math.sin(gam + th) + c * math.sin(th)) * thdd


def scipy_lift_off(rtol: float = 1e-6, atol: float = 1e-6, method: str = "RK45") -> dict:
    """One solve_ivp (RK45 unless told) from rest at θ0 = π/4 to λ1 = 0: lift-off time, evaluations, wall time."""
    p = seed_parameters()
    thdd = reduced_equation(p)
    calls = [0]

    def rhs(t, y):
        return [y[1], thdd(y[0], y[1])]

    def lam1(t, y):
        calls[0] += 1
        return seed_lambda_1(p, y[0], y[1], thdd(y[0], y[1]))

    lam1.terminal, lam1.direction = True, -1
    t0 = time.perf_counter()
    sol = solve_ivp(rhs, (0.0, 10.0), [math.pi / 4, 0.0], method=method, rtol=rtol, atol=atol, events=lam1)
    wall = time.perf_counter() - t0
    return {"lift_off": float(sol.t_events[0][0]), "evaluations": sol.nfev + calls[0], "nfev": sol.nfev,
            "steps": len(sol.t) - 1, "wall": wall}


MESSAGES: list[str] = []


#: logger thunks handed to fmpy's process-wide logger proxy (see FmuLiftOff)
_THUNKS_KEPT_ALIVE: list = []


class FmuLiftOff:
    """The wall_climb FMU through fmpy: one instance, reset between runs."""

    def __init__(self, start: dict | None = None):
        from fmpy import extract, read_model_description
        from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE
        from fmpy.fmi2 import fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
        from fmpy import calloc, free
        from fmpy.logging import addLoggerProxy

        self.md = read_model_description(str(FMU))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.start = start or {}
        # fmpy's logger proxy forwards every instance's messages to the last
        # logger registered: one list for all instances (runs are sequential)
        self.messages = MESSAGES

        def logger(env, name, status, category, message):
            MESSAGES.append(message.decode())

        self._logger = fmi2CallbackLoggerTYPE(logger)
        # fmpy's C logger proxy keeps ONE process-wide pointer to the last
        # Python logger: a thunk freed with this object would leave it
        # dangling, and the next FMU that logs in this process (any test
        # after this one) would crash in fmpy's logMessage. Keep it alive.
        _THUNKS_KEPT_ALIVE.append(self._logger)
        cb = fmi2CallbackFunctions()
        cb.logger = self._logger
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(cb))
        self._cb = cb
        _THUNKS_KEPT_ALIVE.append(cb)
        self.s = FMU2Slave(guid=self.md.guid, unzipDirectory=extract(str(FMU)),
                           modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName="bench")
        self.s.instantiate(callbacks=cb)

    def run(self) -> dict:
        from fmpy.fmi1 import FMICallException

        s = self.s
        s.reset()
        for name, value in self.start.items():
            s.setReal([self.vr[name]], [value])
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        self.messages.clear()
        t0 = time.perf_counter()
        try:
            s.doStep(0.0, 3.0)
            status = 0
        except FMICallException as e:
            status = e.status
        wall = time.perf_counter() - t0
        leave = s.getReal([self.vr["leave_time"]])[0]
        msg = next((m for m in self.messages if "leaves the wall" in m), "")
        ev = re.search(r"(\d+) evaluations of theta'', (\d+) steps, (\d+) rejected", msg)
        return {"lift_off": leave, "status": status, "wall": wall, "message": msg,
                "evaluations": int(ev.group(1)) if ev else None, "steps": int(ev.group(2)) if ev else None,
                "rejected": int(ev.group(3)) if ev else None}


LIKE_FOR_LIKE = {"numerics.rtol": 1e-6, "numerics.atol": 1e-6, "integration_step": 1.0}


def stats(xs: list[float]) -> str:
    return f"{statistics.median(xs) * 1e3:.3f} ms (min {min(xs) * 1e3:.3f}, max {max(xs) * 1e3:.3f})"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=7)
    args = ap.parse_args()
    fmu_like, fmu_default = FmuLiftOff(LIKE_FOR_LIKE), FmuLiftOff()
    scipy_lift_off(), fmu_like.run(), fmu_default.run()  # warm-up (imports, caches, page faults)
    runs = {"scipy": [], "fmu": [], "fmu_default": []}
    for _ in range(args.runs):  # interleaved
        runs["scipy"].append(scipy_lift_off())
        runs["fmu"].append(fmu_like.run())
        runs["fmu_default"].append(fmu_default.run())
    sc, fl, fd = runs["scipy"][-1], runs["fmu"][-1], runs["fmu_default"][-1]
    for r in runs["fmu"] + runs["fmu_default"]:
        assert r["status"] == 2, "fmi2Discard at lift-off"
    print(f"wall climb to lift-off, {args.runs} interleaved runs (2-core machine shared with other jobs)")
    print(f"  lift-off: scipy RK45 {sc['lift_off']:.6f} s, FMU (rtol 1e-6) {fl['lift_off']:.6f} s, "
          f"FMU defaults {fd['lift_off']:.6f} s; seed 002: 2.73 s; "
          f"|FMU - scipy| = {abs(fl['lift_off'] - sc['lift_off']):.1e} s (must be <= 1 ms)")
    print(f"  evaluations: scipy {sc['evaluations']} (nfev {sc['nfev']} + event, {sc['steps']} steps); "
          f"FMU (rtol 1e-6) {fl['evaluations']} ({fl['steps']} steps, {fl['rejected']} rejected); "
          f"FMU defaults {fd['evaluations']} ({fd['steps']} steps, {fd['rejected']} rejected)")
    w = {k: [r["wall"] for r in v] for k, v in runs.items()}
    print(f"  wall time: scipy {stats(w['scipy'])}; FMU (rtol 1e-6) {stats(w['fmu'])}; "
          f"FMU defaults {stats(w['fmu_default'])}")
    ratio = statistics.median(w["scipy"]) / statistics.median(w["fmu"])
    ratio_d = statistics.median(w["scipy"]) / statistics.median(w["fmu_default"])
    print(f"  speed ratio scipy / FMU: {ratio:.0f}x at rtol 1e-6 (target >= {TARGET_RATIO:.0f}x: "
          f"{'met' if ratio >= TARGET_RATIO else 'NOT met'}), {ratio_d:.0f}x at the FMU's defaults")
    assert abs(fl["lift_off"] - sc["lift_off"]) <= 1e-3


if __name__ == "__main__":
    main()
