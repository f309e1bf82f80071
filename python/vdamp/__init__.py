"""vdamp tells from one slow drive over a speed bump whether a car's shock absorbers are worn.

The engine is Rust (``vdamp._vdamp``); this package re-exports it and adds the pandas view of the record
lists (fleet, sensitivity), the sweep's result (``vdamp.sweep``: numpy columns, CSV, shards), the validation
report and the plots (``vdamp.plot``, needs the ``plot`` extra: ``pip install vdamp[plot]``).
"""

from __future__ import annotations

import importlib
from types import ModuleType

from vdamp._vdamp import (
    DEFAULT_LIMITS,
    AxleResult,
    CheckResult,
    Evaluator,
    Instants,
    Log,
    LogFormatError,
    SWEEP_CSV_HEADER,
    ParameterError,
    RefusedCrossing,
    VdampError,
    __version__,
    check,
    esd,
    example_vehicle,
    read_log,
    same_car,
    simulate,
)
from vdamp._reports import (
    FleetSets,
    Records,
    SensitivityRecords,
    ValidationResult,
    fleet,
    sensitivity,
    validate,
)
from vdamp._sweep import SweepResult, concat, derive_limits, sweep

__all__ = [
    "DEFAULT_LIMITS",
    "AxleResult",
    "CheckResult",
    "Evaluator",
    "FleetSets",
    "Instants",
    "Log",
    "LogFormatError",
    "ParameterError",
    "RefusedCrossing",
    "SWEEP_CSV_HEADER",
    "VdampError",
    "__version__",
    "check",
    "esd",
    "example_vehicle",
    "fleet",
    "read_log",
    "same_car",
    "simulate",
    "Records",
    "SensitivityRecords",
    "SweepResult",
    "ValidationResult",
    "concat",
    "derive_limits",
    "sensitivity",
    "sweep",
    "validate",
]


def __getattr__(name: str) -> ModuleType:
    # ``vdamp.plot`` on first use, so that ``import vdamp`` does not import matplotlib.
    if name == "plot":
        return importlib.import_module("vdamp.plot")
    raise AttributeError(f"module 'vdamp' has no attribute {name!r}")
