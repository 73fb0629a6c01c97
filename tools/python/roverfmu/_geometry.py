"""Rocker-bogie geometry for drawing: the level pose of one side and the
world positions of the linkage points at a result row.

The numbers come from one place: the rover parameter set
``models/rover/<preset>.toml`` (read with :mod:`tomllib`), or the start
values of the FMU's ``geometry.*`` parameters (which the bundler takes from
that same file), overridden by the ``geometry.*`` values a run set
(``df.attrs["parameters"]``).

Kinematics (seed 000, "Kinematics"; the rover model's
``crates/rover/src/kin.rs::level_side`` and ``bodies_into``): each rocker arm
makes ``gamma/2`` with the downward vertical, each bogie arm ``beta/2``; the
rocker pivot sits at ``(pivot_x, +-track_width/2, pivot_z)`` in the chassis
frame; the rocker turns about the chassis ``+y`` by its angle (the FMU's
``rocker.<side>`` output), the bogie by the rocker angle plus its own
(``bogie.<side>``, relative to the rocker); the chassis attitude is
Tait-Bryan z-y-x (``R = Rz(yaw) Ry(pitch) Rx(roll)``, outputs
``chassis.roll/pitch/yaw``) about the centre of mass ``chassis.x/y/z``.
"""
from __future__ import annotations

import math
import os
import tomllib
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any, Mapping

import numpy as np

SIDES: tuple[str, ...] = ("left", "right")
#: Wheel names in the FMU's output order (``wheel.<side>_<position>.*``).
WHEELS: tuple[str, ...] = tuple(f"{s}_{p}" for s in SIDES for p in ("front", "middle", "rear"))


@dataclass(frozen=True)
class RoverGeometry:
    """The ``[geometry]`` table of a rover parameter set (SI units: m, rad)."""

    pivot_x: float
    pivot_z: float
    track_width: float
    l1: float
    lb: float
    gamma: float
    l2: float
    beta: float
    wheel_radius: float
    wheel_width: float
    rocker_wheel: str = "front"

    @classmethod
    def from_toml(cls, path: str | os.PathLike[str]) -> "RoverGeometry":
        """Reads ``[geometry]`` of a ``models/rover/*.toml`` file."""
        with open(path, "rb") as f:
            g = tomllib.load(f)["geometry"]
        return cls(**{fl.name: (g[fl.name] if fl.name == "rocker_wheel" else float(g[fl.name]))
                      for fl in fields(cls) if fl.name in g})

    @classmethod
    def from_preset(cls, preset: str) -> "RoverGeometry":
        """``models/rover/<preset>.toml`` of this repository (``$ROVERFMU_MODELS_DIR``
        overrides the ``models`` directory)."""
        path = models_dir() / "rover" / f"{preset}.toml"
        if not path.exists():
            known = sorted(p.stem for p in (models_dir() / "rover").glob("*.toml"))
            raise ValueError(f"rover preset {preset!r}: no {path}; known presets: {known}")
        return cls.from_toml(path)

    @classmethod
    def from_start_values(cls, starts: Mapping[str, Any]) -> "RoverGeometry":
        """From FMU variable values named ``geometry.<field>`` (``geometry.rocker_wheel``
        as the item number 1 = front, 2 = rear, or the item name)."""
        kw: dict[str, Any] = {}
        for fl in fields(cls):
            key = f"geometry.{fl.name}"
            if key not in starts:
                if fl.name == "rocker_wheel":
                    continue
                raise ValueError(f"geometry: {key} is missing (have {sorted(k for k in starts if k.startswith('geometry.'))})")
            v = starts[key]
            if fl.name == "rocker_wheel":
                kw[fl.name] = _rocker_wheel_name(v)
            else:
                kw[fl.name] = float(v)
        return cls(**kw)

    def with_overrides(self, parameters: Mapping[str, Any]) -> "RoverGeometry":
        """A copy with the ``geometry.*`` values a run set."""
        kw: dict[str, Any] = {}
        for fl in fields(self):
            key = f"geometry.{fl.name}"
            if key in parameters:
                v = parameters[key]
                if isinstance(v, tuple):  # (value, "unit") as Model.run takes it
                    v = v[0]
                kw[fl.name] = _rocker_wheel_name(v) if fl.name == "rocker_wheel" else float(v)
        return replace(self, **kw) if kw else self


def _rocker_wheel_name(v: Any) -> str:
    if isinstance(v, str) and v in ("front", "rear"):
        return v
    n = int(v)
    if n not in (1, 2):
        raise ValueError(f"geometry.rocker_wheel = {v!r}: allowed 1 = front, 2 = rear")
    return "front" if n == 1 else "rear"


def models_dir() -> Path:
    """The repository's ``models`` directory (``$ROVERFMU_MODELS_DIR`` first)."""
    env = os.environ.get("ROVERFMU_MODELS_DIR")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "models" / "rover").is_dir():
            return parent / "models"
    return Path.cwd() / "models"


@dataclass(frozen=True)
class LevelSide:
    """Level pose of one side in its plane, ``(x, z)`` in m (seed 000 kinematics)."""

    sigma: float
    rocker_wheel: tuple[float, float]
    bogie_pivot: tuple[float, float]
    bogie_front: tuple[float, float]
    bogie_rear: tuple[float, float]


def level_side(g: RoverGeometry) -> LevelSide:
    """Seed 000's rocker (arms ``l1``, ``lb``, included angle ``gamma``) and bogie
    (arms ``l2``, included angle ``beta``) in the level pose, relative to their pivots."""
    sigma = 1.0 if g.rocker_wheel == "front" else -1.0
    sg, cg = math.sin(0.5 * g.gamma), math.cos(0.5 * g.gamma)
    sb, cb = math.sin(0.5 * g.beta), math.cos(0.5 * g.beta)
    return LevelSide(
        sigma=sigma,
        rocker_wheel=(sigma * g.l1 * sg, -g.l1 * cg),
        bogie_pivot=(-sigma * g.lb * sg, -g.lb * cg),
        bogie_front=(g.l2 * sb, -g.l2 * cb),
        bogie_rear=(-g.l2 * sb, -g.l2 * cb),
    )


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """``Rz(yaw) Ry(pitch) Rx(roll)`` (Tait-Bryan z-y-x, the FMU's chassis attitude)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    rz = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return rz @ ry @ rx


def _rot_y(a: float, v: tuple[float, float], y: float) -> np.ndarray:
    """Rotation about ``+y`` by ``a`` of the in-plane point ``v = (x, z)`` at lateral ``y``."""
    s, c = math.sin(a), math.cos(a)
    return np.array([c * v[0] + s * v[1], y, -s * v[0] + c * v[1]])


@dataclass(frozen=True)
class Linkage:
    """World positions (m) of the linkage points at one instant."""

    #: rocker pivot, rocker wheel end, bogie pivot per side (``"left"``, ``"right"``)
    pivot: dict[str, np.ndarray]
    rocker_end: dict[str, np.ndarray]
    bogie_pivot: dict[str, np.ndarray]
    #: wheel centres from the kinematics (not the FMU's centre outputs), by wheel name
    wheel_centre: dict[str, np.ndarray]
    #: 8 corners of the schematic body box, shape (8, 3)
    body: np.ndarray
    rotation: np.ndarray


def body_box(g: RoverGeometry) -> tuple[float, float, float, float]:
    """Schematic chassis box ``(x_front, x_rear, half_width, z_bottom)`` in the chassis
    frame: NOT a dimension of the model (the parameter sets hold no body size); it spans
    the level wheel centres front to rear, the track less one wheel width, and sits on
    the rocker pivots (its top as far above the centre of mass as the pivot is below)."""
    ls = level_side(g)
    xs = [g.pivot_x + ls.rocker_wheel[0], g.pivot_x + ls.bogie_pivot[0] + ls.bogie_front[0],
          g.pivot_x + ls.bogie_pivot[0] + ls.bogie_rear[0]]
    return max(xs), min(xs), 0.5 * (g.track_width - g.wheel_width), g.pivot_z


def linkage(g: RoverGeometry, row: Mapping[str, float]) -> Linkage:
    """The linkage at a result row (``chassis.x/y/z/roll/pitch/yaw``,
    ``rocker.left/right``, ``bogie.left/right``)."""
    ls = level_side(g)
    rot = rotation(float(row["chassis.roll"]), float(row["chassis.pitch"]), float(row["chassis.yaw"]))
    pos = np.array([float(row["chassis.x"]), float(row["chassis.y"]), float(row["chassis.z"])])

    def world(p: np.ndarray) -> np.ndarray:
        return pos + rot @ p

    pivot, rocker_end, bogie_pivot, centres = {}, {}, {}, {}
    for s, side in zip((1.0, -1.0), SIDES):
        y = s * 0.5 * g.track_width
        phi = float(row[f"rocker.{side}"])
        phib = phi + float(row[f"bogie.{side}"])
        p_piv = np.array([g.pivot_x, y, g.pivot_z])
        p_rw = p_piv + _rot_y(phi, ls.rocker_wheel, 0.0)
        p_bp = p_piv + _rot_y(phi, ls.bogie_pivot, 0.0)
        p_bf = p_bp + _rot_y(phib, ls.bogie_front, 0.0)
        p_br = p_bp + _rot_y(phib, ls.bogie_rear, 0.0)
        pivot[side], rocker_end[side], bogie_pivot[side] = world(p_piv), world(p_rw), world(p_bp)
        if ls.sigma > 0:  # rocker wheel in front, bogie carries middle and rear
            wf, wm, wr = p_rw, p_bf, p_br
        else:  # rocker wheel at the rear, bogie carries front and middle
            wf, wm, wr = p_bf, p_br, p_rw
        for name, p in (("front", wf), ("middle", wm), ("rear", wr)):
            centres[f"{side}_{name}"] = world(p)
    xf, xr, hw, zb = body_box(g)
    zt = -zb
    corners = np.array([[x, y, z] for x in (xf, xr) for y in (hw, -hw) for z in (zb, zt)])
    body = pos + corners @ rot.T
    return Linkage(pivot, rocker_end, bogie_pivot, centres, body, rot)


def preset_of(identifier: str) -> str | None:
    """``rover_mer`` -> ``mer`` (the FMUs named after a ``models/rover`` parameter set)."""
    if identifier.startswith("rover_"):
        name = identifier[len("rover_"):]
        if (models_dir() / "rover" / f"{name}.toml").exists():
            return name
    return None
