# The typed interface of the Rust module (crates/py), checked by `python -m mypy.stubtest vdamp._vdamp`.

import os
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any, Final, Literal, Optional, TypedDict, Union, final, overload

import numpy as np
from numpy.typing import ArrayLike, NDArray

_Path = Union[str, os.PathLike[str]]
_Limits = Union[Mapping[str, Any], str, os.PathLike[str], None]
_Columns = Union[str, Mapping[str, str], None]

__all__ = [
    "__version__",
    "VdampError",
    "LogFormatError",
    "RefusedCrossing",
    "ParameterError",
    "Log",
    "read_log",
    "AxleResult",
    "Instants",
    "CheckResult",
    "check",
    "same_car",
    "DEFAULT_LIMITS",
    "Evaluator",
    "esd",
    "simulate",
    "example_vehicle",
    "fleet",
    "SWEEP_CSV_HEADER",
    "sweep",
    "derive_limits",
    "validate",
    "sensitivity",
]

__version__: Final[str]
DEFAULT_LIMITS: Final[dict[str, Any]]

class VdampError(Exception): ...

class LogFormatError(VdampError):
    path: Optional[str]
    row: Optional[int]
    column: Optional[int]
    column_name: Optional[str]
    kind: Optional[str]

class RefusedCrossing(VdampError):
    path: Optional[str]
    reason: Optional[str]
    kind: Optional[str]

class ParameterError(VdampError):
    name: Optional[str]
    value: Any

@final
class Log:
    @property
    def t(self) -> NDArray[np.float64]: ...
    @property
    def ax(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def ay(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def az(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def wx(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def wy(self) -> NDArray[np.float64]: ...
    @property
    def wz(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def speed(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def channels(self) -> list[str]: ...
    @property
    def wheelbase_m(self) -> Optional[float]: ...
    @property
    def sample_rate_hz(self) -> Optional[float]: ...
    @property
    def vehicle(self) -> Optional[str]: ...
    @property
    def format(self) -> Optional[str]: ...
    @property
    def meta(self) -> dict[str, str]: ...
    @property
    def path(self) -> Optional[str]: ...
    def to_csv(self) -> str: ...
    @staticmethod
    def from_arrays(
        t: ArrayLike,
        ax: Optional[ArrayLike] = None,
        ay: Optional[ArrayLike] = None,
        az: Optional[ArrayLike] = None,
        wx: Optional[ArrayLike] = None,
        wy: Optional[ArrayLike] = None,
        wz: Optional[ArrayLike] = None,
        *,
        wheelbase_m: Optional[float] = None,
        vehicle: Optional[str] = None,
    ) -> Log: ...
    def __len__(self) -> int: ...

def read_log(
    path: _Path,
    *,
    columns: _Columns = None,
    gyro_unit: str = "rad/s",
    accel_unit: str = "m/s2",
    time_unit: str = "s",
    delimiter: str = ",",
) -> Log: ...

@final
class AxleResult:
    @property
    def k(self) -> float: ...
    @property
    def limit(self) -> float: ...
    @property
    def passed(self) -> bool: ...
    @property
    def excitation_esd_max(self) -> float: ...
    @property
    def excitation_peak_hz(self) -> float: ...
    @property
    def oscillation_esd_max(self) -> float: ...
    @property
    def oscillation_peak_hz(self) -> float: ...
    @property
    def pitch_decay(self) -> float: ...
    @property
    def heave_decay(self) -> float: ...
    @property
    def end_free_ratio(self) -> float: ...
    @property
    def end_late_ratio(self) -> float: ...
    @property
    def end_damping(self) -> float: ...
    @property
    def end_frequency_hz(self) -> float: ...
    @property
    def end_swing_ratios(self) -> list[float]: ...
    @property
    def end_drop_ratio(self) -> float: ...
    @property
    def end_rebound_ratio(self) -> float: ...
    @property
    def end_rebound_s(self) -> float: ...
    @property
    def roll_ratio(self) -> float: ...
    @property
    def roll_peak_rad_s(self) -> float: ...
    @property
    def roll_coupling(self) -> float: ...
    @property
    def roll_heave_coupling(self) -> float: ...
    @property
    def roll_climb_rad(self) -> float: ...
    @property
    def roll_climb_peak_rad_s(self) -> float: ...
    @property
    def score(self) -> Optional[float]: ...
    @property
    def damping_left(self) -> Optional[list[float]]: ...
    @property
    def left_worn_probability(self) -> Optional[float]: ...
    def to_dict(self) -> dict[str, Any]: ...

@final
class Instants:
    @property
    def front_axle_s(self) -> float: ...
    @property
    def rear_axle_s(self) -> float: ...
    @property
    def front_excitation(self) -> tuple[float, float]: ...
    @property
    def front_oscillation(self) -> tuple[float, float]: ...
    @property
    def rear_excitation(self) -> tuple[float, float]: ...
    @property
    def rear_oscillation(self) -> tuple[float, float]: ...
    @property
    def ranges(self) -> list[tuple[float, float]]: ...
    def to_dict(self) -> dict[str, Any]: ...

class _Corner(TypedDict):
    state: Literal["pass", "fail", "partner"]
    score: float
    threshold: float
    worn_probability: Optional[float]

@final
class CheckResult:
    @property
    def file(self) -> Optional[str]: ...
    @property
    def method(self) -> str: ...
    @property
    def verdict(self) -> str: ...
    @property
    def reason(self) -> Optional[str]: ...
    @property
    def warnings(self) -> list[str]: ...
    @property
    def error(self) -> Optional[BaseException]: ...
    @property
    def refused(self) -> bool: ...
    @property
    def passed(self) -> bool: ...
    @property
    def speed_kmh(self) -> Optional[float]: ...
    @property
    def front(self) -> Optional[AxleResult]: ...
    @property
    def rear(self) -> Optional[AxleResult]: ...
    @property
    def corners(self) -> Optional[dict[str, _Corner]]: ...
    @property
    def instants(self) -> Optional[Instants]: ...
    @property
    def gyro_bias_rad_s(self) -> Optional[float]: ...
    @property
    def noise_rad_s(self) -> Optional[float]: ...
    @property
    def floor_band_energies(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def t(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def pitch_rate(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def spectra(self) -> Optional[NDArray[np.float64]]: ...
    @property
    def frequencies(self) -> Optional[NDArray[np.float64]]: ...
    def to_dict(self) -> dict[str, Any]: ...
    def to_html(self) -> str: ...

def same_car(results: Sequence[CheckResult], *, limits: _Limits = None) -> dict[str, Any]: ...

@overload
def check(  # type: ignore[overload-overlap]  # a str is an Iterable too: the first overload wins
    logs: Union[_Path, Log],
    *,
    wheelbase_m: Optional[float] = None,
    limits: _Limits = None,
    method: Optional[str] = None,
    raise_on_refusal: bool = False,
    columns: _Columns = None,
    gyro_unit: str = "rad/s",
    accel_unit: str = "m/s2",
    time_unit: str = "s",
    delimiter: str = ",",
    box_side: str = "left",
    wheelbase: Optional[float] = None,
) -> CheckResult: ...
@overload
def check(
    logs: Iterable[Union[_Path, Log]],
    *,
    wheelbase_m: Optional[float] = None,
    limits: _Limits = None,
    method: Optional[str] = None,
    raise_on_refusal: bool = False,
    columns: _Columns = None,
    gyro_unit: str = "rad/s",
    accel_unit: str = "m/s2",
    time_unit: str = "s",
    delimiter: str = ",",
    box_side: str = "left",
    wheelbase: Optional[float] = None,
) -> list[CheckResult]: ...

@final
class Evaluator:
    def __new__(
        cls,
        wheelbase_m: float,
        *,
        limits: _Limits = None,
        method: Optional[str] = None,
        capacity: int = 1500,
        raise_on_refusal: bool = False,
        box_side: str = "left",
    ) -> Evaluator: ...
    def push(
        self, t: float, ax: float, ay: float, az: float, wx: float, wy: float, wz: float
    ) -> Optional[CheckResult]: ...
    def push_many(
        self, t: ArrayLike, ax: ArrayLike, ay: ArrayLike, az: ArrayLike, wx: ArrayLike, wy: ArrayLike, wz: ArrayLike
    ) -> Optional[CheckResult]: ...
    def finish(self) -> Optional[CheckResult]: ...
    def reset(self) -> None: ...
    @property
    def finished(self) -> bool: ...
    @property
    def method(self) -> str: ...
    @property
    def wheelbase_m(self) -> float: ...
    @property
    def capacity(self) -> int: ...
    def __len__(self) -> int: ...

def esd(x: ArrayLike, dt: float = 0.01, n: int = 512) -> NDArray[np.float64]: ...
def simulate(
    vehicle: Union[Mapping[str, Any], str, None] = None,
    condition: str = "intact",
    speed_kmh: float = 8.7,
    bump: Union[str, ArrayLike, None] = None,
    angle_deg: float = 90.0,
    seed: Optional[int] = None,
    *,
    damper: Optional[Sequence[float]] = None,
    bump_height_mm: float = 50.0,
    bump_length_mm: float = 500.0,
    bump_ramp_mm: float = 150.0,
    approach_s: float = 1.5,
    duration_s: Optional[float] = None,
    step_ms: float = 5.0,
) -> Log: ...
def example_vehicle() -> dict[str, Any]: ...
def fleet(registry: Optional[_Path] = None, top: int = 50) -> list[dict[str, Any]]: ...

SWEEP_CSV_HEADER: Final[str]

def sweep(
    options: Mapping[str, Any],
    shard: Optional[tuple[int, int]] = None,
    threads: Optional[int] = None,
    progress: Optional[Callable[[int, int], object]] = None,
) -> dict[str, Any]: ...
def derive_limits(options: Mapping[str, Any], columns: dict[str, Any]) -> str: ...
def validate(
    dir: _Path,
    *,
    labels: Optional[_Path] = None,
    limits: _Limits = None,
    method: Optional[str] = None,
    by: Optional[str] = None,
    bins: int = 5,
) -> tuple[dict[str, Any], str]: ...
def sensitivity(
    condition: Union[str, Sequence[str], None] = None,
    speed_kmh: float = 8.73,
    step: float = 0.1,
    *,
    vehicle: Union[Mapping[str, Any], str, None] = None,
) -> list[dict[str, Any]]: ...
