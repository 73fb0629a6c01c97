"""The closed-loop scenarios of issue 11 (tools/demo/scenario_closed_loop.py)
asserted against closed forms and the seeds' statements.

d. seed 004 EXP-2, skid steering on flat ground (the rover alone, speed
   mode, no steering) next to the skid_steer FMU (seed 003's four-wheel
   model) with the rover's track, wheelbase, mass, gravity and wheels:
   * the kinematic yaw rate r (w_R - w_L) / B of wheels rolling without
     slip is an upper bound of both (skidding only loses yaw rate);
   * Coulomb contact: each FMU's steady yaw rate, forward speed and side
     slips are the steady-turn balance of isotropic regularised Coulomb
     wheels computed here (scipy, no FMU): sum Fx = -m v_y w,
     sum Fy = m v_x w, sum Mz = 0, each wheel's ground force
     mu N tanh(|v_s|/v_reg) v_s/|v_s| along its sliding velocity
     v_s = (r w_i - v_ix, -v_iy) (crates/contact-coulomb's law). The rover
     enters with its six wheels and the normal forces it reports, the
     skid_steer with four wheels and the static loads of seed 003 eq. 11.
     This also explains why the two differ: the rover's middle wheels drive
     at x = 0 and resist no yaw, so the same side speeds turn it faster.
   * Bekker-Wong on dry sand (no closed form): the bound, and the ratio of
     the two FMUs' yaw rates within the stated band (model output).
"""
from __future__ import annotations

import math
import sys

import numpy as np
import pytest
from scipy.optimize import fsolve

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "tools" / "demo"))
import scenario_closed_loop as scl  # noqa: E402

ROVER = str(fmu_path("rover_mer"))
SKID = str(fmu_path("skid_steer"))


# ---------------------------------------------------------------------------
# d. seed 004 EXP-2
# ---------------------------------------------------------------------------

def coulomb_turn(pos, loads, rim_speeds, mu: float, v_reg: float, mass: float):
    """Steady skid turn of rigid wheels under isotropic regularised Coulomb
    friction (see the module docstring). pos: (x_i, y_i) of each wheel
    centre from the centre of gravity, body frame (x forward, y left);
    loads N_i; rim_speeds r w_i. Returns (v_x, v_y, w) and the slip of each
    wheel, drive positive: (r w_i - v_ix) / max(|r w_i|, |v_ix|)."""
    pos, loads, rim = np.asarray(pos, float), np.asarray(loads, float), np.asarray(rim_speeds, float)

    def residual(q):
        vx, vy, w = q
        sx = rim - (vx - w * pos[:, 1])
        sy = -(vy + w * pos[:, 0])
        s = np.hypot(sx, sy)
        g = mu * loads * np.tanh(s / v_reg) / np.maximum(s, 1e-300)
        fx, fy = g * sx, g * sy
        return [fx.sum() + mass * w * vy, fy.sum() - mass * w * vx, float(np.sum(pos[:, 0] * fy - pos[:, 1] * fx))]

    left, right = pos[:, 1] > 0, pos[:, 1] < 0
    guess = [rim.mean(), 0.0, 0.5 * (rim[right].mean() - rim[left].mean()) / (pos[left, 1].mean() - pos[right, 1].mean())]
    q, _, ier, msg = fsolve(residual, guess, full_output=True, xtol=1e-13)
    assert ier == 1, msg
    assert np.max(np.abs(residual(q))) < 1e-8 * mass
    vx_i = q[0] - q[2] * pos[:, 1]
    return q, (rim - vx_i) / np.maximum(np.abs(rim), np.abs(vx_i))


def rover_wheels(last, radius: float) -> tuple[list, list, list]:
    """Body-frame wheel centres (from the chassis centre of mass), normal
    forces and rim speeds of the rover's six wheels at one output sample."""
    c, s = math.cos(float(last["chassis.yaw"])), math.sin(float(last["chassis.yaw"]))
    pos, loads, rim = [], [], []
    for w in scl.WHEELS:
        dx = float(last[f"wheel.{w}.centre_x"] - last["chassis.x"])
        dy = float(last[f"wheel.{w}.centre_y"] - last["chassis.y"])
        pos.append((c * dx + s * dy, -s * dx + c * dy))
        loads.append(float(last[f"wheel.{w}.normal_force"]))
        rim.append(radius * float(last[f"wheel.{w}.spin_rate"]))
    return pos, loads, rim


def steady(series) -> bool:
    """Last sample equals the one 1 s earlier to 1e-4 relative."""
    return abs(float(series[-1]) - float(series[-21])) <= 1e-4 * max(abs(float(series[-1])), 1e-3)


def speed_id(v: float) -> str:
    return f"m{-v:g}" if v < 0 else f"{v:g}"


EXP2_STOP = 4.0  # s: shortened from the demo's 6 s; every case is steady after ~2 s (asserted)


@pytest.mark.parametrize("left, right", [(1.0, 3.0), (-2.0, 2.0), (0.0, 3.0)])
def test_exp2_coulomb_skid_turn_is_the_coulomb_balance_for_both_fmus(left, right, validation):
    """Rover (6 wheels, its reported loads) and skid_steer (4 wheels, eq. 11
    loads) against the steady-turn Coulomb balance of their own wheels:
    yaw rate and forward speed within 0.5 %, side slips within 0.005
    (measured: 1e-4 relative and 3e-4). The kinematic yaw rate bounds both;
    the skid_steer/rover ratio is the balance's 4-wheel/6-wheel ratio within 1 %."""
    p = scl.skid_steer_pair(ROVER, SKID, left, right, "coulomb", stop=EXP2_STOP)
    geo = p["geometry"]
    assert steady(p["rover"]["chassis.wz"]) and steady(p["skid"]["yaw_rate"]), "not a steady turn"
    mu, v_reg, m = geo["contact.coulomb.friction"], geo["contact.coulomb.regularisation_velocity"], geo["vehicle.mass"]
    pos, loads, rim = rover_wheels(p["rover"][-1], geo["vehicle.wheel_radius"])
    assert sum(loads) == pytest.approx(m * geo["vehicle.gravity"], rel=1e-6), "the rover's loads carry its weight"
    (rvx, _, rw), rslip = coulomb_turn(pos, loads, rim, mu, v_reg, m)
    a, L, c, r = geo["vehicle.cg_to_front_axle"], geo["vehicle.wheelbase"], geo["vehicle.half_tread"], geo["vehicle.wheel_radius"]
    pos4 = [(a, c), (a, -c), (a - L, c), (a - L, -c)]  # fl, fr, rl, rr
    g = m * geo["vehicle.gravity"]
    loads4 = [(L - a) / (2 * L) * g] * 2 + [a / (2 * L) * g] * 2  # seed 003 eq. 11
    (svx, _, sw), sslip = coulomb_turn(pos4, loads4, [r * left, r * right] * 2, mu, v_reg, m)
    kin = p["kinematic_yaw_rate"]
    print(f"EXP-2 Coulomb {left:+.0f}/{right:+.0f} rad/s: yaw rate rover {p['rover_yaw_rate']:.5f} (balance {rw:.5f}), "
          f"skid_steer {p['skid_yaw_rate']:.5f} (balance {sw:.5f}), kinematic {kin:.5f}; "
          f"ratio {p['skid_yaw_rate'] / p['rover_yaw_rate']:.4f} (balances {sw / rw:.4f})")
    assert 0 < p["rover_yaw_rate"] < kin and 0 < p["skid_yaw_rate"] < kin
    assert p["rover_yaw_rate"] == pytest.approx(rw, rel=5e-3)
    assert p["skid_yaw_rate"] == pytest.approx(sw, rel=5e-3)
    assert p["rover_v_forward"] == pytest.approx(rvx, rel=5e-3, abs=1e-4)
    assert p["skid_v_forward"] == pytest.approx(svx, rel=5e-3, abs=1e-4)
    for w, s in zip(scl.WHEELS, rslip):
        assert p["rover_slip"][w] == pytest.approx(s, abs=5e-3), w
    for w, s in zip(scl.SKID_WHEELS, sslip):
        assert p["skid_slip"][w] == pytest.approx(s, abs=5e-3), w
    ratio = p["skid_yaw_rate"] / p["rover_yaw_rate"]
    assert ratio == pytest.approx(sw / rw, rel=0.01)
    case = f"{left:+.0f}/{right:+.0f} rad/s"
    validation.record(
        id=f"seed004-exp2-coulomb-{speed_id(left)}-{speed_id(right)}",
        scenario=f"seed 004 EXP-2 skid steering, flat, Coulomb mu {mu:g}, wheels left/right {case}, "
                 "MER rover vs skid_steer (same track, wheelbase, mass)",
        quantity="steady yaw rate: rover; skid_steer; kinematic bound r(w_R - w_L)/B",
        seed="skid steering (values not given); Coulomb steady-turn balance (closed form)",
        ours=f"{p['rover_yaw_rate']:.4f}; {p['skid_yaw_rate']:.4f}; {kin:.4f} rad/s",
        tolerance="each ±0.5 % of its own wheels' Coulomb balance; both < kinematic")


# Bekker-Wong, dry sand: the skid_steer's yaw rate over the rover's, model
# output. Measured 0.478 (+1/+3 rad/s) and 0.446 (-2/+2 rad/s), below the
# Coulomb cases' 0.72 (the wheel layout alone); on soil the rover's uneven
# loads (it turns with a diagonal load transfer: the differential carries no
# twist) change each wheel's sinkage and pull as well. Not analysed further;
# the band is the measured pair +-0.05.
EXP2_BEKKER_RATIO = (0.40, 0.53)


@pytest.mark.parametrize("left, right", [(1.0, 3.0), (-2.0, 2.0)])
def test_exp2_bekker_dry_sand_yaw_rate_below_the_kinematic_bound_and_in_the_band(left, right):
    p = scl.skid_steer_pair(ROVER, SKID, left, right, "bekker_dry_sand", stop=EXP2_STOP)
    assert steady(p["rover"]["chassis.wz"]) and steady(p["skid"]["yaw_rate"]), "not a steady turn"
    kin, ratio = p["kinematic_yaw_rate"], p["skid_yaw_rate"] / p["rover_yaw_rate"]
    print(f"EXP-2 dry sand {left:+.0f}/{right:+.0f} rad/s: yaw rate rover {p['rover_yaw_rate']:.5f}, "
          f"skid_steer {p['skid_yaw_rate']:.5f}, kinematic {kin:.5f}; ratio {ratio:.3f}")
    assert 0 < p["rover_yaw_rate"] < kin and 0 < p["skid_yaw_rate"] < kin
    assert EXP2_BEKKER_RATIO[0] <= ratio <= EXP2_BEKKER_RATIO[1]
    # the faster side drives harder in both models
    assert p["rover_slip"]["right_front"] > p["rover_slip"]["left_front"]
    assert p["skid_slip"]["fr"] > p["skid_slip"]["fl"]
