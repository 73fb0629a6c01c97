"""Sweeps and Monte Carlo over a product FMU, run on Dask (issue 13, item 2).

A :class:`Spec` names the FMU, fixed values, a grid (cartesian product),
sampled distributions, named input scenarios, the run length (or
"initialize only" for steady-state rigs) and the metrics. :func:`run`
expands it into runs, sends them to Dask workers in CHUNKS (one task per
chunk, so the per-task overhead of the scheduler does not dominate a
sub-millisecond wheel-rig run), and returns one table row per run.

Each worker process keeps one :class:`roverfmu.Model` per FMU (and thread)
in a module-level cache, and the Model resets its one instance between runs
(fmi2Reset): the FMU is unzipped and its model description read once per
worker process, never per run.

Result table (the contract of /tmp/team12/contract-sweep.md): ``run``,
``status`` ('ok' | 'error' | 'discard'), ``message`` (the FMU's own log
messages, or the ParameterError/UnitError text), ``scenario`` (when
scenarios are given), one column per fixed/grid/sampled variable named as
the FMU variable (switches hold the item NAME), then ``metric.<name>``.
``attrs["units"]`` maps every column to its unit.

Sampling: inverse transform sampling (Devroye, *Non-Uniform Random Variate
Generation*, 1986, ch. II.2): each distribution maps a uniform u in (0, 1)
through its inverse CDF, so the plain random design and the Latin
hypercube design (McKay, Beckman & Conover, *Technometrics* 21(2), 1979:
one point in each of n equal-probability strata per variable, strata
paired by independent random permutations) draw from the same
distributions. Uniforms come from ``numpy.random.default_rng(seed)``,
one column per distribution in declaration order, so a seed reproduces
the draws, and the TOML and Python forms of a spec give the same runs.

Resuming: finished runs are written to ``<out>.parts/`` (complete Parquet
files, renamed into place) at most every ``checkpoint_every`` seconds, so
a killed sweep loses at most that much work and the chunks in flight; run again with the same spec and ``out``, the
rows already in ``out`` or in its parts are skipped.
"""
from __future__ import annotations

import argparse
import hashlib
import importlib
import itertools
import json
import math
import os
import shutil
import sys
import threading
import time
import tomllib
from collections.abc import Callable, Generator, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from statistics import NormalDist
from typing import Any

import numpy as np
import pandas as pd

from .errors import FMUError, ParameterError, UnitError
from .model import Model
from .paths import product_fmu
from .variables import Variable, read_variables

__all__ = [
    "AllItems",
    "Choice",
    "Final",
    "Func",
    "LogNormal",
    "Max",
    "Mean",
    "Min",
    "Normal",
    "Samples",
    "Spec",
    "SpecError",
    "TruncNormal",
    "Uniform",
    "Values",
    "expand",
    "load_spec",
    "main",
    "read_table",
    "run",
]

#: Schema-metadata key of the Parquet files (units, spec, spec hash).
META_KEY = b"roverfmu"


class SpecError(ValueError):
    """A sweep spec that cannot be run (names the field and what is allowed)."""


# ---------------------------------------------------------------------------
# Distributions (inverse CDFs of a uniform u in (0, 1))
# ---------------------------------------------------------------------------

_STD_NORMAL = NormalDist()
_U_MIN = float(np.nextafter(0.0, 1.0))


def _ndtri(u: np.ndarray) -> np.ndarray:
    """Standard normal inverse CDF, elementwise (statistics.NormalDist, stdlib)."""
    u = np.clip(np.asarray(u, dtype=float), _U_MIN, 1.0 - 2**-53)
    return np.array([_STD_NORMAL.inv_cdf(float(x)) for x in u.ravel()]).reshape(u.shape)


def _ndtr(z: float) -> float:
    return _STD_NORMAL.cdf(z)


@dataclass(frozen=True)
class Uniform:
    """Uniform on [low, high]."""

    low: float
    high: float

    def ppf(self, u: np.ndarray) -> np.ndarray:
        return self.low + np.asarray(u) * (self.high - self.low)

    def check(self, name: str) -> None:
        if not self.high > self.low:
            raise SpecError(f"{name}: uniform needs high > low, got low={self.low}, high={self.high}")


@dataclass(frozen=True)
class Normal:
    """Normal with mean and standard deviation sd."""

    mean: float
    sd: float

    def ppf(self, u: np.ndarray) -> np.ndarray:
        return self.mean + self.sd * _ndtri(u)

    def check(self, name: str) -> None:
        if not self.sd > 0:
            raise SpecError(f"{name}: normal needs sd > 0, got sd={self.sd}")


@dataclass(frozen=True)
class LogNormal:
    """Log-normal: X = median * exp(sigma * Z), Z standard normal (sigma: sd of ln X)."""

    median: float
    sigma: float

    def ppf(self, u: np.ndarray) -> np.ndarray:
        return self.median * np.exp(self.sigma * _ndtri(u))

    def check(self, name: str) -> None:
        if not (self.median > 0 and self.sigma > 0):
            raise SpecError(f"{name}: lognormal needs median > 0 and sigma > 0, got {self}")


@dataclass(frozen=True)
class TruncNormal:
    """Normal(mean, sd) truncated to [low, high] (inverse CDF restricted to the
    CDF interval [Phi(a), Phi(b)], a = (low - mean)/sd, b = (high - mean)/sd)."""

    mean: float
    sd: float
    low: float
    high: float

    def ppf(self, u: np.ndarray) -> np.ndarray:
        pa = _ndtr((self.low - self.mean) / self.sd)
        pb = _ndtr((self.high - self.mean) / self.sd)
        x = self.mean + self.sd * _ndtri(pa + np.asarray(u) * (pb - pa))
        return np.clip(x, self.low, self.high)

    def check(self, name: str) -> None:
        if not (self.sd > 0 and self.high > self.low):
            raise SpecError(f"{name}: truncnormal needs sd > 0 and high > low, got {self}")


@dataclass(frozen=True)
class Choice:
    """One of the values (e.g. switch item names), equal probabilities."""

    values: tuple[Any, ...]

    def __init__(self, values: Iterable[Any]):
        object.__setattr__(self, "values", tuple(values))

    def ppf(self, u: np.ndarray) -> list[Any]:
        k = np.minimum((np.asarray(u) * len(self.values)).astype(int), len(self.values) - 1)
        return [self.values[i] for i in k]

    def check(self, name: str) -> None:
        if not self.values:
            raise SpecError(f"{name}: choice needs at least one value")


Distribution = Uniform | Normal | LogNormal | TruncNormal | Choice


@dataclass
class Samples:
    """n joint draws of the distributions; method 'random' or 'lhs'."""

    n: int
    dists: dict[str, Distribution]
    seed: int = 0
    method: str = "random"

    def draw(self) -> dict[str, list[Any]]:
        """The n values of every variable, in declaration order (reproducible)."""
        if self.n < 1:
            raise SpecError(f"samples.n = {self.n}: must be >= 1")
        if self.method not in ("random", "lhs"):
            raise SpecError(f"samples.method = {self.method!r}: allowed 'random', 'lhs'")
        rng = np.random.default_rng(self.seed)
        d = len(self.dists)
        if self.method == "random":
            u = rng.random((self.n, d))
        else:
            u = np.empty((self.n, d))
            for j in range(d):
                u[:, j] = (rng.permutation(self.n) + rng.random(self.n)) / self.n
        out: dict[str, list[Any]] = {}
        for j, (name, dist) in enumerate(self.dists.items()):
            dist.check(name)
            vals = dist.ppf(u[:, j])
            out[name] = [v if isinstance(dist, Choice) else float(v) for v in vals]
        return out


# ---------------------------------------------------------------------------
# Grid values
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class AllItems:
    """Every item of a switch (Integer variable with items), in item-number order."""

    exclude: tuple[str, ...] = ()

    def __init__(self, exclude: Iterable[str] = ()):
        object.__setattr__(self, "exclude", tuple(exclude))


@dataclass(frozen=True)
class Values:
    """Grid values with a unit checked against the variable's (like Model.run's (value, unit))."""

    values: tuple[Any, ...]
    unit: str | None = None

    def __init__(self, values: Iterable[Any], unit: str | None = None):
        object.__setattr__(self, "values", tuple(values))
        object.__setattr__(self, "unit", unit)


# ---------------------------------------------------------------------------
# Metrics
# ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Stat:
    output: str
    window: tuple[float, float] | None = None
    stat: str = "final"

    def describe(self) -> dict[str, Any]:
        return {"output": self.output, "stat": self.stat, "window": list(self.window) if self.window else None}

    def value(self, frame: pd.DataFrame) -> float:
        """The statistic of the output's samples in a result frame."""
        return self.of(frame["time"].to_numpy(), frame[self.output].to_numpy(dtype=float))

    def of(self, t: np.ndarray, y: np.ndarray) -> float:
        """The statistic of samples y at times t (s)."""
        if self.window is not None:
            t0, t1 = self.window
            sel = (t >= t0 - 1e-9) & (t <= t1 + 1e-9)
            t, y = t[sel], y[sel]
            if len(t) == 0:
                raise SpecError(f"metric window {self.window} of {self.output!r} holds no sample")
        if self.stat == "final":
            return float(y[-1])
        if self.stat == "max":
            return float(np.max(y))
        if self.stat == "min":
            return float(np.min(y))
        if len(t) == 1:
            return float(y[0])
        # time average by the trapezoidal rule over the window's samples
        trapezoid = getattr(np, "trapezoid", None) or np.trapz  # numpy < 2.0: trapz
        return float(trapezoid(y, t) / (t[-1] - t[0]))


def Final(output: str, window: tuple[float, float] | None = None) -> _Stat:
    """The output's last value (in the window, if given; at t0 in initialize-only mode)."""
    return _Stat(output, tuple(window) if window else None, "final")


def Mean(output: str, window: tuple[float, float] | None = None) -> _Stat:
    """Time average of the output over the window (trapezoidal rule on the samples)."""
    return _Stat(output, tuple(window) if window else None, "mean")


def Max(output: str, window: tuple[float, float] | None = None) -> _Stat:
    """Largest sample of the output in the window."""
    return _Stat(output, tuple(window) if window else None, "max")


def Min(output: str, window: tuple[float, float] | None = None) -> _Stat:
    """Smallest sample of the output in the window."""
    return _Stat(output, tuple(window) if window else None, "min")


@dataclass(frozen=True)
class Func:
    """A metric computed by fn(frame) -> float on the run's result frame
    (``Model.run``'s DataFrame; one row at t0 in initialize-only mode).
    ``fn`` is a callable (pickled to the workers) or "module:function",
    imported on the workers."""

    fn: Callable[[pd.DataFrame], float] | str
    unit: str = ""

    def resolve(self) -> Callable[[pd.DataFrame], float]:
        if callable(self.fn):
            return self.fn
        mod, _, name = str(self.fn).partition(":")
        if not mod or not name:
            raise SpecError(f"metric func {self.fn!r}: expected 'module:function'")
        try:
            return getattr(importlib.import_module(mod), name)
        except (ImportError, AttributeError) as e:
            raise SpecError(f"metric func {self.fn!r} cannot be imported: {e}") from e

    def describe(self) -> dict[str, Any]:
        fn = self.fn if isinstance(self.fn, str) else f"{self.fn.__module__}:{self.fn.__qualname__}"
        return {"func": fn, "unit": self.unit}


Metric = _Stat | Func


# ---------------------------------------------------------------------------
# The spec
# ---------------------------------------------------------------------------


@dataclass
class Spec:
    """What to run: see the module docstring and /tmp/team12/contract-sweep.md.

    ``stop_time=None`` runs "initialize only": reset, set, initialize, and
    the metrics read the outputs right after fmi2ExitInitializationMode
    (the wheel rig's steady values). A number runs ``Model.run(stop_time,
    step_size)``.
    """

    fmu: str | os.PathLike[str]
    fixed: dict[str, Any] = field(default_factory=dict)
    grid: dict[str, Any] = field(default_factory=dict)
    samples: Samples | None = None
    scenarios: dict[str, dict[str, Any]] = field(default_factory=dict)
    stop_time: float | None = None
    step_size: float = 0.01
    start_time: float = 0.0
    metrics: dict[str, Metric | Callable[[pd.DataFrame], float]] = field(default_factory=dict)


@dataclass
class _Run:
    run: int
    scenario: str | None
    values: dict[str, Any]  # variable -> value as given (name, number or (value, unit))
    inputs: dict[str, Any]  # scenario inputs (constants, callables, (t, v))
    row: dict[str, Any]  # table cells of the variables (switch names, plain numbers)


@dataclass
class _Plan:
    fmu: str
    spec: Spec
    runs: list[_Run]
    columns: list[str]
    units: dict[str, str]
    metrics: dict[str, Metric]
    spec_json: dict[str, Any]
    digest: str
    fmu_sha256: str
    descriptions: dict[str, str]


def _plain(value: Any) -> Any:
    """The table cell of a given value: (value, unit) -> value; numpy scalars -> Python."""
    if isinstance(value, tuple) and len(value) == 2 and isinstance(value[1], str):
        value = value[0]
    if isinstance(value, np.generic):
        value = value.item()
    return value


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if callable(x):
        return f"{getattr(x, '__module__', '?')}:{getattr(x, '__qualname__', repr(x))}"
    if isinstance(x, (AllItems, Values, Uniform, Normal, LogNormal, TruncNormal, Choice)):
        return {type(x).__name__: _jsonable(x.__dict__)}
    return x


def _variables(fmu: str) -> tuple[dict[str, Variable], str]:
    """The FMU's variables, read the way Model reads them (no instance on the client), and its GUID."""
    from fmpy import read_model_description

    md = read_model_description(fmu, validate=False)
    return read_variables(md), md.guid


def _items(var: Variable) -> dict[str, int]:
    return dict(var.items or {})


def _cell(var: Variable, value: Any) -> Any:
    """Table cell of a value: what the FMU is given (a (value, unit) pair converted to
    the variable's unit), switches as their item NAME. A value the FMU would refuse
    (out of range: a sampled tail) keeps its plain number; its run records the error."""
    try:
        return var.display(var.to_fmu(value))
    except ParameterError:
        v = _plain(value)
        return float(v) if var.type == "Real" and isinstance(v, (int, float)) else v


def _grid_values(name: str, var: Any, given: Any) -> list[Any]:
    if isinstance(given, AllItems):
        items = _items(var)
        if not items:
            raise SpecError(f"grid {name!r}: AllItems needs a switch with items; {name} has none")
        unknown = [e for e in given.exclude if e not in items]
        if unknown:
            raise SpecError(f"grid {name!r}: exclude {unknown} not among the items {list(items)}")
        return [k for k, _ in sorted(items.items(), key=lambda kv: kv[1]) if k not in given.exclude]
    if isinstance(given, Values):
        return [(v, given.unit) if given.unit is not None else v for v in given.values]
    if isinstance(given, (str, bytes)) or not isinstance(given, Iterable):
        raise SpecError(f"grid {name!r}: expected a list of values, got {given!r}")
    vals = [_plain(v) if isinstance(v, np.generic) else v for v in given]
    if not vals:
        raise SpecError(f"grid {name!r}: empty list of values")
    return vals


def _metrics(spec: Spec, variables: Mapping[str, Any]) -> dict[str, Metric]:
    out: dict[str, Metric] = {}
    for name, m in spec.metrics.items():
        if not isinstance(m, (_Stat, Func)):
            if callable(m):
                m = Func(m)
            else:
                raise SpecError(f"metric {name!r}: expected Final/Mean/Max/Min/Func or a callable, got {m!r}")
        if isinstance(m, _Stat):
            if m.output not in variables:
                raise SpecError(f"metric {name!r}: no variable {m.output!r} in the FMU")
            if m.window is not None and spec.stop_time is None:
                raise SpecError(f"metric {name!r}: a window needs a stop_time (initialize-only mode has t0 only)")
        else:
            m.resolve()
        out[name] = m
    if not out:
        raise SpecError("metrics: give at least one metric")
    return out


def _plan(spec: Spec) -> _Plan:
    fmu = str(spec.fmu) if Path(str(spec.fmu)).suffix == ".fmu" else str(product_fmu(str(spec.fmu)))
    variables, guid = _variables(fmu)
    samples = spec.samples.draw() if spec.samples else {}
    names = list(spec.fixed) + list(spec.grid) + list(samples)
    for name in names:
        if name not in variables:
            raise ParameterError(f"sweep variable {name!r}: no such variable in {Path(fmu).name}")
        if variables[name].causality not in ("parameter", "input"):
            raise SpecError(f"sweep variable {name!r}: causality {variables[name].causality}, "
                            "allowed: parameter or input")
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise SpecError(f"variables given twice (fixed/grid/samples): {dup}")
    for sc, inputs in spec.scenarios.items():
        for name in inputs:
            if name not in variables or variables[name].causality != "input":
                raise SpecError(f"scenario {sc!r}: {name!r} is not an input of {Path(fmu).name}")
            if name in names:
                raise SpecError(f"scenario {sc!r}: input {name!r} is also in fixed/grid/samples")
    if spec.stop_time is not None and not spec.stop_time > spec.start_time:
        raise SpecError(f"stop_time = {spec.stop_time}: must be > start_time = {spec.start_time}")
    metrics = _metrics(spec, variables)
    grid = {n: _grid_values(n, variables[n], g) for n, g in spec.grid.items()}
    n_samples = spec.samples.n if spec.samples else 1
    scenarios: list[tuple[str | None, dict[str, Any]]] = (
        list(spec.scenarios.items()) if spec.scenarios else [(None, {})]
    )
    runs: list[_Run] = []
    cells: dict[tuple[str, Any, Any], Any] = {}  # grid and fixed values repeat: one check each

    def cell(name: str, value: Any) -> Any:
        try:
            key = (name, value, type(value))
            hash(key)
        except TypeError:
            key = (name, repr(value), None)
        if key not in cells:
            cells[key] = _cell(variables[name], value)
        return cells[key]

    # A fixed or grid value the FMU would refuse is a typo in the spec: refused now, before
    # any run (a SAMPLED value outside the range is that run's 'error' row: a tail of a draw).
    for where, given in (("fixed", {n: [v] for n, v in spec.fixed.items()}), ("grid", grid)):
        for n, vals in given.items():
            for v in vals:
                try:
                    variables[n].to_fmu(v)
                except ParameterError as e:
                    raise type(e)(f"{where} {n!r}: {e}") from None
    # cells once per fixed value, grid point and sample; rows are merges of the three
    fixed_row = {n: cell(n, v) for n, v in spec.fixed.items()}
    sample_values = [{n: v[k] for n, v in samples.items()} for k in range(n_samples)]
    sample_rows = [{n: cell(n, v) for n, v in sv.items()} for sv in sample_values]
    points = [dict(zip(grid, point)) for point in itertools.product(*grid.values())]
    point_rows = [{n: cell(n, v) for n, v in pt.items()} for pt in points]
    for sc_name, inputs in scenarios:
        for pt, pt_row in zip(points, point_rows):
            for sv, sv_row in zip(sample_values, sample_rows):
                runs.append(_Run(len(runs), sc_name, {**spec.fixed, **pt, **sv}, inputs,
                                 {**fixed_row, **pt_row, **sv_row}))
    columns = ["run", "status", "message"] + (["scenario"] if spec.scenarios else []) + names
    columns += [f"metric.{m}" for m in metrics]
    units = {"run": "", "status": "", "message": "", "scenario": ""}
    for n in names:
        units[n] = "" if _items(variables[n]) else (variables[n].unit or "")
    for m, metric in metrics.items():
        units[f"metric.{m}"] = (
            (variables[metric.output].unit or "") if isinstance(metric, _Stat) else metric.unit
        )
    units = {c: units[c] for c in columns}
    descriptions = {"run": "run id (the order of the spec's expansion)", "status": "ok | error | discard",
                    "message": "the FMU's message (or the refused value) when status is not ok",
                    "scenario": "named input scenario"}
    descriptions.update({n: variables[n].description for n in names})
    for m, metric in metrics.items():
        descriptions[f"metric.{m}"] = (
            f"{metric.stat} of {metric.output}" + (f" over t in {list(metric.window)} s" if metric.window else "")
            + ("" if spec.stop_time is not None else " (right after initialization)")
            if isinstance(metric, _Stat) else f"{metric.describe()['func']}(run frame)")
    descriptions = {c: descriptions[c] for c in columns}
    spec_json = {
        "fmu": Path(fmu).name,
        "fixed": _jsonable(spec.fixed),
        "grid": _jsonable(spec.grid),
        "samples": None if spec.samples is None else {
            "n": spec.samples.n, "seed": spec.samples.seed, "method": spec.samples.method,
            "dists": _jsonable(spec.samples.dists)},
        "scenarios": _jsonable(spec.scenarios),
        "stop_time": spec.stop_time,
        "step_size": spec.step_size,
        "start_time": spec.start_time,
        "metrics": {m: metric.describe() for m, metric in metrics.items()},
    }
    # The runs follow from the spec, the FMU (its items) and the drawn samples: the
    # digest covers those three. The FMU by the sha256 of its file: a rebuild that
    # changes the physics but not the modelDescription keeps the GUID, not the hash.
    fmu_sha = _file_sha256(fmu)
    digest_src = json.dumps({"spec": spec_json, "guid": guid, "fmu_sha256": fmu_sha,
                             "samples": _jsonable(samples)}, sort_keys=True, default=repr)
    digest = hashlib.sha256(digest_src.encode()).hexdigest()[:16]
    return _Plan(fmu, spec, runs, columns, units, metrics, spec_json, digest, fmu_sha, descriptions)


def _file_sha256(path: str) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def expand(spec: Spec) -> list[dict[str, Any]]:
    """The runs of a spec, in run order: ``{"run", "scenario", **variables}``
    with the table cells (switch item names, plain numbers)."""
    return [{"run": r.run, "scenario": r.scenario, **r.row} for r in _plan(spec).runs]


# ---------------------------------------------------------------------------
# TOML
# ---------------------------------------------------------------------------


def _toml_value(x: Any) -> Any:
    if isinstance(x, list) and len(x) == 2 and isinstance(x[1], str) and not isinstance(x[0], str):
        return (x[0], x[1])
    return x


def _toml_grid(name: str, g: Any) -> Any:
    if isinstance(g, list):
        return [_toml_value(v) for v in g]
    if isinstance(g, dict):
        unit = g.get("unit")
        if "items" in g:
            if g["items"] != "all":
                raise SpecError(f"grid {name!r}: items = {g['items']!r}, allowed 'all'")
            return AllItems(g.get("exclude", []))
        if "linspace" in g:
            a, b, n = g["linspace"]
            vals = np.linspace(float(a), float(b), int(n))
        elif "values" in g:
            vals = g["values"]
        else:
            raise SpecError(f"grid {name!r}: expected a list, {{linspace = [a, b, n]}}, "
                            "{values = [...]} or {items = 'all'}")
        return Values(vals, unit) if unit is not None else list(vals)
    raise SpecError(f"grid {name!r}: expected a list or a table, got {g!r}")


_DISTS = {"uniform": Uniform, "normal": Normal, "lognormal": LogNormal, "truncnormal": TruncNormal}


def _toml_dist(name: str, d: Mapping[str, Any]) -> Distribution:
    d = dict(d)
    kind = d.pop("dist", None)
    if kind == "choice":
        return Choice(d.get("values", []))
    if kind not in _DISTS:
        raise SpecError(f"samples.dists {name!r}: dist = {kind!r}, allowed {sorted(_DISTS) + ['choice']}")
    try:
        return _DISTS[kind](**{k: float(v) for k, v in d.items()})
    except TypeError as e:
        raise SpecError(f"samples.dists {name!r} ({kind}): {e}") from e


def _toml_input(v: Any) -> Any:
    if isinstance(v, dict):
        if set(v) != {"t", "v"}:
            raise SpecError(f"scenario input {v!r}: expected a number or {{t = [...], v = [...]}}")
        return (np.asarray(v["t"], dtype=float), np.asarray(v["v"], dtype=float))
    return v


def _toml_metric(name: str, m: Mapping[str, Any]) -> Metric:
    if "func" in m:
        return Func(str(m["func"]), str(m.get("unit", "")))
    stat = m.get("stat", "final")
    make = {"final": Final, "mean": Mean, "max": Max, "min": Min}.get(stat)
    if make is None or "output" not in m:
        raise SpecError(f"metrics {name!r}: expected {{output = ..., stat = final|mean|max|min}} or {{func = ...}}")
    return make(m["output"], tuple(m["window"]) if "window" in m else None)


def load_spec(source: str | os.PathLike[str]) -> Spec:
    """A Spec from a TOML file (or TOML text): see the module docstring."""
    p = Path(source)
    text = p.read_text() if ("\n" not in str(source) and p.exists()) else str(source)
    try:
        d = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"sweep spec {source}: {e}") from e
    known = {"fmu", "fixed", "grid", "samples", "scenarios", "stop_time", "step_size", "start_time", "metrics"}
    unknown = sorted(set(d) - known)
    if unknown:
        raise SpecError(f"sweep spec: unknown keys {unknown}, allowed {sorted(known)}")
    if "fmu" not in d:
        raise SpecError("sweep spec: 'fmu' (identifier or path) is required")
    stop = d.get("stop_time", "initialize")
    if stop == "initialize":
        stop = None
    elif not isinstance(stop, (int, float)):
        raise SpecError(f"stop_time = {stop!r}: a number in s or 'initialize'")
    samples = None
    if "samples" in d:
        s = d["samples"]
        samples = Samples(
            n=int(s["n"]),
            seed=int(s.get("seed", 0)),
            method=str(s.get("method", "random")),
            dists={n: _toml_dist(n, v) for n, v in s.get("dists", {}).items()},
        )
    fmu = d["fmu"]
    if isinstance(source, (str, os.PathLike)) and p.exists() and fmu.endswith(".fmu"):
        fmu = str((p.parent / fmu).resolve()) if not Path(fmu).is_absolute() else fmu
    return Spec(
        fmu=fmu,
        fixed={n: _toml_value(v) for n, v in d.get("fixed", {}).items()},
        grid={n: _toml_grid(n, g) for n, g in d.get("grid", {}).items()},
        samples=samples,
        scenarios={sc: {n: _toml_input(v) for n, v in inp.items()} for sc, inp in d.get("scenarios", {}).items()},
        stop_time=None if stop is None else float(stop),
        step_size=float(d.get("step_size", 0.01)),
        start_time=float(d.get("start_time", 0.0)),
        metrics={n: _toml_metric(n, m) for n, m in d.get("metrics", {}).items()},
    )


# ---------------------------------------------------------------------------
# Worker side
# ---------------------------------------------------------------------------

#: Per-process cache of open Models: (FMU path, thread id) -> Model. A
#: Model is one FMU instance, so threads do not share one.
_MODELS: dict[tuple[str, int], Model] = {}
#: Models created and runs done in this process (read by the tests through
#: ``Client.run``: one Model per FMU and worker thread, however many runs).
MODELS_CREATED = 0
RUNS_DONE = 0


def _model(path: str) -> Model:
    global MODELS_CREATED
    key = (path, threading.get_ident())
    m = _MODELS.get(key)
    if m is None:
        m = Model(path)
        _MODELS[key] = m
        MODELS_CREATED += 1
    return m


@dataclass(frozen=True)
class _Job:
    fmu: str
    stop_time: float | None
    step_size: float
    start_time: float
    metrics: dict[str, Metric]
    outputs: list[str] | None
    timeseries: bool


def _at(value: Any, t: float) -> Any:
    """An input's value at t (initialize-only mode): constant, callable(t) or (t, v) interpolated."""
    if callable(value):
        return float(value(t))
    if isinstance(value, tuple) and len(value) == 2 and not isinstance(value[1], str):
        return float(np.interp(t, np.asarray(value[0], float), np.asarray(value[1], float)))
    return value


def _one(job: _Job, model: Model, values: dict[str, Any], inputs: dict[str, Any],
         funcs: dict[str, Callable[[pd.DataFrame], float]]) -> tuple[str, str, list[float], pd.DataFrame | None]:
    """One run on a cached Model: (status, message, metric values, frame if kept)."""
    try:
        params, swept_inputs = model.split(values)
        swept_inputs.update(inputs)
        if job.stop_time is None:
            at_t0 = {n: _at(v, job.start_time) for n, v in swept_inputs.items()}
            outs = model.initialize(params, at_t0, start_time=job.start_time, outputs=job.outputs)
            if not (funcs or job.timeseries):
                # steady values at t0: every statistic is the value itself (no frame needed)
                return "ok", "", [float(outs[m.output]) for m in job.metrics.values()], None
            frame = pd.DataFrame({"time": [job.start_time], **{k: [v] for k, v in outs.items()}})
        else:
            frame = model.run(job.stop_time, step_size=job.step_size, parameters=params, inputs=swept_inputs,
                              outputs=job.outputs, start_time=job.start_time)
    except FMUError as e:  # fmi2Discard -> 'discard'; fmi2Error/fmi2Fatal -> 'error'
        return ("discard" if e.status == "discard" else "error"), (e.message or str(e)), [], None
    except ParameterError as e:  # UnitError included: refused before the FMU saw it
        return "error", f"{type(e).__name__}: {e}", [], None
    except Exception as e:  # e.g. an input callable that raises: this run's error, the sweep goes on
        return "error", f"{type(e).__name__}: {e}", [], None
    vals: list[float] = []
    for name, metric in job.metrics.items():
        try:
            vals.append(float(funcs[name](frame)) if name in funcs else metric.value(frame))
        except Exception as e:  # a metric that fails is this run's error, with its reason
            return "error", f"metric {name}: {type(e).__name__}: {e}", [], None
    return "ok", "", vals, frame if job.timeseries else None


def _run_task(chunk: _Chunk) -> list[tuple[Any, ...]]:
    """The Dask task: a chunk carrying its job."""
    assert chunk.job is not None
    return _run_chunk(chunk.job, chunk)


def _run_chunk(job: _Job, chunk: _Chunk) -> list[tuple[Any, ...]]:
    """Runs of one task on a worker: [(run, status, message, metric values, frame or None)].
    The worker's cached Model resets its instance at the start of every run (after a
    failed run too: Model replaces an instance that cannot reset)."""
    global RUNS_DONE
    funcs = {n: m.resolve() for n, m in job.metrics.items() if isinstance(m, Func)}
    model = _model(job.fmu)
    RUNS_DONE += len(chunk)
    return [(run_id, *_one(job, model, values, inputs, funcs)) for run_id, values, inputs in chunk.items]


# ---------------------------------------------------------------------------
# Client side: files
# ---------------------------------------------------------------------------


def _meta(plan: _Plan) -> dict[str, Any]:
    return {"units": plan.units, "descriptions": plan.descriptions, "spec": plan.spec_json, "digest": plan.digest,
            "fmu": plan.fmu,
            "fmu_sha256": plan.fmu_sha256}


def _write(df: pd.DataFrame, path: Path, meta: dict[str, Any]) -> None:
    """Atomic write (temp file + rename) of a table with its metadata."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    tmp = path.with_name(path.name + ".tmp")
    if path.suffix == ".csv":
        df.to_csv(tmp, index=False)
        Path(str(path) + ".meta.json").write_text(json.dumps(meta, indent=1))
    else:
        table = pa.Table.from_pandas(df, preserve_index=False)
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), META_KEY: json.dumps(meta).encode()})
        pq.write_table(table, tmp)
    os.replace(tmp, path)


def read_table(path: str | os.PathLike[str]) -> pd.DataFrame:
    """A sweep table (Parquet or CSV) with attrs units, spec, digest and fmu restored."""
    import pyarrow.parquet as pq

    p = Path(path)
    if p.suffix == ".csv":
        df = pd.read_csv(p, keep_default_na=False, na_values=[""])
        df["message"] = df["message"].fillna("").astype(str)
        side = Path(str(p) + ".meta.json")
        meta = json.loads(side.read_text()) if side.exists() else {}
    else:
        table = pq.read_table(p)
        raw = (table.schema.metadata or {}).get(META_KEY)
        meta = json.loads(raw) if raw else {}
        df = table.to_pandas()
    df.attrs.update(meta)
    return df


def _parts_dir(out: Path) -> Path:
    return out.with_name(out.name + ".parts")


def _done(out: Path, plan: _Plan, overwrite: bool) -> pd.DataFrame | None:
    """Rows already computed for this plan (out file + parts), or None."""
    frames = []
    parts = _parts_dir(out)
    if overwrite:  # this table's checkpoints and time series go with it
        shutil.rmtree(parts, ignore_errors=True)
        shutil.rmtree(out.with_name(out.stem + ".timeseries"), ignore_errors=True)
        if out.exists():
            out.unlink()
        return None
    if out.exists():
        old = read_table(out)
        if old.attrs.get("digest") != plan.digest:
            why = ("the FMU changed since this table was written (sha256 "
                   f"{str(old.attrs.get('fmu_sha256'))[:12]}… -> {plan.fmu_sha256[:12]}…)"
                   if old.attrs.get("fmu_sha256") != plan.fmu_sha256 else "another spec")
            raise SpecError(f"{out} holds another sweep: {why} (digest {old.attrs.get('digest')} != "
                            f"{plan.digest}); choose another output or pass overwrite=True")
        frames.append(old)
    if parts.exists():
        for f in sorted(parts.glob("*.parquet")):
            part = read_table(f)
            if part.attrs.get("digest") != plan.digest:
                raise SpecError(f"{f} belongs to another sweep (digest {part.attrs.get('digest')}); "
                                "remove it or pass overwrite=True")
            frames.append(part)
    if not frames:
        return None
    return pd.concat(frames, ignore_index=True).drop_duplicates("run")


def _rows(plan: _Plan, results: list[tuple[Any, ...]]) -> pd.DataFrame:
    """Table rows of results [(run, status, message, metric values, _)], column by column."""
    ids = [r[0] for r in results]
    runs = [plan.runs[i] for i in ids]
    cols: dict[str, Any] = {
        "run": np.array(ids, dtype=np.int64),
        "status": [r[1] for r in results],
        "message": [r[2] for r in results],
    }
    if "scenario" in plan.columns:
        cols["scenario"] = [r.scenario for r in runs]
    names = [c for c in plan.columns[len(cols):] if not c.startswith("metric.")]
    for n in names:
        cols[n] = [r.row[n] for r in runs]
    n_metrics = len(plan.metrics)
    vals = np.full((len(results), n_metrics), np.nan)
    for k, r in enumerate(results):
        if len(r[3]) == n_metrics:
            vals[k] = r[3]
    for j, m in enumerate(plan.metrics):
        cols[f"metric.{m}"] = vals[:, j]
    return pd.DataFrame(cols, columns=plan.columns)


# ---------------------------------------------------------------------------
# Client side: execution
# ---------------------------------------------------------------------------


class _Chunk:
    """The runs of one task. An opaque object: Dask walks lists and dicts given
    to a task looking for futures (20 000 calls for 2000 runs), not this."""

    __slots__ = ("items", "job")

    def __init__(self, items: list[tuple[int, dict[str, Any], dict[str, Any]]], job: _Job | None = None):
        self.items = items
        self.job = job  # sent with every chunk (small): nothing is lost when a worker dies

    def __len__(self) -> int:
        return len(self.items)


def _chunks(todo: list[_Run], size: int) -> list[_Chunk]:
    items = [(r.run, r.values, r.inputs) for r in todo]
    return [_Chunk(items[i:i + size]) for i in range(0, len(items), size)]


def _serial(job: _Job, chunks: list[Any]) -> Generator[list[tuple[Any, ...]], None, None]:
    for c in chunks:
        yield _run_chunk(job, c)


def _dask(client: Any, job: _Job, chunks: list[Any]) -> Generator[list[tuple[Any, ...]], None, None]:
    """Chunk results as they complete; a chunk whose worker kept dying (KilledWorker)
    is re-run one run a task, and a run that still kills its worker is an 'error' row."""
    from distributed import as_completed
    from distributed.scheduler import KilledWorker

    # The job travels inside every chunk, not scattered: scattered data dies with the
    # workers holding it, and with it every task that needs it.
    for c in chunks:
        c.job = job
    futures = {client.submit(_run_task, c, pure=False): c for c in chunks}
    ac = as_completed(list(futures))
    try:
        yield from _completed(client, futures, ac, KilledWorker)
    finally:  # stopped early (an exception, Ctrl-C): the cluster drops what is left
        client.cancel(list(futures))


def _completed(client: Any, futures: dict[Any, _Chunk], ac: Any,
               KilledWorker: type) -> Generator[list[tuple[Any, ...]], None, None]:
    """Results as they complete. The runs of a chunk whose worker died (KilledWorker) are
    re-run ONE AT A TIME, each its own task, so a worker that dies again was running
    exactly that run: it becomes an 'error' row and no other run is blamed for it."""
    from collections import deque

    queue: deque[_Chunk] = deque()
    single: list[Any] = []  # the one single-run task in flight

    def next_single() -> None:
        if queue and not single:
            one = queue.popleft()
            f = client.submit(_run_task, one, pure=False)
            futures[f] = one
            single.append(f)
            ac.add(f)

    for fut in ac:
        chunk = futures.pop(fut)
        is_single = bool(single) and fut is single[0]
        if is_single:
            single.clear()
        try:
            yield fut.result()
        except KilledWorker as e:
            if is_single:
                yield [(chunk.items[0][0], "error", f"the worker process died running this run ({e})", [], None)]
            else:
                queue.extend(_Chunk([item], chunk.job) for item in chunk.items)
        next_single()


def _need(module: str, what: str) -> None:
    """ImportError naming the extra to install, before any run."""
    try:
        importlib.import_module(module)
    except ImportError as e:
        raise ImportError(f"roverfmu.sweep needs {module} for {what}: pip install 'roverfmu[sweep]'") from e


def run(
    spec: Spec,
    out: str | os.PathLike[str] | None = None,
    *,
    scheduler: str | None = None,
    client: Any = None,
    n_workers: int | None = None,
    chunk_size: int | None = None,
    progress: bool = True,
    timeseries: bool = False,
    resume: bool = True,
    overwrite: bool = False,
    checkpoint_every: float = 1.0,
) -> pd.DataFrame:
    """Run a sweep; returns the table (and writes it to ``out``, Parquet or .csv).

    scheduler: None = a LocalCluster of ``n_workers`` (default: the cores)
    processes with one thread each, closed at the end; "tcp://host:port" =
    an existing Dask scheduler; "serial" = in this process without Dask.
    client: a distributed.Client to use (kept open: a warm cluster).
    On a cluster, every worker must import roverfmu and open the FMU at the
    path the client resolves (a shared file system, or the same install).
    chunk_size: runs per Dask task (default: about 4 tasks per worker, at
    most 1000 runs a task; fewer, larger tasks cost less scheduling,
    more give finer progress and load balance). checkpoint_every: with
    ``out``, finished runs are written to ``<out>.parts/`` at most this
    often (s; 0 = after every chunk): what a kill can lose. timeseries: also write each run's result frame to
    ``<out stem>.timeseries/run-<run>.parquet`` (needs ``out``).
    """
    if scheduler != "serial":
        _need("distributed", "Dask (scheduler=None or 'tcp://…')")
    if progress:
        _need("tqdm", "the progress bar (or progress=False)")
    if out is not None and Path(out).suffix != ".csv" or timeseries:
        _need("pyarrow", "Parquet files (or out='….csv')")
    plan = _plan(spec)
    outp = Path(out) if out is not None else None
    if timeseries and outp is None:
        raise SpecError("timeseries=True needs an output path `out`")
    done = _done(outp, plan, overwrite or not resume) if outp is not None else None
    done_ids = set(done["run"]) if done is not None else set()
    todo = [r for r in plan.runs if r.run not in done_ids]
    needs_all = timeseries or any(isinstance(m, Func) for m in plan.metrics.values())
    outputs = None if needs_all else sorted({m.output for m in plan.metrics.values() if isinstance(m, _Stat)})
    job = _Job(plan.fmu, spec.stop_time, spec.step_size, spec.start_time, plan.metrics, outputs, timeseries)
    meta = _meta(plan)
    parts = _parts_dir(outp) if outp is not None else None
    ts_dir = outp.with_name(outp.stem + ".timeseries") if (timeseries and outp is not None) else None
    if parts is not None:
        parts.mkdir(parents=True, exist_ok=True)
    if ts_dir is not None:
        ts_dir.mkdir(parents=True, exist_ok=True)

    own_cluster = own_client = None
    if todo and scheduler != "serial" and client is None:
        from distributed import Client, LocalCluster

        if scheduler is None:
            import dask

            # no dashboard, so no statistical profiler on the workers either (it samples the
            # task thread every 10 ms for the dashboard's profile page); the scheduler's HTTP
            # server (health routes) on a free localhost port, not on 8787 of every interface
            with dask.config.set({"distributed.worker.profile.enabled": False}):
                own_cluster = LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1,
                                           processes=True, dashboard_address=None,
                                           scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})
            own_client = client = Client(own_cluster)
        else:
            own_client = client = Client(scheduler)
    workers = 1 if scheduler == "serial" else max(1, len(client.scheduler_info()["workers"])) if todo else 1
    size = chunk_size or max(1, min(1000, math.ceil(len(todo) / (4 * workers))))
    chunks = _chunks(todo, size)
    collected: list[tuple[Any, ...]] = []
    pending: list[tuple[Any, ...]] = []  # finished, not yet in a part file
    last_checkpoint = time.monotonic()
    bar = None
    if progress and todo:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(todo), unit="run", desc=f"sweep {Path(plan.fmu).stem}", file=sys.stderr)
    stream = _serial(job, chunks) if scheduler == "serial" else _dask(client, job, chunks)
    finished = False
    try:
        for results in stream:
            if parts is not None:
                pending.extend(results)
                if time.monotonic() - last_checkpoint >= checkpoint_every:  # safe on disk from here on
                    _write(_rows(plan, pending), parts / f"runs-{min(r[0] for r in pending):08d}.parquet", meta)
                    pending, last_checkpoint = [], time.monotonic()
            if ts_dir is not None:
                for run_id, _, _, _, frame in results:
                    if frame is not None:
                        frame.to_parquet(ts_dir / f"run-{run_id}.parquet")
            collected.extend((r[0], r[1], r[2], r[3], None) for r in results)
            if bar is not None:
                bar.update(len(results))
        finished = True
    finally:
        stream.close()  # on an early exit: cancels the chunks still queued on the cluster
        if parts is not None and pending and not finished:  # stopped early (exception, Ctrl-C): keep what finished
            _write(_rows(plan, pending), parts / f"runs-{min(r[0] for r in pending):08d}.parquet", meta)
            pending = []
        if bar is not None:
            bar.close()
        if own_client is not None:
            own_client.close()
        if own_cluster is not None:
            own_cluster.close()
    frames = ([done] if done is not None else []) + [_rows(plan, collected)]
    df = pd.concat(frames, ignore_index=True) if len(frames) > 1 else frames[0]
    df = df[plan.columns].sort_values("run", kind="stable").reset_index(drop=True)
    df.attrs.update(meta)
    df.attrs["workers"] = workers  # Dask workers at the start (1 for "serial")
    df.attrs["runs_resumed"] = len(done_ids)  # rows taken from `out` / its parts, not run again
    if outp is not None:
        _write(df, outp, meta)
        shutil.rmtree(parts, ignore_errors=True)
    return df


# ---------------------------------------------------------------------------
# Command line
# ---------------------------------------------------------------------------


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m roverfmu.sweep SPEC.toml --out TABLE.parquet`` (see --help)."""
    ap = argparse.ArgumentParser(prog="roverfmu-sweep", description="Run a sweep spec (TOML) on Dask.")
    ap.add_argument("spec", help="sweep spec, TOML")
    ap.add_argument("--out", required=True, help="result table, .parquet or .csv (resumed if it exists)")
    ap.add_argument("--scheduler", default=None,
                    help="tcp://host:port of a Dask scheduler (its workers must import roverfmu and see the FMU at "
                         "the same path), or 'serial'")
    ap.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: cores)")
    ap.add_argument("--chunk-size", type=int, default=None, help="runs per Dask task")
    ap.add_argument("--timeseries", action="store_true", help="also write each run's time series")
    ap.add_argument("--no-progress", action="store_true", help="no progress bar")
    ap.add_argument("--overwrite", action="store_true", help="start again instead of resuming")
    ap.add_argument("--checkpoint-every", type=float, default=1.0,
                    help="write finished runs to <out>.parts/ at most every this many s (0: every chunk)")
    a = ap.parse_args(argv)
    t0 = time.perf_counter()
    try:
        df = run(load_spec(a.spec), a.out, scheduler=a.scheduler, n_workers=a.workers, chunk_size=a.chunk_size,
                 progress=not a.no_progress, timeseries=a.timeseries, overwrite=a.overwrite,
                 checkpoint_every=a.checkpoint_every)
    except (SpecError, ParameterError, UnitError) as e:
        print(f"roverfmu-sweep: {e}", file=sys.stderr)
        return 2
    counts = df["status"].value_counts().to_dict()
    print(f"{len(df)} runs in {a.out} ({', '.join(f'{k}: {v}' for k, v in sorted(counts.items()))}), "
          f"{time.perf_counter() - t0:.2f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
