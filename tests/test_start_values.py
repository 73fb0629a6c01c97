"""Start values are values, not flags, and the FMUs say what they do not use.

FMI 2.0 lets a host write every parameter's start value before
initialization, and Modelica and Simulink importers, OMSimulator and FMU
containers do. These tests write every declared start value and then the
experiment's own values, and require bit-identical outputs to writing the
experiment's values alone — for every FMU, on a non-default soil where the
FMU has one. They also check the warnings an FMU logs for settings that have
no effect under the chosen options (and that writing start values gives none).
"""
from __future__ import annotations

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from conftest import ALL_FMUS, LogCapture, open_fmu


def items(md, type_name: str) -> dict[str, int]:
    """Item name -> value of a switch type (the SimpleType of the same name)."""
    t = next(t for t in md.typeDefinitions if t.name == type_name)
    return {i.name: int(i.value) for i in t.items}


def write(o, s, values: dict):
    for name, value in values.items():
        v = o.var[name]
        if v.type == "Real":
            s.setReal([v.valueReference], [float(value)])
        elif v.type == "Boolean":
            s.setBoolean([v.valueReference], [value in (True, "true", "1", 1)])
        elif v.type == "String":
            s.setString([v.valueReference], [value])
        else:
            s.setInteger([v.valueReference], [int(value)])


def start_values(o) -> dict:
    return {v.name: v.start for v in o.md.modelVariables if v.causality == "parameter"}


def experiment(ident: str, o) -> dict:
    """A non-default experiment: bekker_wong on LETE sand where the FMU has a soil."""
    names = set(o.var)
    exp: dict = {}
    if "soil.name" in names:
        exp["soil.name"] = items(o.md, "Soil")["lete_sand"]
    if "contact.model" in names:
        exp["contact.model"] = items(o.md, "ContactModel")["bekker_wong"]
    if ident == "skid_steer":
        exp["vehicle.forces"] = 2  # contact_models: the soil is used
    return exp


def run(o, values: dict, steps: int = 50, h: float = 0.01, log: LogCapture | None = None):
    s = o.slave(callbacks=log.callbacks if log else None)
    write(o, s, values)
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    outs = [v.valueReference for v in o.md.modelVariables if v.causality in ("output", "calculatedParameter") and v.type == "Real"]
    rows = [s.getReal(outs)]
    t = 0.0
    for _ in range(steps):
        s.doStep(t, h)
        t += h
        rows.append(s.getReal(outs))
    s.terminate()
    s.freeInstance()
    return np.array(rows)


@pytest.mark.parametrize("fmu", ALL_FMUS, ids=[p.stem for p in ALL_FMUS])
def test_writing_every_start_value_is_bit_identical_to_writing_none(fmu):
    o = open_fmu(fmu.stem)
    try:
        exp = experiment(fmu.stem, o)
        plain = run(o, exp)
        every = run(o, {**start_values(o), **exp})
        assert np.array_equal(plain, every, equal_nan=False), f"{fmu.stem}: writing the start values changed the run"
        # and the experiment differs from the defaults, so the check has teeth
        if exp:
            default = run(o, {})
            assert not np.array_equal(plain, default), f"{fmu.stem}: the non-default experiment changed nothing"
    finally:
        o.cleanup()


def wheel_rig_lete(extra: dict) -> dict:
    o = open_fmu("wheel_rig")
    try:
        s = o.slave()
        write(o, s, {**extra, "contact.model": items(o.md, "ContactModel")["bekker_wong"], "soil.name": items(o.md, "Soil")["lete_sand"], "cmd.slip": 0.2})
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        s.exitInitializationMode()
        s.doStep(0.0, 0.01)
        names = ["sinkage", "drawbar_pull", "soil.used.kphi", "soil.used.n"]
        got = dict(zip(names, s.getReal([o.vr[n] for n in names])))
        s.terminate()
        s.freeInstance()
        return got
    finally:
        o.cleanup()


def test_lete_sand_stays_lete_sand_when_every_start_value_is_written():
    """The reviewer's case: LETE sand at slip 0.2, every start value written.
    Before the fix the dry-sand start values of soil.* counted as overrides
    (28.4 mm sinkage, -13.2 N drawbar pull); the reviewer's figures for LETE
    sand are 3.45 mm and +0.74 N. Now the library soil is used as the library
    gives it (models/soils.toml: n = 0.79, kphi = 5301 kN/m^(n+2))."""
    o = open_fmu("wheel_rig")
    every = start_values(o)
    o.cleanup()
    plain = wheel_rig_lete({})
    written = wheel_rig_lete(every)
    print(f"LETE sand: sinkage {plain['sinkage'] * 1e3:.3f} mm, drawbar pull {plain['drawbar_pull']:+.3f} N")
    assert written == plain
    assert plain["soil.used.kphi"] == 5_301_000.0 and plain["soil.used.n"] == 0.79
    assert plain["sinkage"] == pytest.approx(3.45e-3, abs=0.005e-3), "the reviewer's 3.45 mm"
    assert plain["drawbar_pull"] == pytest.approx(0.74, abs=0.005), "the reviewer's +0.74 N"


def notices(ident: str, values: dict) -> list[str]:
    o = open_fmu(ident)
    log = LogCapture()
    try:
        run(o, values, steps=1, log=log)
    finally:
        o.cleanup()
    return [m for (status, cat, m) in log.messages if status == 1]  # fmi2Warning


def test_soil_under_a_rigid_ground_law_is_reported_as_ignored():
    o = open_fmu("wheel_rig")
    soil, contact = items(o.md, "Soil"), items(o.md, "ContactModel")
    o.cleanup()
    w = notices("wheel_rig", {"contact.model": contact["pacejka"], "soil.name": soil["lete_sand"]})
    assert len(w) == 1 and "soil.name = " + str(soil["lete_sand"]) in w[0] and "pacejka" in w[0] and "rigid ground" in w[0], w


def test_parameters_of_another_law_are_reported_as_ignored():
    o = open_fmu("rover_mer")
    contact = items(o.md, "ContactModel")
    o.cleanup()
    w = notices("rover_mer", {"contact.model": contact["bekker_wong"], "contact.pacejka.B": 7.0})
    assert any("contact.pacejka.B = 7 is ignored" in m and "bekker_wong" in m for m in w), w


def test_soil_parameters_under_a_library_soil_are_reported_as_ignored():
    o = open_fmu("tracked_vehicle")
    soil = items(o.md, "Soil")
    o.cleanup()
    w = notices("tracked_vehicle", {"soil.name": soil["lete_sand"], "soil.cohesion": 99.0})
    assert any("soil.cohesion = 99 is ignored" in m and "custom" in m for m in w), w
    # under custom the same value is used: no warning
    assert notices("tracked_vehicle", {"soil.name": soil["custom"], "soil.cohesion": 99.0}) == []


def test_skid_steer_seed_forces_report_the_contact_settings_as_ignored():
    o = open_fmu("skid_steer")
    contact = items(o.md, "ContactModel")
    o.cleanup()
    w = notices("skid_steer", {"vehicle.forces": 1, "contact.model": contact["coulomb"]})
    assert len(w) == 1 and "contact.model" in w[0] and "vehicle.forces = seed" in w[0], w


@pytest.mark.parametrize("fmu", ALL_FMUS, ids=[p.stem for p in ALL_FMUS])
def test_writing_every_start_value_gives_no_warning(fmu):
    o = open_fmu(fmu.stem)
    every = start_values(o)
    o.cleanup()
    assert notices(fmu.stem, every) == []


def test_a_switch_value_outside_its_items_is_refused_naming_it():
    o = open_fmu("wheel_rig")
    log = LogCapture()
    s = o.slave(callbacks=log.callbacks)
    try:
        with pytest.raises(FMICallException):
            s.setInteger([o.vr["contact.model"]], [9])
        assert "contact.model" in log.last() and "9" in log.last(), log.text()
    finally:
        s.freeInstance()
        o.cleanup()
