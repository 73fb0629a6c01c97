"""Seed 000's terrain pipeline: a DEM (here a synthetic crater field: no
satellite image can be fetched here), the Gaussian pre-filter, a profile
with elevation bounds, and the MER-class rover driving it."""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

from common import ROOT, fmu, plt, save, scenario

sys.path.insert(0, str(ROOT / "tools" / "terrain"))
import dem_profile  # noqa: E402


@scenario
def terrain_from_dem(out: Path) -> None:
    """DEM -> Gaussian filter -> profile z = g(x) with bounds (seed 000) -> the MER-class rover drives it."""
    pixel, sigma = 0.25, 2.0
    dem = dem_profile.synthetic_crater_field(pixel=pixel)
    s, z, up, lo = dem_profile.profile(dem, pixel, sigma, (2.0, 25.0), (48.0, 25.0))
    path = out / "terrain_profile.csv"
    dem_profile.write(path, s, z, up, lo, f"# synthetic crater field, sigma = {sigma} px\n")
    r = simulate_fmu(fmu("rover_mer"), stop_time=60.0, output_interval=0.1,
                     start_values={"terrain.profile": 8, "terrain.csv": str(path), "init.x": 2.0,
                                   "cmd.speed.all": 3.0, "contact.model": 2},
                     output=["chassis.x", "chassis.z", "chassis.pitch"] + [f"wheel.left_{w}.normal_force" for w in ("front", "middle", "rear")])
    fig, ax = plt.subplots(3, 1, figsize=(10, 9))
    ax[0].imshow(dem_profile.gaussian_filter(dem, sigma), origin="lower", extent=(0, dem.shape[1] * pixel, 0, dem.shape[0] * pixel), cmap="terrain")
    ax[0].plot([2, 48], [25, 25], "r-", lw=1)
    ax[0].set(title="Synthetic DEM after the Gaussian pre-filter; red: profile line", xlabel="x (m)", ylabel="y (m)")
    ax[1].plot(s, z, label="profile z")
    ax[1].fill_between(s, lo, up, alpha=0.3, label="elevation bounds z ± sigma_z")
    ax[1].plot(np.asarray(r["chassis.x"]), np.asarray(r["chassis.z"]) - float(r["chassis.z"][0]), label="rover chassis z (from its start)")
    ax[1].set(xlabel="x along the profile (m)", ylabel="z (m)")
    ax[1].legend(fontsize=8)
    for w in ("front", "middle", "rear"):
        ax[2].plot(r["chassis.x"], r[f"wheel.left_{w}.normal_force"], label=w)
    ax[2].set(xlabel="chassis x (m)", ylabel="normal force, left (N)")
    ax[2].legend(fontsize=8)
    for a in ax[1:]:
        a.grid(alpha=0.3)
    save(fig, out / "terrain_from_dem.png")
    print(f"  profile {len(s)} points, relief {np.ptp(z):.3f} m, sigma_z {up[0] - z[0]:.4f} m; rover reached x = {float(r['chassis.x'][-1]):.1f} m")
