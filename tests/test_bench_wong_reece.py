"""Our Wong-Reece wheel (the wheel_rig FMU with contact.model = bekker_wong,
through fmpy) against the independent numpy integration of
tools/bench/wong_reece_vs_numpy.py (the equations written out again,
tanh-sinh quadrature exact at the edge singularities, soil values read here
from models/soils.toml), on a grid of soils, slips and loads.

The rig solves the sinkage that carries the load; the numpy peer integrates
the stresses at that sinkage. The crate docs claim the default quadrature is
within 1e-4 of W of a fine reference: asserted here for the normal force
(against the imposed load), the drawbar pull and the torque (over r·W).
Untimed: the speed comparison is the script's, never a test.
"""
from __future__ import annotations

import math
import sys
import tomllib

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "tools" / "bench"))
import wong_reece_vs_numpy as peer  # noqa: E402

RIG = str(fmu_path("wheel_rig"))
MD = read_model_description(RIG)
SOIL_ITEMS = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "Soil").items}
BEKKER = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "ContactModel").items}[
    "bekker_wong"]
LIBRARY = {s["key"]: s for s in tomllib.loads((ROOT / "models" / "soils.toml").read_text())["soil"]}
#: the MER-class wheel of the benchmark
RADIUS, WIDTH = 0.13, 0.16
SOILS = ["dry_sand", "lete_sand", "lunar_nominal", "heavy_clay_wes_25", "sandy_loam_lll_22"]
SLIPS = [-0.3, 0.0, 0.3, 0.7]
LOADS = [40.0, 150.0]
#: the crate docs' stated tolerance of the default quadrature, of W
TOLERANCE = 1e-4


def soil(key: str) -> peer.Soil:
    s = LIBRARY[key]
    return peer.Soil(s["n"], s["kc"], s["kphi"], s["cohesion"], math.radians(s["friction_angle_deg"]),
                     s["shear_modulus"], s["a0"], s["a1"], s["rear_angle_ratio"])


@pytest.fixture(scope="module")
def unzipped(tmp_path_factory):
    return extract(RIG, unzipdir=str(tmp_path_factory.mktemp("rig")))


def rig(unzipped: str, key: str, slip: float, load: float) -> dict[str, float]:
    start = {
        "contact.model": BEKKER, "soil.name": SOIL_ITEMS[key],
        "rig.radius": RADIUS, "rig.width": WIDTH, "rig.load": load,
        "cmd.slip": slip, "cmd.reference_speed": 0.1,
    }
    r = simulate_fmu(unzipped, start_values=start, stop_time=0.01, output_interval=0.01,
                     output=["drawbar_pull", "drive_torque", "sinkage", "normal_force", "wheel_speed",
                             "carriage_speed"])[-1]
    return {k: float(r[k]) for k in r.dtype.names}


@pytest.mark.parametrize("key", SOILS)
def test_rig_forces_agree_with_the_independent_numpy_integration(unzipped, key):
    s = soil(key)
    worst = (0.0, "")
    for slip in SLIPS:
        for load in LOADS:
            out = rig(unzipped, key, slip, load)
            # the sinkage search's stated tolerance: its last root's forces are
            # interpolated to <= 1e-8 of W (contact-bekker INTERPOLATION_STEPS)
            assert out["normal_force"] == pytest.approx(load, rel=1e-8)
            # the peer's kinematics from the rig's own speeds
            sl, rho, lat = peer.kinematics(out["wheel_speed"], out["carriage_speed"], 0.0, RADIUS)
            assert float(sl) == pytest.approx(slip, abs=1e-12)
            w, dp, t, _ = peer.forces(s, RADIUS, WIDTH, out["sinkage"], sl, rho, lat, m=64)
            errors = {
                "W": abs(float(w) - load) / load,
                "DP": abs(float(dp) - out["drawbar_pull"]) / load,
                "T": abs(float(t) - out["drive_torque"]) / (RADIUS * load),
            }
            for name, e in errors.items():
                if e > worst[0]:
                    worst = (e, f"{name} at slip {slip}, load {load} N, sinkage {out['sinkage']:.5f} m")
    assert worst[0] < TOLERANCE, worst


def test_the_peer_is_converged_and_sees_the_edge_singularity():
    """The peer's own check: at m = 64 it agrees with m = 128 to 1e-12 of W on
    the low-n clay (n = 0.13, the hardest edge singularity) and a braked
    wheel (the split at the shear sign change)."""
    s = soil("heavy_clay_wes_25")
    for slip in (-0.5, 0.0, 0.8):
        sl = np.array(slip)
        rho = 1.0 - slip if slip >= 0 else 1.0 / (1.0 + slip)
        a = peer.forces(s, RADIUS, WIDTH, 0.2 * RADIUS, sl, rho, 0.2, m=64)
        b = peer.forces(s, RADIUS, WIDTH, 0.2 * RADIUS, sl, rho, 0.2, m=128)
        assert np.max(np.abs(a - b)) < 1e-12 * float(b[0]), (slip, a, b)
    # Bekker's flat-plate limit as an outside anchor: no shear strength and
    # the stress peak at bottom dead centre make W the plate integral
    # b * int_0^z p(z') dx over the chord, whose shallow limit is Bekker's
    # closed form W = b k sqrt(2 r) z^(n + 1/2) (3 - n) / 3 (Wong, Theory of
    # Ground Vehicles, sec. 2.5): within 1 % at z = 0.1 mm.
    flat = peer.Soil(1.0, 0.0, 1e6, 0.0, 0.0, 0.025, 0.0, 0.0, 0.0)
    z = 1e-4
    w = float(peer.forces(flat, RADIUS, WIDTH, z, np.array(0.0), 1.0, 0.0, m=64)[0])
    closed = WIDTH * 1e6 * math.sqrt(2 * RADIUS) * z ** 1.5 * (3 - 1.0) / 3
    assert w == pytest.approx(closed, rel=1e-2)
