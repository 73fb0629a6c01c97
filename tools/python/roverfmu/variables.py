"""The variables of an FMU's modelDescription.xml, with their switch items
and the checks a value passes before the FMU sees it."""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any

from .errors import ParameterError
from .units import DisplayUnit, to_variable_unit

#: "… Items (ContactModel): 1 = coulomb, 2 = pacejka, …": how our FMI layer
#: (crates/fmi2, xml.rs) lists the items of an Integer switch in its description.
_ITEMS_RE = re.compile(r"Items \(([^)]*)\):\s*(.*)$")
_ITEM_RE = re.compile(r"^\s*(-?\d+)\s*=\s*(\S+)\s*$")


@dataclass
class Variable:
    """One ScalarVariable of a modelDescription.xml.

    Attributes:
        name: the structured name, e.g. ``"contact.model"``.
        value_reference: the fmi2ValueReference.
        type: ``"Real"``, ``"Integer"``, ``"Boolean"``, ``"String"`` or
            ``"Enumeration"`` (set through fmi2SetInteger).
        causality, variability: as in the modelDescription.
        unit: the unit name (``""`` if none); values are in this unit.
        display_units: the unit's DisplayUnits (name -> factor/offset); a
            ``(value, "deg")`` pair is accepted where ``deg`` is one of them.
        start: the start value (typed), or ``None``.
        min, max: the declared range, or ``None``.
        description: the modelDescription's description.
        items: switch item name -> number (from the SimpleType Enumeration
            named in the description "Items (…): 1 = coulomb, …", or that
            list itself); empty for a variable that is not a switch.
    """

    name: str
    value_reference: int
    type: str
    causality: str
    variability: str
    unit: str = ""
    display_units: dict[str, DisplayUnit] = field(default_factory=dict)
    start: Any = None
    min: float | None = None
    max: float | None = None
    description: str = ""
    items: dict[str, int] = field(default_factory=dict)
    _names: dict[int, str] | None = field(default=None, init=False, repr=False, compare=False)

    # -- checks ---------------------------------------------------------
    def range_text(self) -> str:
        """``"[min, max]"`` with ``-inf``/``+inf`` for a missing bound."""
        lo = "-inf" if self.min is None else f"{self.min:g}"
        hi = "+inf" if self.max is None else f"{self.max:g}"
        unit = f" {self.unit}" if self.unit and self.unit != "1" else ""
        return f"[{lo}, {hi}]{unit}"

    def items_text(self) -> str:
        return ", ".join(f"{v} = {k}" for k, v in self.items.items())

    def item_name(self, number: int) -> str | None:
        """The item name of a switch number, or ``None``."""
        names = self._names
        if names is None or len(names) != len(self.items):
            names = self._names = {v: k for k, v in self.items.items()}
        return names.get(number)

    def to_fmu(self, value: Any) -> Any:
        """``value`` checked and converted to what the FMU is given.

        Accepts: a number (in the variable's own unit); ``(number, "unit")``
        (checked against :attr:`unit` and :attr:`display_units`, converted);
        for a switch, an item name or number; ``bool`` for a Boolean; ``str``
        for a String. Raises :class:`ParameterError` (or ``UnitError``) naming
        the variable, the value and the allowed range/items.
        """
        if isinstance(value, tuple):
            if len(value) != 2 or not isinstance(value[1], str):
                raise ParameterError(f"{self.name} = {value!r}: a value with a unit is (number, 'unit')")
            if self.type != "Real":
                raise ParameterError(f"{self.name} = {value!r}: units apply to Real variables; {self.name} is {self.type}")
            number, unit = value
            if isinstance(number, bool) or not isinstance(number, (int, float)):
                raise ParameterError(f"{self.name} = {value!r}: a Real needs a number, allowed range {self.range_text()}")
            value = to_variable_unit(self.name, self.unit, self.display_units, float(number), unit)
        t = self.type
        if t == "Real":
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                try:  # numpy scalars
                    import numpy as np

                    if isinstance(value, np.generic) and np.issubdtype(type(value), np.number):
                        value = float(value)
                    else:
                        raise TypeError
                except TypeError:
                    raise ParameterError(
                        f"{self.name} = {value!r}: a Real needs a number, allowed range {self.range_text()}"
                    ) from None
            x = float(value)
            if not math.isfinite(x):
                raise ParameterError(f"{self.name} = {value!r}: not finite, allowed range {self.range_text()}")
            if (self.min is not None and x < self.min) or (self.max is not None and x > self.max):
                raise ParameterError(f"{self.name} = {value!r} is outside the allowed range {self.range_text()}")
            return x
        if t in ("Integer", "Enumeration"):
            if isinstance(value, str):
                if not self.items:
                    raise ParameterError(f"{self.name} = {value!r}: an Integer without items needs a number, "
                                         f"allowed range {self.range_text()}")
                if value not in self.items:
                    raise ParameterError(f"{self.name} = {value!r} is not one of its items: {self.items_text()}")
                return self.items[value]
            if not isinstance(value, bool) and hasattr(value, "__index__"):
                value = int(value.__index__())
            elif isinstance(value, float) and value.is_integer():
                value = int(value)
            if isinstance(value, bool) or not isinstance(value, int):
                allowed = self.items_text() if self.items else f"range {self.range_text()}"
                raise ParameterError(f"{self.name} = {value!r}: an Integer needs an integer, allowed {allowed}")
            if self.items and value not in self.items.values():
                raise ParameterError(f"{self.name} = {value!r} is not one of its items: {self.items_text()}")
            if (self.min is not None and value < self.min) or (self.max is not None and value > self.max):
                raise ParameterError(f"{self.name} = {value!r} is outside the allowed range {self.range_text()}")
            return value
        if t == "Boolean":
            if isinstance(value, bool):
                return value
            try:
                import numpy as np

                if isinstance(value, np.bool_):
                    return bool(value)
            except ImportError:  # pragma: no cover - numpy is a dependency
                pass
            raise ParameterError(f"{self.name} = {value!r}: a Boolean needs True or False")
        if not isinstance(value, str):
            raise ParameterError(f"{self.name} = {value!r}: a String needs a str")
        return value

    def display(self, fmu_value: Any) -> Any:
        """What a result table records for a value set in the FMU: the item
        NAME for a switch (when the number is an item), else the value."""
        if self.items and isinstance(fmu_value, int):
            return self.item_name(fmu_value) or fmu_value
        return fmu_value


def _number(text: str | None) -> float | None:
    return None if text is None else float(text)


def _typed_start(type_: str, text: Any) -> Any:
    if text is None:
        return None
    if type_ == "Real":
        return float(text)
    if type_ in ("Integer", "Enumeration"):
        return int(text)
    if type_ == "Boolean":
        return str(text).lower() in ("true", "1")
    return str(text)


def _items_from_description(description: str, enumerations: dict[str, dict[str, int]]) -> dict[str, int]:
    m = _ITEMS_RE.search(description or "")
    if not m:
        return {}
    type_name, listing = m.group(1).strip(), m.group(2)
    if type_name in enumerations:
        return dict(enumerations[type_name])
    items: dict[str, int] = {}
    for part in listing.split(","):
        im = _ITEM_RE.match(part)
        if im:
            items[im.group(2)] = int(im.group(1))
    return items


def read_variables(md: Any) -> dict[str, Variable]:
    """The variables of an fmpy ``ModelDescription`` (``fmpy.read_model_description``),
    in modelDescription order."""
    display: dict[str, dict[str, DisplayUnit]] = {}
    for u in md.unitDefinitions or []:
        display[u.name] = {
            d.name: DisplayUnit(d.name, float(d.factor or 1.0), float(d.offset or 0.0)) for d in (u.displayUnits or [])
        }
    enumerations: dict[str, dict[str, int]] = {}
    for t in md.typeDefinitions or []:
        if t.type == "Enumeration":
            enumerations[t.name] = {i.name: int(i.value) for i in t.items}
    out: dict[str, Variable] = {}
    for sv in md.modelVariables:
        dt = sv.declaredType
        unit = sv.unit or (getattr(dt, "unit", None) if dt is not None else None) or ""
        v = Variable(
            name=sv.name,
            value_reference=int(sv.valueReference),
            type=sv.type,
            causality=sv.causality or "local",
            variability=sv.variability or "continuous",
            unit=unit,
            display_units=display.get(unit, {}),
            start=_typed_start(sv.type, sv.start),
            min=_number(sv.min if sv.min is not None else getattr(dt, "min", None)),
            max=_number(sv.max if sv.max is not None else getattr(dt, "max", None)),
            description=sv.description or "",
        )
        if sv.type == "Enumeration" and dt is not None:
            v.items = {i.name: int(i.value) for i in dt.items}
        elif sv.type == "Integer":
            v.items = _items_from_description(v.description, enumerations)
        out[v.name] = v
    return out
