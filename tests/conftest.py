"""Shared fixtures of the FMU test suite.

Every test here drives a *built* FMU (target/fmu/*.fmu, produced by the
bundler) through a real importer: fmpy, libcosimpy (libcosim) or ecospy
(ecos). Nothing is mocked.
"""
from __future__ import annotations

import ctypes
import os
import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
FMU_DIR = Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target")) / "fmu"


def _ensure_fmus() -> list[Path]:
    fmus = sorted(FMU_DIR.glob("*.fmu"))
    if not fmus:
        subprocess.run(
            ["cargo", "run", "--release", "-q", "-p", "fmu-bundler", "--", "--all"],
            cwd=ROOT,
            check=True,
        )
        fmus = sorted(FMU_DIR.glob("*.fmu"))
    assert fmus, f"the bundler produced no FMU in {FMU_DIR}"
    return fmus


ALL_FMUS = _ensure_fmus()


def fmu_path(identifier: str) -> Path:
    """The built FMU with this model identifier."""
    p = FMU_DIR / f"{identifier}.fmu"
    assert p.exists(), f"{p} was not built"
    return p


@pytest.fixture(params=ALL_FMUS, ids=[p.stem for p in ALL_FMUS])
def any_fmu(request) -> Path:
    """Each FMU the bundler produced, in turn."""
    return request.param


# fmpy's C logger proxy keeps ONE process-wide pointer to the Python logger
# it forwards to (the last one given to addLoggerProxy), and every proxied
# callback struct — fmpy's default callbacks included — logs through it. If
# that Python callback were garbage-collected with its LogCapture, the next
# message any FMU logs (e.g. a warning at initialization) would jump into
# freed memory. So every logger thunk handed to the proxy lives as long as the
# process.
_LOGGERS_KEPT_ALIVE: list = []


class LogCapture:
    """fmi2 callbacks whose logger records (status, category, message).

    fmpy's C logger proxy formats the variadic message, so what is recorded
    is exactly what a user sees.
    """

    def __init__(self):
        from fmpy.fmi2 import (
            fmi2CallbackFunctions,
            fmi2CallbackLoggerTYPE,
            fmi2CallbackAllocateMemoryTYPE,
            fmi2CallbackFreeMemoryTYPE,
        )
        from fmpy import calloc, free
        from fmpy.logging import addLoggerProxy

        self.messages: list[tuple[int, str, str]] = []

        def logger(env, name, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(logger)
        _LOGGERS_KEPT_ALIVE.append(self._logger)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        addLoggerProxy(ctypes.byref(self.callbacks))

    def last(self) -> str:
        return self.messages[-1][2] if self.messages else ""

    def text(self) -> str:
        return "\n".join(m[2] for m in self.messages)


@pytest.fixture
def log() -> LogCapture:
    return LogCapture()


class Opened:
    """An FMU unzipped once, with its model description and value references."""

    def __init__(self, path: Path):
        from fmpy import extract, read_model_description

        self.path = path
        self.md = read_model_description(str(path))
        self.dir = extract(str(path), unzipdir=tempfile.mkdtemp(prefix=f"{path.stem}-"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.var = {v.name: v for v in self.md.modelVariables}

    def slave(self, name: str = "instance", callbacks=None, logging: bool = False):
        """A new instance, instantiated (not yet initialized)."""
        from fmpy.fmi2 import FMU2Slave

        s = FMU2Slave(
            guid=self.md.guid,
            unzipDirectory=self.dir,
            modelIdentifier=self.md.coSimulation.modelIdentifier,
            instanceName=name,
        )
        s.instantiate(callbacks=callbacks, loggingOn=logging)
        return s

    def refused_at_initialization(self, values: dict, log: "LogCapture") -> None:
        """Sets ``values`` on a new instance (setReal, setString or setInteger by each variable's type) and
        asserts that fmi2ExitInitializationMode refuses them; the FMU's messages are in ``log``."""
        from fmpy.fmi1 import FMICallException

        s = self.slave(callbacks=log.callbacks)
        try:
            for name, value in values.items():
                v = self.var[name]
                set_ = {"Real": s.setReal, "String": s.setString}.get(v.type, s.setInteger)
                set_([v.valueReference], [value])
            s.setupExperiment(startTime=0.0)
            s.enterInitializationMode()
            with pytest.raises(FMICallException):
                s.exitInitializationMode()
        finally:
            s.freeInstance()

    def cleanup(self):
        shutil.rmtree(self.dir, ignore_errors=True)


@pytest.fixture
def opened(any_fmu):
    o = Opened(any_fmu)
    yield o
    o.cleanup()


def open_fmu(identifier: str) -> Opened:
    return Opened(fmu_path(identifier))


def pytest_terminal_summary(terminalreporter):
    """Prints the host matrix table (tests/test_host_matrix.py) when that module ran."""
    import sys

    for name, module in list(sys.modules.items()):
        if name.rsplit(".", 1)[-1] == "test_host_matrix" and hasattr(module, "summary"):
            text = module.summary()
            if text:
                terminalreporter.write_sep("=", "host matrix")
                terminalreporter.write_line(text)


# ---------------------------------------------------------------------------
# Validation records: every comparison with a seed's or a publication's number
# is recorded here by the test that asserts it. At the end of the session the
# rows are written to out/validation.{json,md}; tests/test_zz_validation_readme.py
# checks that the README's validation table is exactly what the runs produced
# (`tools/validation/readme.py --update` rewrites it from out/validation.json).
# ---------------------------------------------------------------------------

import json  # noqa: E402
import re  # noqa: E402

VALIDATION_ROWS: dict[str, dict] = {}
_ID = re.compile(r"^[a-z0-9][a-z0-9.\-]*$")


class Validation:
    """What a test compares with a source: one row of the README's validation table."""

    def __init__(self, nodeid: str):
        # file::function, without the parametrisation: the test a reader looks up
        self.test = nodeid.split("[", 1)[0]

    def record(self, *, id: str, scenario: str, quantity: str, seed: str, ours: str, tolerance: str):
        assert _ID.match(id), f"validation id {id!r}: lower-case letters, digits, '.', '-'"
        for name, text in (("scenario", scenario), ("quantity", quantity), ("seed", seed),
                           ("ours", ours), ("tolerance", tolerance)):
            assert isinstance(text, str) and text.strip(), f"validation {id}: {name} must be text"
            assert "|" not in text and "\n" not in text, f"validation {id}: {name} has '|' or a newline"
        row = dict(id=id, scenario=scenario, quantity=quantity, seed=seed, ours=ours,
                   tolerance=tolerance, test=self.test)
        old = VALIDATION_ROWS.get(id)
        assert old is None or old == row, f"validation id {id} recorded twice with different rows"
        VALIDATION_ROWS[id] = row


@pytest.fixture
def validation(request) -> Validation:
    return Validation(request.node.nodeid)


def validation_table(rows) -> str:
    """The markdown table of the README's validation section (sorted by id)."""
    lines = [
        "| id | scenario | quantity | source | ours (model output) | asserted | test |",
        "|---|---|---|---|---|---|---|",
    ]
    for r in sorted(rows, key=lambda r: r["id"]):
        lines.append(
            f"| `{r['id']}` | {r['scenario']} | {r['quantity']} | {r['seed']} | {r['ours']} "
            f"| {r['tolerance']} | `{r['test']}` |"
        )
    return "\n".join(lines)


def pytest_sessionfinish(session, exitstatus):
    if not VALIDATION_ROWS:
        return
    out = ROOT / "out"
    out.mkdir(exist_ok=True)
    # keep the rows of tests this session did not run (a partial run updates its own rows only)
    ran = {item.nodeid.split("[", 1)[0] for item in session.items}
    kept = {}
    if (out / "validation.json").exists():
        try:
            kept = {r["id"]: r for r in json.loads((out / "validation.json").read_text()) if r["test"] not in ran}
        except (ValueError, KeyError, TypeError):
            kept = {}
    rows = sorted({**kept, **VALIDATION_ROWS}.values(), key=lambda r: r["id"])
    (out / "validation.json").write_text(json.dumps(rows, indent=1, ensure_ascii=False) + "\n")
    (out / "validation.md").write_text(validation_table(rows) + "\n")
