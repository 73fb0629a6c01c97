"""The host matrix: every FMU, one non-default experiment, every host.

For each FMU the same experiment (a non-default contact model, soil and
terrain where the FMU has them, non-default Real and Integer parameters, an
input held at a non-default value; 1 s at 10 ms; for rover_mer a second
experiment, rover_mer_long_steps: 2 s at 100 ms with numerics.max_step =
50 ms and numerics.load_tolerance = 0.02, the controlled step past 10 ms
under the curvature limit) runs through

1. ``fmpy``            fmpy's FMU2Slave, our step loop: the reference;
   ``fmpy_simulate``   fmpy.simulate_fmu with the values as start_values;
2. ``fmpy_all_starts`` the same, after writing every causality="parameter"
                       variable's declared start value first (what Modelica
                       and Simulink importers do): must be bit-identical to 1;
3. ``fmpy_ssp``        the generated .ssp through fmpy.ssp.simulation.simulate_ssp;
4. ``container``       an FMU container built by fmu-manipulation-toolbox from
                       the generated description, stepped by fmpy;
5. ``libcosim_api``    libcosimpy: add the slave, initial values through the API;
   ``libcosim_ssp``    libcosimpy: CosimExecution.from_ssp_file (the .ssp archive);
   ``libcosim_osp``    libcosimpy: CosimExecution.from_osp_config_file;
6. ``ecos_api``        ecospy: add the model and a parameter set through the API;
   ``ecos_ssp``        ecospy: EcosSimulation(ssp_path=...).

Every host is compared with host 1 on every Real output after each
communication step; the relative difference of an output is taken
against the largest magnitude that the outputs of its unit reach in the
reference run, and the test asks for <= 1e-9 (bit-identical for host 2). Where the host can read
variables back (fmpy, libcosim, ecos), every experiment value is also read
back after initialization and must be the value written. The system files are
written by tools/systems/make_systems.py, never by hand. The terminal summary
prints the table host x FMU.
"""
from __future__ import annotations

import math
import shutil
import sys
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pytest

from conftest import FMU_DIR, ROOT

sys.path.insert(0, str(ROOT / "tools" / "systems"))
import make_systems as ms  # noqa: E402  (tools/systems is not a package)

try:  # libcosim logs every FMI Library call at debug level: keep warnings only
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.WARNING)
except ImportError:  # pragma: no cover - libcosimpy is pinned in tests/requirements.txt
    pass

REL_TOL = 1e-9

# Switches by number (fmi2SetInteger): the same spec works for Enumeration- and Integer-typed switches.
COULOMB, PACEJKA, YOSHIDA, BEKKER = 1, 2, 3, 4
SOIL = {"custom": 0, "sandy_loam_lll_15": 2, "sandy_loam_lll_22": 3, "sandy_loam_michigan_23": 5, "lete_sand": 12, "lunar_nominal": 14}
PROFILE = {"slope": 2, "step": 3, "bump": 4, "sinusoid": 6}

EXPERIMENTS: dict[str, dict] = {
    "wheel_rig": {
        "parameters": {"contact.model": BEKKER, "soil.name": SOIL["lete_sand"], "contact.bekker.quadrature_order": 16,
                       "rig.radius": 0.13, "rig.width": 0.16, "rig.load": 107.6, "contact.bekker.n1": 0.5},
        "inputs": {"cmd.slip": 0.3},
    },
    "rover_mer": {
        "parameters": {"contact.model": BEKKER, "soil.name": SOIL["lunar_nominal"], "terrain.profile": PROFILE["sinusoid"],
                       "terrain.amplitude": 0.015, "terrain.wavelength": 0.8, "motor.torque_limit": 35.0,
                       "numerics.jacobian_reuse": 3, "numerics.iteration_joint_tolerance": 2e-6},
        "inputs": {"cmd.speed.all": 2.0},
    },
    "rover_tohoku": {
        "parameters": {"contact.model": PACEJKA, "soil.name": SOIL["lete_sand"], "terrain.profile": PROFILE["bump"],
                       "terrain.x": 0.1, "terrain.height": 0.02, "contact.pacejka.D": 0.9,
                       "differential.mode": 2,  # locked rockers
                       "numerics.jacobian_reuse": 1},  # a fresh contact Jacobian at every step
        "inputs": {"cmd.speed.all": 3.0},
    },
    "rover_ed4060": {
        "parameters": {"contact.model": YOSHIDA, "soil.name": SOIL["sandy_loam_michigan_23"],
                       "terrain.profile": PROFILE["step"], "terrain.x": 0.45, "terrain.height": 0.05,
                       "contact.yoshida.a1": 0.5, "numerics.jacobian_angle": 0.004},
        "inputs": {"cmd.torque.all": 60.0},
    },
    "wall_climb": {
        "parameters": {"theta_0": 0.7, "m_box": 45.0},
        "inputs": {"torque_u": 300.0},
    },
    "tracked_vehicle": {
        # a custom soil (soil.name = 0): the soil.* values as given
        "parameters": {"soil.name": SOIL["custom"], "soil.n": 1.0, "soil.cohesion": 800.0, "soil.friction_angle": 0.55,
                       "vehicle.drive_mode": 2, "vehicle.quadrature_points_length": 16, "vehicle.mass": 180.0},
        "inputs": {"cmd.left_torque": 25.0, "cmd.right_torque": 15.0},
    },
    "skid_steer": {
        "parameters": {"vehicle.forces": 2, "contact.model": PACEJKA, "soil.name": SOIL["sandy_loam_lll_22"],
                       "vehicle.drive_mode": 2, "vehicle.mass": 180.0, "contact.pacejka.D": 0.8},
        "inputs": {"cmd.left_speed": 3.0, "cmd.right_speed": 5.0},
    },
    # the step-size control's steps past 10 ms (numerics.max_step up to 0.1 s under the control): a
    # 100 ms communication step with max_step 50 ms and the curvature limit on (numerics.load_tolerance,
    # off by default; it binds on these waves at 50 ms), a non-default contact model and terrain
    "rover_mer_long_steps": {
        "parameters": {"contact.model": COULOMB, "terrain.profile": PROFILE["sinusoid"], "terrain.amplitude": 0.02,
                       "terrain.wavelength": 1.0, "numerics.max_step": 0.05, "numerics.load_tolerance": 0.02},
        "inputs": {"cmd.speed.all": 2.0},
        "stop_time": 2.0, "step_size": 0.1,
    },
    "rover_quasi_static": {
        # seed 000's quasi-static analysis: the Tohoku geometry with the seed's mass model on a sinusoid
        "parameters": {"rover.preset": 1, "mass.model": 2, "terrain.profile": PROFILE["sinusoid"],
                       "terrain.amplitude": 0.03, "terrain.wavelength": 0.8, "sweep.speed": 0.2,
                       "traction.mode": 2},
        "inputs": {"position": 0.1},
    },
}
for _spec in EXPERIMENTS.values():
    for _k, _v in {"start_time": 0.0, "stop_time": 1.0, "step_size": 0.01, "instance": "vehicle"}.items():
        _spec.setdefault(_k, _v)
#: Experiments on an FMU other than the one their key names.
FMU_OF = {"rover_mer_long_steps": "rover_mer"}

HOSTS = ["fmpy", "fmpy_simulate", "fmpy_all_starts", "fmpy_ssp", "container", "libcosim_api", "libcosim_ssp", "libcosim_osp",
         "ecos_api", "ecos_ssp"]

#: (fmu, host) -> what the table shows; filled by the tests, printed by conftest's terminal summary.
RESULTS: dict[tuple[str, str], str] = {}


class HostFailure(AssertionError):
    """A host refused or lost part of the experiment (the message says which host, variable and value)."""


@dataclass
class Case:
    """One FMU's experiment: the FMU copied out of target/fmu, its system files, the reference run."""

    ident: str
    fmu: Path
    model: ms.ModelInfo
    exp: ms.Experiment
    files: ms.SystemFiles
    workdir: Path

    @property
    def outputs(self) -> list[str]:
        return [v.name for v in self.model.outputs()]

    @property
    def units(self) -> list[str]:
        return [v.unit for v in self.model.outputs()]

    @property
    def steps(self) -> int:
        return round((self.exp.stop_time - self.exp.start_time) / self.exp.step_size)

    def typed_start(self, v: ms.Variable):
        """A parameter's declared start, in its type."""
        if v.type == "Real":
            return float(v.start)
        if v.type in ("Integer", "Enumeration"):
            return int(v.start)
        if v.type == "Boolean":
            return v.start in ("true", "1")
        return v.start


_CASES: dict[str, Case] = {}
_REFERENCE: dict[str, np.ndarray] = {}


@pytest.fixture(scope="module", autouse=True)
def _remove_work_directories():
    """The FMU copies, generated files and unzipped instances live in one temporary directory per FMU."""
    yield
    for c in _CASES.values():
        shutil.rmtree(c.workdir, ignore_errors=True)
    _CASES.clear()
    _REFERENCE.clear()


def case(ident: str) -> Case:
    """The FMU (copied, so a rebuild of target/fmu mid-test cannot pull it away) and its generated files."""
    if ident not in _CASES:
        src = FMU_DIR / f"{FMU_OF.get(ident, ident)}.fmu"
        assert src.exists(), f"{src} was not built (the bundler builds every FMU before the tests)"
        work = Path(tempfile.mkdtemp(prefix=f"hostmatrix-{ident}-"))
        fmu = work / src.name
        shutil.copyfile(src, fmu)
        model = ms.read_model(fmu)
        exp = ms.make_experiment(model, EXPERIMENTS[ident])
        files = ms.write_all(fmu, EXPERIMENTS[ident], work / "systems")
        _CASES[ident] = Case(ident, fmu, model, exp, files, work)
    return _CASES[ident]


# ---------------------------------------------------------------- fmpy hosts


def _fmpy_slave(c: Case, fmu: Path, name: str = "vehicle"):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    unzip = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="fmpy-", dir=c.workdir))
    s = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    s.instantiate()
    return s, {v.name: v.valueReference for v in md.modelVariables}


def _fmpy_get(s, vr: int, v: ms.Variable):
    if v.type == "Real":
        return s.getReal([vr])[0]
    if v.type in ("Integer", "Enumeration"):
        return s.getInteger([vr])[0]
    if v.type == "Boolean":
        return bool(s.getBoolean([vr])[0])
    return s.getString([vr])[0].decode()


def _check_read_back(host: str, c: Case, read) -> None:
    """Every experiment value, read back after initialization, is the value written."""
    for name, value in c.exp.values().items():
        got = read(name)
        if got != value:
            raise HostFailure(f"{host}, {c.ident}: {name} reads {got!r} after initialization, the experiment set {value!r}")


def run_fmpy(c: Case, all_starts: bool = False, only_starts: list[str] | None = None, steps: int | None = None,
             grid: str = "constant"):
    """fmpy FMU2Slave step loop; with all_starts, every parameter's declared start is written first
    (only_starts: just those parameters' starts, to find which ones change the result).

    grid "constant": the communication points are start + k*h and every step is h. Other hosts step
    by differences of their time points, which differ from h by a few ulps from step to step:
    "ns" is libcosim's grid (integer nanoseconds: t_k = (k*h_ns)/1e9, step t_(k+1) - t_k), "product"
    fmpy.simulate_fmu's (t_k = start + k*h, step t_(k+1) - t_k)."""
    s, vrs = _fmpy_slave(c, c.fmu)
    s.setupExperiment(startTime=c.exp.start_time)
    if all_starts or only_starts:
        for v in c.model.parameters():
            if v.start is not None and (only_starts is None or v.name in only_starts):
                ms.set_value(s, vrs[v.name], v, c.typed_start(v))
    for name, value in c.exp.values().items():
        ms.set_value(s, vrs[name], c.model.variables[name], value)
    s.enterInitializationMode()
    s.exitInitializationMode()
    _check_read_back("fmpy", c, lambda n: _fmpy_get(s, vrs[n], c.model.variables[n]))
    out_vrs = [vrs[n] for n in c.outputs]
    h_ns, t0_ns = round(c.exp.step_size * 1e9), round(c.exp.start_time * 1e9)
    rows = []
    for k in range(steps or c.steps):
        if grid == "ns":
            t, t_next = (t0_ns + k * h_ns) / 1e9, (t0_ns + (k + 1) * h_ns) / 1e9
            s.doStep(t, t_next - t)
        elif grid == "product":
            t, t_next = c.exp.start_time + k * c.exp.step_size, c.exp.start_time + (k + 1) * c.exp.step_size
            s.doStep(t, t_next - t)
        else:
            s.doStep(c.exp.start_time + k * c.exp.step_size, c.exp.step_size)
        rows.append(s.getReal(out_vrs))
    s.terminate()
    s.freeInstance()
    return np.array(rows)


def reference(c: Case) -> np.ndarray:
    if c.ident not in _REFERENCE:
        _REFERENCE[c.ident] = run_fmpy(c)
    return _REFERENCE[c.ident]


def run_fmpy_simulate(c: Case) -> np.ndarray:
    """fmpy.simulate_fmu with the experiment's values as start_values (fmpy's own start-value path)."""
    from fmpy import simulate_fmu

    r = simulate_fmu(str(c.fmu), start_time=c.exp.start_time, stop_time=c.exp.stop_time,
                     step_size=c.exp.step_size, output_interval=c.exp.step_size,
                     start_values=dict(c.exp.values()), output=c.outputs, fmi_type="CoSimulation")
    if len(r) != c.steps + 1:
        raise HostFailure(f"fmpy_simulate, {c.ident}: {len(r)} rows for {c.steps} steps")
    return np.array([[r[n][k] for n in c.outputs] for k in range(1, c.steps + 1)])


def run_fmpy_ssp(c: Case) -> np.ndarray:
    """fmpy.ssp: read_ssd (validates against the SSP 1.0 schema), simulate_ssp with the SSD's own values.

    fmpy 0.3.32's simulate_ssp does not apply the ParameterBindings it reads; it applies the
    parameter_set argument, whose names must carry the component path ("vehicle.contact.model"), and
    its set_value turns every Boolean string into True. So the bound set is passed on, with the
    component prefix and typed Booleans: the values are still the ones the generated file holds.
    """
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    ssd = read_ssd(str(c.files.ssp), validate=True)
    (comp,) = [e for e in ssd.system.elements if e.name == c.exp.instance]
    bound = ParameterSet(name=c.exp.instance)
    for binding in comp.parameterBindings:
        for pset in binding.parameterValues:
            for p in pset.parameters:
                q = Parameter(name=f"{comp.name}.{p.name}")
                q.type, q.value = p.type, (p.value == "true") if p.type == "Boolean" else p.value
                bound.parameters.append(q)
    if sorted(p.name for p in bound.parameters) != sorted(f"{comp.name}.{n}" for n in c.exp.values()):
        raise HostFailure(f"fmpy_ssp, {c.ident}: the SSD binds {[p.name for p in bound.parameters]}")
    r = simulate_ssp(str(c.files.ssp), start_time=c.exp.start_time, stop_time=c.exp.stop_time,
                     step_size=c.exp.step_size, parameter_set=bound)
    # simulate_ssp records each row after the step, labelled with the step's start time; it steps
    # while time < stop_time with an accumulated float time, so it may take one step more.
    return np.array([[r[f"{comp.name}.{n}"][k] for n in c.outputs] for k in range(c.steps)])


def run_container(c: Case) -> np.ndarray:
    """fmu-manipulation-toolbox builds a container FMU from the generated JSON; fmpy steps it."""
    from fmu_manipulation_toolbox.assembly import Assembly

    d = c.files.container_json.parent
    Assembly(c.files.container_json.name, fmu_directory=d).make_fmu()
    container = d / f"{c.model.model_identifier}_container.fmu"
    s, vrs = _fmpy_slave(c, container, "container")
    missing = [n for n in c.outputs if n not in vrs]
    if missing:
        raise HostFailure(f"container, {c.ident}: outputs not exposed: {missing}")
    s.setupExperiment(startTime=c.exp.start_time)
    s.enterInitializationMode()
    s.exitInitializationMode()
    out_vrs = [vrs[n] for n in c.outputs]
    rows = []
    for k in range(c.steps):
        s.doStep(c.exp.start_time + k * c.exp.step_size, c.exp.step_size)
        rows.append(s.getReal(out_vrs))
    s.terminate()
    s.freeInstance()
    return np.array(rows)


# ---------------------------------------------------------------- libcosim


def _cosim_refs(ex, idx) -> dict[str, object]:
    return {v.name.decode(): v for v in ex.slave_variables(idx)}


def _cosim_missing(host: str, c: Case, refs) -> None:
    missing = [f"{n} ({c.model.variables[n].type})" for n in c.exp.values() if n not in refs]
    if missing:
        raise HostFailure(f"{host}, {c.ident}: libcosim does not list the variables {missing}, so it cannot set them "
                          "(libcosim ignores FMI 2.0 Enumeration variables)")


def _cosim_run(host: str, c: Case, ex, idx) -> np.ndarray:
    from libcosimpy.CosimObserver import CosimObserver

    refs = _cosim_refs(ex, idx)
    _cosim_missing(host, c, refs)
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    out = [refs[n].reference for n in c.outputs]
    rows = []
    for k in range(c.steps):
        if not ex.step():
            raise HostFailure(f"{host}, {c.ident}: step {k} failed: {ex.status()}")
        if k == 0:
            def read(n):
                v, r = c.model.variables[n], refs[n].reference
                if v.type == "Real":
                    return obs.last_real_values(idx, [r])[0]
                if v.type in ("Integer", "Enumeration"):
                    return obs.last_integer_values(idx, [r])[0]
                if v.type == "Boolean":
                    return obs.last_boolean_values(idx, [r])[0]
                v = obs.last_string_values(idx, [r])[0]
                # libcosimpy returns String values as bytes
                return v.decode() if isinstance(v, bytes) else v

            # parameters are fixed and inputs unconnected: after one step they still hold what was set
            _check_read_back(host, c, read)
        rows.append(obs.last_real_values(idx, out))
    status = ex.status()
    if status.current_time != round(c.exp.stop_time * 1e9):
        raise HostFailure(f"{host}, {c.ident}: stopped at {status.current_time} ns, step size not {c.exp.step_size} s?")
    return np.array(rows)


def run_libcosim_api(c: Case) -> np.ndarray:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimSlave import CosimLocalSlave

    ex = CosimExecution.from_step_size(step_size=round(c.exp.step_size * 1e9))
    idx = ex.add_local_slave(local_slave=CosimLocalSlave(fmu_path=str(c.fmu), instance_name=c.exp.instance))
    refs = _cosim_refs(ex, idx)
    _cosim_missing("libcosim_api", c, refs)
    for name, value in c.exp.values().items():
        v, r = c.model.variables[name], refs[name].reference
        setter = {"Real": ex.real_initial_value, "Integer": ex.integer_initial_value,
                  "Enumeration": ex.integer_initial_value, "Boolean": ex.boolean_initial_value,
                  "String": ex.string_initial_value}[v.type]
        if not setter(idx, r, value):
            raise HostFailure(f"libcosim_api, {c.ident}: {setter.__name__}({name}, {value!r}) returned false")
    return _cosim_run("libcosim_api", c, ex, idx)


def run_libcosim_ssp(c: Case) -> np.ndarray:
    from libcosimpy.CosimExecution import CosimExecution

    # no step size given: libcosim takes it from the SSD's OSP FixedStepAlgorithm annotation
    ex = CosimExecution.from_ssp_file(str(c.files.ssp))
    return _cosim_run("libcosim_ssp", c, ex, ex.slave_index_from_instance_name(c.exp.instance))


def run_libcosim_osp(c: Case) -> np.ndarray:
    from libcosimpy.CosimExecution import CosimExecution

    try:
        ex = CosimExecution.from_osp_config_file(str(c.files.osp.parent))
    except AssertionError as e:
        raise HostFailure(f"libcosim_osp, {c.ident}: {e}") from None
    return _cosim_run("libcosim_osp", c, ex, ex.slave_index_from_instance_name(c.exp.instance))


# ---------------------------------------------------------------- ecos


def _ecos_run(host: str, c: Case, sim, parameter_set: str) -> np.ndarray:
    if not sim.init(start_time=c.exp.start_time, parameter_set=parameter_set):
        raise HostFailure(f"{host}, {c.ident}: init(parameter_set={parameter_set!r}) failed")

    def read(n):
        v, ident = c.model.variables[n], f"{c.exp.instance}::{n}"
        try:
            if v.type == "Real":
                return sim.get_real(ident)
            if v.type in ("Integer", "Enumeration"):
                return sim.get_integer(ident)
            if v.type == "Boolean":
                return sim.get_bool(ident)
            return sim.get_string(ident)
        except Exception as e:  # ecospy raises a bare Exception with ecos' message
            raise HostFailure(f"{host}, {c.ident}: cannot read {n} ({v.type}): {e}") from None

    _check_read_back(host, c, read)
    ids = [f"{c.exp.instance}::{n}" for n in c.outputs]
    rows = []
    for _ in range(c.steps):
        sim.step(1)
        rows.append([sim.get_real(i) for i in ids])
    sim.terminate()
    return np.array(rows)


def run_ecos_api(c: Case) -> np.ndarray:
    from ecospy import EcosSimulation, EcosSimulationStructure

    ss = EcosSimulationStructure()
    ss.add_model(c.exp.instance, str(c.fmu))
    values = {}
    for name, value in c.exp.values().items():
        # ecospy picks the setter from the Python type: Reals must be floats, Integers ints
        values[f"{c.exp.instance}::{name}"] = float(value) if c.model.variables[name].type == "Real" else value
    if not ss.add_parameter_set("experiment", values):
        raise HostFailure(f"ecos_api, {c.ident}: add_parameter_set refused {values}")
    with EcosSimulation(structure=ss, step_size=c.exp.step_size) as sim:
        return _ecos_run("ecos_api", c, sim, "experiment")


def run_ecos_ssp(c: Case) -> np.ndarray:
    from ecospy import EcosSimulation

    # ecos takes the step size as an argument; the parameter set is chosen by its name (the .ssv's)
    with EcosSimulation(ssp_path=str(c.files.ssp), step_size=c.exp.step_size) as sim:
        return _ecos_run("ecos_ssp", c, sim, c.exp.instance)


RUNNERS = {
    "fmpy_simulate": run_fmpy_simulate,
    "fmpy_all_starts": lambda c: run_fmpy(c, all_starts=True),
    "fmpy_ssp": run_fmpy_ssp,
    "container": run_container,
    "libcosim_api": run_libcosim_api,
    "libcosim_ssp": run_libcosim_ssp,
    "libcosim_osp": run_libcosim_osp,
    "ecos_api": run_ecos_api,
    "ecos_ssp": run_ecos_ssp,
}


# ---------------------------------------------------------------- comparison


def relative_difference(got: np.ndarray, ref: np.ndarray, units: list[str]) -> tuple[float, str, int]:
    """max |got - ref| / scale over outputs and steps, with the output and the step where it is largest.

    An output's scale is the largest magnitude the reference reaches over the run among the outputs of
    its unit (a lateral force that is round-off noise around 0 N is measured against the run's largest
    force, not against its own noise)."""
    if got.shape != ref.shape:
        return math.inf, f"shape {got.shape} vs {ref.shape}", -1
    if not np.all(np.isfinite(got)):
        return math.inf, "non-finite values", -1
    col = np.max(np.abs(ref), axis=0)
    by_unit = {u: max(col[j] for j in range(len(units)) if units[j] == u) for u in set(units)}
    scale = np.array([by_unit[u] for u in units])
    scale[scale == 0.0] = 1.0  # a quantity that is 0 throughout: absolute difference
    rel = np.abs(got - ref) / scale
    k, j = np.unravel_index(int(np.argmax(rel)), rel.shape)
    return float(rel[k, j]), str(j), int(k)


def start_value_culprits(c: Case) -> list[str]:
    """The groups of parameters (by name prefix: soil.*, contact.*, ...) whose declared starts, written
    alone, change the first communication step; a group of up to 12 is narrowed to its members.
    One run per group (a rover's initialization settles it on the ground: about a second each)."""
    ref = run_fmpy(c, steps=1)
    groups: dict[str, list[str]] = {}
    for v in c.model.parameters():
        if v.start is not None and v.name not in c.exp.values():
            groups.setdefault(v.name.split(".")[0], []).append(v.name)

    def changes(names):
        return not np.array_equal(run_fmpy(c, only_starts=names, steps=1), ref)

    found = []
    for prefix, names in groups.items():
        if changes(names):
            members = [n for n in names if changes([n])] if len(names) <= 12 else []
            found += members or [f"{prefix}.* ({len(names)} parameters)"]
    return found


# ---------------------------------------------------------------- tests


@pytest.mark.parametrize("ident", list(EXPERIMENTS))
def test_generated_system_files_are_valid_and_hold_the_experiment(ident):
    """The SSD and SSV validate against the SSP 1.0 schemas (fmpy ships them); the OSP file is
    well formed; each holds exactly the experiment's values, in their type, and the step size."""
    import xml.etree.ElementTree as ET

    from fmpy.ssp.ssd import read_ssd

    c = case(ident)
    assert len(ms.validate(c.files)) == 4  # 3 documents well formed, the SSD and SSV schema-valid
    ssd = read_ssd(str(c.files.ssp), validate=True)  # raises with the schema errors
    (comp,) = ssd.system.elements
    assert comp.name == c.exp.instance and comp.source == f"resources/{c.fmu.name}"
    assert [x.name for x in comp.connectors] == c.outputs
    with zipfile.ZipFile(c.files.ssp) as z:
        assert sorted(z.namelist()) == sorted(["SystemStructure.ssd", f"resources/{c.fmu.name}",
                                               f"resources/{c.exp.instance}.ssv"])
        assert z.read(f"resources/{c.fmu.name}") == c.fmu.read_bytes()
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    step = root.find(".//{%s}FixedStepAlgorithm" % ms.OSP_SSP_NS)
    assert float(step.get("baseStepSize")) == c.exp.step_size
    de = root.find("{%s}DefaultExperiment" % ms.SSD_NS)
    assert (float(de.get("startTime")), float(de.get("stopTime"))) == (c.exp.start_time, c.exp.stop_time)

    def parse(text, type_):
        return float(text) if type_ == "Real" else int(text) if type_ == "Integer" else text

    written = {p.name: parse(p.value, p.type) for p in comp.parameterBindings[0].parameterValues[0].parameters}
    assert written == EXPERIMENTS[ident]["parameters"] | EXPERIMENTS[ident]["inputs"]

    osp = ET.parse(c.files.osp).getroot()
    n = "{%s}" % ms.OSP_NS
    assert float(osp.find(f"{n}BaseStepSize").text) == c.exp.step_size
    (sim,) = osp.find(f"{n}Simulators")
    assert (sim.get("name"), sim.get("source")) == (c.exp.instance, c.fmu.name)
    assert (c.files.osp.parent / c.fmu.name).read_bytes() == c.fmu.read_bytes()
    osp_values = {}
    for iv in sim.find(f"{n}InitialValues"):
        (typed,) = iv
        osp_values[iv.get("variable")] = parse(typed.get("value"), typed.tag[len(n):])
    assert osp_values == written


def test_generator_refuses_bad_values_naming_variable_value_and_range():
    c = case("wheel_rig")
    bad = [
        ({"parameters": {"rig.radius": 20.0}}, "rig.radius = 20.0 is outside the allowed range [0.001, 10.0]"),
        ({"parameters": {"no.such": 1.0}}, "no variable named 'no.such'"),
        ({"parameters": {"cmd.slip": 0.1}}, "cmd.slip has causality 'input'"),
        ({"inputs": {"cmd.slip": 1.5}}, "cmd.slip = 1.5 is outside the allowed range [-1.0, 1.0]"),
        ({"parameters": {"contact.bekker.quadrature_order": 65}}, "contact.bekker.quadrature_order = 65 is outside"),
        ({"parameters": {"rig.radius": float("nan")}}, "rig.radius = nan is outside"),
        ({"step_size": 0.0}, "step_size = 0.0 must be finite and > 0"),
    ]
    for spec, message in bad:
        with pytest.raises(ms.ExperimentError) as e:
            ms.make_experiment(c.model, spec)
        assert message in str(e.value), (spec, str(e.value))


def test_generator_command_line_writes_the_files_and_reports_errors(tmp_path):
    import json
    import subprocess

    c = case("wheel_rig")
    spec = tmp_path / "spec.json"
    spec.write_text(json.dumps(EXPERIMENTS["wheel_rig"]))
    script = ROOT / "tools" / "systems" / "make_systems.py"
    r = subprocess.run([sys.executable, str(script), str(c.fmu), str(spec), "-o", str(tmp_path / "out")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "wheel_rig.ssp").is_file()
    assert (tmp_path / "out" / "osp" / "OspSystemStructure.xml").is_file()
    assert (tmp_path / "out" / "container" / "wheel_rig_container.json").is_file()
    spec.write_text(json.dumps({"parameters": {"rig.width": -1.0}}))
    r = subprocess.run([sys.executable, str(script), str(c.fmu), str(spec), "-o", str(tmp_path / "bad")],
                       capture_output=True, text=True)
    assert r.returncode == 2 and "rig.width = -1.0 is outside the allowed range [0.001, 10.0]" in r.stderr


@pytest.mark.parametrize("ident", list(EXPERIMENTS))
def test_reference_run_in_fmpy_is_non_default_and_finite(ident):
    """Host 1. The experiment must change the outputs (else every other host could lose it unnoticed)."""
    c = case(ident)
    ref = reference(c)
    assert ref.shape == (c.steps, len(c.outputs)) and np.all(np.isfinite(ref))
    default = ms.make_experiment(c.model, {k: v for k, v in EXPERIMENTS[ident].items() if k not in ("parameters", "inputs")})
    plain = run_fmpy(Case(c.ident, c.fmu, c.model, default, c.files, c.workdir))
    assert not np.allclose(plain, ref, rtol=1e-3, atol=0), "the experiment's values do not show in the outputs"
    RESULTS[(ident, "fmpy")] = "reference"


@pytest.mark.parametrize("host", list(RUNNERS))
@pytest.mark.parametrize("ident", list(EXPERIMENTS))
def test_host_gives_the_reference_outputs(ident, host):
    c = case(ident)
    ref = reference(c)
    try:
        got = RUNNERS[host](c)
    except HostFailure:
        RESULTS[(ident, host)] = "FAIL: refused"
        raise
    rel, output, step = relative_difference(got, ref, c.units)
    if not output.isdigit():
        RESULTS[(ident, host)] = f"FAIL: {output}"
        pytest.fail(f"{host}, {ident}: {output}")
    where = f"{c.outputs[int(output)]} at step {step + 1}"
    if host == "fmpy_all_starts":
        if np.array_equal(got, ref):
            RESULTS[(ident, host)] = "bit-identical"
            return
        RESULTS[(ident, host)] = f"FAIL {rel:.1e}"
        culprits = start_value_culprits(c)
        pytest.fail(f"{ident}: writing every declared start value changes the outputs: max rel diff {rel:.3e} "
                    f"({where}: {got[step, int(output)]!r} vs {ref[step, int(output)]!r}); the parameters whose "
                    f"declared start, written alone, changes the first step: {culprits}")
    if rel <= REL_TOL:
        RESULTS[(ident, host)] = "bit-identical" if np.array_equal(got, ref) else f"{rel:.1e}"
        return
    grid = "ns" if host.startswith("libcosim") else "product" if host == "fmpy_simulate" else None
    if grid:
        # the host's step sizes differ from h by ulps (see run_fmpy): fmpy on the same grid must match
        grid_rel, _, _ = relative_difference(got, run_fmpy(c, grid=grid), c.units)
        if grid_rel <= REL_TOL:
            RESULTS[(ident, host)] = f"{rel:.1e} ({grid} grid)"
            print(f"{host}, {ident}: {rel:.3e} from the reference ({where}), because the host steps by "
                  f"t[k+1]-t[k] of its {grid} time grid (ulps away from {c.exp.step_size}); fmpy on that grid "
                  f"gives the host's outputs to {grid_rel:.1e}: the FMU is that sensitive to ulps of h")
            return
    RESULTS[(ident, host)] = f"{rel:.1e} FAIL"
    pytest.fail(f"{host}, {ident}: max rel diff {rel:.3e} > {REL_TOL} ({where}: {got[step, int(output)]!r} vs "
                f"reference {ref[step, int(output)]!r})")


#: FMUs whose outputs legitimately move more than REL_TOL when h moves by ulps, with the reason.
ULP_SENSITIVITY = {
    "tracked_vehicle": (2e-8, "curvature = yaw rate / forward speed while the vehicle accelerates from rest: the "
                              "quotient of two small numbers amplifies 1 ulp of h to 2.5e-9 (ns grid) and 5.3e-9 "
                              "(h + 1 ulp) relative in the first steps (the worst output). Measured "
                              "after the substep count got its tolerance (before: 0.54 on drawbar_pull_coefficient)"),
}


@pytest.mark.parametrize("ident", list(EXPERIMENTS))
def test_outputs_do_not_depend_on_ulps_of_the_step_size(ident):
    """libcosim's steps (t[k+1] - t[k] of a nanosecond clock) and fmpy.simulate_fmu's (t[k+1] - t[k] of
    t0 + k*h) are 0.01 give or take a few ulps; a constant
    h = nextafter(0.01, 1) is one ulp more. Either must leave the outputs where they are (<= 1e-9): an FMU
    that rounds h/max_substep up without a tolerance takes one substep more and moves by far more."""
    c = case(ident)
    ref = reference(c)
    grid_rel, out1, step1 = max(relative_difference(run_fmpy(c, grid=g), ref, c.units) for g in ("ns", "product"))
    one_ulp = Case(c.ident, c.fmu, c.model, ms.Experiment(**{**c.exp.__dict__, "step_size": math.nextafter(
        c.exp.step_size, 1.0), "stop_time": c.exp.start_time + c.steps * math.nextafter(c.exp.step_size, 1.0)}),
        c.files, c.workdir)
    ulp_rel, out2, step2 = relative_difference(run_fmpy(one_ulp)[: c.steps], ref, c.units)
    tol, why = ULP_SENSITIVITY.get(ident, (REL_TOL, ""))
    print(f"{ident}: libcosim's or simulate_fmu's grid {grid_rel:.2e} ({c.outputs[int(out1)]}, step {step1 + 1}), "
          f"h + 1 ulp {ulp_rel:.2e} ({c.outputs[int(out2)]}, step {step2 + 1}){'; allowed ' + str(tol) + ': ' + why if why else ''}")
    assert max(grid_rel, ulp_rel) <= tol, (
        f"{ident}: the outputs move by {grid_rel:.3e} on libcosim's or simulate_fmu's time grid ({c.outputs[int(out1)]}, step "
        f"{step1 + 1}) and by {ulp_rel:.3e} with h = 0.01 + 1 ulp ({c.outputs[int(out2)]}, step {step2 + 1}): "
        "a substep count ceil(h / max_substep) without tolerance gives one substep more for h a hair above 0.01")


def summary() -> str:
    """The host x FMU table of this run (conftest prints it at the end of the session)."""
    if not RESULTS:
        return ""
    idents = [i for i in EXPERIMENTS if any(k[0] == i for k in RESULTS)]
    width = max(len(x) for x in [*idents, *RESULTS.values()]) + 2
    lines = ["host matrix: max relative difference to fmpy (rel. to the largest magnitude of the output's unit; "
             f"pass <= {REL_TOL:g}, all-starts must be bit-identical)",
             f"{'host':<16}" + "".join(f"{i:>{width}}" for i in idents)]
    for h in HOSTS:
        lines.append(f"{h:<16}" + "".join(f"{RESULTS.get((i, h), '-'):>{width}}" for i in idents))
    lines.append("(ns grid), (product grid): the host steps by t[k+1]-t[k] (libcosim: of its nanosecond clock; "
                 "simulate_fmu: of t0 + k*h), a few ulps off h; its outputs are fmpy's on that grid to <= 1e-9, the "
                 "difference is the FMU's own (test_outputs_do_not_depend_on_ulps_of_the_step_size)")
    return "\n".join(lines)
