"""Seed 000's terrain pipeline (tools/terrain/dem_profile.py): a DEM,
Gaussian pre-filter, a profile along a line with elevation bounds, and the
rover FMU driving the resulting CSV profile."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "tools" / "terrain"))
import dem_profile  # noqa: E402


def test_gaussian_filter_keeps_planes_and_attenuates_noise_as_expected():
    y, x = np.mgrid[0:80, 0:100]
    plane = 0.02 * x + 0.01 * y
    f = dem_profile.gaussian_filter(plane, 3.0)
    assert np.allclose(f[15:-15, 15:-15], plane[15:-15, 15:-15], atol=1e-12), "a plane passes unchanged"
    rng = np.random.default_rng(1)
    noise = rng.normal(0.0, 1.0, (400, 400))
    out = dem_profile.gaussian_filter(noise, 2.0)
    # white noise through a normalised 2D Gaussian: variance / (4 pi sigma^2)
    expected = 1.0 / (4 * np.pi * 2.0**2)
    assert np.var(out[20:-20, 20:-20]) == pytest.approx(expected, rel=0.1)


def test_profile_recovers_the_slope_and_bounds_by_the_removed_roughness():
    rng = np.random.default_rng(2)
    y, x = np.mgrid[0:60, 0:300]
    dem = 0.05 * x * 0.5 + rng.normal(0.0, 0.01, x.shape)  # 0.5 m pixels: 5 % slope
    s, z, up, lo = dem_profile.profile(dem, 0.5, 3.0, (10.0, 15.0), (140.0, 15.0))
    slope = np.polyfit(s, z, 1)[0]
    assert slope == pytest.approx(0.05, rel=0.02)
    sigma_z = up[0] - z[0]
    assert 0.0 < sigma_z < 0.01, "the filter removed part of the 1 cm roughness"
    assert np.allclose(up - lo, 2 * sigma_z)
    with pytest.raises(ValueError, match="outside the DEM"):
        dem_profile.profile(dem, 0.5, 3.0, (10.0, 15.0), (400.0, 15.0))


def test_rover_drives_a_profile_made_from_a_dem(tmp_path):
    dem = dem_profile.synthetic_crater_field()
    s, z, up, lo = dem_profile.profile(dem, 0.25, 2.0, (2.0, 25.0), (48.0, 25.0))
    assert np.ptp(z) > 0.2, "the line crosses craters"
    path = tmp_path / "profile.csv"
    dem_profile.write(path, s, z, up, lo, "# synthetic crater field\n")
    assert (tmp_path / "profile_bounds.csv").exists()
    r = simulate_fmu(str(fmu_path("rover_mer")), stop_time=40.0, output_interval=0.1,
                     start_values={"terrain.profile": 8, "terrain.csv": str(path), "init.x": 2.0,
                                   "cmd.speed.all": 3.0, "contact.model": 2},
                     output=["chassis.x", "chassis.z", "chassis.pitch"])
    x_end = float(r["chassis.x"][-1])
    assert x_end > 14.0, "the rover drove into and out of the first crater"
    assert np.max(np.abs(r["chassis.pitch"])) > 0.005, "it felt the relief"
    # the chassis stays at its ride height above the profile
    ground = np.interp(np.asarray(r["chassis.x"]), s, z)
    clearance = np.asarray(r["chassis.z"]) - ground
    assert np.ptp(clearance[5:]) < 0.2
