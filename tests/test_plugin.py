"""Contact plugins (ABI v2, crates/contact-plugin/include/rover_contact.h)
through fmpy, in the wheel rig and in the MER-class rover.

Plugins used:
* the Rust example (crates/contact-plugin-example), shipped in the FMUs'
  resources and named platform-neutrally "contact_plugin_example";
* the C example (crates/contact-plugin/c-example/linear_slip_rr.c), the same
  law plus a rolling-resistance moment, compiled here with the system C
  compiler;
* test fixtures compiled here: tests/fixture_faulty.c (a Coulomb law that
  returns NaN, a negative normal force, a failure status or BREAKS THE
  TORQUE RULE on demand, through its declared `fault` parameter) and
  tests/fixture_plugin.c built as an ABI version 1 plugin.

Checked: the declared parameters are passed exactly (every slot 0 -> the
plugin's declared defaults; otherwise the slots as given), out-of-range and
undeclared slots are refused at initialization naming slot, name, unit,
value, range and default; the slot table is logged; writing every start
value changes nothing; bad plugin output gives fmi2Error (not Discard) in the
rig and the rover, at initialization and during a step; and an energy
balance (motor work >= mechanical energy gained) that the good plugins pass
and the torque-rule breaker fails.
"""
from __future__ import annotations

import math
import os
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy.fmi1 import FMICallException

from conftest import LogCapture, open_fmu

ROOT = Path(__file__).resolve().parents[1]
PLUGIN_CRATE = ROOT / "crates" / "contact-plugin"
PLUGIN = 5  # contact.model = plugin
FMI_DISCARD, FMI_ERROR = 2, 3
SLOTS = [f"contact.plugin.p{k}" for k in range(1, 9)]
# The Rust example's declarations (crates/contact-plugin-example docs).
EXAMPLE_DEFAULTS = [2.0e5, 2.0e3, 5.0, 5.0, 0.6]
EXAMPLE_NAMES = ["normal_stiffness", "normal_damping", "slip_stiffness", "cornering_stiffness", "friction"]


def compile_c(source: Path, out: Path, *defines: str) -> Path:
    cc = os.environ.get("CC", "cc")
    subprocess.run([cc, "-std=c99", "-O2", "-Wall", "-Wextra", "-Werror", "-pedantic", "-shared", "-fPIC",
                    "-I", str(PLUGIN_CRATE / "include"), str(source), "-lm", "-o", str(out),
                    *[f"-D{d}" for d in defines]], check=True)
    return out


@pytest.fixture(scope="module")
def plugins(tmp_path_factory) -> dict[str, str]:
    """Absolute paths of every plugin these tests load."""
    d = tmp_path_factory.mktemp("plugins")
    rust = d / "libcontact_plugin_example.so"
    with zipfile.ZipFile(open_fmu_path("wheel_rig")) as z, z.open("resources/libcontact_plugin_example.so") as f:
        rust.write_bytes(f.read())
    return {
        "rust": str(rust),
        "c": str(compile_c(PLUGIN_CRATE / "c-example" / "linear_slip_rr.c", d / "libcontact_plugin_c_example.so")),
        "faulty": str(compile_c(PLUGIN_CRATE / "tests" / "fixture_faulty.c", d / "libfaulty.so")),
        "v1": str(compile_c(PLUGIN_CRATE / "tests" / "fixture_plugin.c", d / "libv1.so", "ABI=1u", "OMIT_INFO")),
    }


def open_fmu_path(identifier: str) -> Path:
    from conftest import fmu_path

    return fmu_path(identifier)


def set_values(o, s, values: dict):
    for name, value in values.items():
        v = o.var[name]
        if v.type == "Real":
            s.setReal([v.valueReference], [float(value)])
        elif v.type == "String":
            s.setString([v.valueReference], [value])
        elif v.type == "Boolean":
            s.setBoolean([v.valueReference], [bool(value)])
        else:  # Integer or Enumeration switches: by number
            s.setInteger([v.valueReference], [int(value)])


class Run:
    """One instance of an FMU, initialized with `values`, stepping at h."""

    def __init__(self, identifier: str, values: dict, log: LogCapture | None = None, all_starts: bool = False):
        self.o = open_fmu(identifier)
        self.log = log or LogCapture()
        self.s = self.o.slave(callbacks=self.log.callbacks, logging=True)
        self.t = 0.0
        if all_starts:  # a Modelica/Simulink-style host: every parameter's start value first
            starts = {v.name: (v.start if v.type == "String" else float(v.start) if v.type == "Real" else int(v.start)
                               if v.type != "Boolean" else v.start == "true")
                      for v in self.o.md.modelVariables if v.causality == "parameter" and v.variability != "constant"}
            set_values(self.o, self.s, starts)
        set_values(self.o, self.s, values)
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()

    def init(self):
        self.s.exitInitializationMode()
        return self

    def step(self, h: float = 0.01):
        self.s.doStep(currentCommunicationPoint=self.t, communicationStepSize=h)
        self.t += h

    def get(self, *names: str) -> list[float]:
        return self.s.getReal([self.o.vr[n] for n in names])

    def set(self, **values):
        set_values(self.o, self.s, {k.replace("__", "."): v for k, v in values.items()})

    def close(self):
        try:
            self.s.freeInstance()
        finally:
            self.o.cleanup()


def rig(values: dict, **kw) -> Run:
    return Run("wheel_rig", {"contact.model": PLUGIN, **values}, **kw)


def rig_outputs(values: dict, *names: str, slip: float = 0.1) -> list[float]:
    r = rig({**values, "cmd.slip": slip}).init()
    try:
        r.step()
        return r.get(*names)
    finally:
        r.close()


def init_error(identifier: str, values: dict) -> str:
    """The message of the fmi2Error that ends initialization with `values`."""
    r = Run(identifier, values)
    try:
        with pytest.raises(FMICallException) as e:
            r.s.exitInitializationMode()
        assert e.value.status == FMI_ERROR, f"{identifier}: status {e.value.status}, want fmi2Error: {r.log.text()}"
        return r.log.last()
    finally:
        r.close()


# --- parameters: declared, passed exactly, never ignored -------------------

def test_all_slots_zero_runs_the_plugin_on_its_declared_defaults_from_a_neutral_name():
    # friction 0.6, slip stiffness 5: DP/W = min(5*s, 0.6)
    log = LogCapture()
    r = rig({"contact.plugin.path": "contact_plugin_example", "cmd.slip": 0.1}, log=log).init()
    r.step()
    assert r.get("drawbar_pull_coefficient")[0] == pytest.approx(0.5, rel=1e-12)
    r.set(cmd__slip=0.3)
    r.step()
    assert r.get("drawbar_pull_coefficient")[0] == pytest.approx(0.6, rel=1e-12)
    r.close()
    table = log.text()
    assert "contact plugin 'linear-slip'" in table and "runs on its declared defaults" in table, table
    for k, (name, default) in enumerate(zip(EXAMPLE_NAMES, EXAMPLE_DEFAULTS), start=1):
        assert f"contact.plugin.p{k} -> {name} [" in table and f"= {default:g}" in table, table
    assert "contact.plugin.p6: not declared by the plugin (0)" in table, table


def test_declared_slots_are_passed_exactly(plugins):
    values = {"contact.plugin.path": plugins["rust"],
              **dict(zip(SLOTS, [1e6, 1e4, 3.0, 5.0, 0.8]))}
    for slip, expected in [(0.1, 0.3), (0.2, 0.6), (0.5, 0.8), (-0.1, -0.3)]:
        dp, = rig_outputs(values, "drawbar_pull_coefficient", slip=slip)
        assert dp == pytest.approx(expected, rel=1e-12), slip


def test_the_c_example_runs_in_the_rig_with_its_rolling_resistance(plugins):
    c_rr, load, r = 0.04, 100.0, 0.1
    values = {"contact.plugin.path": plugins["c"], **dict(zip(SLOTS, [1e6, 1e4, 5.0, 5.0, 0.8, c_rr]))}
    dp, torque = rig_outputs(values, "drawbar_pull", "drive_torque", slip=0.1)
    # imposed slip 0.1 at reference speed 0.1 m/s: r*omega = 0.1 m/s, v = 0.09 m/s
    assert dp == pytest.approx(load * min(5.0 * 0.1, 0.8), rel=1e-12)
    assert torque == pytest.approx(dp * r + c_rr * load * r * math.tanh(0.1 / 0.01), rel=1e-12)
    # the same slots without rolling resistance give the Rust example's numbers
    c0 = rig_outputs({**values, "contact.plugin.p6": 0.0}, "drawbar_pull", "drive_torque", slip=0.1)
    rust = rig_outputs({**values, "contact.plugin.path": plugins["rust"], "contact.plugin.p6": 0.0},
                       "drawbar_pull", "drive_torque", slip=0.1)
    assert c0 == pytest.approx(rust, rel=1e-12)


@pytest.mark.parametrize("identifier", ["wheel_rig", "rover_mer"])
def test_out_of_range_and_undeclared_slots_are_refused_naming_slot_name_range_and_default(plugins, identifier):
    base = {"contact.model": PLUGIN, "contact.plugin.path": plugins["rust"], **dict(zip(SLOTS, EXAMPLE_DEFAULTS))}
    msg = init_error(identifier, {**base, "contact.plugin.p1": -5.0, "contact.plugin.p5": 12.0})
    for words in ["contact.plugin.p1 -> normal_stiffness [N/m] = -5", "[1, 1000000000]", "default is 200000",
                  "contact.plugin.p5 -> friction [1] = 12", "[0, 10]", "default is 0.6", "'linear-slip'"]:
        assert words in msg, msg
    msg = init_error(identifier, {**base, "contact.plugin.p7": 2.5})
    assert "contact.plugin.p7 = 2.5" in msg and "declares 5 parameters" in msg, msg
    # one slot set, the others left at their start 0: not the defaults (0 is a value)
    msg = init_error(identifier, {"contact.model": PLUGIN, "contact.plugin.path": plugins["rust"],
                                  "contact.plugin.p5": 0.5})
    assert "contact.plugin.p1 -> normal_stiffness [N/m] = 0" in msg and "default is 200000" in msg, msg


def test_a_version_1_plugin_is_refused_naming_the_version(plugins):
    msg = init_error("wheel_rig", {"contact.model": PLUGIN, "contact.plugin.path": plugins["v1"]})
    assert "ABI version 1, this host expects version 2" in msg, msg


def test_a_neutral_name_that_is_not_shipped_names_the_file_it_looked_for():
    msg = init_error("wheel_rig", {"contact.model": PLUGIN, "contact.plugin.path": "no_such_plugin"})
    assert "libno_such_plugin.so" in msg and "not found" in msg, msg


def test_writing_every_start_value_first_changes_nothing(plugins):
    values = {"contact.plugin.path": plugins["c"], "contact.plugin.p3": 4.0, "contact.plugin.p1": 3e5,
              "contact.plugin.p2": 1e3, "contact.plugin.p4": 2.0, "contact.plugin.p5": 0.7, "contact.plugin.p6": 0.01,
              "cmd.slip": 0.15}
    out = []
    for all_starts in (False, True):
        r = rig(values, all_starts=all_starts).init()
        r.step()
        out.append(r.get("drawbar_pull", "drive_torque", "normal_force"))
        r.close()
    assert out[0] == out[1]


# --- bad plugin output: fmi2Error in every FMU ------------------------------

FAULTS = [(1.0, "non-finite longitudinal_force"), (2.0, "negative normal_force"), (4.0, "fault 4 requested")]


def faulty(plugins, fault: float, fault_speed: float) -> dict:
    return {"contact.model": PLUGIN, "contact.plugin.path": plugins["faulty"],
            **dict(zip(SLOTS, [2e5, 2e3, 0.5, fault, fault_speed]))}


@pytest.mark.parametrize("identifier", ["wheel_rig", "rover_mer"])
@pytest.mark.parametrize("fault, words", FAULTS)
def test_bad_plugin_output_at_initialization_is_an_error(plugins, identifier, fault, words):
    msg = init_error(identifier, {**faulty(plugins, fault, 0.0), "cmd.slip": 0.1} if identifier == "wheel_rig"
                     else faulty(plugins, fault, 0.0))
    assert "faulty-coulomb" in msg and words in msg, msg


@pytest.mark.parametrize("identifier", ["wheel_rig", "rover_mer"])
@pytest.mark.parametrize("fault, words", FAULTS)
def test_bad_plugin_output_during_a_step_is_an_error_not_a_discard(plugins, identifier, fault, words):
    # the fault wakes up once the rim speed r*omega reaches 0.2 m/s
    r = Run(identifier, faulty(plugins, fault, 0.2)).init()
    try:
        r.step()  # at rest (rover) or at 0.1 m/s (rig): fine
        if identifier == "wheel_rig":
            r.set(cmd__reference_speed=0.5)
        else:
            r.set(cmd__speed__all=4.0)  # 0.52 m/s at the MER wheel's 0.13 m radius
        with pytest.raises(FMICallException) as e:
            for _ in range(300):
                r.step()
        assert e.value.status == FMI_ERROR, f"status {e.value.status}: {r.log.text()}"
        assert "faulty-coulomb" in r.log.last() and words in r.log.last(), r.log.text()
    finally:
        r.close()


# --- the torque rule: energy balance -----------------------------------------

def test_rig_drive_power_covers_the_drawbar_power_only_when_the_torque_rule_holds(plugins):
    good = [{"contact.plugin.path": "contact_plugin_example"},
            {"contact.plugin.path": plugins["c"], **dict(zip(SLOTS, [2e5, 2e3, 5.0, 5.0, 0.6, 0.02]))},
            {"contact.plugin.path": plugins["faulty"], **dict(zip(SLOTS, [2e5, 2e3, 0.5, 0.0, 0.0]))}]
    breaker = {"contact.plugin.path": plugins["faulty"], **dict(zip(SLOTS, [2e5, 2e3, 0.5, 3.0, 0.0]))}
    for slip in (0.05, 0.2, 0.6):
        for values in good:
            drive, drawbar = rig_outputs(values, "drive_power", "drawbar_power", slip=slip)
            assert drive >= drawbar > 0.0, (values["contact.plugin.path"], slip, drive, drawbar)
        drive, drawbar = rig_outputs(breaker, "drive_power", "drawbar_power", slip=slip)
        assert drive < drawbar, ("the breaker passes", slip, drive, drawbar)


CLIMB = {"terrain.profile": 2, "terrain.angle": math.radians(10.0), "terrain.x": 0.5}


def climb(values: dict, seconds: float = 6.0, h: float = 0.005) -> dict[str, float]:
    """MER-class rover driving up a 10 degree slope at 3 rad/s wheel speed:
    motor work (trapezoid of drive_power) and the energy gained."""
    r = Run("rover_mer", {**CLIMB, **values}).init()
    try:
        names = ("drive_power", "energy.kinetic", "energy.potential", "energy.elastic", "chassis.x")
        first = r.get(*names)
        r.set(cmd__speed__all=3.0)
        work, p_prev = 0.0, first[0]
        for _ in range(round(seconds / h)):
            r.step(h)
            now = r.get(*names)
            work += 0.5 * (p_prev + now[0]) * h
            p_prev = now[0]
        gained = {k: now[i] - first[i] for i, k in enumerate(names) if i > 0}
        return {"work": work, **gained, "mechanical": gained["energy.kinetic"] + gained["energy.potential"]
                + gained["energy.elastic"]}
    finally:
        r.close()


def test_energy_balance_on_a_climb_passes_for_good_plugins_and_fails_for_the_torque_rule_breaker(plugins):
    good = {
        "pacejka (built in, reference)": {"contact.model": 2},
        # nothing but the switch: the default path names the example shipped in
        # the rover's resources, and the all-zero slots select its defaults
        "rust example": {"contact.model": PLUGIN},
        "c example": {"contact.model": PLUGIN, "contact.plugin.path": plugins["c"]},
        "faulty fixture, fault 0": {"contact.model": PLUGIN, "contact.plugin.path": plugins["faulty"]},
    }
    rows = {}
    for label, values in good.items():
        e = climb(values)
        rows[label] = e
        assert e["chassis.x"] > 1.0 and e["energy.potential"] > 50.0, (label, e)  # it really climbed
        assert e["work"] >= e["mechanical"], (label, e)
    bad = climb({"contact.model": PLUGIN, "contact.plugin.path": plugins["faulty"],
                 **dict(zip(SLOTS, [2e5, 2e3, 0.5, 3.0, 0.0]))})
    rows["faulty fixture, fault 3 (no Fx*r)"] = bad
    for label, e in rows.items():
        print(f"{label:36s} motor work {e['work']:8.1f} J, gained {e['mechanical']:8.1f} J "
              f"(potential {e['energy.potential']:.1f} J), travelled {e['chassis.x']:.2f} m")
    assert bad["energy.potential"] > 50.0, bad  # the breaker climbs too ...
    assert bad["work"] < 0.5 * bad["mechanical"], bad  # ... on energy from nowhere: the check fails it


def test_bad_plugin_output_is_an_error_in_the_skid_steer_vehicle_too(plugins):
    # the skid-steer vehicle's contact_models mode (vehicle.forces = 2) on the NaN fault
    r = Run("skid_steer", {"vehicle.forces": 2, **faulty(plugins, 1.0, 0.0)})
    try:
        with pytest.raises(FMICallException) as e:
            r.init()
            r.step()
        assert e.value.status == FMI_ERROR, f"status {e.value.status}: {r.log.text()}"
        assert "faulty-coulomb" in r.log.last() and "non-finite longitudinal_force" in r.log.last(), r.log.text()
    finally:
        r.close()
