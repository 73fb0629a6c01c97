"""Wong-Reece wheel evaluation: our Rust model against a numpy peer (issue 10,
target 4), side by side in one run.

The peer is a numpy implementation of the Wong-Reece rigid-wheel stresses
written here again from the equations (Wong & Reece 1967; the crate docs of
crates/contact-bekker list them), not from our Rust code, and integrated by a
different rule: tanh-sinh (double-exponential) quadrature of each stress
region (Takahasi & Mori 1974, Publ. RIMS 9: 721-741), which is exact at the
algebraic edge singularities (theta_f - theta)^n without any substitution,
with each region split where a braked wheel's shear displacement changes
sign (batched bisection). It is vectorised over a batch of wheels (one numpy
array operation per step for the whole batch), the way a numpy user would
write it.

Benchmark (timings are reported, never asserted): the MER-class wheel of
``cargo run --release -p contact-bekker --example eval_cost`` (r 0.13 m,
b 0.16 m, omega 4 rad/s, v_x 0.416 m/s: 20 % slip, v_y 0.02 m/s, dry sand),
penetration 2 cm and load 107.6 N. Our side: that example (15 batches of
20 000 calls, median and min-max of the batch means). The peer: the same
wheel repeated over a batch of 1000 wheels, 15 repetitions, per-wheel cost;
its node count is the smallest of a doubling sequence whose forces agree with
the 2x finer peer to 1e-4 of W (our default's stated tolerance), printed
with the convergence of both sides. Load given: the peer solves the sinkage
of the whole batch by a vectorised secant search on ln z (to 1e-10 of the
load).

``.venv/bin/python tools/bench/wong_reece_vs_numpy.py`` (about 1 min; builds
the example with cargo first). tests/test_bench_wong_reece.py checks the
agreement of the two on a grid of soils, slips and sinkages, untimed.
"""
from __future__ import annotations

import os
import re
import statistics
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]


@dataclass(frozen=True)
class Soil:
    """Wong-Reece soil in SI units (friction angle in rad)."""

    n: float
    kc: float
    kphi: float
    cohesion: float
    friction_angle: float
    shear_modulus: float
    a0: float
    a1: float
    rear_angle_ratio: float


#: Dry sand of Wong's terrain table (LLL) with the library's K, a0, a1 — the
#: values of models/soils.toml's dry_sand (the default soil of our model).
DRY_SAND = Soil(1.1, 990.0, 1_528_430.0, 1_040.0, np.radians(28.0), 0.025, 0.40, 0.15, 0.0)

#: The benchmark wheel (eval_cost's MER-class wheel).
WHEEL = dict(radius=0.13, width=0.16, omega=4.0, v_x=0.416, v_y=0.02)
DEPTH, LOAD = 0.02, 107.6


def tanh_sinh(m: int) -> tuple[np.ndarray, np.ndarray]:
    """Tanh-sinh nodes on [0, 1] as distances d from the nearer end (both
    halves), their end flag (True: measured from the lower end) and weights
    for an interval of unit length: step h = 4/m on t in [-4, 4]."""
    h = 4.0 / m
    t = np.arange(-m, m + 1) * h
    u = 0.5 * np.pi * np.sinh(t)
    # distance from the nearer end of [0, 1], without cancellation
    d = 1.0 / (1.0 + np.exp(2.0 * np.abs(u)))
    w = h * 0.5 * np.pi * np.cosh(t) / np.cosh(u) ** 2 * 0.5
    keep = (d > 0.0) & np.isfinite(w)
    return d[keep], (u < 0.0)[keep], w[keep]


def kinematics(omega, v_x, v_y, radius):
    """Drive-positive slip (seed 000), travel ratio v/(r omega) and lateral
    ratio |v_y|/|r omega| of a wheel heading forward."""
    r_omega = radius * omega
    slip = np.where(r_omega >= v_x, (r_omega - v_x) / np.maximum(r_omega, 1e-300),
                    (r_omega - v_x) / np.maximum(v_x, 1e-300))
    rho = np.where(slip >= 0.0, 1.0 - slip, 1.0 / np.maximum(1.0 + slip, 1e-3))
    lat = np.abs(v_y) / np.maximum(np.abs(r_omega), 1e-9)
    return slip, rho, lat


def forces(soil: Soil, radius, width, z, slip, rho, lat, m: int = 64) -> np.ndarray:
    """(W, DP, T, |Fy|) of a batch of wheels at sinkages z (arrays of one
    shape), by tanh-sinh with 2m + 1 nodes per piece. Returns shape (4, ...)."""
    radius, width, z, slip, rho, lat = np.broadcast_arrays(
        *(np.asarray(a, dtype=float) for a in (radius, width, z, slip, rho, lat)))
    r, b = radius[..., None], width[..., None]
    k = soil.kc / width + soil.kphi
    cf = 1.0 - z / radius
    tf = np.arccos(np.clip(cf, -1.0, 1.0))
    tr = soil.rear_angle_ratio * tf
    tm = np.clip(soil.a0 + soil.a1 * np.maximum(slip, 0.0), 0.0, 1.0) * tf
    sf = np.sin(tf)
    tphi = np.tan(soil.friction_angle)

    def j(t, tf_, sf_, rho_, r_):
        return r_ * ((tf_ - t) - rho_ * (sf_ - np.sin(t)))

    # sign change of j on the rising branch (-theta_c, theta_c) of a braked
    # wheel sunk past theta_c = acos(1/rho): batched bisection
    theta_c = np.arccos(np.minimum(1.0, 1.0 / np.maximum(rho, 1.0)))
    lo = np.maximum(-theta_c, -tr)
    hi = theta_c.copy()
    has = (rho > 1.0) & (tf > theta_c) & (j(lo, tf, sf, rho, radius) < 0.0)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        neg = j(mid, tf, sf, rho, radius) < 0.0
        lo = np.where(neg, mid, lo)
        hi = np.where(neg, hi, mid)
    t0 = np.where(has, 0.5 * (lo + hi), tm)

    d, from_lo, w = tanh_sinh(m)

    def region(a, c, rear):
        """Integrals over [a, c] (arrays), rear or front stress law."""
        a_, c_ = a[..., None], c[..., None]
        length = c_ - a_
        theta = np.where(from_lo, a_ + length * d, c_ - length * d)
        wt = w * length
        tf_, tm_, tr_ = tf[..., None], tm[..., None], tr[..., None]
        if rear:
            te = tf_ - (theta + tr_) / np.maximum(tm_ + tr_, 1e-300) * (tf_ - tm_)
        else:
            te = theta
        x = np.maximum(np.cos(te) - np.cos(tf_), 0.0)
        sigma = (k[..., None] * r ** soil.n) * x ** soil.n
        strength = soil.cohesion + sigma * tphi
        jt = j(theta, tf_, sf[..., None], rho[..., None], r)
        tau = np.copysign(strength * (1.0 - np.exp(-np.abs(jt) / soil.shear_modulus)), jt)
        jy = r * lat[..., None] * (tf_ - theta)
        tau_y = strength * (1.0 - np.exp(-jy / soil.shear_modulus))
        c, s = np.cos(theta), np.sin(theta)
        return np.stack([
            ((sigma * c + tau * s) * wt).sum(-1),
            ((tau * c - sigma * s) * wt).sum(-1),
            (tau * wt).sum(-1),
            (tau_y * wt).sum(-1),
        ])

    # pieces: [-tr, min(t0, tm)] rear, [min, tm] rear, [tm, max(t0, tm)]
    # front, [max, tf] front (empty pieces have zero length)
    if has.any():
        p1 = np.minimum(t0, tm)
        p2 = np.maximum(t0, tm)
        out = region(-tr, p1, True) + region(p1, tm, True) + region(tm, p2, False) + region(p2, tf, False)
    else:
        out = region(-tr, tm, True) + region(tm, tf, False)
    rb = radius * width
    return np.stack([rb * out[0], rb * out[1], radius * rb * out[2], rb * out[3]])


def sinkage_for_load(soil: Soil, radius, width, load, slip, rho, lat, m: int) -> np.ndarray:
    """Sinkages carrying the loads: vectorised secant on ln z from 1.25x
    Bekker's closed-form sinkage (Wong, Theory of Ground Vehicles), to
    |W - load| <= 1e-10 load, bracketed (bisection when the secant leaves the
    bracket)."""
    n = soil.n
    k = soil.kc / width + soil.kphi
    z_b = (3.0 * load / ((3.0 - n) * width * k * np.sqrt(2.0 * radius))) ** (2.0 / (2.0 * n + 1.0))
    x_max = np.log(radius)
    x0 = np.minimum(np.log(1.25 * z_b), x_max)
    target = np.log(load)
    f0 = np.log(forces(soil, radius, width, np.exp(x0), slip, rho, lat, m)[0]) - target
    lo = np.where(f0 < 0, x0, -np.inf)
    hi = np.where(f0 < 0, x_max, x0)
    x1 = np.minimum(x0 - f0 / (n + 0.5), x_max)
    for _ in range(30):
        wl = forces(soil, radius, width, np.exp(x1), slip, rho, lat, m)[0]
        f1 = np.log(wl) - target
        if np.all(np.abs(wl - load) <= 1e-10 * load):
            return np.exp(x1)
        lo = np.where(f1 < 0, x1, lo)
        hi = np.where(f1 < 0, hi, x1)
        sec = x1 - f1 * (x1 - x0) / np.where(f1 != f0, f1 - f0, 1.0)
        ok = np.isfinite(sec) & (sec > lo) & (sec < hi)
        nxt = np.where(ok, sec, np.where(np.isfinite(lo), 0.5 * (lo + hi), x1 - f1 / (n + 0.5)))
        x0, f0, x1 = x1, f1, np.minimum(nxt, x_max)
    raise RuntimeError("the peer's sinkage search did not converge")


def peer_inputs(batch: int):
    slip, rho, lat = kinematics(WHEEL["omega"], WHEEL["v_x"], WHEEL["v_y"], WHEEL["radius"])
    ones = np.ones(batch)
    return (WHEEL["radius"] * ones, WHEEL["width"] * ones, slip * ones, rho * ones, lat * ones)


def peer_nodes(tol: float = 1e-4) -> tuple[int, list[tuple[int, float]]]:
    """Smallest m (doubling from 4) whose forces agree with m*2 to tol of W on
    the benchmark wheel; the convergence rows."""
    r, b, s, rho, lat = peer_inputs(1)
    rows = []
    m = 4
    chosen = None
    while m <= 256:
        a = forces(DRY_SAND, r, b, DEPTH, s, rho, lat, m)[:, 0]
        c = forces(DRY_SAND, r, b, DEPTH, s, rho, lat, 2 * m)[:, 0]
        e = float(np.max(np.abs(a - c) / c[0] * np.array([1, 1, 1 / WHEEL["radius"], 1])))
        rows.append((m, e))
        if chosen is None and e <= tol:
            chosen = m
        m *= 2
    return chosen or 256, rows


def time_peer(m: int, batch: int = 1000, reps: int = 15) -> tuple[list[float], list[float]]:
    r, b, s, rho, lat = peer_inputs(batch)
    z = DEPTH * np.ones(batch)
    pen, load = [], []
    for _ in range(reps):
        t = time.perf_counter()
        forces(DRY_SAND, r, b, z, s, rho, lat, m)
        pen.append((time.perf_counter() - t) / batch * 1e6)
        t = time.perf_counter()
        sinkage_for_load(DRY_SAND, r, b, LOAD * np.ones(batch), s, rho, lat, m)
        load.append((time.perf_counter() - t) / batch * 1e6)
    return pen, load


def run_ours() -> dict[str, tuple[float, float, float]]:
    target = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))
    subprocess.run(["cargo", "build", "--release", "-q", "-p", "contact-bekker", "--example", "eval_cost"],
                   cwd=ROOT, check=True)
    out = subprocess.run([str(target / "release" / "examples" / "eval_cost")], check=True,
                         capture_output=True, text=True).stdout
    res = {}
    for line in out.splitlines():
        mt = re.match(r"order \d+ (\w+): median ([\d.]+) µs \(min ([\d.]+), max ([\d.]+)\)", line)
        if mt:
            res[mt.group(1)] = tuple(float(x) for x in mt.groups()[1:])
    return res


def fmt(xs: list[float]) -> str:
    return f"{statistics.median(xs):.3f} µs ({min(xs):.3f}–{max(xs):.3f})"


def main() -> int:
    load_avg = os.getloadavg()
    print(f"machine: {os.cpu_count()} cores, load average {load_avg[0]:.1f} / {load_avg[1]:.1f} / "
          f"{load_avg[2]:.1f}; numpy {np.__version__}, python {sys.version.split()[0]}")
    m, rows = peer_nodes()
    print("peer convergence on the benchmark wheel (m vs 2m, largest of |dW|, |dDP|, |dT|/r, |dFy| over W):")
    for mm, e in rows:
        print(f"  m = {mm:3d} ({2 * mm + 1} nodes per piece): {e:.1e}")
    print(f"peer uses m = {m} ({2 * m + 1} nodes per piece)")
    # interleaved: ours, peer, ours, peer, ours, peer
    ours_pen, ours_load, peer_pen, peer_load = [], [], [], []
    for _ in range(3):
        o = run_ours()
        ours_pen.append(o["penetration"][0])
        ours_load.append(o["load"][0])
        p, q = time_peer(m, reps=5)
        peer_pen += p
        peer_load += q
    print("| Wong–Reece evaluation | ours (Rust, median of 3 runs' medians) | numpy peer, batch 1000 (median, min–max) | ratio |")
    print("|---|---|---|---|")
    for name, ours, peer, goal in [("penetration given", ours_pen, peer_pen, 0.5),
                                   ("load given", ours_load, peer_load, 3.0)]:
        ratio = statistics.median(peer) / statistics.median(ours)
        print(f"| {name} (target ≤ {goal} µs) | {fmt(ours)} | {fmt(peer)} | peer / ours = {ratio:.1f} |")
    # agreement on the benchmark wheel
    r, b, s, rho, lat = peer_inputs(1)
    ref = forces(DRY_SAND, r, b, DEPTH, s, rho, lat, 128)[:, 0]
    print(f"peer at the benchmark wheel, penetration {DEPTH} m: W {ref[0]:.4f} N, DP {ref[1]:.4f} N, "
          f"T {ref[2]:.5f} N·m, |Fy| {ref[3]:.4f} N (model output)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
