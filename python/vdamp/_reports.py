"""The Python views of the record lists (fleet, sensitivity) and of the validation report."""

from __future__ import annotations

import copy
import importlib
import os
from collections.abc import Mapping, Sequence
from typing import Any, Optional, Union

from vdamp import _vdamp


class Records(list[dict[str, Any]]):
    """A list of flat records (one dict each) with a pandas view."""

    def to_pandas(self) -> Any:
        """The records as a ``pandas.DataFrame`` (pandas is not a dependency of vdamp: install it yourself)."""
        try:
            pandas = importlib.import_module("pandas")
        except ImportError as e:
            raise ImportError(f"{type(self).__name__}.to_pandas() needs pandas: pip install pandas") from e
        return pandas.DataFrame.from_records(list(self))


class FleetSets(Records):
    """The top parameter sets of a fleet: a list of flat records, one dict per set, most common first."""


class SensitivityRecords(Records):
    """The elementary effects: one flat record per condition and parameter, in the order of
    ``vdamp sensitivity --format json`` (``condition``, ``parameter``, ``unit``, ``note``, ``base_value``,
    ``error``, and ``base_<metric>``, ``low_<metric>``, ``high_<metric>``, ``effect_<metric>`` per metric,
    ``None`` where a perturbed crossing failed)."""


class ValidationResult:
    """The report of ``vdamp validate --format json`` (schema ``vdamp-validate-1``): counts as attributes,
    the whole document from :meth:`to_dict`, the text report from :meth:`to_text`."""

    schema: str
    method: str
    limits_source: str
    labels: str
    logs: int
    judged: int
    refused: int
    confusion: list[dict[str, Any]]
    axles: dict[str, Any]
    accuracy: dict[str, Any]
    refusals: dict[str, Any]
    results: list[dict[str, Any]]
    by: Optional[dict[str, Any]]

    def __init__(self, report: Mapping[str, Any], text: str) -> None:
        self._report = dict(report)
        self._text = text
        self.by = None
        for key, value in self._report.items():
            setattr(self, key, value)

    def to_dict(self) -> dict[str, Any]:
        """The JSON document of ``vdamp validate --format json`` (a copy)."""
        return copy.deepcopy(self._report)

    def to_text(self) -> str:
        """The text report of ``vdamp validate`` after its header lines."""
        return self._text

    def __repr__(self) -> str:
        return (
            f"<ValidationResult: {self.logs} logs, {self.judged} judged, {self.refused} refused, "
            f"accuracy {self.accuracy['hits']}/{self.accuracy['total']}>"
        )


def fleet(registry: Union[str, os.PathLike[str], None] = None, top: int = 50) -> FleetSets:
    """The ``top`` most common parameter sets of a vehicle registry (default: the shipped German-fleet
    approximation) with their estimated figures; the columns of ``vdamp fleet --format csv``."""
    return FleetSets(_vdamp.fleet(registry, top))


def sensitivity(
    condition: Union[str, Sequence[str]] = "intact",
    speed_kmh: float = 8.73,
    step: float = 0.1,
    *,
    vehicle: Union[Mapping[str, Any], str, None] = None,
) -> SensitivityRecords:
    """The paper's elementary effect analysis as ``vdamp sensitivity``: each parameter of the vehicle (default:
    the example Passat) ± ``step`` (relative), its elastic effect on the four ESD maxima and K per axle, for
    each damper ``condition``."""
    return SensitivityRecords(_vdamp.sensitivity(condition, speed_kmh, step, vehicle=vehicle))


def validate(
    dir: Union[str, os.PathLike[str]],
    *,
    labels: Union[str, os.PathLike[str], None] = None,
    limits: Union[Mapping[str, Any], str, os.PathLike[str], None] = None,
    method: Optional[str] = None,
    by: Optional[str] = None,
    bins: int = 5,
) -> ValidationResult:
    """Judges every log of a labelled set (``dir/labels.csv`` unless ``labels``) through the check path and
    compares the verdicts with the truth, as ``vdamp validate``; ``by`` (``--by``) also groups the judged logs
    by a labels column (numbers into ``bins`` bins of equal counts, names one group each), as ``.by``."""
    report, text = _vdamp.validate(dir, labels=labels, limits=limits, method=method, by=by, bins=bins)
    return ValidationResult(report, text)
