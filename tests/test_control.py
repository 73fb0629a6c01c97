"""Seed 000's double-PID position/velocity controller closed around the
MER-class rover FMU in co-simulation (tools/demo/double_pid.py)."""
from __future__ import annotations

import sys

import numpy as np

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "tools" / "demo"))
import double_pid  # noqa: E402


def test_trapezoid_reference_reaches_the_distance_with_the_velocity_limits():
    t = np.linspace(0.0, 30.0, 3001)
    x, v = double_pid.trapezoid(t, 5.0, 0.3, 0.2)
    assert x[-1] == 5.0 and v[-1] == 0.0
    assert np.max(v) == 0.3
    assert np.allclose(np.gradient(x, t)[10:-10], v[10:-10], atol=2e-3)


def test_double_pid_tracks_position_and_velocity_on_flat_ground():
    t, x_ref, v_ref, x, v, traction = double_pid.run(str(fmu_path("rover_mer")), start_values={"contact.model": 2})
    print(f"final position error {abs(x[-1] - x_ref[-1]) * 1000:.1f} mm, max velocity error {np.max(np.abs(v - v_ref)):.3f} m/s")
    assert abs(x[-1] - x_ref[-1]) < 0.01
    assert np.max(np.abs(v - v_ref)) < 0.1
    assert np.max(np.abs(x - x_ref)) < 0.2
