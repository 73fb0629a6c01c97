#!/usr/bin/env python3
"""Closed-loop systems: a rover FMU and its controller FMU as an SSP and an OSP
system structure, and one runner for each master (fmpy, libcosim, ecos).

    python tools/systems/closed_loop.py target/fmu/rover_mer.fmu target/fmu/rover_controller.fmu \\
        -o out/closed_loop --stop-time 20 --step-size 0.01 \\
        --rover contact.model=4 --controller goal.distance=3.0 --run fmpy libcosim ecos

Nothing in the written files is typed by hand: the components, connectors,
connections and values all come from the two modelDescription.xml files and
the values given, checked by ``make_systems`` (name, causality, type, declared
range; a bad value is refused with a message naming the variable, the value
and what is allowed).

Connections follow the shared-name rule of the rover/controller contract: a
controller INPUT named like a rover OUTPUT is driven by it
(``rover.chassis.x -> controller.chassis.x``), and a controller OUTPUT named
like a rover INPUT drives it (``controller.cmd.torque.left_front ->
rover.cmd.torque.left_front``). The rover is put in torque mode
(``motor.mode = 1``) by the writer: the controller commands torques.

Written in ``out_dir`` (see tools/systems/README.md, "Closed loop"):

- ``closed_loop.ssp``: ``SystemStructure.ssd`` (two Components, their connectors,
  the connections, a ParameterBinding per component to
  ``resources/<instance>.ssv``, a DefaultExperiment with the OSP fixed-step
  annotation), the two ``.ssv`` files and the two FMUs under ``resources/``;
- ``SystemStructure.ssd`` and ``<instance>.ssv`` beside it, for reading;
- ``osp/OspSystemStructure.xml`` (two Simulators with InitialValues, the
  VariableConnections) with the two FMUs beside it.

``run(master, paths, outputs)`` runs the written system on ``"fmpy"``,
``"libcosim"`` (the .ssp archive), ``"libcosim_osp"`` (the OSP file) or
``"ecos"`` (the .ssp archive) and returns ``{"time": t, "<instance>.<variable>": values}``
with one row after each communication step (t = t0 + h, ..., stop time).
Every master runs the same Jacobi scheme: all components step from the same
inputs, then every connection transfers (what libcosim's and ecos' fixed-step
algorithms do). See ``run`` for what each master needs.
"""
from __future__ import annotations

import argparse
import ctypes
import math
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import make_systems as ms  # noqa: E402  (tools/systems is not a package)

from make_systems import OSP_NS, OSP_SSP_NS, SSC_NS, SSD_NS, SSV_NS, ExperimentError  # noqa: E402

#: the rover's motor mode the closed loop needs (1 = torque: the controller commands torques)
ROVER_TORQUE_MODE = 1
#: the name of every component's parameter set in the SSP (ecos applies the sets of one name at init)
PARAMETER_SET = "initial_values"
MASTERS = ("fmpy", "libcosim", "libcosim_osp", "ecos")


@dataclass
class Component:
    """One FMU instance of a system: its name, its modelDescription, the values set before initialization."""

    name: str
    model: ms.ModelInfo
    values: dict[str, Any]


@dataclass(frozen=True)
class Connection:
    """``start.start_var -> end.end_var`` (an output of one component to an input of another)."""

    start: str
    start_var: str
    end: str
    end_var: str

    def __str__(self) -> str:
        return f"{self.start}.{self.start_var} -> {self.end}.{self.end_var}"


def checked_values(model: ms.ModelInfo, values: dict[str, Any], owner: str, connected: set[str]) -> dict[str, Any]:
    """Parameters and held (unconnected) inputs, typed and range-checked by make_systems' rules."""
    out = {}
    for name, value in values.items():
        v = model.variables.get(name)
        if v is None:
            raise ExperimentError(f"{owner} ({model.path.name}): no variable named {name!r}")
        if v.causality not in ("parameter", "input"):
            raise ExperimentError(f"{owner}.{name} has causality {v.causality!r}; a value can be given to a "
                                  "parameter or an unconnected input only")
        if name in connected:
            raise ExperimentError(f"{owner}.{name} is an input driven by a connection; it cannot also be held at "
                                  f"{value!r}")
        try:
            out[name] = ms.typed_value(v, value)
        except ExperimentError as e:
            raise ExperimentError(f"{owner}.{e}") from None
    return out


def shared_name_connections(rover: str, rover_model: ms.ModelInfo, controller: str,
                            controller_model: ms.ModelInfo) -> list[Connection]:
    """The contract's connections: rover output -> controller input and controller output -> rover input
    wherever the names are equal (modelDescription order). Every controller input must find its rover output."""
    rv, cv = rover_model.variables, controller_model.variables
    conns = []
    missing = []
    for v in cv.values():
        if v.causality == "input":
            src = rv.get(v.name)
            if src is None or src.causality != "output":
                missing.append(v.name)
            elif src.type != v.type:
                raise ExperimentError(f"{rover}.{v.name} is a {src.type} output, {controller}.{v.name} a {v.type} input")
            else:
                conns.append(Connection(rover, v.name, controller, v.name))
    if missing:
        raise ExperimentError(f"{controller} ({controller_model.path.name}) inputs with no {rover} output of that name "
                              f"({rover_model.path.name}): {missing}")
    for v in cv.values():
        dst = rv.get(v.name)
        if v.causality == "output" and dst is not None and dst.causality == "input":
            if dst.type != v.type:
                raise ExperimentError(f"{controller}.{v.name} is a {v.type} output, {rover}.{v.name} a {dst.type} input")
            conns.append(Connection(controller, v.name, rover, v.name))
    if not any(c.end == rover for c in conns):
        raise ExperimentError(f"no {controller} output is named like a {rover} input: nothing closes the loop")
    return conns


def check_connections(components: list[Component], connections: list[Connection]) -> None:
    """Each connection joins an existing output to an existing input of the same type; an input has one source."""
    by_name = {c.name: c for c in components}
    driven: set[tuple[str, str]] = set()
    for k in connections:
        for inst, var, causality in ((k.start, k.start_var, "output"), (k.end, k.end_var, "input")):
            if inst not in by_name:
                raise ExperimentError(f"connection {k}: no component {inst!r} (components: {list(by_name)})")
            v = by_name[inst].model.variables.get(var)
            if v is None or v.causality != causality:
                raise ExperimentError(f"connection {k}: {inst}.{var} is not an {causality} of {by_name[inst].model.path.name}")
        a = by_name[k.start].model.variables[k.start_var]
        b = by_name[k.end].model.variables[k.end_var]
        if a.type != b.type:
            raise ExperimentError(f"connection {k}: {a.type} to {b.type}")
        if (k.end, k.end_var) in driven:
            raise ExperimentError(f"connection {k}: {k.end}.{k.end_var} already has a source")
        driven.add((k.end, k.end_var))


# ---------------------------------------------------------------- the documents


def _connector_type(v: ms.Variable) -> str:
    return "Integer" if v.type == "Enumeration" else v.type


def connectors(comp: Component, connections: list[Connection]) -> list[tuple[ms.Variable, str]]:
    """A component's SSD connectors: every output (so every master can record it) and the connected inputs.
    An unconnected input gets no connector: fmpy.ssp would drive it with 0.0 at every step."""
    inputs = {k.end_var for k in connections if k.end == comp.name}
    out = []
    for v in comp.model.variables.values():
        if v.causality == "output" and v.type in ("Real", "Integer", "Enumeration", "Boolean"):
            out.append((v, "output"))
        elif v.causality == "input" and v.name in inputs:
            out.append((v, "input"))
    return out


def ssv_tree(comp: Component) -> ET.Element:
    """The component's ParameterSet (named PARAMETER_SET: ecos applies every set of that name at init)."""
    ET.register_namespace("ssv", SSV_NS)
    ps = ET.Element(f"{{{SSV_NS}}}ParameterSet", {"version": "1.0", "name": PARAMETER_SET})
    params = ET.SubElement(ps, f"{{{SSV_NS}}}Parameters")
    for name, value in comp.values.items():
        p = ET.SubElement(params, f"{{{SSV_NS}}}Parameter", {"name": name})
        ET.SubElement(p, f"{{{SSV_NS}}}{_connector_type(comp.model.variables[name])}", {"value": ms.value_text(value)})
    return ps


def ssd_tree(name: str, components: list[Component], connections: list[Connection], start_time: float,
             stop_time: float, step_size: float) -> ET.Element:
    """SystemStructureDescription: the components with connectors and bindings, the connections, the experiment."""
    for prefix, ns in (("ssd", SSD_NS), ("ssc", SSC_NS), ("ssv", SSV_NS), ("osp", OSP_SSP_NS)):
        ET.register_namespace(prefix, ns)
    d, c = f"{{{SSD_NS}}}", f"{{{SSC_NS}}}"
    root = ET.Element(f"{d}SystemStructureDescription", {"version": "1.0", "name": name})
    system = ET.SubElement(root, f"{d}System", {"name": f"{name}_system"})
    elements = ET.SubElement(system, f"{d}Elements")
    for comp in components:
        e = ET.SubElement(elements, f"{d}Component", {"name": comp.name, "type": "application/x-fmu-sharedlibrary",
                                                         "source": f"resources/{comp.model.path.name}"})
        conns = ET.SubElement(e, f"{d}Connectors")
        for v, kind in connectors(comp, connections):
            ET.SubElement(ET.SubElement(conns, f"{d}Connector", {"name": v.name, "kind": kind}), f"{c}{_connector_type(v)}")
        bindings = ET.SubElement(e, f"{d}ParameterBindings")
        ET.SubElement(bindings, f"{d}ParameterBinding", {"type": "application/x-ssp-parameter-set",
                                                         "source": f"resources/{comp.name}.ssv"})
    cs = ET.SubElement(system, f"{d}Connections")
    for k in connections:
        ET.SubElement(cs, f"{d}Connection", {"startElement": k.start, "startConnector": k.start_var,
                                             "endElement": k.end, "endConnector": k.end_var})
    de = ET.SubElement(root, f"{d}DefaultExperiment", {"startTime": ms.value_text(start_time),
                                                       "stopTime": ms.value_text(stop_time)})
    ann = ET.SubElement(ET.SubElement(de, f"{d}Annotations"), f"{c}Annotation", {"type": "com.opensimulationplatform"})
    alg = ET.SubElement(ann, f"{{{OSP_SSP_NS}}}Algorithm")
    ET.SubElement(alg, f"{{{OSP_SSP_NS}}}FixedStepAlgorithm", {"baseStepSize": ms.value_text(step_size)})
    return root


def osp_tree(components: list[Component], connections: list[Connection], start_time: float,
             step_size: float) -> ET.Element:
    """OspSystemStructure.xml: the simulators with their InitialValues, the VariableConnections."""
    ET.register_namespace("", OSP_NS)
    n = f"{{{OSP_NS}}}"
    root = ET.Element(f"{n}OspSystemStructure", {"version": "0.1"})
    ET.SubElement(root, f"{n}StartTime").text = ms.value_text(start_time)
    ET.SubElement(root, f"{n}BaseStepSize").text = ms.value_text(step_size)
    ET.SubElement(root, f"{n}Algorithm").text = "fixedStep"
    sims = ET.SubElement(root, f"{n}Simulators")
    for comp in components:
        sim = ET.SubElement(sims, f"{n}Simulator", {"name": comp.name, "source": comp.model.path.name})
        ivs = ET.SubElement(sim, f"{n}InitialValues")
        for name, value in comp.values.items():
            iv = ET.SubElement(ivs, f"{n}InitialValue", {"variable": name})
            ET.SubElement(iv, f"{n}{_connector_type(comp.model.variables[name])}", {"value": ms.value_text(value)})
    cs = ET.SubElement(root, f"{n}Connections")
    for k in connections:
        vc = ET.SubElement(cs, f"{n}VariableConnection")
        ET.SubElement(vc, f"{n}Variable", {"simulator": k.start, "name": k.start_var})
        ET.SubElement(vc, f"{n}Variable", {"simulator": k.end, "name": k.end_var})
    return root


def write_system(out_dir: str | Path, components: list[Component], connections: list[Connection], *,
                 start_time: float, stop_time: float, step_size: float, name: str = "closed_loop") -> dict[str, Path]:
    """Writes the SSP and the OSP files of any system of components (write_closed_loop's worker)."""
    if not (math.isfinite(step_size) and step_size > 0):
        raise ExperimentError(f"step_size = {step_size!r} must be finite and > 0")
    if not (math.isfinite(start_time) and math.isfinite(stop_time) and stop_time > start_time):
        raise ExperimentError(f"stop_time = {stop_time!r} must be > start_time = {start_time!r}")
    names = [c.name for c in components]
    if len(set(names)) != len(names) or not all(n and n.replace("_", "").isalnum() for n in names):
        raise ExperimentError(f"component names {names} must be distinct identifiers [A-Za-z0-9_]")
    if len({c.model.path.name for c in components}) != len(components):
        raise ExperimentError("two components from FMU files of the same name: "
                              f"{[c.model.path.name for c in components]}")
    check_connections(components, connections)
    out_dir = Path(out_dir)
    (out_dir / "osp").mkdir(parents=True, exist_ok=True)
    paths: dict[str, Path] = {}
    ssd = out_dir / "SystemStructure.ssd"
    ms._write_xml(ssd_tree(name, components, connections, start_time, stop_time, step_size), ssd)
    paths["ssd"] = ssd
    for comp in components:
        p = out_dir / f"{comp.name}.ssv"
        ms._write_xml(ssv_tree(comp), p)
        paths[f"ssv.{comp.name}"] = p
    ssp = out_dir / f"{name}.ssp"
    with zipfile.ZipFile(ssp, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(ssd, "SystemStructure.ssd")
        for comp in components:
            z.write(paths[f"ssv.{comp.name}"], f"resources/{comp.name}.ssv")
            z.write(comp.model.path, f"resources/{comp.model.path.name}")
    paths["ssp"] = ssp
    for comp in components:
        shutil.copyfile(comp.model.path, out_dir / "osp" / comp.model.path.name)
    osp = out_dir / "osp" / "OspSystemStructure.xml"
    ms._write_xml(osp_tree(components, connections, start_time, step_size), osp)
    paths["osp"] = osp
    return paths


def _rover_preset(rover_model: ms.ModelInfo, controller_model: ms.ModelInfo) -> tuple[ms.Variable, str] | None:
    """The controller's vehicle.preset switch and the item named after the rover (rover_mer -> "mer"), if both exist."""
    preset = controller_model.variables.get("vehicle.preset")
    if preset is None or not preset.items:
        return None
    name = rover_model.model_identifier.removeprefix("rover_")
    return (preset, name) if name in preset.items else None


def _preset_for(rover_model: ms.ModelInfo, controller_model: ms.ModelInfo) -> dict[str, int]:
    """vehicle.preset = the rover's own preset (the controller's geometry and tau_sat are then the rover's)."""
    found = _rover_preset(rover_model, controller_model)
    return {"vehicle.preset": found[0].items[found[1]]} if found else {}


def _check_preset(rover: str, rover_model: ms.ModelInfo, controller: str, controller_model: ms.ModelInfo,
                  values: dict[str, Any]) -> None:
    """A preset given for another vehicle than the rover is refused (custom is allowed: explicit geometry)."""
    found = _rover_preset(rover_model, controller_model)
    if found is None:
        return
    preset, own = found
    allowed = {preset.items[own], preset.items.get("custom")}
    if values["vehicle.preset"] not in allowed:
        names = {v: k for k, v in preset.items.items()}
        raise ExperimentError(f"{controller}.vehicle.preset = {values['vehicle.preset']} "
                              f"({names.get(values['vehicle.preset'])}) is another vehicle than {rover} "
                              f"({rover_model.model_identifier}); allowed {own} = {preset.items[own]}"
                              + (f" or custom = {preset.items['custom']}" if "custom" in preset.items else ""))


def _peak_friction_for(rover_model: ms.ModelInfo, controller_model: ms.ModelInfo,
                       rover_values: dict[str, Any]) -> dict[str, float]:
    """traction.peak_friction = the rover's Pacejka peak D (contact.pacejka.D, the value the rover runs with: the
    one given, else its start value) when the rover's contact model is Pacejka; nothing otherwise (Coulomb,
    Yoshida, Bekker-Wong: no single peak factor, the controller's own start value stays, an assumption).
    One source of truth: the feasibility check's mu_max is the terrain's (seed 000: "the peak D of the magic
    formula")."""
    mu = controller_model.variables.get("traction.peak_friction")
    model, peak = rover_model.variables.get("contact.model"), rover_model.variables.get("contact.pacejka.D")
    if mu is None or model is None or peak is None or "pacejka" not in model.items:
        return {}
    used = rover_values.get("contact.model", int(model.start))
    if used != model.items["pacejka"]:
        return {}
    return {"traction.peak_friction": float(rover_values.get("contact.pacejka.D", float(peak.start)))}


def write_closed_loop(out_dir, rover_fmu, controller_fmu, *, rover_params: dict, controller_params: dict,
                      start_time: float = 0.0, stop_time: float, step_size: float,
                      names: tuple[str, str] = ("rover", "controller")) -> dict[str, Path]:
    """Writes the rover + controller system (SSP and OSP) in out_dir; returns the paths by key:
    "ssp" (the archive every master reads), "ssd", "ssv.<instance>" (copies for reading), "osp"
    (osp/OspSystemStructure.xml, the FMUs beside it).

    rover_params / controller_params: values by variable name for parameters and unconnected inputs
    (checked against each modelDescription.xml; a switch by number or item name). The rover gets
    motor.mode = torque (1); another motor.mode is refused. The controller's vehicle.preset defaults to the
    rover's own (rover_tohoku -> tohoku); a preset of another vehicle is refused (custom is allowed).
    The controller's traction.peak_friction (mu_max of its feasibility check) defaults to the rover's Pacejka
    peak D (contact.pacejka.D, given or its start value) when the rover runs the Pacejka contact; with
    another contact model it keeps the controller's start value (an assumption). A given value wins.
    Connections by the shared-name rule (module docstring)."""
    rover_name, controller_name = names
    rover_model, controller_model = ms.read_model(rover_fmu), ms.read_model(controller_fmu)
    conns = shared_name_connections(rover_name, rover_model, controller_name, controller_model)
    mode = rover_model.variables.get("motor.mode")
    if mode is None:
        raise ExperimentError(f"{rover_model.path.name} has no motor.mode: not a rover with a torque mode")
    torque = mode.items.get("torque", ROVER_TORQUE_MODE)
    rover_values = checked_values(rover_model, {"motor.mode": torque, **rover_params}, rover_name,
                                  {k.end_var for k in conns if k.end == rover_name})
    if rover_values["motor.mode"] != torque:
        raise ExperimentError(f"{rover_name}.motor.mode = {rover_params['motor.mode']!r}: the closed loop commands "
                              f"torques, it needs motor.mode = {torque} (torque)")
    controller_values = checked_values(controller_model, {**_preset_for(rover_model, controller_model),
                                                          **_peak_friction_for(rover_model, controller_model,
                                                                               rover_values),
                                                          **controller_params}, controller_name,
                                       {k.end_var for k in conns if k.end == controller_name})
    _check_preset(rover_name, rover_model, controller_name, controller_model, controller_values)
    components = [Component(rover_name, rover_model, rover_values),
                  Component(controller_name, controller_model, controller_values)]
    return write_system(out_dir, components, conns, start_time=float(start_time), stop_time=float(stop_time),
                        step_size=float(step_size))


def validate(paths: dict[str, Path]) -> list[str]:
    """The SSD and both SSVs (inside the archive) against the SSP 1.0 schemas fmpy ships; the OSP file well
    formed. Raises on the first failure; returns what was checked."""
    from fmpy.ssp.ssd import read_ssd

    done = []
    with zipfile.ZipFile(paths["ssp"]) as z:
        for entry in z.namelist():
            if entry.endswith((".ssd", ".ssv")):
                ET.fromstring(z.read(entry))
                done.append(f"{entry} well formed")
    read_ssd(str(paths["ssp"]), validate=True)  # raises with the schema errors (the SSD and every bound SSV)
    done.append(f"{paths['ssp'].name}: SystemStructure.ssd and its .ssv files valid against the SSP 1.0 schemas")
    ET.parse(paths["osp"])
    done.append(f"{paths['osp'].name} well formed")
    return done


# ---------------------------------------------------------------- reading a written system back


@dataclass
class System:
    """What run() needs, read back from the written SSD/SSV (not from the writer's arguments)."""

    components: list[Component]
    connections: list[Connection]
    start_time: float
    stop_time: float
    step_size: float

    @property
    def steps(self) -> int:
        return round((self.stop_time - self.start_time) / self.step_size)

    def component(self, name: str) -> Component:
        for c in self.components:
            if c.name == name:
                return c
        raise KeyError(f"no component {name!r} in the system (components: {[c.name for c in self.components]})")


def _parse_value(type_: str, text: str) -> Any:
    if type_ == "Real":
        return float(text)
    if type_ == "Integer":
        return int(text)
    if type_ == "Boolean":
        return text == "true"
    return text


def read_system(ssp: str | Path, workdir: Path) -> System:
    """Reads the .ssp archive: components (FMUs extracted to workdir), bound values, connections, experiment."""
    d, v = f"{{{SSD_NS}}}", f"{{{SSV_NS}}}"
    with zipfile.ZipFile(ssp) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        components = []
        for e in root.iterfind(f"{d}System/{d}Elements/{d}Component"):
            fmu = workdir / Path(e.get("source")).name
            fmu.write_bytes(z.read(e.get("source")))
            values = {}
            for b in e.iterfind(f"{d}ParameterBindings/{d}ParameterBinding"):
                ps = ET.fromstring(z.read(b.get("source")))
                for p in ps.iterfind(f"{v}Parameters/{v}Parameter"):
                    (typed,) = p
                    values[p.get("name")] = _parse_value(typed.tag[len(v):], typed.get("value"))
            components.append(Component(e.get("name"), ms.read_model(fmu), values))
    connections = [Connection(k.get("startElement"), k.get("startConnector"), k.get("endElement"), k.get("endConnector"))
                   for k in root.iterfind(f"{d}System/{d}Connections/{d}Connection")]
    de = root.find(f"{d}DefaultExperiment")
    step = root.find(f".//{{{OSP_SSP_NS}}}FixedStepAlgorithm")
    return System(components, connections, float(de.get("startTime")), float(de.get("stopTime")),
                  float(step.get("baseStepSize")))


# ---------------------------------------------------------------- masters


class MasterError(RuntimeError):
    """A master refused the system or a step (names the master and what failed)."""


def _split(system: System, outputs: list[str]) -> list[tuple[Component, ms.Variable]]:
    """'<instance>.<variable>' -> (component, variable) to read; any variable of the FMU can be recorded.

    A connected input is read as its source output: after the transfer at t_k that is the value the input
    holds from t_k on (libcosim's observer reads inputs before the transfer, one step behind)."""
    out = []
    names = [c.name for c in system.components]
    source = {(k.end, k.end_var): (k.start, k.start_var) for k in system.connections}
    for key in outputs:
        inst, _, var = key.partition(".")
        if inst not in names:
            raise KeyError(f"output {key!r}: no component {inst!r} (components: {names})")
        comp = system.component(inst)
        if var not in comp.model.variables:
            raise KeyError(f"output {key!r}: {comp.model.path.name} has no variable {var!r}")
        inst, var = source.get((inst, var), (inst, var))
        comp = system.component(inst)
        out.append((comp, comp.model.variables[var]))
    return out


def _result(times: list[float], outputs: list[str], rows: list[list[Any]], wanted) -> dict[str, np.ndarray]:
    res = {"time": np.array(times, dtype=float)}
    cols = list(zip(*rows)) if rows else [[] for _ in outputs]
    for key, (_, v), col in zip(outputs, wanted, cols):
        dtype = float if v.type == "Real" else bool if v.type == "Boolean" else int if v.type != "String" else object
        res[key] = np.array(col, dtype=dtype)
    return res


#: what the FMUs run by our fmpy master logged (status, instance, message), newest last
FMU_LOG: list[tuple[int, str, str]] = []
_CALLBACKS = None  # one fmi2CallbackFunctions for the process, kept alive (fmpy's logger proxy points at it)


def _callbacks():
    """fmi2 callbacks whose logger records into FMU_LOG (fmpy's C proxy formats the variadic message)."""
    global _CALLBACKS
    if _CALLBACKS is None:
        from fmpy import calloc, free
        from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                               fmi2CallbackLoggerTYPE)
        from fmpy.logging import addLoggerProxy

        def logger(env, name, status, category, message):
            FMU_LOG.append((status, name.decode(errors="replace"), message.decode(errors="replace")))

        cb = fmi2CallbackFunctions()
        cb.logger = fmi2CallbackLoggerTYPE(logger)
        cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        _CALLBACKS = (cb, cb.logger, cb.allocateMemory, cb.freeMemory)
        addLoggerProxy(ctypes.byref(cb))
    return _CALLBACKS[0]


def _fmu_errors(instance: str) -> str:
    """The error messages (status >= fmi2Error) an instance logged, or a pointer to its log."""
    errs = [m for st, name, m in FMU_LOG if st >= 3 and name == instance]
    return "; ".join(errs) if errs else "(no error message logged)"


def _slaves(system: System, workdir: Path):
    """One instantiated fmpy FMU2Slave per component, its value references by name."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    slaves, vrs = {}, {}
    for comp in system.components:
        unzip = extract(str(comp.model.path), unzipdir=tempfile.mkdtemp(prefix=f"fmpy-{comp.name}-", dir=workdir))
        md = read_model_description(str(comp.model.path))
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzip, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName=comp.name)
        s.instantiate(callbacks=_callbacks())
        slaves[comp.name], vrs[comp.name] = s, {x.name: x.valueReference for x in md.modelVariables}
    return slaves, vrs


def _free(slaves) -> None:
    for s in slaves.values():
        try:
            s.terminate()
        except Exception:  # noqa: BLE001 - an FMU in error refuses fmi2Terminate; it is freed all the same
            pass
        s.freeInstance()


def _preflight(master: str, system: System, workdir: Path) -> None:
    """Initializes each component alone (its values, no connections) through fmpy and raises MasterError with
    the FMU's message if it refuses: libcosim aborts the whole process on an FMU error at initialization
    (std::terminate from its worker thread) and ecos carries on as if the FMU had accepted."""
    slaves, vrs = _slaves(system, workdir)
    try:
        for comp in system.components:
            s, n = slaves[comp.name], len(FMU_LOG)
            try:
                s.setupExperiment(startTime=system.start_time, stopTime=system.stop_time)
                for name, value in comp.values.items():
                    ms.set_value(s, vrs[comp.name][name], comp.model.variables[name], value)
                s.enterInitializationMode()
                s.exitInitializationMode()
            except Exception:  # noqa: BLE001 - fmpy raises FMICallException; the FMU's message is in FMU_LOG
                del FMU_LOG[:n]
                raise MasterError(f"{master}: {comp.name} ({comp.model.path.name}) refuses to initialize: "
                                  f"{_fmu_errors(comp.name)}") from None
    finally:
        _free(slaves)


def _run_fmpy(system: System, outputs: list[str], workdir: Path, grid: str = "constant") -> dict[str, np.ndarray]:
    wanted = _split(system, outputs)
    FMU_LOG.clear()
    slaves, vrs = _slaves(system, workdir)

    def get(inst, v):
        s, r = slaves[inst], [vrs[inst][v.name]]
        if v.type == "Real":
            return s.getReal(r)[0]
        if v.type in ("Integer", "Enumeration"):
            return s.getInteger(r)[0]
        if v.type == "Boolean":
            return bool(s.getBoolean(r)[0])
        return s.getString(r)[0].decode()

    def put(inst, v, value):
        ms.set_value(slaves[inst], vrs[inst][v.name], v, value)

    conns = [(k, system.component(k.start).model.variables[k.start_var], system.component(k.end).model.variables[k.end_var])
             for k in system.connections]

    last: list[Any] = [None] * len(conns)

    def transfer() -> bool:
        """Every output to its inputs (all read first, then all written: Jacobi); True if any value changed."""
        vals = [get(k.start, a) for k, a, _ in conns]
        for (k, _, b), x in zip(conns, vals):
            put(k.end, b, x)
        changed = vals != last
        last[:] = vals
        return changed

    def failed(what: str) -> MasterError:
        logged = "; ".join(f"{name}: {m}" for st, name, m in FMU_LOG if st >= 3) or "(no error message logged)"
        return MasterError(f"fmpy: {what} failed: {logged}")

    try:
        try:
            for comp in system.components:
                s = slaves[comp.name]
                s.setupExperiment(startTime=system.start_time, stopTime=system.stop_time)
                for name, value in comp.values.items():
                    put(comp.name, comp.model.variables[name], value)
                s.enterInitializationMode()
            # the outputs of initialization mode to the inputs until nothing changes (a chain of n
            # feed-through connections needs n passes), as libcosim and ecos do before exitInitializationMode
            for _ in range(INIT_ITERATIONS):
                if not transfer():
                    break
            else:
                raise MasterError(f"fmpy: the connected values did not settle in {INIT_ITERATIONS} initialization passes")
            for comp in system.components:
                slaves[comp.name].exitInitializationMode()
        except MasterError:
            raise
        except Exception:  # noqa: BLE001 - fmpy raises FMICallException; the FMU's message is in FMU_LOG
            raise failed("initialization") from None
        h, t0 = system.step_size, system.start_time
        h_ns, t0_ns = round(h * 1e9), round(t0 * 1e9)
        times, rows = [], []
        for k in range(system.steps):
            if grid == "ns":  # libcosim's clock: integer nanoseconds, each step t[k+1] - t[k] in seconds
                t, t_next = (t0_ns + k * h_ns) / 1e9, (t0_ns + (k + 1) * h_ns) / 1e9
                dt = t_next - t
            else:
                t, t_next, dt = t0 + k * h, t0 + (k + 1) * h, h
            try:
                for comp in system.components:
                    slaves[comp.name].doStep(t, dt)
                transfer()
            except Exception:  # noqa: BLE001 - as above
                raise failed(f"the step from t = {t!r} s") from None
            times.append(t_next)
            rows.append([get(c.name, v) for c, v in wanted])
    finally:
        _free(slaves)
    return _result(times, outputs, rows, wanted)


#: output-to-input transfers in initialization mode before exitInitializationMode (fmpy master)
INIT_ITERATIONS = 20


def _run_libcosim(system: System, outputs: list[str], ssp: Path | None, osp_dir: Path | None) -> dict[str, np.ndarray]:
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)  # libcosim logs every FMI Library call at debug level
    wanted = _split(system, outputs)
    if ssp is not None:
        ex = CosimExecution.from_ssp_file(str(ssp))  # the step size from the SSD's OSP annotation
    else:
        try:
            ex = CosimExecution.from_osp_config_file(str(osp_dir))
        except AssertionError as e:
            raise MasterError(f"libcosim_osp: {e}") from None
    idx = {c.name: ex.slave_index_from_instance_name(c.name) for c in system.components}
    refs = {c.name: {v.name.decode(): v.reference for v in ex.slave_variables(idx[c.name])} for c in system.components}
    for comp, v in wanted:
        if v.name not in refs[comp.name]:
            raise MasterError(f"libcosim does not list {comp.name}.{v.name} ({v.type}; it ignores FMI 2.0 Enumerations)")
    obs = CosimObserver.create_last_value()
    ex.add_observer(observer=obs)
    readers = {"Real": obs.last_real_values, "Integer": obs.last_integer_values, "Enumeration": obs.last_integer_values,
               "Boolean": obs.last_boolean_values, "String": obs.last_string_values}
    times, rows = [], []
    for k in range(system.steps):
        if not ex.step():
            raise MasterError(f"libcosim: step {k} failed: {ex.status()}")
        times.append(ex.status().current_time / 1e9)
        rows.append([readers[v.type](idx[c.name], [refs[c.name][v.name]])[0] for c, v in wanted])
    return _result(times, outputs, rows, wanted)


def _run_ecos(system: System, outputs: list[str], ssp: Path) -> dict[str, np.ndarray]:
    from ecospy import EcosSimulation

    wanted = _split(system, outputs)
    getters = {"Real": "get_real", "Integer": "get_integer", "Enumeration": "get_integer", "Boolean": "get_bool",
               "String": "get_string"}
    with EcosSimulation(ssp_path=str(ssp), step_size=system.step_size) as sim:
        # ecos applies the parameter sets of this name at init; without it every start value stays
        if not sim.init(start_time=system.start_time, parameter_set=PARAMETER_SET):
            raise MasterError(f"ecos: init(parameter_set={PARAMETER_SET!r}) failed")
        read = [(getattr(sim, getters[v.type]), f"{c.name}::{v.name}") for c, v in wanted]
        times, rows = [], []
        for _ in range(system.steps):
            times.append(sim.step(1))
            rows.append([f(ident) for f, ident in read])
        sim.terminate()
    return _result(times, outputs, rows, wanted)


def run(master: str, paths: dict[str, Path], outputs: list[str], *, grid: str = "constant") -> dict[str, np.ndarray]:
    """Runs the written system on one master; {"time": t_k, "<instance>.<variable>": values} after each step.

    - "fmpy": our master on fmpy's FMU2Slave (fmpy.ssp.simulate_ssp cannot run this system as written:
      see tools/systems/README.md): the values bound in the SSD set before initialization, one
      output->input transfers in initialization mode until they settle, then Jacobi steps of h from
      t_k = t0 + k h (grid="ns": libcosim's nanosecond clock instead, to show that libcosim's
      difference from the others is its clock alone).
    - "libcosim": libcosimpy CosimExecution.from_ssp_file (step size from the SSD annotation; its clock
      counts integer nanoseconds). "libcosim_osp": from_osp_config_file on osp/.
    - "ecos": ecospy EcosSimulation(ssp_path=..., step_size from the SSD), init with the parameter set.
    Any variable can be recorded (parameters too, to read a value back)."""
    if master not in MASTERS:
        raise ValueError(f"master = {master!r}; allowed {MASTERS}")
    workdir = Path(tempfile.mkdtemp(prefix="closed-loop-"))
    try:
        system = read_system(paths["ssp"], workdir)
        if grid not in ("constant", "ns") or (grid == "ns" and master != "fmpy"):
            raise ValueError(f"grid = {grid!r}: 'constant', or 'ns' with master 'fmpy'")
        if master == "fmpy":
            return _run_fmpy(system, outputs, workdir, grid)
        if master != "fmpy":
            _preflight(master, system, workdir)
        if master == "libcosim":
            return _run_libcosim(system, outputs, Path(paths["ssp"]), None)
        if master == "libcosim_osp":
            return _run_libcosim(system, outputs, None, Path(paths["osp"]).parent)
        return _run_ecos(system, outputs, Path(paths["ssp"]))
    finally:
        shutil.rmtree(workdir, ignore_errors=True)


# ---------------------------------------------------------------- command line


def _values(items: list[str]) -> dict[str, Any]:
    out = {}
    for item in items:
        name, eq, text = item.partition("=")
        if not eq:
            raise ExperimentError(f"{item!r}: expected name=value")
        t = text.strip()
        if t in ("true", "false"):
            out[name] = t == "true"
        else:
            try:
                out[name] = int(t)
            except ValueError:
                try:
                    out[name] = float(t)
                except ValueError:
                    out[name] = t
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("rover_fmu")
    ap.add_argument("controller_fmu")
    ap.add_argument("-o", "--out", required=True, help="output directory")
    ap.add_argument("--start-time", type=float, default=0.0)
    ap.add_argument("--stop-time", type=float, required=True)
    ap.add_argument("--step-size", type=float, required=True)
    ap.add_argument("--rover", nargs="*", default=[], metavar="NAME=VALUE", help="rover parameters / held inputs")
    ap.add_argument("--controller", nargs="*", default=[], metavar="NAME=VALUE", help="controller parameters")
    ap.add_argument("--run", nargs="*", default=[], choices=MASTERS, help="run the system on these masters")
    ap.add_argument("--print", nargs="*", default=["rover.chassis.x", "rover.chassis.vx"], dest="show",
                    help="outputs whose final values --run prints")
    args = ap.parse_args(argv)
    try:
        paths = write_closed_loop(args.out, args.rover_fmu, args.controller_fmu, rover_params=_values(args.rover),
                                  controller_params=_values(args.controller), start_time=args.start_time,
                                  stop_time=args.stop_time, step_size=args.step_size)
    except (OSError, ExperimentError) as e:
        print(f"closed_loop: {e}", file=sys.stderr)
        return 2
    try:
        checked = validate(paths)
    except Exception as e:  # fmpy's schema validation raises a bare Exception listing the errors
        print(f"closed_loop: the written files do not validate: {e}", file=sys.stderr)
        return 3
    for key, p in paths.items():
        print(f"{key}: {p}")
    for line in checked:
        print(f"checked: {line}", file=sys.stderr)
    for master in args.run:
        r = run(master, paths, args.show)
        print(f"{master}: t = {r['time'][-1]:.6g} s: " + ", ".join(f"{k} = {r[k][-1].item()!r}" for k in args.show))
    return 0


if __name__ == "__main__":
    sys.exit(main())
