"""libcosim's nanosecond clock and fmpy's step size give the rover and its controller one run (fmi2::nominal_step).

libcosim passes fmi2DoStep the difference fl(t_{k+1}) - fl(t_k) of its integer-nanosecond clock converted
to seconds, off 0.01 s by the rounding of the two time points; fmpy (tools/systems' master) passes 0.01. The
rover's internal steps (h / n fixed, or chosen from what remains of h by the step-size control) and the
controller's integrators took those last bits into every step, and the closed loop's start from rest on sand
(seed 004 EXP-1, traction control on, 4 s) amplified them: the controller's slip estimate differed by 0.7e-9
(fixed steps) and 1.9e-9 (numerics.rtol = 1e-4, max_step = 0.01) between the two masters, where
test_closed_loop_scenarios asserts 1e-9. The fmi2 layer now gives the model the step as the master meant it
(a whole number of nanoseconds up to the clock's rounding), so the two runs are the same bit for bit, with the
rover's fixed steps and with its step-size control. The motor torques follow the controller's command and are read by libcosim's
observer one sample late (as in test_closed_loop_scenarios.assert_same_run): compared one sample shifted, bit
for bit; the drive power (torque x spin rate) mixes the two samples there and is left out."""
from __future__ import annotations

import sys

import numpy as np
import pytest

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "tools" / "demo"))
import scenario_closed_loop as scl  # noqa: E402

ROVER = str(fmu_path("rover_mer"))
CONTROLLER = str(fmu_path("rover_controller"))
FOLLOWERS = {f"rover.wheel.{w}.motor_torque" for w in scl.WHEELS}
MIXED = {"rover.drive_power"}  # torque x spin rate: on libcosim one factor late, the other not
# Both settings spelled out, so the cases stay what their names say whichever is MER's default
# (models/rover/mer.toml: the step-size control since team15-h5; fixed 2 ms before).
NUMERICS = {"fixed 2 ms": {"numerics.rtol": 0.0, "numerics.max_step": 0.002},
            "step-size control": {"numerics.rtol": 1e-4, "numerics.max_step": 0.01}}


def exp1(work, numerics: dict, master: str) -> dict:
    ctl = {"controller.mode": 1, "goal.wheel_speed": scl.EXP1_WHEEL_SPEED, "traction.enabled": True}
    return scl.closed_loop(work / master, ROVER, CONTROLLER, rover_params={**scl.EXP1_ROVER, **numerics},
                           controller_params=ctl, stop=scl.EXP1_SHORT_STOP, rover_outputs=scl.EXP1_ROVER_OUT,
                           controller_outputs=scl.EXP1_CTL_OUT, master=master)


@pytest.mark.parametrize("case", list(NUMERICS))
def test_exp1_traction_control_is_the_same_run_bit_for_bit_on_libcosim_and_fmpy(tmp_path, case):
    a = exp1(tmp_path, NUMERICS[case], "fmpy")
    b = exp1(tmp_path, NUMERICS[case], "libcosim")
    n = len(b["time"])
    assert n == len(a["time"]) == round(scl.EXP1_SHORT_STOP / 0.01)
    assert np.allclose(a["time"], b["time"], rtol=0, atol=1e-12)
    assert np.any(a["time"] != b["time"]), "the masters' clocks differ in their last bits (the case this covers)"
    slip = max(float(np.max(np.abs(a[f"controller.ctl.slip.{w}"]))) for w in scl.WHEELS)
    print(f"EXP-1, {case}: x at {scl.EXP1_SHORT_STOP:g} s {a['rover.chassis.x'][-1]:.10f} m (fmpy) / "
          f"{b['rover.chassis.x'][-1]:.10f} m (libcosim); largest slip estimate {slip:.3f}")
    assert slip > 0.01, "the slip estimate the masters differed in is not trivially 0"
    for k in a:
        if k == "time" or k in MIXED:
            continue
        if k in FOLLOWERS:
            assert b[k][0] == 0.0 and np.array_equal(b[k][1:], a[k][:-1]), k
        else:
            assert np.array_equal(a[k], b[k]), (case, k, float(np.max(np.abs(a[k].astype(float) - b[k]))))
