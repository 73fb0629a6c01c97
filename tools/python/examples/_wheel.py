"""Shared by the getting-started examples: the MER-class wheel on the wheel rig.

The examples put the wheel rig's wheel in the rover's place: radius and width
are the `rover_mer` FMU's start values of `geometry.wheel_radius` and
`geometry.wheel_width`, the vertical load is the rover's weight shared by six
wheels, m·g/6 with m = chassis + 2·(rocker + bogie) + 6·wheel masses and g the
FMU's `gravity` (all start values of `rover_mer`, which come from
`models/rover/mer.toml`). Nothing here copies a number: change the parameter
set and the examples follow. The same reduction is used by
`tests/test_soft_soil.py` for the README's stall table.

The rig runs in its default `imposed_slip` drive mode; its outputs right
after initialization are the steady values (checked: equal to the outputs
after 0.1 s of stepping on all four contact laws), so an operating point
costs one initialization.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import roverfmu

#: Inputs of the rig in imposed-slip mode: slip (seed 000 convention, positive
#: when driving) and the larger of r·omega and the carriage speed.
SLIP, REFERENCE_SPEED = "cmd.slip", "cmd.reference_speed"

#: The wheel speed of seed 004 EXP-1 (wheels commanded at 2 rad/s), used as the
#: rig's reference speed r·omega.
EXP1_WHEEL_SPEED = 2.0  # rad/s

@dataclass(frozen=True)
class Wheel:
    """A wheel as the rig sees it (SI units)."""

    radius: float  # m
    width: float  # m
    load: float  # N, vertical load on the wheel

    def rig_parameters(self) -> dict[str, float]:
        """The rig's geometry and load parameters for this wheel."""
        return {"rig.radius": self.radius, "rig.width": self.width, "rig.load": self.load}

    @property
    def reference_speed(self) -> float:
        """r·omega at seed 004 EXP-1's 2 rad/s, m/s."""
        return EXP1_WHEEL_SPEED * self.radius


def mer_wheel(rover: roverfmu.Model | None = None) -> Wheel:
    """The MER-class rover's wheel and mean wheel load, from the FMU's start values."""
    own = rover is None
    model = roverfmu.Model("rover_mer") if rover is None else rover
    try:
        p = {name: v.start for name, v in model.variables.items()}
        mass = p["chassis.mass"] + 2 * (p["rocker.mass"] + p["bogie.mass"]) + 6 * p["wheel.mass"]
        return Wheel(radius=float(p["geometry.wheel_radius"]), width=float(p["geometry.wheel_width"]),
                     load=mass * float(p["gravity"]) / 6.0)
    finally:
        if own:
            model.close()


def rig_point(rig: roverfmu.Model, parameters: dict, slip: float, reference_speed: float,
              outputs: list[str]) -> dict[str, float]:
    """The rig's steady outputs at one imposed slip: its outputs right after
    initialization (`Model.initialize`; the rig solves its equilibrium there)."""
    out = rig.initialize(parameters, inputs={SLIP: slip, REFERENCE_SPEED: reference_speed}, outputs=outputs)
    return {name: float(out[name]) for name in outputs}


def deg(angle_rad: float) -> float:
    """Radians to degrees (for printing only; SI inside)."""
    return math.degrees(angle_rad)
