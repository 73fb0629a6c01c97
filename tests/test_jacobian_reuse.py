"""The contact Jacobian reused by the step-size control (crates/rover docs,
"Step-size control"; numerics.jacobian_reuse, numerics.jacobian_angle) and
the iteration matrix kept with it ("The kept iteration matrix";
numerics.iteration_joint_tolerance),
through fmpy on every rover FMU, driven and parked (motors off: the rover
rolls freely, on the height field back and forth in a trough). The switch
acts (1 = a fresh Jacobian at every internal step gives other bits than the
preset's reuse), and the reused Jacobian is as accurate as a fresh one
against an independent reference, the same FMU at fixed 1 ms steps
(numerics.rtol = 0), on flat ground and on a sinusoidal height field.
Values outside the declared ranges are refused with fmi2Error
(tests/test_bounds.py checks every declared range is the enforced one)."""
from __future__ import annotations

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException

from conftest import fmu_path

ROVERS = ["rover_mer", "rover_tohoku", "rover_ed4060"]
SINUSOID = 6
OUT = ["chassis.x", "chassis.z", "chassis.pitch"]


def start_of(ident: str, name: str):
    md = read_model_description(str(fmu_path(ident)))
    return next(v.start for v in md.modelVariables if v.name == name)


def run(ident: str, ground: str, drive: bool = True, **numerics):
    md = read_model_description(str(fmu_path(ident)))
    starts = {v.name: v.start for v in md.modelVariables}
    r0 = float(starts["geometry.wheel_radius"])
    # Pacejka, driven at 0.25 m/s (motor.mode = speed), or parked (motor.mode = torque, no torque)
    sv = {"motor.mode": 2, "cmd.speed.all": 0.25 / r0} if drive else {"motor.mode": 1}
    sv["contact.model"] = 1
    if ground == "sinusoid":
        sv.update({"terrain.profile": SINUSOID, "terrain.amplitude": 0.3 * r0, "terrain.wavelength": 8 * r0})
    sv.update({f"numerics.{k}": v for k, v in numerics.items()})
    return simulate_fmu(str(fmu_path(ident)), start_time=0.0, stop_time=6.0, output_interval=0.01,
                        start_values=sv, output=OUT)


@pytest.mark.parametrize("drive", [True, False], ids=["driven", "parked"])
@pytest.mark.parametrize("ground", ["flat", "sinusoid"])
@pytest.mark.parametrize("ident", ROVERS)
def test_a_reused_jacobian_drives_as_accurately_as_a_fresh_one(ident, ground, drive):
    reuse = int(start_of(ident, "numerics.jacobian_reuse"))
    assert reuse > 1, "the presets reuse the Jacobian"
    kept = run(ident, ground, drive)
    fresh = run(ident, ground, drive, jacobian_reuse=1)
    ref = run(ident, ground, drive, rtol=0.0, max_step=0.001)
    if ground == "flat" and drive:
        # the switch acts: other bits (on the height field the contact
        # normals turn by more than numerics.jacobian_angle between steps,
        # so the Jacobian is formed afresh at nearly every step anyway)
        assert not np.array_equal(kept["chassis.x"], fresh["chassis.x"])
    err = {k: float(np.max(np.abs(r["chassis.x"] - ref["chassis.x"]))) for k, r in (("kept", kept), ("fresh", fresh))}
    dz = {k: float(np.max(np.abs(r["chassis.z"] - ref["chassis.z"]))) for k, r in (("kept", kept), ("fresh", fresh))}
    print(f"{ident} {ground} {'driven' if drive else 'parked'}: |x - x_ref| kept {err['kept']:.2e} m, "
          f"fresh {err['fresh']:.2e} m; |z - z_ref| kept {dz['kept']:.2e}, fresh {dz['fresh']:.2e} m")
    # as accurate as the fresh Jacobian: within 20 % of its error, or
    # 0.2 mm / 0.05 mm where that is smaller (1.5 m driven)
    assert err["kept"] <= max(1.2 * err["fresh"], err["fresh"] + 2e-4)
    assert dz["kept"] <= max(1.2 * dz["fresh"], dz["fresh"] + 5e-5)


@pytest.mark.parametrize("ident", ROVERS)
def test_the_kept_iteration_matrix_changes_results_far_below_the_step_error(ident):
    """Driven on flat ground, where the joints hold still and the kept
    iteration matrix is reused: the preset's tolerance against 0 (formed at
    every step), both against the fixed 1 ms reference."""
    tol = float(start_of(ident, "numerics.iteration_joint_tolerance"))
    assert tol == 1e-6, "the default"
    kept = run(ident, "flat")
    formed = run(ident, "flat", iteration_joint_tolerance=0.0)
    ref = run(ident, "flat", rtol=0.0, max_step=0.001)
    # the switch acts (other bits) ...
    assert not np.array_equal(kept["chassis.x"], formed["chassis.x"])
    d = {k: float(np.max(np.abs(kept[k] - formed[k]))) for k in OUT}
    e = float(np.max(np.abs(formed["chassis.x"] - ref["chassis.x"])))
    print(f"{ident} flat: kept vs formed |dx| {d['chassis.x']:.2e} m, |dz| {d['chassis.z']:.2e} m, "
          f"|dpitch| {d['chassis.pitch']:.2e} rad; formed vs 1 ms reference |dx| {e:.2e} m")
    # ... by far less than the step's own error against the reference
    assert d["chassis.x"] <= 1e-3 * e
    assert d["chassis.z"] <= 1e-9 and d["chassis.pitch"] <= 1e-9


@pytest.mark.parametrize("name, value", [("numerics.jacobian_reuse", 0), ("numerics.jacobian_reuse", 1001),
                                         ("numerics.jacobian_angle", 0.0), ("numerics.jacobian_angle", 2.0),
                                         ("numerics.iteration_joint_tolerance", -1e-9),
                                         ("numerics.iteration_joint_tolerance", 2e-3)])
def test_bad_reuse_settings_are_refused(name, value):
    with pytest.raises(FMICallException):
        simulate_fmu(str(fmu_path("rover_mer")), stop_time=0.1, start_values={name: value})
