#!/usr/bin/env python3
"""Write the system files of one FMU experiment: an SSP archive, the OSP
configuration and an FMU-container description, from the FMU itself and an
experiment spec (parameter values by name, input values, step size, stop
time). Nothing in these files is written by hand.

    python tools/systems/make_systems.py target/fmu/wheel_rig.fmu experiment.json -o out/wheel_rig

The experiment spec (JSON)::

    {
      "instance": "vehicle",                       # component / simulator name (default "vehicle")
      "start_time": 0.0, "stop_time": 1.0, "step_size": 0.01,
      "parameters": {"contact.model": 4, "soil.name": "lete_sand", "rig.radius": 0.13},
      "inputs": {"cmd.slip": 0.3}                  # held at this value for the whole run
    }

Every name is checked against the FMU's modelDescription.xml (causality,
type, declared min/max, Enumeration items; an Enumeration, or an Integer
switch whose items our FMI layer lists in a SimpleType, accepts its item
name or number); a bad value is refused with a message naming the variable,
the value and what is allowed. Values are written in their FMI type (Real as
the shortest decimal that reads back to the same double).

Written (see tools/systems/README.md):

- ``<stem>.ssp``: ``SystemStructure.ssd`` (one Component with an output
  Connector per Real output, a ParameterBinding to ``resources/<instance>.ssv``
  holding the parameter *and* input values, a DefaultExperiment with the OSP
  fixed-step annotation), the ``.ssv`` and the FMU under ``resources/``;
- ``osp/OspSystemStructure.xml`` with the FMU beside it (InitialValues);
- ``container/<stem>_container.json`` with the FMU beside it: the
  fmu-manipulation-toolbox (``fmucontainer``) description, start values for
  the parameters and inputs, every output exposed.
"""
from __future__ import annotations

import argparse
import json
import math
import shutil
import sys
import xml.etree.ElementTree as ET
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV_NS = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP_SSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
OSP_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"

#: FMI 2.0 types the generator writes, in the element names SSP and OSP use.
TYPES = ("Real", "Integer", "Enumeration", "Boolean", "String")
#: how our FMI layer (crates/fmi2, xml.rs) names the Integer switches a SimpleType's items belong to:
#: "<what it is>. Item names of the Integer switch contact.model[, other.switch]"
SWITCH_MARKER = "Item names of the Integer switch "


class ExperimentError(ValueError):
    """An experiment spec that does not fit the FMU (names the variable, value and rule)."""


@dataclass
class Variable:
    """One ScalarVariable of a modelDescription.xml (what the generator needs of it)."""

    name: str
    causality: str
    variability: str
    type: str
    start: str | None = None
    min: float | None = None
    max: float | None = None
    unit: str = ""
    items: dict[str, int] = field(default_factory=dict)  # Enumeration or Integer switch: item name -> value


@dataclass
class ModelInfo:
    """The parts of an FMU's modelDescription.xml the system files refer to."""

    path: Path
    model_identifier: str
    guid: str
    variables: dict[str, Variable]

    def outputs(self, type_: str = "Real") -> list[Variable]:
        """The output variables of one type, in modelDescription order."""
        return [v for v in self.variables.values() if v.causality == "output" and v.type == type_]

    def parameters(self) -> list[Variable]:
        """Every causality="parameter" variable, in modelDescription order."""
        return [v for v in self.variables.values() if v.causality == "parameter"]


def read_model(fmu: str | Path) -> ModelInfo:
    """Reads the variables (with types, ranges and Enumeration items) of an FMU 2.0 archive."""
    fmu = Path(fmu)
    if not fmu.is_file():
        raise FileNotFoundError(f"FMU not found: {fmu}")
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    if root.get("fmiVersion") != "2.0":
        raise ExperimentError(f"{fmu}: fmiVersion {root.get('fmiVersion')!r}, only FMI 2.0 is supported")
    cs = root.find("CoSimulation")
    if cs is None:
        raise ExperimentError(f"{fmu}: not a Co-Simulation FMU (no <CoSimulation> element)")
    enums: dict[str, dict[str, int]] = {}
    switch_items: dict[str, dict[str, int]] = {}  # Integer switch -> its items (our FMI layer's convention)
    for st in root.iterfind("TypeDefinitions/SimpleType"):
        e = st.find("Enumeration")
        if e is not None:
            enums[st.get("name")] = {i.get("name"): int(i.get("value")) for i in e.iterfind("Item")}
            _, marker, users = (st.get("description") or "").rpartition(SWITCH_MARKER)
            if marker:
                for user in users.split(", "):
                    switch_items[user.strip()] = enums[st.get("name")]
    variables: dict[str, Variable] = {}
    for sv in root.iterfind("ModelVariables/ScalarVariable"):
        t = next(c for c in sv if c.tag in TYPES)
        v = Variable(
            name=sv.get("name"),
            causality=sv.get("causality", "local"),
            variability=sv.get("variability", "continuous"),
            type=t.tag,
            start=t.get("start"),
            min=float(t.get("min")) if t.get("min") is not None else None,
            max=float(t.get("max")) if t.get("max") is not None else None,
            unit=t.get("unit", ""),
        )
        if v.type == "Enumeration":
            v.items = enums.get(t.get("declaredType"), {})
        elif v.type == "Integer":
            v.items = switch_items.get(v.name, {})
        variables[v.name] = v
    return ModelInfo(fmu, cs.get("modelIdentifier"), root.get("guid"), variables)


@dataclass
class Experiment:
    """A run of one FMU: values by name (already checked and typed), step size, times."""

    parameters: dict[str, Any]
    inputs: dict[str, Any]
    start_time: float = 0.0
    stop_time: float = 1.0
    step_size: float = 0.01
    instance: str = "vehicle"

    def values(self) -> dict[str, Any]:
        """Parameters then inputs: everything a host sets before initialization."""
        return {**self.parameters, **self.inputs}


def _range_text(v: Variable) -> str:
    lo = "-inf" if v.min is None else repr(v.min)
    hi = "+inf" if v.max is None else repr(v.max)
    return f"[{lo}, {hi}]"


def typed_value(v: Variable, value: Any) -> Any:
    """The value converted to the variable's FMI type, or ExperimentError naming what is allowed."""
    if v.type == "Real":
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ExperimentError(f"{v.name} = {value!r}: a Real needs a number, allowed range {_range_text(v)}")
        x = float(value)
        if not math.isfinite(x) or (v.min is not None and x < v.min) or (v.max is not None and x > v.max):
            raise ExperimentError(f"{v.name} = {value!r} is outside the allowed range {_range_text(v)}")
        return x
    if v.type in ("Integer", "Enumeration"):
        if v.items and isinstance(value, str):
            if value not in v.items:
                raise ExperimentError(f"{v.name} = {value!r}: not an item, allowed {v.items}")
            return v.items[value]
        if isinstance(value, bool) or not isinstance(value, int):
            raise ExperimentError(f"{v.name} = {value!r}: an {v.type} needs an integer, allowed range {_range_text(v)}")
        if v.type == "Enumeration" and value not in v.items.values():
            raise ExperimentError(f"{v.name} = {value!r}: not an item number, allowed {v.items}")
        if (v.min is not None and value < v.min) or (v.max is not None and value > v.max):
            raise ExperimentError(f"{v.name} = {value!r} is outside the allowed range {_range_text(v)}")
        return value
    if v.type == "Boolean":
        if not isinstance(value, bool):
            raise ExperimentError(f"{v.name} = {value!r}: a Boolean needs true or false")
        return value
    if not isinstance(value, str):
        raise ExperimentError(f"{v.name} = {value!r}: a String needs a string")
    return value


def set_value(slave: Any, vr: int, v: Variable, value: Any) -> None:
    """Sets one typed value on an fmpy FMU2Slave with the setter its type
    needs (an Enumeration through fmi2SetInteger, as every host does)."""
    if v.type == "Real":
        slave.setReal([vr], [value])
    elif v.type in ("Integer", "Enumeration"):
        slave.setInteger([vr], [value])
    elif v.type == "Boolean":
        slave.setBoolean([vr], [value])
    else:
        slave.setString([vr], [value])


def make_experiment(model: ModelInfo, spec: dict[str, Any]) -> Experiment:
    """Checks a spec (dict as in the module docstring) against the FMU and types its values."""
    known = {"instance", "start_time", "stop_time", "step_size", "parameters", "inputs", "description"}
    unknown = set(spec) - known
    if unknown:
        raise ExperimentError(f"unknown experiment keys {sorted(unknown)}; allowed {sorted(known)}")

    def checked(group: str, causalities: tuple[str, ...]) -> dict[str, Any]:
        out = {}
        for name, value in spec.get(group, {}).items():
            v = model.variables.get(name)
            if v is None:
                raise ExperimentError(f"{model.path.name}: no variable named {name!r} ({group})")
            if v.causality not in causalities:
                raise ExperimentError(
                    f"{name} has causality {v.causality!r}; {group} must have causality {' or '.join(causalities)}"
                )
            out[name] = typed_value(v, value)
        return out

    exp = Experiment(
        parameters=checked("parameters", ("parameter",)),
        inputs=checked("inputs", ("input",)),
        start_time=float(spec.get("start_time", 0.0)),
        stop_time=float(spec.get("stop_time", 1.0)),
        step_size=float(spec.get("step_size", 0.01)),
        instance=str(spec.get("instance", "vehicle")),
    )
    if not (math.isfinite(exp.step_size) and exp.step_size > 0):
        raise ExperimentError(f"step_size = {exp.step_size!r} must be finite and > 0")
    if not (exp.stop_time > exp.start_time):
        raise ExperimentError(f"stop_time = {exp.stop_time!r} must be > start_time = {exp.start_time!r}")
    if not exp.instance or not exp.instance.replace("_", "").isalnum():
        raise ExperimentError(f"instance = {exp.instance!r} must be a non-empty identifier [A-Za-z0-9_]")
    return exp


def value_text(value: Any) -> str:
    """The XML text of a typed value: shortest round-trip decimal for a Real, true/false for a Boolean."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    return str(value)


def _xml_type(v: Variable) -> str:
    # Enumeration values are written as their number (Integer): every host in
    # the matrix sets them with fmi2SetInteger, and libcosim/ecos know no
    # Enumeration type in their value files.
    return "Integer" if v.type == "Enumeration" else v.type


def _write_xml(root: ET.Element, path: Path) -> None:
    ET.indent(root)
    path.write_bytes(ET.tostring(root, encoding="UTF-8", xml_declaration=True) + b"\n")


def ssv_tree(model: ModelInfo, exp: Experiment) -> ET.Element:
    """The SystemStructureParameterValues document of the experiment's values."""
    ET.register_namespace("ssv", SSV_NS)
    ps = ET.Element(f"{{{SSV_NS}}}ParameterSet", {"version": "1.0", "name": exp.instance})
    params = ET.SubElement(ps, f"{{{SSV_NS}}}Parameters")
    for name, value in exp.values().items():
        p = ET.SubElement(params, f"{{{SSV_NS}}}Parameter", {"name": name})
        ET.SubElement(p, f"{{{SSV_NS}}}{_xml_type(model.variables[name])}", {"value": value_text(value)})
    return ps


def ssd_tree(model: ModelInfo, exp: Experiment, fmu_entry: str, ssv_entry: str) -> ET.Element:
    """The SystemStructureDescription: one component, its outputs, its values, the default experiment."""
    for prefix, ns in (("ssd", SSD_NS), ("ssc", SSC_NS), ("ssv", SSV_NS), ("osp", OSP_SSP_NS)):
        ET.register_namespace(prefix, ns)
    d, c = f"{{{SSD_NS}}}", f"{{{SSC_NS}}}"
    root = ET.Element(f"{d}SystemStructureDescription", {"version": "1.0", "name": f"{model.model_identifier}_experiment"})
    system = ET.SubElement(root, f"{d}System", {"name": f"{model.model_identifier}_system"})
    elements = ET.SubElement(system, f"{d}Elements")
    comp = ET.SubElement(
        elements,
        f"{d}Component",
        {"name": exp.instance, "type": "application/x-fmu-sharedlibrary", "source": fmu_entry},
    )
    # Outputs only: an unconnected input Connector would be driven by fmpy.ssp
    # with 0.0 at every step; the inputs are held through the parameter values.
    connectors = ET.SubElement(comp, f"{d}Connectors")
    for v in model.outputs():
        ET.SubElement(ET.SubElement(connectors, f"{d}Connector", {"name": v.name, "kind": "output"}), f"{c}Real")
    bindings = ET.SubElement(comp, f"{d}ParameterBindings")
    ET.SubElement(bindings, f"{d}ParameterBinding", {"type": "application/x-ssp-parameter-set", "source": ssv_entry})
    de = ET.SubElement(
        root, f"{d}DefaultExperiment", {"startTime": value_text(exp.start_time), "stopTime": value_text(exp.stop_time)}
    )
    ann = ET.SubElement(ET.SubElement(de, f"{d}Annotations"), f"{c}Annotation", {"type": "com.opensimulationplatform"})
    alg = ET.SubElement(ann, f"{{{OSP_SSP_NS}}}Algorithm")
    ET.SubElement(alg, f"{{{OSP_SSP_NS}}}FixedStepAlgorithm", {"baseStepSize": value_text(exp.step_size)})
    return root


def write_ssp(model: ModelInfo, exp: Experiment, out: Path) -> Path:
    """Writes ``out`` (an .ssp archive) and, beside it, ``out.with_suffix('.ssd')`` (the same SSD, for reading)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    fmu_entry = f"resources/{model.path.name}"
    ssv_entry = f"resources/{exp.instance}.ssv"
    ssd = ssd_tree(model, exp, fmu_entry, ssv_entry)
    ssv = ssv_tree(model, exp)
    ssd_file, ssv_file = out.with_suffix(".ssd"), out.with_suffix(".ssv")
    _write_xml(ssd, ssd_file)
    _write_xml(ssv, ssv_file)
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        z.write(ssd_file, "SystemStructure.ssd")
        z.write(ssv_file, ssv_entry)
        z.write(model.path, fmu_entry)
    return out


def osp_tree(model: ModelInfo, exp: Experiment) -> ET.Element:
    """The OspSystemStructure.xml document: one simulator with its InitialValues."""
    ET.register_namespace("", OSP_NS)
    n = f"{{{OSP_NS}}}"
    root = ET.Element(f"{n}OspSystemStructure", {"version": "0.1"})
    ET.SubElement(root, f"{n}StartTime").text = value_text(exp.start_time)
    ET.SubElement(root, f"{n}BaseStepSize").text = value_text(exp.step_size)
    ET.SubElement(root, f"{n}Algorithm").text = "fixedStep"
    sims = ET.SubElement(root, f"{n}Simulators")
    sim = ET.SubElement(sims, f"{n}Simulator", {"name": exp.instance, "source": model.path.name})
    ivs = ET.SubElement(sim, f"{n}InitialValues")
    for name, value in exp.values().items():
        iv = ET.SubElement(ivs, f"{n}InitialValue", {"variable": name})
        ET.SubElement(iv, f"{n}{_xml_type(model.variables[name])}", {"value": value_text(value)})
    ET.SubElement(root, f"{n}Connections")
    return root


def write_osp(model: ModelInfo, exp: Experiment, out_dir: Path) -> Path:
    """Writes ``out_dir/OspSystemStructure.xml`` and copies the FMU beside it."""
    out_dir.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(model.path, out_dir / model.path.name)
    path = out_dir / "OspSystemStructure.xml"
    _write_xml(osp_tree(model, exp), path)
    return path


def container_description(model: ModelInfo, exp: Experiment, container_name: str) -> dict[str, Any]:
    """The fmucontainer JSON: the FMU, its values as start values, every Real output exposed, no inputs."""
    fmu = model.path.name
    return {
        "name": container_name,
        "step_size": exp.step_size,
        "auto_link": False,
        "auto_input": False,  # the inputs are held at their experiment values (start values)
        "auto_output": False,
        "fmu": [fmu],
        "output": [[fmu, v.name, v.name] for v in model.outputs()],
        "start": [[fmu, name, value_text(value)] for name, value in exp.values().items()],
    }


def write_container_json(model: ModelInfo, exp: Experiment, out_dir: Path) -> Path:
    """Writes ``out_dir/<id>_container.json`` and copies the FMU beside it (fmucontainer's -fmu-directory)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(model.path, out_dir / model.path.name)
    name = f"{model.model_identifier}_container"
    path = out_dir / f"{name}.json"
    path.write_text(json.dumps(container_description(model, exp, f"{name}.fmu"), indent=2) + "\n")
    return path


@dataclass
class SystemFiles:
    """Where write_all put each file."""

    ssp: Path
    osp: Path
    container_json: Path


def write_all(fmu: str | Path, spec: dict[str, Any], out_dir: str | Path) -> SystemFiles:
    """Checks the spec against the FMU and writes the SSP, the OSP files and the container description."""
    model = read_model(fmu)
    exp = make_experiment(model, spec)
    out_dir = Path(out_dir)
    stem = model.model_identifier
    return SystemFiles(
        ssp=write_ssp(model, exp, out_dir / f"{stem}.ssp"),
        osp=write_osp(model, exp, out_dir / "osp"),
        container_json=write_container_json(model, exp, out_dir / "container"),
    )


def validate(files: SystemFiles) -> list[str]:
    """Checks what was written: every XML document parses (well formed); the SSD and its SSV validate
    against the SSP 1.0 schemas when fmpy (which ships them) is importable. Returns what was checked."""
    done = []
    with zipfile.ZipFile(files.ssp) as z:
        for name in z.namelist():
            if name.endswith((".ssd", ".ssv")):
                ET.fromstring(z.read(name))  # raises ParseError if not well formed
                done.append(f"{files.ssp.name}:{name} well formed")
    ET.parse(files.osp)
    done.append(f"{files.osp.name} well formed")
    try:
        from fmpy.ssp.ssd import read_ssd
    except ImportError:
        return done
    read_ssd(str(files.ssp), validate=True)  # raises with the schema errors (the SSD and every bound SSV)
    done.append(f"{files.ssp.name}: SystemStructure.ssd and its .ssv valid against the SSP 1.0 schemas")
    return done


def main(argv: list[str] | None = None) -> int:
    """Command line: FMU, experiment JSON, output directory."""
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("fmu", help="the FMU 2.0 Co-Simulation archive")
    ap.add_argument("experiment", help="experiment spec (JSON; see tools/systems/README.md)")
    ap.add_argument("-o", "--out", required=True, help="output directory")
    args = ap.parse_args(argv)
    try:
        spec = json.loads(Path(args.experiment).read_text())
        files = write_all(args.fmu, spec, args.out)
        checked = validate(files)
    except (OSError, json.JSONDecodeError, ExperimentError, ET.ParseError) as e:
        print(f"make_systems: {e}", file=sys.stderr)
        return 2
    except Exception as e:  # fmpy's schema validation raises a bare Exception listing the errors
        print(f"make_systems: the written files do not validate: {e}", file=sys.stderr)
        return 3
    print(f"{files.ssp}\n{files.osp}\n{files.container_json}")
    for line in checked:
        print(f"checked: {line}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
