"""The wall_climb FMU's adaptive integrator against an independent solution
(issue 10 item 5): the same ODE written independently in Python
(tools/bench/wall_climb_vs_scipy.py, from seed 002 §6.3/§6.5.1 with the
seed's own λ1 expression as the lift-off switching function), solved by
scipy's RK45 at rtol 1e-6 with event location. Untimed: the speed is the
benchmark's to report; here the lift-off times must agree.
"""
from __future__ import annotations

import sys

import pytest

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "tools" / "bench"))
import wall_climb_vs_scipy as bench  # noqa: E402

TODAY = 2.7343  # s, the lift-off of the fixed-step RK4 FMU before issue 10 (README)
SEED = 2.73  # s, seed 002 §6.5.2


@pytest.fixture(scope="module")
def scipy_run():
    return bench.scipy_lift_off()


@pytest.mark.parametrize("settings", ["defaults", "scipy_tolerances", "tight"])
def test_fmu_lift_off_agrees_with_an_independent_scipy_solution(scipy_run, settings):
    start = {"defaults": {}, "scipy_tolerances": bench.LIKE_FOR_LIKE,
             "tight": {"numerics.rtol": 1e-11, "numerics.atol": 1e-12}}[settings]
    bench.FMU = fmu_path("wall_climb")
    run = bench.FmuLiftOff(start).run()
    print(f"{settings}: FMU lift-off {run['lift_off']:.7f} s ({run['evaluations']} evaluations, {run['steps']} steps, "
          f"{run['rejected']} rejected); scipy RK45 {scipy_run['lift_off']:.7f} s ({scipy_run['evaluations']} evaluations)")
    assert run["status"] == 2, "fmi2Discard at the lift-off"
    assert abs(run["lift_off"] - scipy_run["lift_off"]) <= 1e-3
    assert abs(run["lift_off"] - TODAY) <= 1e-3 and abs(run["lift_off"] - SEED) <= 0.005
    # the event is located to far better than the 1 ms asked: the tolerances only move it by their size
    assert abs(run["lift_off"] - scipy_run["lift_off"]) <= 1e-4
    assert run["evaluations"] is not None and run["evaluations"] < 2000, "an adaptive step count, not 44 000"


def test_scipy_solution_is_converged_itself():
    """The reference at rtol 1e-6 against scipy's own DOP853 at rtol 1e-12: the
    1 ms above is not spent on the reference's error."""
    coarse = bench.scipy_lift_off()
    fine = bench.scipy_lift_off(rtol=1e-12, atol=1e-12, method="DOP853")
    assert abs(coarse["lift_off"] - fine["lift_off"]) < 1e-5, (coarse, fine)
