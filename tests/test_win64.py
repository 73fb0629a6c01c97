"""The win64 binaries in every FMU: exports checked, and run for real under wine.

Every .fmu carries ``binaries/win64/<id>.dll`` (cross-compiled by the
bundler for x86_64-pc-windows-gnu with mingw-w64) beside
``binaries/linux64/<id>.so``. Always checked: both binaries export the 34
FMI 2.0 functions (the DLL's PE export table read by binutils' objdump, the
.so's dynamic symbols by nm) and the DLL imports only system DLLs.

Under wine (Debian's wine 8, headless, a temporary WINEPREFIX), the Windows
test host ``tools/win64/fmuhost.c`` runs each DLL with the same parameters
and steps as fmpy runs the linux64 binary of the same FMU; the outputs must
agree (see ``compare``). wine lacks bcryptprimitives.dll, which Rust's std
for windows-gnu imports: the test-only stub built beside the host provides
it (tools/win64/README.md). If wine cannot run here the wine tests are
skipped with the exact reason; the export checks still run.
"""
from __future__ import annotations

import math
import os
import shutil
import subprocess
import urllib.parse
import zipfile
from pathlib import Path

import pytest

from conftest import ROOT, fmu_path

# FMI 2.0 standard, §2.1 (common) and §4.2 (Co-Simulation): 34 functions.
FMI2_FUNCTIONS = """
fmi2GetTypesPlatform fmi2GetVersion fmi2SetDebugLogging fmi2Instantiate
fmi2FreeInstance fmi2SetupExperiment fmi2EnterInitializationMode
fmi2ExitInitializationMode fmi2Terminate fmi2Reset fmi2GetReal
fmi2GetInteger fmi2GetBoolean fmi2GetString fmi2SetReal fmi2SetInteger
fmi2SetBoolean fmi2SetString fmi2GetFMUstate fmi2SetFMUstate
fmi2FreeFMUstate fmi2SerializedFMUstateSize fmi2SerializeFMUstate
fmi2DeSerializeFMUstate fmi2GetDirectionalDerivative
fmi2SetRealInputDerivatives fmi2GetRealOutputDerivatives fmi2DoStep
fmi2CancelStep fmi2GetStatus fmi2GetRealStatus fmi2GetIntegerStatus
fmi2GetBooleanStatus fmi2GetStringStatus
""".split()
assert len(set(FMI2_FUNCTIONS)) == 34

OBJDUMP = "x86_64-w64-mingw32-objdump"
# The 7 FMUs of fmu/* (the bundler bundles every one; a missing one fails).
FMU_IDS = sorted(p.name for p in (ROOT / "fmu").iterdir() if (p / "Cargo.toml").is_file())


def unpack(fmu: Path, dest: Path) -> Path:
    with zipfile.ZipFile(fmu) as z:
        z.extractall(dest)
    return dest


def objdump_p(dll: Path) -> str:
    tool = shutil.which(OBJDUMP)
    assert tool, f"{OBJDUMP} is not installed (tools/env.sh installs gcc-mingw-w64-x86-64)"
    return subprocess.run([tool, "-p", str(dll)], check=True, capture_output=True, text=True).stdout


def pe_exports(dump: str) -> list[str]:
    """Names of the export table as objdump -p lists them ('[   3] name')."""
    table = dump.split("[Ordinal/Name Pointer] Table", 1)
    assert len(table) == 2, "the DLL has no export name table"
    names = []
    for line in table[1].splitlines()[1:]:
        line = line.strip()
        if not line.startswith("["):
            break
        names.append(line.split("]", 1)[1].strip())
    return names


def pe_imports(dump: str) -> list[str]:
    return [l.split(":", 1)[1].strip().lower() for l in dump.splitlines() if "DLL Name:" in l]


def elf_exports(so: Path) -> set[str]:
    out = subprocess.run(
        ["nm", "-D", "--defined-only", str(so)], check=True, capture_output=True, text=True
    ).stdout
    return {parts[-1] for parts in (l.split() for l in out.splitlines()) if len(parts) == 3}


# DLLs a stock Windows 10+ provides (api-ms-win-* are API sets). A mingw
# runtime DLL (libgcc_s_seh-1, libwinpthread-1, libstdc++-6) would be missing
# on a user's machine, so the FMU would not load there.
SYSTEM_DLLS = {"kernel32.dll", "msvcrt.dll", "ntdll.dll", "bcryptprimitives.dll",
               "advapi32.dll", "ws2_32.dll", "userenv.dll", "bcrypt.dll", "user32.dll"}


@pytest.mark.parametrize("ident", FMU_IDS)
def test_both_binaries_export_the_34_fmi2_functions(ident, tmp_path):
    d = unpack(fmu_path(ident), tmp_path)
    dll = d / "binaries" / "win64" / f"{ident}.dll"
    so = d / "binaries" / "linux64" / f"{ident}.so"
    assert dll.is_file(), f"{ident}.fmu has no binaries/win64/{ident}.dll"
    assert so.is_file(), f"{ident}.fmu has no binaries/linux64/{ident}.so"
    dump = objdump_p(dll)
    assert "Magic\t\t\t020b" in dump, "not a PE32+ (64-bit) image"
    assert "x86-64" in subprocess.run([OBJDUMP, "-f", str(dll)], capture_output=True, text=True).stdout
    win = set(pe_exports(dump))
    missing_win = [f for f in FMI2_FUNCTIONS if f not in win]
    assert not missing_win, f"{dll.name} lacks {len(missing_win)} exports: {missing_win}"
    lin = elf_exports(so)
    missing_lin = [f for f in FMI2_FUNCTIONS if f not in lin]
    assert not missing_lin, f"{so.name} lacks {len(missing_lin)} exports: {missing_lin}"
    # Both platforms export the same fmi2* set (nothing extra on one side).
    assert {e for e in win if e.startswith("fmi2")} == {e for e in lin if e.startswith("fmi2")}
    foreign = [i for i in pe_imports(dump) if i not in SYSTEM_DLLS and not i.startswith("api-ms-win-")]
    assert not foreign, f"{dll.name} imports non-system DLLs {foreign}"


def test_wheel_rig_ships_the_example_plugin_for_both_platforms(tmp_path):
    d = unpack(fmu_path("wheel_rig"), tmp_path) / "resources"
    dll, so = d / "contact_plugin_example.dll", d / "libcontact_plugin_example.so"
    assert dll.is_file() and so.is_file(), sorted(p.name for p in d.iterdir())
    win = {e for e in pe_exports(objdump_p(dll)) if e.startswith("rover_contact_")}
    lin = {e for e in elf_exports(so) if e.startswith("rover_contact_")}
    assert len(lin) >= 5 and win == lin, (win, lin)


# --------------------------------------------------------------------------
# Under wine


def _wine_env(prefix: Path) -> dict[str, str]:
    env = dict(os.environ)
    env.update(
        WINEPREFIX=str(prefix),
        WINEDEBUG="-all",
        WINEARCH="win64",
        # No Mono/Gecko installer dialogs while the prefix is created.
        WINEDLLOVERRIDES="mscoree=;mshtml=",
    )
    env.pop("DISPLAY", None)
    return env


class WineHost:
    """fmuhost.exe (with the bcryptprimitives stub beside it) under wine."""

    def __init__(self, exe: Path, env: dict[str, str]):
        self.exe, self.env = exe, env

    def run(self, *args: str, check: bool = True) -> subprocess.CompletedProcess:
        r = subprocess.run(
            ["wine", str(self.exe), *args], env=self.env, capture_output=True, text=True,
            timeout=600,
        )
        if check and r.returncode != 0:
            raise AssertionError(f"fmuhost {' '.join(args)} exited {r.returncode}:\n{r.stderr[-3000:]}")
        return r


def windows_path(p: Path) -> str:
    """wine maps drive Z: to the Unix root."""
    return "Z:" + str(p.resolve()).replace("/", "\\")


def windows_resource_uri(d: Path) -> str:
    return "file:///Z:" + urllib.parse.quote(str((d / "resources").resolve()))


@pytest.fixture(scope="module")
def wine(tmp_path_factory) -> WineHost:
    # tools/env.sh installs wine: a host that cannot run it is a failure, never a skip
    if shutil.which("wine") is None:
        pytest.fail("wine cannot run here: no `wine` on PATH (tools/env.sh installs Debian's wine, wine64)")
    build = tmp_path_factory.mktemp("win64host")
    subprocess.run(["bash", str(ROOT / "tools/win64/build.sh"), str(build)], check=True,
                   capture_output=True)
    prefix = tmp_path_factory.mktemp("wineprefix")
    env = _wine_env(prefix)
    host = WineHost(build / "fmuhost.exe", env)
    try:
        # First start creates the prefix (~10-30 s). A DLL that does not
        # exist must give the host's own error: proof that wine runs it.
        r = host.run("--dll", "Z:\\nonexistent\\x.dll", check=False)
    except (OSError, subprocess.TimeoutExpired) as e:
        pytest.fail(f"wine cannot run here: starting `wine fmuhost.exe` failed: {e}")
    if r.returncode != 1 or "LoadLibrary(Z:\\nonexistent\\x.dll) failed" not in r.stderr:
        pytest.fail(
            f"wine cannot run here: `wine fmuhost.exe` exited {r.returncode}, stderr: {r.stderr.strip()[-500:]!r}"
        )
    yield host
    subprocess.run(["wineserver", "-k"], env=env, capture_output=True)


@pytest.mark.parametrize("ident", FMU_IDS)
def test_every_win64_dll_loads_under_wine_and_describes_the_same_model(ident, wine, tmp_path):
    d = unpack(fmu_path(ident), tmp_path)
    r = wine.run("--dll", windows_path(d / "binaries" / "win64" / f"{ident}.dll"), "--xml")
    assert r.stdout == (d / "modelDescription.xml").read_text(encoding="utf-8")


TYPE_LETTER = {"Real": "r", "Integer": "i", "Enumeration": "i", "Boolean": "b", "String": "s"}


def _variables(md):
    return {v.name: v for v in md.modelVariables}


def run_linux(d: Path, md, sets: dict, outs: list[str], h: float, n: int) -> list[list[float]]:
    """fmpy on binaries/linux64: the same calls, in the same order, as fmuhost.c."""
    from fmpy.fmi2 import FMU2Slave

    var = _variables(md)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(d),
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="fmuhost")
    fmu.instantiate(loggingOn=False)
    fmu.setupExperiment(startTime=0.0, stopTime=0.0 + n * h)
    for name, value in sets.items():
        v = var[name]
        {"Real": fmu.setReal, "Integer": fmu.setInteger, "Enumeration": fmu.setInteger,
         "Boolean": fmu.setBoolean, "String": fmu.setString}[v.type]([v.valueReference], [value])
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()

    def row(t):
        out = [t]
        for name in outs:
            v = var[name]
            get = {"Real": fmu.getReal, "Integer": fmu.getInteger, "Boolean": fmu.getBoolean}[v.type]
            out.append(float(get([v.valueReference])[0]))
        return out

    rows = [row(0.0)]
    for k in range(1, n + 1):
        fmu.doStep(currentCommunicationPoint=0.0 + (k - 1) * h, communicationStepSize=h)
        rows.append(row(0.0 + k * h))
    fmu.terminate()
    fmu.freeInstance()
    return rows


def run_wine(wine: WineHost, d: Path, md, sets: dict, outs: list[str], h: float, n: int):
    var = _variables(md)
    args = ["--dll", windows_path(d / "binaries" / "win64" / f"{md.coSimulation.modelIdentifier}.dll"),
            "--guid", md.guid, "--resources", windows_resource_uri(d),
            "--step", repr(h), "--steps", str(n)]
    for name, value in sets.items():
        v = var[name]
        text = repr(float(value)) if v.type == "Real" else str(int(value)) if v.type != "String" else value
        args += ["--set", f"{TYPE_LETTER[v.type]}:{v.valueReference}={text}"]
    args += ["--out", ",".join(f"{TYPE_LETTER[var[o].type]}:{var[o].valueReference}" for o in outs)]
    lines = wine.run(*args).stdout.strip().splitlines()
    assert len(lines) == n + 2, lines[:3]
    return [[float(x) for x in line.split(",")] for line in lines[1:]]


def compare(linux, windows, names, units):
    """The largest |linux - windows| relative to the magnitude of that
    physical quantity in the experiment (the largest |value| of any output
    with the same unit: a lateral force that is 1e-8 N of round-off around
    zero is judged against the 100 N wheel loads, not against itself); and
    how many values are bitwise identical."""
    assert len(linux) == len(windows)
    scale: dict[str, float] = {}
    for j, unit in enumerate(units):
        scale[unit] = max(scale.get(unit, 0.0), max(abs(r[j]) for r in linux))
    worst, identical, total, where = 0.0, 0, 0, None
    for j, (name, unit) in enumerate(zip(names, units)):
        for i, (lr, wr) in enumerate(zip(linux, windows)):
            a, b = lr[j], wr[j]
            total += 1
            assert math.isfinite(a) and math.isfinite(b), (name, i, a, b)
            if a == b:
                identical += 1
                continue
            rel = abs(a - b) / scale[unit]
            if rel > worst:
                worst, where = rel, (name, i, a, b)
    return worst, identical, total, where


CASES = {
    # The wheel rig: Bekker-Wong on lunar soil at 20 % slip under 150 N.
    "wheel_rig-bekker_wong-lunar_nominal": (
        "wheel_rig", {"contact.model": 4, "soil.name": 14, "cmd.slip": 0.2, "cmd.load": 150.0},
        1e-2, 100),
    # The wheel rig through the example plugin: the win64 DLL loads
    # resources/contact_plugin_example.dll through the file:///Z:/ URI.
    "wheel_rig-plugin-lete_sand": (
        "wheel_rig", {"contact.model": 5, "soil.name": 12, "cmd.slip": 0.3,
                      "contact.plugin.path": "@plugin"}, 1e-2, 100),
    # The MER-class rover on LETE sand (Bekker-Wong), sinusoidal terrain,
    # wheel-speed command 2 rad/s: 2 s. Not bitwise (glibc and wine's msvcrt
    # libm differ in last bits); measured 9.9e-10, near the rover's own
    # round-off sensitivity (tools/win64/README.md).
    "rover_mer-bekker_wong-lete_sand-sinusoid": (
        "rover_mer", {"contact.model": 4, "soil.name": 12, "terrain.profile": 6,
                      "cmd.speed.all": 2.0}, 1e-2, 200),
    # Pacejka over a bump, dry sand selected (read by no law here but set).
    "rover_mer-pacejka-bump": (
        "rover_mer", {"contact.model": 2, "soil.name": 1, "terrain.profile": 4,
                      "cmd.speed.all": 3.0}, 1e-2, 200),
}

PLUGIN_FILE = {"linux": "libcontact_plugin_example.so", "windows": "contact_plugin_example.dll"}


def _sets_for(sets: dict, platform: str) -> dict:
    return {k: (PLUGIN_FILE[platform] if v == "@plugin" else v) for k, v in sets.items()}


@pytest.mark.parametrize("case", sorted(CASES))
def test_win64_under_wine_gives_the_linux64_outputs(case, wine, tmp_path):
    from fmpy import read_model_description

    ident, sets, h, n = CASES[case]
    d = unpack(fmu_path(ident), tmp_path)
    md = read_model_description(str(d / "modelDescription.xml"))
    real_outputs = [v for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    outs = [v.name for v in real_outputs]
    names = ["time", *outs]
    units = ["s", *((v.unit or (v.declaredType.unit if v.declaredType else None) or "1") for v in real_outputs)]
    linux = run_linux(d, md, _sets_for(sets, "linux"), outs, h, n)
    windows = run_wine(wine, d, md, _sets_for(sets, "windows"), outs, h, n)
    worst, identical, total, where = compare(linux, windows, names, units)
    print(f"{case}: {total} values ({len(outs)} outputs x {n + 1} rows), "
          f"{identical} bitwise identical, worst difference {worst:.3g} of the quantity's magnitude at {where}")
    # 1e-9 for the wheel rig (bitwise in practice); the rover's own round-off
    # sensitivity is above that: on Linux alone a 1-ulp change of
    # cmd.speed.all moves its Pacejka run by 1.6e-9 (tools/win64/README.md),
    # and issue 10's mass-matrix summation order moved the libm last-bit
    # differences of the Pacejka bump case from 9.2e-10 to 1.9e-9. The bound
    # sits above that floor, far below any modelling difference.
    bound = 1e-8 if ident.startswith("rover") else 1e-9
    assert worst <= bound, where

    # The switches took effect: the defaults (same commands) give other outputs.
    commands = {k: v for k, v in sets.items() if k.startswith("cmd.")}
    default = run_linux(d, md, commands, outs, h, n)
    assert compare(linux, default, names, units)[0] > 1e-6, "the non-default settings changed nothing"
