"""The rover + controller closed loop on three masters: fmpy, libcosim, ecos.

The system (rover_mer + rover_controller, seed 000's position move on flat
ground) is written by tools/systems/closed_loop.py, never by hand, and run on

- ``fmpy``          our Jacobi master on fmpy's FMU2Slave (fmpy.ssp.simulate_ssp
                    starts every connected input at 0.0 and ignores the SSD's
                    parameter bindings: tools/systems/README.md),
- ``libcosim``      libcosimpy from the .ssp archive,
- ``libcosim_osp``  libcosimpy from the OSP system structure,
- ``ecos``          ecospy from the .ssp archive.

All three are Jacobi masters (every FMU steps from the inputs of the previous
communication point, then every connection transfers) that settle the
connected values in initialization mode first. ecos steps on the same time
grid as our fmpy master (t_k = t0 + k h, each step h), so the two must give
the same trajectory bit for bit; libcosim counts time in integer nanoseconds
and steps by t[k+1] - t[k] of that clock, which is h give or take a few ulps:
its trajectory is the fmpy master's on that grid bit for bit, and within
TRAJECTORY_TOL of the constant-grid one (the rover's response to ulps of h, fed
through the loop; measured 9.1e-14 m on chassis.x over the 20 s 5 m move). To keep the
file's time short (D11 of the issue 11 review), the run is a shortened copy of seed 000's
move: GOAL = 2 m instead of 5 m at the seed's speed and acceleration (0.3 m/s, 0.2 m/s^2;
the trapezoid ends at 2/0.3 + 0.3/0.2 = 8.2 s), STOP_TIME = 10 s. What is compared
(the masters' trajectories, bit for bit or within TRAJECTORY_TOL) does not depend on the
move's length; the full 5 m move is tests/test_closed_loop_scenarios.py's. Connected
inputs are recorded as their source outputs (closed_loop.run), so the rover's
cmd.torque.* are the controller's commands as the rover holds them.
"""
from __future__ import annotations

import shutil
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from conftest import ROOT, fmu_path

sys.path.insert(0, str(ROOT / "tools" / "systems"))
import closed_loop as cl  # noqa: E402  (tools/systems is not a package)
import make_systems as ms  # noqa: E402

WHEELS = ["left_front", "left_middle", "left_rear", "right_front", "right_middle", "right_rear"]
STEERED = ["left_front", "left_rear", "right_front", "right_rear"]
#: the shared contract (/tmp/team11 common.md, README "Closed loop"): what the controller reads of the rover
CONTRACT_MEASUREMENTS = (["chassis.x", "chassis.y", "chassis.yaw", "chassis.roll", "chassis.pitch", "chassis.vx",
                          "chassis.vy", "chassis.wz"]
                         + [f"wheel.{w}.{q}" for w in WHEELS for q in ("spin_rate", "normal_force", "contact_angle")]
                         # added by h8 (19:08) for the slip estimate's rigid-body wheel-centre velocity
                         + ["chassis.vz", "chassis.wx", "chassis.wy"])
#: ... and what it commands
CONTRACT_COMMANDS = [f"cmd.torque.{w}" for w in WHEELS] + [f"cmd.steer.{w}" for w in STEERED]

STEP = 0.01
STOP_TIME = 10.0
#: the shortened move (module docstring)
GOAL = 2.0
#: the OSP file runs a shortened copy of the move (the .ssp runs all of it)
OSP_STOP_TIME = 2.0
#: max |difference| of chassis.x between libcosim and the fmpy master (m), see the module docstring
TRAJECTORY_TOL = 1e-9

TRAJECTORY = ["rover.chassis.x", "rover.chassis.vx", "rover.chassis.yaw", "controller.ctl.x_ref",
              "controller.ctl.v_ref", "controller.ctl.traction_demand", "controller.ctl.goal_reached"] + [f"rover.cmd.torque.{w}" for w in WHEELS]
MASTERS = ["fmpy", "libcosim", "ecos"]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory):
    """Copies of the two FMUs (a rebuild of target/fmu mid-test cannot pull them away)."""
    d = tmp_path_factory.mktemp("closed-loop-fmus")
    out = {}
    for ident in ("rover_mer", "rover_controller"):
        out[ident] = d / f"{ident}.fmu"
        shutil.copyfile(fmu_path(ident), out[ident])
    return out


@pytest.fixture(scope="module")
def move(fmus, tmp_path_factory):
    """Seed 000's move on flat ground (the controller's defaults: position mode), written once."""
    return cl.write_closed_loop(tmp_path_factory.mktemp("move"), fmus["rover_mer"], fmus["rover_controller"],
                                rover_params={}, controller_params={"controller.mode": 0, "goal.distance": GOAL},
                                stop_time=STOP_TIME, step_size=STEP)


@pytest.fixture(scope="module")
def runs(move):
    return {m: cl.run(m, move, TRAJECTORY) for m in MASTERS}


def test_libcosim_from_the_osp_file_is_libcosim_from_the_ssp(fmus, tmp_path):
    """The OSP system structure (InitialValues, VariableConnections) gives what the .ssp gives, bit for bit,
    on the first OSP_STOP_TIME of the move (the whole move runs from the .ssp above)."""
    short = cl.write_closed_loop(tmp_path, fmus["rover_mer"], fmus["rover_controller"], rover_params={},
                                 controller_params={"controller.mode": 0, "goal.distance": GOAL},
                                 stop_time=OSP_STOP_TIME, step_size=STEP)
    a, b = cl.run("libcosim_osp", short, TRAJECTORY), cl.run("libcosim", short, TRAJECTORY)
    assert len(a["time"]) == round(OSP_STOP_TIME / STEP)
    for key in ["time", *TRAJECTORY]:
        assert np.array_equal(a[key], b[key]), key


def test_written_files_validate_and_connect_by_the_contract(move, fmus):
    """SSD + SSVs valid against the SSP 1.0 schemas; the connections are the contract's list (written out here,
    independently of the writer's name matching), the same in the SSD and the OSP file."""
    from fmpy.ssp.ssd import read_ssd

    assert len(cl.validate(move)) == 5  # 3 documents well formed, the SSP schema-valid, the OSP well formed
    ssd = read_ssd(str(move["ssp"]), validate=True)
    assert sorted(e.name for e in ssd.system.elements) == ["controller", "rover"]
    expected = ({("rover", n, "controller", n) for n in CONTRACT_MEASUREMENTS}
                | {("controller", n, "rover", n) for n in CONTRACT_COMMANDS})
    root = ET.parse(move["ssd"]).getroot()
    d = "{%s}" % ms.SSD_NS
    in_ssd = {(k.get("startElement"), k.get("startConnector"), k.get("endElement"), k.get("endConnector"))
              for k in root.iter(f"{d}Connection")}
    assert in_ssd == expected
    osp = ET.parse(move["osp"]).getroot()
    n = "{%s}" % ms.OSP_NS
    in_osp = set()
    for vc in osp.iter(f"{n}VariableConnection"):
        (a, b) = vc
        in_osp.add((a.get("simulator"), a.get("name"), b.get("simulator"), b.get("name")))
    assert in_osp == expected
    with zipfile.ZipFile(move["ssp"]) as z:
        assert sorted(z.namelist()) == sorted(["SystemStructure.ssd", "resources/rover.ssv", "resources/controller.ssv",
                                               "resources/rover_mer.fmu", "resources/rover_controller.fmu"])
        assert z.read("resources/rover_controller.fmu") == fmus["rover_controller"].read_bytes()
        rover_ssv = ET.fromstring(z.read("resources/rover.ssv"))
    v = "{%s}" % ms.SSV_NS
    (mode,) = [p for p in rover_ssv.iter(f"{v}Parameter") if p.get("name") == "motor.mode"]
    assert mode[0].tag == f"{v}Integer" and mode[0].get("value") == "1"  # torque mode, set by the writer


def test_the_loop_moves_the_rover(runs):
    """The comparison below is between trajectories that do something: the controller drives the rover
    through the (shortened) move of GOAL = goal.distance and stops it there on every master."""
    for m, r in runs.items():
        assert r["time"][-1] == pytest.approx(STOP_TIME, abs=1e-9) and len(r["time"]) == round(STOP_TIME / STEP), m
        assert np.max(np.abs(r["rover.cmd.torque.left_front"])) > 0.1, m
        assert abs(r["rover.chassis.x"][-1] - GOAL) < 0.1, m
        assert r["controller.ctl.goal_reached"][-1], m
        x = r["rover.chassis.x"]
        print(f"{m}: x({STOP_TIME:g} s) = {x[-1]:.4f} m, overshoot {x.max() - GOAL:.3f} m, goal reached at "
              f"{r['time'][np.argmax(r['controller.ctl.goal_reached'])]:.2f} s (model output)")


def test_ecos_gives_the_fmpy_masters_trajectory_bit_for_bit(runs):
    for key in TRAJECTORY:
        assert np.array_equal(runs["ecos"][key], runs["fmpy"][key]), key


def test_libcosim_differs_by_its_nanosecond_clock_only(runs, move):
    """libcosim (from the .ssp and from the OSP file) is the fmpy master on libcosim's clock bit for bit,
    and within TRAJECTORY_TOL of the fmpy master on t0 + k h."""
    on_ns = cl.run("fmpy", move, TRAJECTORY, grid="ns")
    for key in ["time", *TRAJECTORY]:
        assert np.array_equal(runs["libcosim"][key], on_ns[key]), key
    dx = float(np.max(np.abs(runs["libcosim"]["rover.chassis.x"] - runs["fmpy"]["rover.chassis.x"])))
    print(f"libcosim vs fmpy master: max |dx| = {dx:.2e} m over {STOP_TIME} s")
    assert dx <= TRAJECTORY_TOL


NON_DEFAULT_ROVER = {"contact.model": 4, "soil.name": 14}  # Bekker–Wong on lunar_nominal (defaults: 2, 16)
NON_DEFAULT_CONTROLLER = {"goal.distance": 2.0, "goal.speed": 0.2, "traction.enabled": True}


def test_non_default_values_reach_the_fmus_on_every_master(fmus, tmp_path):
    """A rover switch (contact model, soil), the rover's torque mode and non-default controller parameters
    (a Real, a Boolean) read back from the FMUs after the first step on every master."""
    paths = cl.write_closed_loop(tmp_path, fmus["rover_mer"], fmus["rover_controller"], rover_params=NON_DEFAULT_ROVER,
                                 controller_params=NON_DEFAULT_CONTROLLER, stop_time=0.05, step_size=STEP)
    model = {"rover": ms.read_model(fmus["rover_mer"]), "controller": ms.read_model(fmus["rover_controller"])}
    written = {f"rover.{k}": v for k, v in {**NON_DEFAULT_ROVER, "motor.mode": 1}.items()}
    written |= {f"controller.{k}": v for k, v in NON_DEFAULT_CONTROLLER.items()}
    for key, value in written.items():
        inst, _, name = key.partition(".")
        assert ms.typed_value(model[inst].variables[name], value) != ms.typed_value(
            model[inst].variables[name], _start(model[inst].variables[name])), f"{key} = {value!r} is its default"
    for m in [*MASTERS, "libcosim_osp"]:
        r = cl.run(m, paths, list(written))
        for key, value in written.items():
            assert r[key][0] == value, f"{m}: {key} reads {r[key][0]!r}, the system file holds {value!r}"


def _start(v: ms.Variable):
    return {"Real": float, "Integer": int}.get(v.type, lambda s: s in ("true", "1"))(v.start)


def test_switches_by_item_name_and_the_rovers_own_preset(fmus, tmp_path):
    """A switch may be given by its item name (the file holds its number); the controller's vehicle.preset
    defaults to the rover's own vehicle (rover_tohoku -> tohoku), so its geometry and tau_sat are the rover's."""
    paths = cl.write_closed_loop(tmp_path / "mer", fmus["rover_mer"], fmus["rover_controller"],
                                 rover_params={"contact.model": "bekker_wong", "soil.name": "lunar_nominal"},
                                 controller_params={"controller.mode": "position"}, stop_time=1.0, step_size=STEP)
    system = cl.read_system(paths["ssp"], tmp_path)
    assert system.component("rover").values == {"motor.mode": 1, "contact.model": 4, "soil.name": 14}
    assert system.component("controller").values == {"vehicle.preset": 1, "controller.mode": 0}
    tohoku = cl.write_closed_loop(tmp_path / "tohoku", fmu_path("rover_tohoku"), fmus["rover_controller"],
                                  rover_params={}, controller_params={}, stop_time=1.0, step_size=STEP)
    assert cl.read_system(tohoku["ssp"], tmp_path / "tohoku").component("controller").values == {
        "vehicle.preset": 2}  # and no traction.peak_friction: rover_tohoku's default contact model is Yoshida's


def test_the_feasibility_checks_mu_max_is_the_rovers_pacejka_peak(fmus, tmp_path):
    """One source of truth for mu_max: under the Pacejka contact the writer gives the controller's
    traction.peak_friction the rover's contact.pacejka.D (its start value, read here from the rover's own
    modelDescription, or the value given); under another contact model (no single peak factor) the
    controller's start value stays; a value given for the controller wins. Read from the written SSV, and
    back from the FMU for the default case."""
    rover, ctl = ms.read_model(fmus["rover_mer"]), ms.read_model(fmus["rover_controller"])
    d_start = float(rover.variables["contact.pacejka.D"].start)
    mu_start = float(ctl.variables["traction.peak_friction"].start)
    assert rover.variables["contact.model"].start == str(rover.variables["contact.model"].items["pacejka"])
    assert d_start != mu_start  # else the test could not tell the two apart
    cases = [({}, {}, d_start), ({"contact.pacejka.D": 0.7}, {}, 0.7),
             ({"contact.model": "pacejka", "contact.pacejka.D": 0.8}, {"traction.peak_friction": 0.3}, 0.3),
             ({"contact.model": "bekker_wong"}, {}, mu_start), ({"contact.model": "coulomb"}, {}, mu_start)]
    for k, (rover_params, controller_params, want) in enumerate(cases):
        paths = cl.write_closed_loop(tmp_path / str(k), fmus["rover_mer"], fmus["rover_controller"],
                                     rover_params=rover_params, controller_params=controller_params,
                                     stop_time=STEP, step_size=STEP)
        values = cl.read_system(paths["ssp"], tmp_path / str(k)).component("controller").values
        assert values.get("traction.peak_friction", mu_start) == want, (rover_params, controller_params)
        if k == 0:  # and the FMU runs with it (one run: the others differ only in the written value)
            r = cl.run("fmpy", paths, ["controller.traction.peak_friction"])
            assert r["controller.traction.peak_friction"][0] == want


def test_writer_refuses_what_does_not_fit(fmus, tmp_path):
    def write(**kw):
        args = dict(rover_params={}, controller_params={}, stop_time=1.0, step_size=STEP) | kw
        cl.write_closed_loop(tmp_path, fmus["rover_mer"], fmus["rover_controller"], **args)

    bad = [
        (dict(rover_params={"motor.mode": 2}), "rover.motor.mode = 2: the closed loop commands torques"),
        (dict(rover_params={"cmd.torque.left_front": 1.0}), "rover.cmd.torque.left_front is an input driven by a connection"),
        (dict(rover_params={"soil.name": 99}), "soil.name = 99 is outside the allowed range [0.0, 16.0]"),
        (dict(controller_params={"no.such": 1.0}), "no variable named 'no.such'"),
        (dict(controller_params={"ctl.x_ref": 1.0}), "controller.ctl.x_ref has causality 'output'"),
        (dict(step_size=0.0), "step_size = 0.0 must be finite and > 0"),
        (dict(stop_time=-1.0), "stop_time = -1.0 must be > start_time = 0.0"),
        (dict(rover_params={"contact.model": "bekker"}), "rover.contact.model = 'bekker': not an item, allowed"),
        (dict(controller_params={"vehicle.preset": "tohoku"}),
         "controller.vehicle.preset = 2 (tohoku) is another vehicle than rover (rover_mer); allowed mer = 1 or custom = 4"),
    ]
    for kw, message in bad:
        with pytest.raises(ms.ExperimentError) as e:
            write(**kw)
        assert message in str(e.value), (kw, str(e.value))
    with pytest.raises(ms.ExperimentError, match="controller .*wheel_rig.fmu.* inputs with no rover output"):
        cl.write_closed_loop(tmp_path, fmus["rover_mer"], fmu_path("wheel_rig"), rover_params={}, controller_params={},
                             stop_time=1.0, step_size=STEP)


def bound_parameter_set(paths):
    """The SSD's bound SSV values as one fmpy ParameterSet (names prefixed by the component): simulate_ssp
    applies only its parameter_set argument, not the bindings."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    bound = ParameterSet(name="bound")
    for comp in read_ssd(str(paths["ssp"]), validate=True).system.elements:
        for p in comp.parameterBindings[0].parameterValues[0].parameters:
            q = Parameter(name=f"{comp.name}.{p.name}")
            q.type, q.value = p.type, p.value
            bound.parameters.append(q)
    return bound


def test_why_not_fmpy_ssp_simulate_ssp(tmp_path):
    """fmpy 0.3.32's simulate_ssp starts every connected input at 0.0: its first step ignores what the
    driving FMU outputs after initialization. Shown on a system whose driver outputs a non-zero value from the
    start (the wheel rig's drive torque into the rover's cmd.torque.all; the rover's applied torque is its
    output wheel.<id>.motor_torque): 0.0 N·m in simulate_ssp's first step, the rig's torque on our masters.
    If fmpy ever fixes this, this test fails and simulate_ssp can be the fmpy master."""
    from fmpy.ssp.simulation import simulate_ssp

    rover, rig = ms.read_model(fmu_path("rover_mer")), ms.read_model(fmu_path("wheel_rig"))
    comps = [cl.Component("rover", rover, cl.checked_values(rover, {"motor.mode": 1}, "rover", {"cmd.torque.all"})),
             cl.Component("rig", rig, cl.checked_values(rig, {"rig.drive_mode": 2, "cmd.carriage_speed": 0.3}, "rig",
                                                        {"cmd.omega"}))]
    conns = [cl.Connection("rig", "drive_torque", "rover", "cmd.torque.all"),
             cl.Connection("rover", "wheel.left_front.spin_rate", "rig", "cmd.omega")]
    paths = cl.write_system(tmp_path, comps, conns, start_time=0.0, stop_time=0.03, step_size=STEP)
    cl.validate(paths)
    bound = bound_parameter_set(paths)
    fmpy_ssp = simulate_ssp(str(paths["ssp"]), start_time=0.0, stop_time=0.03, step_size=STEP, parameter_set=bound)
    key = "rover.wheel.left_front.motor_torque"
    ours = {m: cl.run(m, paths, [key, "rig.drive_torque"]) for m in ("fmpy", "libcosim", "ecos")}
    rig_torque = ours["fmpy"]["rig.drive_torque"][0]
    assert abs(rig_torque) > 1.0 and np.all(ours["fmpy"]["rig.drive_torque"] == rig_torque)  # constant here
    for m, r in ours.items():
        assert r[key][0] == pytest.approx(rig_torque, rel=1e-12), m
    assert fmpy_ssp[key][0] == 0.0 and fmpy_ssp[key][1] == pytest.approx(rig_torque, rel=1e-12)


def test_component_order_does_not_matter(move, tmp_path):
    """Jacobi masters: the system written with the controller listed first gives the same trajectory bit for
    bit on every master (a Gauss–Seidel master would feed the first FMU's new outputs to the second)."""
    system = cl.read_system(move["ssp"], tmp_path)
    short = 0.5
    reordered = cl.write_system(tmp_path / "reordered", system.components[::-1], system.connections,
                                start_time=0.0, stop_time=short, step_size=STEP)
    ordered = cl.write_system(tmp_path / "ordered", system.components, system.connections,
                              start_time=0.0, stop_time=short, step_size=STEP)
    assert ET.parse(reordered["ssd"]).getroot().find(".//{%s}Component" % ms.SSD_NS).get("name") == "controller"
    for m in ("fmpy", "libcosim", "ecos"):
        a, b = cl.run(m, ordered, TRAJECTORY), cl.run(m, reordered, TRAJECTORY)
        for key in TRAJECTORY:
            assert np.array_equal(a[key], b[key]), (m, key)


def test_command_line_writes_runs_and_refuses(fmus, tmp_path):
    import subprocess

    script = ROOT / "tools" / "systems" / "closed_loop.py"
    base = [sys.executable, str(script), str(fmus["rover_mer"]), str(fmus["rover_controller"]), "--step-size", "0.01"]
    r = subprocess.run(base + ["-o", str(tmp_path / "ok"), "--stop-time", "0.1", "--controller", "traction.enabled=true",
                               "--run", "ecos", "--print", "controller.traction.enabled"], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "ok" / "closed_loop.ssp").is_file() and (tmp_path / "ok" / "osp" / "OspSystemStructure.xml").is_file()
    assert "ecos: t = 0.1 s: controller.traction.enabled = True" in r.stdout
    r = subprocess.run(base + ["-o", str(tmp_path / "bad"), "--stop-time", "1", "--controller", "goal.speed=99"],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "controller.goal.speed = 99 is outside the allowed range [0.001, 10.0]" in r.stderr


def test_steering_reaches_the_rover_and_every_master_agrees(fmus, tmp_path):
    """A waypoint course (the controller's path mode, corner steering): the four steering commands reach the
    rover and turn it, and the masters agree as on the straight move (ecos = fmpy bit for bit, libcosim within
    TRAJECTORY_TOL). Waypoints use FMI array names (goal.waypoint[k].x), which every master sets."""
    ctl = {"controller.mode": "waypoints", "goal.waypoint_count": 3, "goal.waypoint[1].x": 2.0,
           "goal.waypoint[1].y": 0.5, "goal.waypoint[2].x": 4.0, "goal.waypoint[2].y": 1.5}
    paths = cl.write_closed_loop(tmp_path, fmus["rover_mer"], fmus["rover_controller"], rover_params={},
                                 controller_params=ctl, stop_time=4.0, step_size=STEP)
    keys = ["rover.chassis.x", "rover.chassis.y", "rover.chassis.yaw", "controller.goal.waypoint[2].y"] + [
        f"rover.cmd.steer.{w}" for w in STEERED]
    r = {m: cl.run(m, paths, keys) for m in ("fmpy", "libcosim", "ecos")}
    for m in r:
        assert r[m]["controller.goal.waypoint[2].y"][0] == 1.5, m
    assert r["fmpy"]["rover.chassis.y"][-1] > 0.1 and r["fmpy"]["rover.chassis.yaw"][-1] > 0.05
    for w in STEERED:
        assert np.max(np.abs(r["fmpy"][f"rover.cmd.steer.{w}"])) > 0.01, w
    for key in keys:
        assert np.array_equal(r["ecos"][key], r["fmpy"][key]), key
    for key in ("rover.chassis.x", "rover.chassis.y"):
        assert np.max(np.abs(r["libcosim"][key] - r["fmpy"][key])) <= TRAJECTORY_TOL, key


def test_an_fmu_that_refuses_to_initialize_is_reported_by_every_master(fmus, tmp_path):
    """A missing goal (waypoints mode, no waypoints): the controller answers fmi2Error at initialization. Every
    master raises MasterError with the controller's message. Needed because, measured here, ecos' own init
    returns true as if the FMU had accepted, and libcosim ends the whole process (std::terminate on a
    cosim::error from its worker thread): run() first initializes each component alone through fmpy."""
    import subprocess

    paths = cl.write_closed_loop(tmp_path, fmus["rover_mer"], fmus["rover_controller"], rover_params={},
                                 controller_params={"controller.mode": "waypoints"}, stop_time=0.05, step_size=STEP)
    for m in MASTERS:
        with pytest.raises(cl.MasterError) as e:
            cl.run(m, paths, ["rover.chassis.x"])
        assert f"{m}: " in str(e.value) and "goal.waypoint_count = 0 is not allowed" in str(e.value), str(e.value)
    from ecospy import EcosSimulation

    with EcosSimulation(ssp_path=str(paths["ssp"]), step_size=STEP) as sim:
        assert sim.init(start_time=0.0, parameter_set=cl.PARAMETER_SET)  # ecos' own answer: accepted
        sim.terminate()
    code = ("from libcosimpy.CosimExecution import CosimExecution as E; "
            f"ex = E.from_ssp_file({str(paths['ssp'])!r}); ex.step(); print('survived')")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode != 0 and "survived" not in r.stdout and "goal.waypoint_count = 0" in r.stderr


#: the rover's outputs that follow its cmd.torque inputs as soon as they are set (no step needed) and the
#: controller's that follow its measurement inputs: a master that samples before the output -> input transfer
#: sees the previous step's value
INPUT_FOLLOWERS = {f"rover.wheel.{w}.motor_torque" for w in WHEELS} | {"rover.drive_power",
                                                                      "controller.ctl.traction_available"}


def test_fmpy_ssp_simulate_ssp_on_the_closed_loop(fmus, tmp_path):
    """The rover + controller loop once through fmpy.ssp.simulate_ssp (fmpy 0.3.32) with the SSV values passed
    as its parameter_set (it ignores the SSD's bindings), 2 s of the move: because the controller outputs zero
    commands at t0 (no feedthrough), simulate_ssp's zero start of connected inputs costs nothing on this loop,
    and it gives our fmpy master's trajectory bit for bit on every recorded output except INPUT_FOLLOWERS,
    which it samples before the transfer (the value of one step earlier: asserted for the motor torques);
    it labels each row with the step's start time (ours: the time after the step). Why it is still not the
    fmpy master: tools/systems/README.md ("Closed loop")."""
    from fmpy.ssp.simulation import simulate_ssp

    stop = 2.0
    paths = cl.write_closed_loop(tmp_path, fmus["rover_mer"], fmus["rover_controller"], rover_params={},
                                 controller_params={"controller.mode": 0, "goal.distance": GOAL},
                                 stop_time=stop, step_size=STEP)
    bound = bound_parameter_set(paths)
    s = simulate_ssp(str(paths["ssp"]), start_time=0.0, stop_time=stop, step_size=STEP, parameter_set=bound)
    keys = [k for k in s.dtype.names if k != "time"]
    ours = cl.run("fmpy", paths, keys)
    assert len(s) == len(ours["time"]) == round(stop / STEP)
    assert np.allclose(s["time"] + STEP, ours["time"], rtol=0, atol=1e-12)
    assert "rover.chassis.x" in keys and "controller.ctl.x_ref" in keys and len(keys) > 150
    assert np.max(ours["rover.chassis.x"]) > 0.05, "the loop moves the rover"
    differ = {k for k in keys if not np.array_equal(s[k], ours[k])}
    print(f"simulate_ssp vs our fmpy master: {len(keys) - len(differ)} of {len(keys)} outputs bit for bit; "
          f"differ: {sorted(differ)}")
    assert differ <= INPUT_FOLLOWERS
    for w in WHEELS:
        k = f"rover.wheel.{w}.motor_torque"
        assert s[k][0] == 0.0 and np.array_equal(s[k][1:], ours[k][:-1]), k
