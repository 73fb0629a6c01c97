"""Units of a value given as ``(value, "unit")``.

The check is against the modelDescription's own unit definitions (FMI 2.0
standard, section 2.2.2 "Definition of Units"): a value is accepted in the
variable's unit, or in one of that unit's ``DisplayUnit``\\ s, which FMI
defines by ``display_value = factor * value + offset``; it is converted back
to the variable's unit with ``value = (display_value - offset) / factor``.
No other conversion is attempted (no unit algebra: "kN" is refused for a
variable in "N" unless the FMU declares kN as a display unit).
"""
from __future__ import annotations

from dataclasses import dataclass

from .errors import UnitError


@dataclass(frozen=True)
class DisplayUnit:
    """An FMI DisplayUnit: ``display = factor * value + offset``."""

    name: str
    factor: float = 1.0
    offset: float = 0.0


def to_variable_unit(name: str, unit: str, display_units: dict[str, DisplayUnit], value: float,
                     given_unit: str) -> float:
    """``value`` given in ``given_unit`` expressed in the variable's ``unit``.

    Raises :class:`UnitError` naming the variable, the given and the expected
    unit when ``given_unit`` is neither ``unit`` nor one of ``display_units``.
    """
    if given_unit == unit:
        return value
    du = display_units.get(given_unit)
    if du is not None:
        return (value - du.offset) / du.factor
    allowed = [unit or "(no unit)"] + list(display_units)
    raise UnitError(
        f"{name} = ({value!r}, {given_unit!r}): unit {given_unit!r} does not match the variable's unit "
        f"{unit or '(no unit)'!r}; allowed units: {', '.join(repr(a) for a in allowed)}"
    )
