"""vdamp tells from one slow drive over a speed bump whether a car's shock absorbers are worn.

The engine is Rust (``vdamp._vdamp``); this package re-exports it and adds the fleet records' pandas
view, the sweep's result (``vdamp.sweep``: numpy columns, CSV, shards) and the plots (``vdamp.plot``, needs the ``plot`` extra: ``pip install vdamp[plot]``).
"""

from __future__ import annotations

import importlib
import os
from types import ModuleType
from typing import Any, Union

from vdamp._vdamp import (
    DEFAULT_LIMITS,
    AxleResult,
    CheckResult,
    Evaluator,
    Instants,
    Log,
    LogFormatError,
    ParameterError,
    SWEEP_CSV_HEADER,
    RefusedCrossing,
    VdampError,
    __version__,
    check,
    esd,
    example_vehicle,
    read_log,
    simulate,
)
from vdamp._vdamp import fleet as _fleet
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
    "simulate",
    "SweepResult",
    "concat",
    "derive_limits",
    "sweep",
]


class FleetSets(list[dict[str, Any]]):
    """The top parameter sets of a fleet: a list of flat records, one dict per set, most common first."""

    def to_pandas(self) -> Any:
        """The records as a ``pandas.DataFrame`` (pandas is not a dependency of vdamp: install it yourself)."""
        try:
            pandas = importlib.import_module("pandas")
        except ImportError as e:
            raise ImportError("FleetSets.to_pandas() needs pandas: pip install pandas") from e
        return pandas.DataFrame.from_records(list(self))


def fleet(registry: Union[str, os.PathLike[str], None] = None, top: int = 50) -> FleetSets:
    """The ``top`` most common parameter sets of a vehicle registry (default: the shipped German-fleet
    approximation) with their estimated figures; the columns of ``vdamp fleet --format csv``."""
    return FleetSets(_fleet(registry, top))


def __getattr__(name: str) -> ModuleType:
    # ``vdamp.plot`` on first use, so that ``import vdamp`` does not import matplotlib.
    if name == "plot":
        return importlib.import_module("vdamp.plot")
    raise AttributeError(f"module 'vdamp' has no attribute {name!r}")
