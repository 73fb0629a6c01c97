"""Multi-pass on the single-wheel rig (issue 12): ``rig.passes`` = n runs pass n in the rut of n - 1
identical passes, on Bekker/Wong-Reece with Wong's repetitive loading (contact-bekker, "Soil memory").

Checks that can fail:
* pass n's rut is the sinkage of pass n - 1, from a separate run with ``rig.passes`` = n - 1;
* the second pass's sinkage equals an independent reloading balance computed here with scipy
  (frictionless custom soil, stress peak at the bottom: W = b * integral of Wong's law over the
  front arc's horizontal projection, solved for the sinkage with brentq);
* every pass's motion resistance on that soil equals the closed-form compaction work of Bekker's
  law along Wong's reloading line (Bekker's R_c = b k z^(n+1)/(n+1) on the first pass);
* the non-default ``rig.passes`` (with the non-default ``contact.model = bekker_wong``, an Integer
  switch) through the other hosts — ecospy, and libcosim through its API and an SSP file — gives the
  fmpy numbers;
* out-of-range ``rig.passes`` is refused by name, and a law without memory logs that the passes do
  nothing.
The sinkage and motion-resistance checks compare with the published relations (Bekker's, Wong's)
computed independently; no published multi-pass measurement was reachable from this project, so
the figures printed by ``test_multipass_trend_on_library_soils`` are model output, not validation
against measurements.
"""
from __future__ import annotations

import math

import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from scipy.integrate import quad
from scipy.optimize import brentq

from conftest import fmu_path, open_fmu

RIG = str(fmu_path("wheel_rig"))
MD = read_model_description(RIG)
SOIL = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "Soil").items}
CONTACT = {i.name: int(i.value) for i in next(t for t in MD.typeDefinitions if t.name == "ContactModel").items}
R, B, LOAD = 0.25, 0.125, 150.0
OUT = ["sinkage", "drawbar_pull", "drive_torque", "normal_force", "entry_angle", "rut_depth",
       "first_pass.sinkage", "first_pass.drawbar_pull", "first_pass.drive_torque"]


def rig(passes: int, soil: dict, slip: float = 0.2, **extra) -> dict:
    """The outputs after one 10 ms step of the rig on Bekker/Wong-Reece."""
    start = {"contact.model": CONTACT["bekker_wong"], "rig.radius": R, "rig.width": B, "rig.load": LOAD,
             "cmd.slip": slip, "cmd.reference_speed": 0.1, "rig.passes": passes, **soil, **extra}
    r = simulate_fmu(RIG, start_values=start, stop_time=0.01, output_interval=0.01, output=OUT)
    return {n: float(r[n][-1]) for n in OUT}


def test_pass_n_runs_in_the_rut_of_pass_n_minus_1():
    soil = {"soil.name": SOIL["dry_sand"]}
    runs = {n: rig(n, soil) for n in (1, 2, 3)}
    one = runs[1]
    assert one["rut_depth"] == 0.0
    for k in ("sinkage", "drawbar_pull", "drive_torque"):
        assert one[k] == one[f"first_pass.{k}"]
        assert runs[3][f"first_pass.{k}"] == one[k]
    for n in (2, 3):
        # the rut is the sinkage of the pass before, from its own run (independent of this run)
        assert runs[n]["rut_depth"] == pytest.approx(runs[n - 1]["sinkage"], rel=1e-12)
        assert runs[n]["normal_force"] == pytest.approx(LOAD, rel=1e-8)
        assert runs[n]["sinkage"] > runs[n]["rut_depth"]


# ---------------------------------------------------------------- independent reloading balance

K0, AU = 0.0, 5.03e8  # Wong's sandy-terrain k0, A_u (models/soils.toml)
FRICTIONLESS = {"soil.name": SOIL["custom"], "soil.n": 1.1, "soil.kc": 990.0, "soil.kphi": 1_528_430.0,
                "soil.cohesion": 0.0, "soil.friction_angle": 0.0, "soil.a0": 0.0, "soil.a1": 0.0,
                "soil.rear_angle_ratio": 0.0, "soil.reload_k0": K0, "soil.reload_au": AU}


def wong_pressure(d: float, m: float, k: float, n: float) -> float:
    """Wong's repetitive loading at one point, written out here: virgin Bekker k*d^n beyond the
    memory m, the reloading line p_u - k_u (m - d) below it (k_u = k0 + A_u m, floored at the
    secant p_u/m as the crate documents), never negative."""
    if d <= 0.0:
        return 0.0
    if d >= m:
        return k * d ** n
    p_u = k * m ** n
    k_u = max(K0 + AU * m, p_u / m)
    return max(0.0, p_u - k_u * (m - d))


def load_carried(z: float, floor: float) -> float:
    """Normal force at sinkage z in a flat rut of floor `floor`: b * integral over x of the pressure at
    the local depth z - (r - sqrt(r^2 - x^2)), over the front arc (no shear, stress peak at the bottom,
    no rear arc: the Wong-Reece normal force reduces to this)."""
    n, k = FRICTIONLESS["soil.n"], FRICTIONLESS["soil.kc"] / B + FRICTIONLESS["soil.kphi"]
    x_max = math.sqrt(R * R - (R - z) ** 2)
    breaks = [x for x in (math.sqrt(max(0.0, R * R - (R - (z - floor)) ** 2)),) if 0.0 < x < x_max]
    val, _ = quad(lambda x: wong_pressure(z - (R - math.sqrt(R * R - x * x)), floor, k, n), 0.0, x_max,
                  points=breaks or None, epsabs=0.0, epsrel=1e-12, limit=400)
    return B * val


def test_second_pass_sinkage_equals_an_independent_reloading_balance(validation):
    fmu = rig(2, FRICTIONLESS)
    z1 = brentq(lambda z: load_carried(z, 0.0) - LOAD, 1e-4, 0.2, xtol=1e-15)
    # the first pass on virgin soil: the default quadrature's 1e-4 of W (crate docs)
    assert fmu["first_pass.sinkage"] == pytest.approx(z1, rel=2e-4)
    assert fmu["rut_depth"] == fmu["first_pass.sinkage"]
    # the second pass in the FMU's own rut: the arc is integrated in pieces split at the law's
    # kinks, so the default order is as good as a fine one here
    rut = fmu["rut_depth"]
    z2 = brentq(lambda z: load_carried(z, rut) - LOAD, rut, 0.2, xtol=1e-15)
    assert fmu["sinkage"] == pytest.approx(z2, rel=1e-7)
    print(f"\nfrictionless dry-sand moduli, W = {LOAD} N: scipy z1 = {z1 * 1e3:.5f} mm, z2 = {z2 * 1e3:.5f} mm; "
          f"FMU {fmu['first_pass.sinkage'] * 1e3:.5f} / {fmu['sinkage'] * 1e3:.5f} mm")
    validation.record(
        id="issue12-multipass-rig-sinkage",
        scenario="wheel rig r 0.25 m, b 0.125 m, W 150 N, frictionless soil (dry-sand moduli), rig.passes = 2",
        quantity="second-pass sinkage in the first pass's rut",
        seed=f"Wong's repetitive loading (k0 0, A_u 503 000 kN/m4), balance solved with scipy: {z2 * 1e3:.5f} mm",
        ours=f"{fmu['sinkage'] * 1e3:.5f} mm (first pass {fmu['first_pass.sinkage'] * 1e3:.5f} mm)",
        tolerance="1e-7 relative (first pass 2e-4)")


def compaction_resistance(z: float, floor: float) -> float:
    """Motion resistance of a rigid wheel at sinkage z in a flat rut of floor `floor`, in closed form:
    the work of pressing the ground from its surface to z per unit length travelled (Bekker,
    *Theory of Land Locomotion*, 1956: R_c = b k z^(n+1) / (n+1) on virgin soil), here along Wong's
    repetitive loading — the reloading line from the rebounded floor up to the memory (the
    triangle p_u^2 / (2 k_u)), then the virgin curve from the memory to z. On frictionless soil with
    the stress peak at the bottom the Wong-Reece horizontal force is b * integral of p over the
    local depth, which is this."""
    n, k = FRICTIONLESS["soil.n"], FRICTIONLESS["soil.kc"] / B + FRICTIONLESS["soil.kphi"]
    if floor <= 0.0:
        return B * k * z ** (n + 1) / (n + 1)
    p_u = k * floor ** n
    k_u = max(K0 + AU * floor, p_u / floor)
    return B * (p_u * p_u / (2.0 * k_u) + k * (z ** (n + 1) - floor ** (n + 1)) / (n + 1))


def test_motion_resistance_of_every_pass_equals_the_compaction_work_of_wongs_law(validation):
    """The rut's motion resistance against the published relation: on the frictionless soil (no
    shear: the drawbar pull is minus the motion resistance, the drive torque zero) each pass's
    drawbar pull equals minus the closed-form compaction work of Bekker's pressure-sinkage law
    along Wong's unloading-reloading line, at the FMU's own sinkage and rut. The first pass is
    Bekker's compaction resistance (to the default quadrature's 1e-4 of W); later passes are
    integrated in pieces split at the law's kinks (1e-8). The resistance drops with every pass."""
    runs = {p: rig(p, FRICTIONLESS) for p in (1, 2, 3)}
    resist = []
    for p, f in runs.items():
        closed = compaction_resistance(f["sinkage"], f["rut_depth"])
        assert f["drive_torque"] == pytest.approx(0.0, abs=1e-12)
        tol = 1e-4 * LOAD if p == 1 else 1e-8 * closed
        assert -f["drawbar_pull"] == pytest.approx(closed, abs=tol), p
        resist.append(-f["drawbar_pull"])
    assert resist[0] > resist[1] > resist[2] > 0.0
    closed = [compaction_resistance(runs[p]["sinkage"], runs[p]["rut_depth"]) for p in runs]
    validation.record(
        id="issue12-multipass-rig-resistance",
        scenario="wheel rig r 0.25 m, b 0.125 m, W 150 N, frictionless soil (dry-sand moduli), rig.passes = 1/2/3",
        quantity="motion resistance (minus drawbar pull) of passes 1/2/3",
        seed="Bekker's compaction work along Wong's reloading line, closed form: "
             + "/".join(f"{c:.4f}" for c in closed) + " N",
        ours="/".join(f"{r:.4f}" for r in resist) + " N",
        tolerance="pass 1: 1e-4 of W; passes 2-3: 1e-8 relative")
    print("\nfrictionless dry-sand moduli, W = 150 N: motion resistance, FMU vs closed form: "
          + "; ".join(f"pass {p} {-runs[p]['drawbar_pull']:.6f} / "
                      f"{compaction_resistance(runs[p]['sinkage'], runs[p]['rut_depth']):.6f} N"
                      for p in runs))


# ---------------------------------------------------------------- trend (model output)


def test_multipass_trend_on_library_soils():
    """Model output, printed for the README: sinkage grows with every pass by less each time, and the
    driving torque of the second pass is below the first's on the sands (the compaction resistance
    is paid once); the clays, whose reloading is softer (A_u 109 000 kN/m^4), sink and pull more."""
    rows = []
    for name in ("dry_sand", "lunar_nominal", "lete_sand", "clayey_soil_thailand_38"):
        runs = [rig(n, {"soil.name": SOIL[name]}) for n in (1, 2, 3)]
        z = [r["sinkage"] for r in runs]
        assert z[0] < z[1] < z[2] and z[2] - z[1] < z[1] - z[0], (name, z)
        if name in ("dry_sand", "lunar_nominal"):
            assert runs[1]["drive_torque"] < runs[0]["drive_torque"], name
        rows.append((name, runs))
    print()
    for name, runs in rows:
        print(f"{name:>26}: " + " | ".join(
            f"pass {n}: z {r['sinkage'] * 1e3:.2f} mm, DP {r['drawbar_pull']:.2f} N, T {r['drive_torque']:.3f} N.m"
            for n, r in enumerate(runs, 1)))


# ---------------------------------------------------------------- second host, bad values


def test_rig_passes_through_ecos_equals_fmpy():
    from ecospy import EcosSimulation, EcosSimulationStructure

    start = {"contact.model": CONTACT["bekker_wong"], "soil.name": SOIL["lunar_nominal"], "rig.radius": R,
             "rig.width": B, "rig.load": LOAD, "rig.passes": 3}
    ss = EcosSimulationStructure()
    ss.add_model("rig", RIG)
    assert ss.add_parameter_set("p", {f"rig::{k}": float(v) if MD_TYPES[k] == "Real" else int(v)
                                      for k, v in start.items()})
    with EcosSimulation(structure=ss, step_size=0.01) as sim:
        assert sim.init(start_time=0.0, parameter_set="p")
        sim.set_real("rig::cmd.slip", 0.2)
        sim.set_real("rig::cmd.reference_speed", 0.1)
        sim.step(2)
        got = {n: sim.get_real(f"rig::{n}") for n in OUT}
        assert sim.get_integer("rig::rig.passes") == 3
        sim.terminate()
    ref = rig(3, {"soil.name": SOIL["lunar_nominal"]})
    for n in OUT:
        assert got[n] == pytest.approx(ref[n], rel=1e-12, abs=1e-15), n
    assert got["rut_depth"] > 0.0


MD_TYPES = {v.name: v.type for v in MD.modelVariables}


@pytest.mark.parametrize("host", ["libcosim_api", "libcosim_ssp"])
def test_rig_passes_through_libcosim_equals_fmpy(host, tmp_path):
    """tests/test_host_matrix.py's libcosim drivers (API and a generated SSP file), 0.5 s at 10 ms, the
    third pass on lunar nominal soil: every Real output equals fmpy's run (<= 1e-9 of its unit's scale),
    and the reference is in a rut (so a host that dropped rig.passes or contact.model would differ)."""
    import shutil

    import numpy as np
    import test_host_matrix as hm

    fmu = tmp_path / "wheel_rig.fmu"
    shutil.copyfile(RIG, fmu)
    spec = {"parameters": {"contact.model": CONTACT["bekker_wong"], "soil.name": SOIL["lunar_nominal"], "rig.radius": R,
                           "rig.width": B, "rig.load": LOAD, "rig.passes": 3},
            "inputs": {"cmd.slip": 0.2, "cmd.reference_speed": 0.1},
            "start_time": 0.0, "stop_time": 0.5, "step_size": 0.01, "instance": "rig"}
    model = hm.ms.read_model(fmu)
    c = hm.Case("wheel_rig", fmu, model, hm.ms.make_experiment(model, spec), hm.ms.write_all(fmu, spec, tmp_path / "systems"),
                tmp_path)
    ref = hm.run_fmpy(c, grid="ns")
    rut = c.outputs.index("rut_depth")
    assert np.min(ref[1:, rut]) > 1e-3, "the reference runs in the rut of two passes"
    got = hm.RUNNERS[host](c)
    rel, name, step = hm.relative_difference(got, ref, c.units)
    assert rel <= hm.REL_TOL, f"{host}: {c.outputs[int(name)] if name.isdigit() else name} differs by {rel:.2e} at step {step}"


def test_bad_passes_are_refused_by_name_and_a_forgetful_law_says_so(log):
    o = open_fmu("wheel_rig")
    for bad in (0, 101):
        s = o.slave(callbacks=log.callbacks)
        with pytest.raises(FMICallException):
            s.setInteger([o.vr["rig.passes"]], [bad])
        assert "rig.passes" in log.text() and str(bad) in log.text(), log.text()
        s.freeInstance()
    s = o.slave(callbacks=log.callbacks, logging=True)
    s.setInteger([o.vr["rig.passes"]], [2])  # contact.model stays pacejka
    s.setupExperiment(startTime=0.0)
    s.enterInitializationMode()
    s.exitInitializationMode()
    assert "rig.passes = 2 has no effect" in log.text(), log.text()
    s.doStep(0.0, 0.01)
    first, last = s.getReal([o.vr["first_pass.drawbar_pull"], o.vr["drawbar_pull"]])
    assert first == last
    s.terminate()
    s.freeInstance()
    o.cleanup()
