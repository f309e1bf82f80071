"""The fleet sweep of ``vdamp sweep`` as Python objects: :func:`sweep`, its :class:`SweepResult`, and the
joining of shards (:func:`concat`) and deriving of limits from joined rows (:func:`derive_limits`).

A ``SweepResult`` is plain data (numpy arrays, a str, dicts), so it pickles: shards can be computed in other
processes or on other machines (e.g. with Dask) and joined where the limits are wanted.
"""

from __future__ import annotations

import importlib
import json
import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, Optional, Union

import numpy as np
from numpy.typing import NDArray

from vdamp import _vdamp

class SweepResult:
    """The crossings of a sweep, or of one shard of it (``start``..``stop`` of ``total``).

    ``columns`` maps every column of ``crossings.csv`` to a numpy array (int64 ``index``, ``set_rank`` and ``draw``,
    str for the text columns, float64 otherwise with NaN for an empty cell); ``result["front_k"]`` is
    ``result.columns["front_k"]``. ``limits`` is the dict of ``limits.json`` for a whole sweep, ``None`` for
    a shard. ``options`` are the sweep's options (without shard, threads and progress).
    """

    columns: dict[str, NDArray[Any]]
    limits: Optional[dict[str, Any]]
    options: dict[str, Any]
    total: int
    start: int
    stop: int
    registry: str

    def __init__(
        self,
        options: Mapping[str, Any],
        columns: Mapping[str, Any],
        csv: str,
        limits: Optional[dict[str, Any]],
        total: int,
        start: int,
        stop: int,
        registry: str,
    ) -> None:
        self.options = dict(options)
        self.columns = {name: np.asarray(values) for name, values in columns.items()}
        for name in ("front_axle", "rear_axle", "level", "case", "status", "reason"):
            self.columns[name] = np.asarray(columns[name], dtype=str)
        self._csv = csv
        self.limits = limits
        self.total, self.start, self.stop = total, start, stop
        self.registry = registry

    def __len__(self) -> int:
        return self.stop - self.start

    def __getitem__(self, name: str) -> NDArray[Any]:
        return self.columns[name]

    def __repr__(self) -> str:
        part = "" if self.whole else f" (crossings {self.start}..{self.stop} of {self.total})"
        return f"<SweepResult: {len(self)} crossings{part}>"

    @property
    def whole(self) -> bool:
        """Whether the rows are the whole sweep (so that limits can be derived from them)."""
        return self.start == 0 and self.stop == self.total

    def to_csv(self, path: Union[str, os.PathLike[str]]) -> None:
        """Writes ``crossings.csv`` exactly as ``vdamp sweep`` (or ``--shard``) writes it."""
        with open(path, "w", encoding="utf-8", newline="") as f:
            f.write(_vdamp.SWEEP_CSV_HEADER + "\n")
            f.write(self._csv)

    def to_pandas(self) -> Any:
        """The rows as a ``pandas.DataFrame`` (pandas is not a dependency of vdamp: install it yourself)."""
        try:
            pandas = importlib.import_module("pandas")
        except ImportError as e:
            raise ImportError("SweepResult.to_pandas() needs pandas: pip install pandas") from e
        return pandas.DataFrame(self.columns)

    def derive_limits(self) -> dict[str, Any]:
        """The limits (the dict of ``limits.json``) derived from the rows, which must be the whole sweep (e.g.
        its shards joined with :func:`concat`): the same as the whole sweep's ``limits``."""
        return derive_limits(self)

    @staticmethod
    def concat(parts: Iterable[SweepResult]) -> SweepResult:
        """See :func:`concat`."""
        return concat(parts)


def sweep(
    registry: Union[str, os.PathLike[str], None] = None,
    top: int = 200,
    levels: Sequence[str] = ("minimum", "average", "maximum"),
    speeds_kmh: Sequence[float] = (6.0, 8.73, 11.0),
    angles_deg: Sequence[float] = (80.0, 85.0, 90.0),
    friction_factors: Sequence[float] = (1.0,),
    partial: Sequence[float] = (),
    single: bool = False,
    both: bool = True,
    bump: str = "circular",
    noise_seed: Optional[int] = 1,
    conditions_seed: Optional[int] = 1,
    shard: Optional[tuple[int, int]] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], object]] = None,
    *,
    bump_height_mm: float = 50.0,
    bump_length_mm: float = 500.0,
    bump_ramp_mm: float = 150.0,
    draws: Optional[int] = None,
    false_fail_weight: int = 30,
    method: str = "combined",
) -> SweepResult:
    """Simulates the ``top`` most common parameter sets of a registry (default: the shipped one) intact and with
    worn dampers and judges every crossing: the rows and limits of ``vdamp sweep`` with the same options
    (``noise_seed`` and ``conditions_seed`` as ``--seed``, ``noise_seed=None`` as ``--ideal-box``,
    ``conditions_seed=None`` as ``--nominal-conditions``, which the ``bump*`` arguments need; ``both=False`` as ``--no-both``; ``shard=(i, n)`` as ``--shard i/n``; ``draws`` as ``--draws``, by default 3 under the stations' conditions and 1 with ``conditions_seed=None``; ``false_fail_weight`` as ``--false-fail-weight``; ``method="paper_esd"`` as ``--method paper_esd``, limits of the paper's method alone without the combined method's fit). Runs on ``threads`` threads
    (default: all cores) without the GIL; ``progress(done, total)`` is called now and then."""
    options: dict[str, Any] = {
        "registry": None if registry is None else os.fspath(registry),
        "top": top,
        "levels": [str(level) for level in ([levels] if isinstance(levels, str) else levels)],
        "speeds_kmh": [float(v) for v in speeds_kmh],
        "angles_deg": [float(v) for v in angles_deg],
        "friction_factors": [float(v) for v in friction_factors],
        "partial": [float(v) for v in partial],
        "single": bool(single),
        "both": bool(both),
        "bump": bump,
        "bump_height_mm": float(bump_height_mm),
        "bump_length_mm": float(bump_length_mm),
        "bump_ramp_mm": float(bump_ramp_mm),
        "noise_seed": noise_seed,
        "envelope_seed": conditions_seed,
        "draws": None if draws is None else int(draws),
        "false_fail_weight": int(false_fail_weight),
        "method": method,
    }
    raw = _vdamp.sweep(options, shard, threads, progress)
    limits = None if raw["limits"] is None else json.loads(raw["limits"])
    return SweepResult(
        options, raw["columns"], raw["csv"], limits, raw["total"], raw["start"], raw["stop"], raw["registry"]
    )


def concat(parts: Iterable[SweepResult]) -> SweepResult:
    """Joins shards of one sweep, in order, into one result; when they make up the whole sweep its limits are
    derived from the joined rows (equal to the whole sweep's)."""
    parts = list(parts)
    if not parts:
        raise _vdamp.ParameterError("concat needs at least one SweepResult")
    first = parts[0]
    for previous, part in zip(parts, parts[1:]):
        if part.options != first.options or part.total != first.total:
            raise _vdamp.ParameterError("concat: the parts come from different sweeps")
        if part.start != previous.stop:
            raise _vdamp.ParameterError(
                f"concat: crossings {previous.start}..{previous.stop} are followed by {part.start}..{part.stop}"
            )
    columns = {name: np.concatenate([p.columns[name] for p in parts]) for name in first.columns}
    joined = SweepResult(
        first.options,
        columns,
        "".join(p._csv for p in parts),
        None,
        first.total,
        first.start,
        parts[-1].stop,
        first.registry,
    )
    if joined.whole:
        joined.limits = derive_limits(joined)
    return joined


def derive_limits(result: SweepResult) -> dict[str, Any]:
    """The limits (the dict of ``limits.json``) derived from the rows of a whole sweep."""
    if not result.whole:
        raise _vdamp.ParameterError(
            f"limits need the whole sweep: these are crossings {result.start}..{result.stop} of {result.total}"
        )
    text = _vdamp.derive_limits(result.options, dict(result.columns))
    limits: dict[str, Any] = json.loads(text)
    return limits
