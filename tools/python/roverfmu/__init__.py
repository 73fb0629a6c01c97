"""roverfmu: thin, typed helpers over fmpy for the rover-fmu product FMUs.

Open a product FMU once, run it many times (one instance, fmi2Reset between
runs), set switches by item name, give values with units, get pandas
DataFrames with units in ``attrs``::

    import roverfmu

    with roverfmu.Model("wheel_rig") as rig:          # roverfmu.product_fmu("wheel_rig")
        df = rig.run(
            stop_time=1.0, step_size=0.01,
            parameters={"contact.model": "bekker_wong", "soil.name": "lete_sand",
                        "rig.load": (150.0, "N")},
            inputs={"cmd.slip": lambda t: min(0.5, t)},   # or 0.3, or (t_array, values_array)
            outputs=["drawbar_pull_coefficient", "sinkage"],
        )
        df.attrs["units"]          # {"time": "s", "drawbar_pull_coefficient": "1", "sinkage": "m"}
        steady = rig.initialize({"soil.name": 12}, inputs={"cmd.slip": 0.2})  # outputs at t0

API (see each docstring):

- :func:`product_fmu` (identifier) -> Path of the built FMU
  (``$ROVERFMU_FMU_DIR``, else ``$CARGO_TARGET_DIR/fmu``, else ``<repo>/target/fmu``).
- :class:`Model` (path or identifier): ``variables`` {name: :class:`Variable`},
  ``outputs``/``inputs``/``parameters`` (names), ``run(stop_time, step_size=0.01,
  parameters=None, inputs=None, outputs=None, start_time=0.0) -> DataFrame``,
  ``initialize(parameters=None, inputs=None, start_time=0.0, outputs=None) -> dict``,
  ``step(h, inputs=None) -> t``, ``outputs_now(names=None) -> dict``, ``set(values)``,
  ``check(parameters) -> dict`` (validate without running), ``split(values) ->
  (parameters, inputs)`` (by causality), ``reset()``, ``close()``, context manager.
- :class:`Variable`: name, value_reference, type, causality, variability, unit,
  display_units, start, min, max, description, items {name: number};
  ``to_fmu(value)``, ``display(fmu_value)`` (item name of a switch number).
- Errors: :class:`ParameterError` (unknown name, causality, type, range, item;
  also a ValueError), :class:`UnitError` (a ParameterError),
  :class:`FMUError` (status 'discard'|'error'|'fatal', function, messages, time;
  ``.message`` is the FMU's own text), all :class:`RoverFMUError`.

One Model per thread / per Dask worker. Sweeps and Monte Carlo on Dask:
:mod:`roverfmu.sweep`; animations: :mod:`roverfmu.animate`; run and sweep
reports: :mod:`roverfmu.report` (extras ``[sweep]`` and ``[viz]``).
"""
from __future__ import annotations

from .errors import FMUError, LogMessage, ParameterError, RoverFMUError, UnitError
from .model import Model
from .paths import fmu_dir, product_fmu
from .units import DisplayUnit
from .variables import Variable, read_variables

__all__ = [
    "DisplayUnit",
    "FMUError",
    "LogMessage",
    "Model",
    "ParameterError",
    "RoverFMUError",
    "UnitError",
    "Variable",
    "fmu_dir",
    "product_fmu",
    "read_variables",
]

__version__ = "0.1.0"
