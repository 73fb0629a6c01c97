"""The MuJoCo peer of tools/bench/rover_vs_mujoco.py (issue 10) is the same
rover: the generated MJCF loads, carries mer.toml's mass and wheels (read
here independently of the generator), places the wheels where our FMU's
kinematics puts them, couples the rockers as a differential, and drives the
same distance as our FMU on flat ground. Untimed: no speed is asserted.
"""
from __future__ import annotations

import math
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools" / "bench"))

mujoco = pytest.importorskip("mujoco")

import mujoco_rover  # noqa: E402
import peers  # noqa: E402
from conftest import fmu_path  # noqa: E402

MER = tomllib.loads((ROOT / "models" / "rover" / "mer.toml").read_text())
#: The time step rover_vs_mujoco.py finds MuJoCo needs on flat ground (the
#: largest candidate within 2 % of its 0.5 ms run and of ours).
FLAT_STEP = 0.01


def test_mjcf_loads_with_the_mass_and_wheels_of_mer_toml():
    r = mujoco_rover.Rover("flat", 0.002)
    m = r.model
    # seed 002 section 4.1.3: 174 kg; mer.toml splits it over 11 bodies
    expected = MER["chassis"]["mass"] + 2 * MER["rocker"]["mass"] + 2 * MER["bogie"]["mass"] + 6 * MER["wheel"]["mass"]
    assert expected == pytest.approx(174.0)
    assert float(m.body_mass.sum()) == pytest.approx(expected, rel=1e-12)
    tyres = [g for g in range(m.ngeom) if m.geom(g).name.startswith("tyre_")]
    assert len(tyres) == 6
    for g in tyres:
        assert m.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER
        assert m.geom_size[g][0] == pytest.approx(MER["geometry"]["wheel_radius"], rel=1e-12)
        assert 2 * m.geom_size[g][1] == pytest.approx(MER["geometry"]["wheel_width"], rel=1e-12)
        assert m.geom_friction[g][0] == pytest.approx(MER["contact"]["friction"])
    # the chassis carries mer.toml's principal inertias
    assert list(m.body_inertia[m.body("chassis").id]) == pytest.approx(MER["chassis"]["inertia"])
    # motors: kv = kp, integral gain = ki, total clamped at the torque limit
    assert m.actuator_gainprm[m.actuator("kv_left_front").id][0] == pytest.approx(MER["motor"]["kp"])
    assert m.actuator_gainprm[m.actuator("ki_left_front").id][0] == pytest.approx(MER["motor"]["ki"])
    j = m.joint("spin_left_front").id
    assert list(m.jnt_actfrcrange[j]) == pytest.approx([-MER["motor"]["torque_limit"], MER["motor"]["torque_limit"]])


def test_wheel_centres_match_the_fmu_kinematics():
    """Wheel centres relative to the chassis centre of mass, MuJoCo's forward
    kinematics of the MJCF against our FMU's wheel.*.centre_* outputs at t = 0
    (the FMU's own rocker-bogie kinematics; its rest pitch is 0.4 mrad, which
    moves the centres by < 0.5 mm)."""
    r = mujoco_rover.Rover("flat", 0.002)
    mujoco.mj_forward(r.model, r.data)
    chassis = r.data.body("chassis").xpos.copy()
    fmu = peers.FmpyRover("rover_mer")
    s = fmu.slave({"contact.model": 2, "terrain.profile": 1})
    names = ["chassis.x", "chassis.y", "chassis.z"]
    c = s.getReal([fmu.vr[n] for n in names])
    for w in mujoco_rover.WHEELS:
        ours = [a - b for a, b in zip(s.getReal([fmu.vr[f"wheel.{w}.centre_{k}"] for k in "xyz"]), c)]
        theirs = r.data.body(f"wheel_{w}").xpos - chassis
        assert list(theirs) == pytest.approx(ours, abs=1e-3), w
    s.terminate()
    s.freeInstance()


def test_rockers_turn_opposite_through_the_differential():
    """A torque on the left rocker alone turns both rockers, oppositely:
    the equality constraint is MuJoCo's differential (q_R = -q_L)."""
    r = mujoco_rover.Rover("flat", 0.002)
    m, d = r.model, r.data
    m.opt.gravity[:] = 0.0
    d.qpos[r.chassis_qpos + 2] += 1.0  # in the air: no ground contact
    left, right = m.joint("rocker_left").id, m.joint("rocker_right").id
    d.qfrc_applied[m.jnt_dofadr[left]] = 5.0
    mujoco.mj_step(m, d, 250)
    assert d.ncon == 0
    ql, qr = d.qpos[m.jnt_qposadr[left]], d.qpos[m.jnt_qposadr[right]]
    assert abs(ql) > 1e-3, "the push should turn the rockers"
    assert qr == pytest.approx(-ql, rel=1e-2, abs=1e-5)


def test_mujoco_and_the_fmu_drive_the_same_distance_on_flat_ground():
    """3 s at 2 rad/s from rest: MuJoCo at the step rover_vs_mujoco.py
    chooses (10 ms) against the FMU (Pacejka) within 2 %, and against the
    kinematic bound r * omega * t (pure rolling after a short start)."""
    fmu_path("rover_mer")
    ours = peers.FmpyRover("rover_mer").run("pacejka", "flat", stop=3.0).distance
    theirs = peers.mujoco_run("flat", FLAT_STEP, stop=3.0).distance
    rolling = MER["geometry"]["wheel_radius"] * peers.WHEEL_SPEED * 3.0
    assert 0.9 * rolling < ours <= rolling * 1.001
    assert theirs == pytest.approx(ours, rel=0.02)


def test_height_field_is_the_fmu_sinusoid():
    """The sinusoid's height field samples z = A sin(2 pi x / L) with the
    FMU's defaults (terrain.amplitude 2 cm, terrain.wavelength 1 m): MuJoCo's
    ground under a vertical ray (beside the rover) is compared with the
    formula."""
    md = peers.FmpyRover("rover_mer").var
    a, wl = float(md["terrain.amplitude"].start), float(md["terrain.wavelength"].start)
    sin = mujoco_rover.Sinusoid()
    assert (sin.amplitude, sin.wavelength) == (a, wl)
    m = mujoco.MjModel.from_xml_string(mujoco_rover.mjcf(terrain="sinusoid"))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    geom = m.geom("ground").id
    for x in [0.0, 0.13, 0.25, 0.61, 1.75, 3.3]:
        hit = np.array([-1], dtype=np.int32)
        dist = mujoco.mj_ray(m, d, np.array([x, 0.95, 1.0]), np.array([0.0, 0.0, -1.0]), None, 1, -1, hit)
        assert hit[0] == geom
        z = 1.0 - dist
        assert z == pytest.approx(a * math.sin(2 * math.pi * x / wl), abs=2e-5), x


def test_wheel_motors_are_pi_speed_controllers():
    """In the air (no gravity, no contact) a wheel commanded at 2 rad/s
    spins at 2 rad/s: the bearing damping d would leave a P-only controller
    d * omega / kp = 5 mrad/s short; the integral term removes that error.
    The torque stays within mer.toml's limit."""
    r = mujoco_rover.Rover("flat", 0.002)
    m, d = r.model, r.data
    m.opt.gravity[:] = 0.0
    d.qpos[r.chassis_qpos + 2] += 1.0
    r.command(2.0)
    mujoco.mj_step(m, d, 1500)
    assert d.ncon == 0
    p_only_error = MER["damping"]["wheel"] * 2.0 / MER["motor"]["kp"]
    assert p_only_error > 4e-3
    for w in mujoco_rover.WHEELS:
        j = m.joint(f"spin_{w}")
        # spin relative to the carrier (the chassis turns a little in reaction)
        assert d.qvel[m.jnt_dofadr[j.id]] == pytest.approx(2.0, abs=0.1 * p_only_error), w
        assert abs(d.qfrc_actuator[m.jnt_dofadr[j.id]]) <= MER["motor"]["torque_limit"] + 1e-9
