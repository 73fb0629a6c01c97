"""Exceptions of :mod:`roverfmu`.

Every error a user can cause is a :class:`RoverFMUError`; the ones about a
value (:class:`ParameterError`, :class:`UnitError`) are also ``ValueError`` so
generic code that catches bad values keeps working.
"""
from __future__ import annotations

from dataclasses import dataclass

#: fmi2Status numbers (FMI 2.0 standard, section 2.1.3) and the names used here.
STATUS_NAMES: dict[int, str] = {
    0: "ok",
    1: "warning",
    2: "discard",
    3: "error",
    4: "fatal",
    5: "pending",
}


class RoverFMUError(Exception):
    """Base class of every error raised by :mod:`roverfmu`."""


class ParameterError(RoverFMUError, ValueError):
    """A value refused *before* the FMU sees it: unknown variable, wrong
    causality, wrong type, outside the declared ``[min, max]`` or not one of a
    switch's items. The message names the variable, the value and what is
    allowed."""


class UnitError(ParameterError):
    """A ``(value, "unit")`` pair whose unit is neither the variable's unit nor
    one of its display units; names the variable, the given and the expected
    unit."""


@dataclass(frozen=True)
class LogMessage:
    """One message the FMU sent through the fmi2 logger callback."""

    status: str  # "ok", "warning", "discard", "error", "fatal"
    category: str  # the FMU's log category, e.g. "logStatusError"
    message: str  # the text, formatted by fmpy's C logger proxy

    def __str__(self) -> str:
        return f"[{self.status}] {self.category}: {self.message}"


class FMUError(RoverFMUError):
    """An FMI call returned fmi2Discard, fmi2Error or fmi2Fatal.

    Attributes:
        status: ``"discard"``, ``"error"`` or ``"fatal"`` (see :data:`STATUS_NAMES`).
        status_code: the fmi2Status number.
        function: the FMI function, e.g. ``"fmi2ExitInitializationMode"``.
        messages: what the FMU logged during the failing call (and since the
            last successful call), as :class:`LogMessage`; ``str(error)`` carries
            their text, so the FMU's own explanation reaches the user.
        time: simulation time of the failing call (s), if known.
    """

    def __init__(self, status_code: int, function: str, messages: list[LogMessage] | None = None,
                 time: float | None = None):
        self.status_code = int(status_code)
        self.status = STATUS_NAMES.get(self.status_code, f"status {status_code}")
        self.function = function
        self.messages = list(messages or [])
        self.time = time
        super().__init__(self._text())

    def _text(self) -> str:
        at = "" if self.time is None else f" at t = {self.time:g} s"
        head = f"{self.function} returned fmi2{self.status.capitalize()}{at}"
        bad = [m for m in self.messages if m.status != "ok"] or self.messages
        if not bad:
            return f"{head} (the FMU logged no message)"
        return head + ": " + " | ".join(m.message for m in bad)

    @property
    def message(self) -> str:
        """The FMU's own message(s), without the function name (what a sweep records)."""
        bad = [m for m in self.messages if m.status != "ok"] or self.messages
        return " | ".join(m.message for m in bad)
