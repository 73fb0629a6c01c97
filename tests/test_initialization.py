"""Initialization of the rover FMUs by the static solve (rover::equilibrium):
no transient in the first 10 ms at zero command, and a start the terrain
cannot carry refused with a clear fmi2Error message."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import fmu_path, open_fmu

PRESETS = ["rover_tohoku", "rover_ed4060", "rover_mer"]
SINUSOID, BEKKER = 6, 4
TERRAINS = {
    "flat": {},
    "sinusoid": {"terrain.profile": SINUSOID, "terrain.amplitude": 0.02, "terrain.wavelength": 1.5},
    "soil": {"contact.model": BEKKER},
}
RATES = ["chassis.vx", "chassis.vy", "chassis.vz", "chassis.wx", "chassis.wy", "chassis.wz"]


@pytest.mark.parametrize("terrain", list(TERRAINS))
@pytest.mark.parametrize("preset", PRESETS)
def test_the_first_10_ms_show_no_transient(preset, terrain):
    """From the solved rest state with zero command the chassis velocities
    after 10 ms stay below 1 cm/s and 0.05 rad/s (measured: < 1e-11 on flat
    ground and soil, 0.8 .. 4.7 mm/s on the sinusoid) (a start off equilibrium by
    1 mm of penetration would spring at ~0.1 m/s; the sinusoid's slope load
    passes from the held x, y to the regularised friction, which needs a
    creep speed of about a millimetre per second), and the suspension angles
    move by less than 1e-4 rad."""
    out = RATES + ["chassis.z", "rocker.left", "bogie.left", "bogie.right"]
    r = simulate_fmu(str(fmu_path(preset)), start_time=0.0, stop_time=0.01, output_interval=0.01,
                     start_values=TERRAINS[terrain], output=out)
    v = max(abs(r[n][-1]) for n in RATES[:3])
    w = max(abs(r[n][-1]) for n in RATES[3:])
    dang = max(abs(r[n][-1] - r[n][0]) for n in ["rocker.left", "bogie.left", "bogie.right"])
    print(f"{preset} {terrain}: |v| {v:.2e} m/s, |w| {w:.2e} rad/s, dangle {dang:.2e} rad")
    assert v < 1e-2 and w < 5e-2 and dang < 1e-4


def test_a_start_the_terrain_cannot_carry_is_refused_with_a_message(log):
    """On a 10 degree slope with limits.max_tilt = 0.05 rad the rover cannot
    stand within its tilt limit: fmi2ExitInitializationMode fails naming the
    start position."""
    o = open_fmu("rover_mer")
    s = o.slave(callbacks=log.callbacks, logging=True)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.setInteger([o.vr["terrain.profile"]], [2])
    s.setReal([o.vr["terrain.angle"], o.vr["terrain.x"], o.vr["limits.max_tilt"]], [0.1745, -20.0, 0.05])
    with pytest.raises(FMICallException):
        s.exitInitializationMode()
    text = log.text()
    assert "cannot be placed on the terrain at init.x = 0 m" in text and "no static equilibrium" in text, text
    s.freeInstance()
    o.cleanup()
