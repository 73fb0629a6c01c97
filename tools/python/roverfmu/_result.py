"""Reading a run's result from any of the forms it comes in, for drawing.

Accepted: a pandas DataFrame (``Model.run``'s, with ``attrs["units"]`` and
``attrs["parameters"]``), a numpy structured array (fmpy's
``simulate_fmu``), or a CSV file (the runner ``fmu-run``'s, fmpy's or one
written from a DataFrame; a leading unnamed index column is dropped).
A CSV's metadata is the JSON file ``<csv>.meta.json`` beside it when there
is one (the convention of ``roverfmu.sweep``'s CSV tables and the
examples: ``{"units": {...}, "parameters": {...}, "inputs": {...}}``, each
key optional).
Units come from the result's metadata, else from the FMU's
modelDescription when an FMU is given; a column whose unit is known to
neither is labelled "unit not in the result".
"""
from __future__ import annotations

import json
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import pandas as pd

@dataclass
class Result:
    """A result table with what is known about it."""

    df: pd.DataFrame
    units: dict[str, str] = field(default_factory=dict)
    parameters: dict[str, Any] = field(default_factory=dict)
    #: inputs the run gave (``Model.run``'s ``attrs["inputs"]``: a constant, or a description)
    inputs: dict[str, Any] = field(default_factory=dict)
    source: str = ""

    def unit(self, column: str) -> str:
        """The unit of ``column`` (``"1"`` dimensionless), or ``"?"`` when unknown."""
        return self.units.get(column, "?")

    def label(self, column: str, text: str | None = None) -> str:
        """``text (unit)`` for an axis label."""
        u = self.unit(column)
        shown = "unit not in the result" if u == "?" else u
        return f"{text or column} ({shown})"


def fmu_path(fmu: str | os.PathLike[str]) -> Path:
    """An FMU file path, or a product identifier (``rover_mer``) located by
    ``roverfmu.product_fmu``."""
    p = Path(fmu)
    if p.suffix == ".fmu" or p.exists():
        if not p.exists():
            raise FileNotFoundError(f"FMU {p} does not exist")
        return p
    from . import product_fmu  # the package's one lookup rule

    return Path(product_fmu(str(fmu)))


def fmu_variables(fmu: str | os.PathLike[str]) -> dict[str, Any]:
    """``name -> fmpy ScalarVariable`` of the FMU's modelDescription."""
    from fmpy import read_model_description

    md = read_model_description(str(fmu_path(fmu)))
    return {v.name: v for v in md.modelVariables}


def fmu_switch(fmu: str | os.PathLike[str], name: str, value: Any) -> str:
    """The item name of switch ``name`` (e.g. ``terrain.profile``) for ``value``, a
    number or an item name, read from the FMU's modelDescription (the one source of
    the numbering). Raises ``roverfmu.ParameterError`` naming the allowed items."""
    from fmpy import read_model_description

    from .variables import read_variables

    variables = read_variables(read_model_description(str(fmu_path(fmu))))
    if name not in variables:
        raise ValueError(f"{name}: the FMU {fmu_path(fmu).name} has no such variable")
    v = variables[name]
    if isinstance(value, float) and value.is_integer():
        value = int(value)  # a command line's "--set terrain.profile=8" arrives as 8.0
    elif isinstance(value, str) and value.strip().lstrip("-").isdigit():
        value = int(value)
    number = v.to_fmu(value)
    return v.item_name(int(number)) or str(number)


def meta_sidecar(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The metadata of a CSV result in ``<path>.meta.json`` (``{}`` when there is none)."""
    side = Path(str(path) + ".meta.json")
    if not side.exists():
        return {}
    meta = json.loads(side.read_text(encoding="utf-8"))
    if not isinstance(meta, dict):
        raise ValueError(f"{side}: expected a JSON object with 'units' (and 'parameters', 'inputs'), got {type(meta).__name__}")
    return meta


def load_result(result: Any, *, fmu: str | os.PathLike[str] | None = None,
                units: Mapping[str, str] | None = None,
                parameters: Mapping[str, Any] | None = None) -> Result:
    """The result as a :class:`Result` (see the module docstring)."""
    source = ""
    attrs: dict[str, Any] = {}
    if isinstance(result, Result):
        res = result
        df, attrs = res.df, {"units": res.units, "parameters": res.parameters, "inputs": res.inputs}
        source = res.source
    elif isinstance(result, pd.DataFrame):
        df, attrs = result, dict(result.attrs)
    elif isinstance(result, np.ndarray) and result.dtype.names:
        df = pd.DataFrame({n: np.asarray(result[n]) for n in result.dtype.names})
    elif isinstance(result, (str, os.PathLike)):
        source = str(result)
        df = pd.read_csv(result, comment=None)
        attrs = meta_sidecar(result)
        if len(df.columns) and str(df.columns[0]).startswith("Unnamed"):
            df = df.drop(columns=df.columns[0])
    else:
        raise TypeError(f"result: expected a DataFrame, a numpy structured array or a CSV path, got {type(result).__name__}")
    if "time" not in df.columns:
        raise ValueError(f"result {source or ''}: no 'time' column (columns: {list(df.columns)[:8]}...)")
    u: dict[str, str] = {}
    if fmu is not None:
        for name, v in fmu_variables(fmu).items():
            unit = getattr(v, "unit", None) or (getattr(v.declaredType, "unit", None) if getattr(v, "declaredType", None) else None)
            if unit:
                u[name] = unit
        u["time"] = "s"
    u.update(attrs.get("units") or {})
    u.update(units or {})
    u.setdefault("time", "s")
    params = dict(attrs.get("parameters") or {})
    params.update(parameters or {})
    return Result(df=df.reset_index(drop=True), units=u, parameters=params,
                  inputs=dict(attrs.get("inputs") or {}), source=source)
