"""`vdamp.check` against the CLI's `vdamp check --format json`, field by field."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import vdamp
from conftest import ROOT, run_cli

LOGS = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "fixtures/logs").glob("*.csv"))
BAD = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "fixtures/bad").glob("*.csv"))


def assert_same(ours: Any, theirs: Any, where: str = "") -> None:
    """Equal JSON values: same keys, same strings and booleans, floats within 1e-12 (relative)."""
    if isinstance(theirs, dict):
        assert isinstance(ours, dict) and sorted(ours) == sorted(theirs), where
        for key in theirs:
            assert_same(ours[key], theirs[key], f"{where}.{key}")
    elif isinstance(theirs, list):
        assert isinstance(ours, list) and len(ours) == len(theirs), where
        for i, (a, b) in enumerate(zip(ours, theirs)):
            assert_same(a, b, f"{where}[{i}]")
    elif isinstance(theirs, float) and not isinstance(ours, bool):
        assert math.isclose(ours, theirs, rel_tol=1e-12, abs_tol=1e-300), f"{where}: {ours} != {theirs}"
    else:
        assert ours == theirs, f"{where}: {ours!r} != {theirs!r}"


def test_example_logs_equal_the_cli(cli: Path) -> None:
    report = run_cli(cli, "check", "--format", "json", *LOGS)
    ours = vdamp.check(LOGS)
    assert len(ours) == len(report["results"]) == 3
    for result, theirs in zip(ours, report["results"]):
        assert_same(result.to_dict(), theirs, theirs["file"])
    verdicts = {Path(r.file or "").stem: r.verdict for r in ours}
    assert verdicts == {"intact": "intact", "front_degraded": "front_degraded", "rear_degraded": "rear_degraded"}


def test_bad_logs_are_refused_with_the_cli_reasons(cli: Path) -> None:
    report = run_cli(cli, "check", "--format", "json", *BAD)
    ours = vdamp.check(BAD)
    for result, theirs in zip(ours, report["results"]):
        assert_same(result.to_dict(), theirs, theirs["file"])
    refused = [r for r in ours if r.refused]
    assert all(r.verdict == "refused" and r.reason and r.error is not None for r in refused)
    # Only the files that are valid logs to the reader with its default options are judged.
    assert {Path(r.file or "").name for r in ours if not r.refused} <= {"too_large.csv", "unknown_mapped_column.csv"}


@pytest.mark.parametrize("method", ["paper_esd", "combined"])
def test_methods_equal_the_cli(cli: Path, method: str) -> None:
    report = run_cli(cli, "check", "--format", "json", "--method", method, *LOGS)
    ours = vdamp.check(LOGS, method=method)
    assert report["method"] == method and all(r.method == method for r in ours)
    for result, theirs in zip(ours, report["results"]):
        assert_same(result.to_dict(), theirs, theirs["file"])


def test_options_equal_the_cli(cli: Path) -> None:
    path = "fixtures/logs/intact.csv"
    limits = {"method": "paper_esd", "front": 100.0, "rear": 5000.0}
    report = run_cli(cli, "check", "--format", "json", "--wheelbase", "2.7", "--limits", "fixtures/limits/default.json", path)
    assert_same(vdamp.check(path, wheelbase_m=2.7, limits="fixtures/limits/default.json").to_dict(), report["results"][0])
    assert vdamp.check(path).method == vdamp.DEFAULT_LIMITS["method"]
    strict = vdamp.check(path, limits=limits)
    assert strict.method == "paper_esd" and strict.front is not None and strict.front.score is None
    assert strict.front.limit == 100.0 and not strict.front.passed and strict.verdict == "front_degraded"


def test_the_built_in_service_calibration_equals_the_cli(cli: Path) -> None:
    logs = ["fixtures/corners/fl_degraded.csv", "fixtures/corners/rr_degraded.csv"]
    report = run_cli(cli, "check", "--format", "json", "--limits", "builtin:service", *logs)
    ours = vdamp.check(logs, limits="builtin:service")
    assert [r.verdict for r in ours] == ["front_degraded", "rear_degraded"]
    # The damping estimate: the worn axle well below an intact one's share, within its own 90 % range.
    front, rear = ours[0].front, ours[0].rear
    assert front is not None and rear is not None and front.damping_left is not None and rear.damping_left is not None
    low, estimate, high = front.damping_left
    assert low <= estimate <= high < rear.damping_left[0]
    assert [r.verdict for r in vdamp.check(logs)] == ["intact", "intact"]
    # The corners: the worn one named, its partner flagged, the other axle's corners passing.
    states = [{k: c["state"] for k, c in (r.corners or {}).items()} for r in ours]
    assert states == [
        {"fl": "fail", "fr": "partner", "rl": "pass", "rr": "pass"},
        {"fl": "pass", "fr": "pass", "rl": "partner", "rr": "fail"},
    ]
    assert front.left_worn_probability is not None and front.left_worn_probability > 0.5
    assert ours[0].corners is not None and ours[0].corners["fl"]["threshold"] == 0.0
    for result, theirs in zip(ours, report["results"]):
        assert_same(result.to_dict(), theirs, theirs["file"])
    with pytest.raises(vdamp.ParameterError, match="unknown built-in limits"):
        vdamp.check(logs[0], limits="builtin:nope")


def test_same_car_equals_the_cli(cli: Path) -> None:
    logs = ["fixtures/corners/fl_degraded.csv", "fixtures/logs/front_degraded.csv"]
    report = run_cli(cli, "check", "--format", "json", "--limits", "builtin:service", "--same-car", *logs)
    ours = vdamp.check(logs, limits="builtin:service")
    car = vdamp.same_car(ours, limits="builtin:service")
    assert_same(car, report["same_car"], "same_car")
    fronts = [r.front.score for r in ours if r.front is not None and r.front.score is not None]
    assert car["crossings"] == 2 and car["front"]["score"] == pytest.approx(sum(fronts) / 2)
    with pytest.raises(vdamp.ParameterError, match="two or more"):
        vdamp.same_car(ours[:1], limits="builtin:service")


def test_a_log_object_and_its_file_give_the_same_result() -> None:
    log = vdamp.read_log("fixtures/logs/front_degraded.csv")
    assert vdamp.check(log).to_dict() == vdamp.check("fixtures/logs/front_degraded.csv").to_dict()
    assert vdamp.check([log, log])[1].verdict == "front_degraded"


def test_result_attributes() -> None:
    result = vdamp.check("fixtures/logs/intact.csv")
    assert result.passed and not result.refused and result.reason is None and result.error is None
    assert result.front is not None and result.front.passed and result.front.k > 0.0
    assert result.instants is not None and result.instants.front_axle_s < result.instants.rear_axle_s
    assert result.speed_kmh is not None and 7.0 < result.speed_kmh < 10.0
    assert "intact" in repr(result)


def test_read_log_gives_numpy_arrays_and_metadata() -> None:
    log = vdamp.read_log("fixtures/logs/intact.csv")
    assert len(log) == 801 and log.t.shape == (801,) and log.wy.dtype.name == "float64"
    assert log.az is not None and abs(float(log.az[:50].mean()) - 9.81) < 0.1
    assert log.speed is None and log.wheelbase_m == 2.791 and log.sample_rate_hz == 100.0
    assert log.channels == ["ax", "ay", "az", "wx", "wy", "wz"]
    assert log.meta["condition"] == "intact" and log.path == "fixtures/logs/intact.csv"
    assert log.to_csv().splitlines()[0] == "# format: vdamp-log-1"


def test_other_loggers_time_units_and_delimiters() -> None:
    original = vdamp.read_log("fixtures/logs/front_degraded.csv")
    for path, options in [
        ("fixtures/foreign/time_ms.csv", {"time_unit": "ms"}),
        ("fixtures/foreign/time_us.csv", {"time_unit": "us"}),
        ("fixtures/foreign/semicolon.csv", {"delimiter": ";"}),
        ("fixtures/foreign/tab.tsv", {"delimiter": "tab"}),
    ]:
        log = vdamp.read_log(path, **options)
        assert np.array_equal(log.t, original.t) and np.array_equal(log.wy, original.wy), path
        assert vdamp.check(path, **options).to_dict()["front"] == vdamp.check(original).to_dict()["front"], path
    with pytest.raises(vdamp.LogFormatError) as e:
        vdamp.read_log("fixtures/foreign/semicolon.csv")
    assert e.value.kind == "WrongDelimiter" and e.value.row == 11
    with pytest.raises(vdamp.LogFormatError) as e:
        vdamp.read_log("fixtures/foreign/time_us.csv")
    assert e.value.kind == "RateOutOfRange" and e.value.column_name == "t"
    assert "--time-unit us" in str(e.value)


def test_other_loggers_through_a_column_mapping(tmp_path: Path) -> None:
    mapping = {"t": "time", "wy": "gyro_y", "az": "acc_z"}
    with pytest.raises(vdamp.LogFormatError) as e:
        vdamp.read_log("fixtures/bad/unknown_mapped_column.csv", columns=mapping)
    assert e.value.kind == "UnknownMappedColumn"
    text = Path("fixtures/logs/intact.csv").read_text().replace("t,ax,ay,az,wx,wy,wz", "time,ax,ay,acc_z,wx,gyro_y,wz")
    path = tmp_path / "mapped_intact.csv"
    path.write_text(text)
    a = vdamp.check(path, columns="t=time,wy=gyro_y,az=acc_z")
    b = vdamp.check(path, columns=mapping)
    assert a.verdict == b.verdict == "intact"


def test_a_box_on_the_right_judges_the_mirrored_car_like_the_car(tmp_path: Path) -> None:
    sim = vdamp.simulate(condition="rear_degraded", angle_deg=82.0, seed=4)
    assert sim.ay is not None and sim.az is not None and sim.wx is not None and sim.wz is not None
    # The log a mirrored car records: the lateral axis and the rates about x and z change sign.
    columns = [sim.t, sim.ax, -sim.ay, sim.az, -sim.wx, sim.wy, -sim.wz]
    rows = "\n".join(",".join(repr(float(v)) for v in row) for row in zip(*columns))
    path = tmp_path / "mirrored.csv"
    path.write_text(f"# wheelbase_m: {sim.wheelbase_m}\nt,ax,ay,az,wx,wy,wz\n{rows}\n")
    original = vdamp.check(sim).to_dict()
    mirrored = vdamp.check(path, box_side="right").to_dict()
    for record in (original, mirrored):
        record.pop("file")
    # The roll's sign is the side's: the mirror's signed roll values are the original's negated, all else the
    # same.
    signed = ("roll_peak_rad_s", "roll_coupling", "roll_heave_coupling", "roll_climb_rad", "roll_climb_peak_rad_s")
    for axle in ("front", "rear"):
        for name in signed:
            assert mirrored[axle].pop(name) == -original[axle].pop(name), name
    assert mirrored == original
    assert vdamp.check(path).to_dict()["rear"]["end_late_ratio"] != original["rear"]["end_late_ratio"]
    with pytest.raises(vdamp.ParameterError, match="box_side"):
        vdamp.check(path, box_side="middle")
    # The streaming evaluator takes the side too, and gives the batch numbers.
    mirror = vdamp.read_log(path)
    assert mirror.ax is not None and mirror.ay is not None and mirror.az is not None
    assert mirror.wx is not None and mirror.wz is not None
    evaluator = vdamp.Evaluator(wheelbase_m=sim.wheelbase_m or 2.791, box_side="right")
    streamed = evaluator.push_many(mirror.t, mirror.ax, mirror.ay, mirror.az, mirror.wx, mirror.wy, mirror.wz)
    assert streamed is not None
    assert streamed.rear is not None and original["rear"]["end_late_ratio"] == streamed.rear.end_late_ratio


def test_floor_band_energies_are_a_windows_by_bands_array() -> None:
    intact, rear_worn = vdamp.check(["fixtures/logs/intact.csv", "fixtures/logs/rear_degraded.csv"])
    assert intact.floor_band_energies is not None and rear_worn.floor_band_energies is not None
    assert intact.floor_band_energies.shape == (9, 6)
    assert intact.floor_band_energies.tolist() == intact.to_dict()["floor_band_energies"]
    # An oil-empty rear leaves the rear end swinging after its climb: the rear free window's 1-2 Hz band.
    assert rear_worn.floor_band_energies[3, 1] > intact.floor_band_energies[3, 1] + 1.0
    assert vdamp.check("fixtures/bad/truncated.csv").floor_band_energies is None


def test_the_module_is_the_stable_abi_build() -> None:
    import vdamp._vdamp

    # One wheel for CPython 3.9 and later (pyo3's abi3-py39): the module's file carries the abi3 tag.
    assert vdamp._vdamp.__file__ is not None and vdamp._vdamp.__file__.endswith(".abi3.so")


def test_a_log_from_arrays_is_judged_as_its_file() -> None:
    log = vdamp.read_log("fixtures/logs/front_degraded.csv")
    own = vdamp.Log.from_arrays(
        log.t, log.ax, log.ay, log.az, log.wx, log.wy, log.wz, wheelbase_m=log.wheelbase_m, vehicle="mine"
    )
    assert len(own) == len(log) and own.channels == log.channels and own.vehicle == "mine"
    assert np.array_equal(own.az, log.az) and np.array_equal(own.t, log.t)
    assert vdamp.check(own).to_dict()["front"] == vdamp.check(log).to_dict()["front"]
    # Channels left out are absent, as in a file without them: no az, the paper's K alone, with a warning.
    pitch_only = vdamp.Log.from_arrays(log.t, wy=log.wy, wheelbase_m=2.791)
    assert pitch_only.channels == ["wy"] and pitch_only.az is None
    assert any("no az" in w for w in vdamp.check(pitch_only).warnings)
    # Another rate is resampled to 100 Hz by the reader's rules.
    t200 = np.arange(0.0, 8.0, 0.005)
    wy200 = np.interp(t200, log.t, log.wy)
    resampled = vdamp.Log.from_arrays(t200, wy=wy200, wheelbase_m=2.791)
    assert resampled.sample_rate_hz == 100.0 and abs(len(resampled) - 800) <= 1


def test_a_log_from_arrays_names_the_sample_the_reader_refuses() -> None:
    log = vdamp.read_log("fixtures/logs/intact.csv")
    az = np.array(log.az)
    az[17] = np.nan
    with pytest.raises(vdamp.LogFormatError) as caught:
        vdamp.Log.from_arrays(log.t, log.ax, log.ay, az, log.wx, log.wy, log.wz, wheelbase_m=2.791)
    assert caught.value.row == 17 and caught.value.column_name == "az"
    assert str(caught.value).startswith("sample 17 of `az`: ")
    t = np.array(log.t)
    t[40] = t[39]
    with pytest.raises(vdamp.LogFormatError) as caught:
        vdamp.Log.from_arrays(t, wy=log.wy)
    assert caught.value.row == 40
    with pytest.raises(vdamp.ParameterError, match="`az` has 3 values"):
        vdamp.Log.from_arrays(log.t, az=[9.8, 9.8, 9.8], wy=log.wy)
    with pytest.raises(vdamp.ParameterError, match="`wy` is required"):
        vdamp.Log.from_arrays(log.t, az=log.az)


def test_wheelbase_is_the_deprecated_name_of_wheelbase_m() -> None:
    with pytest.warns(DeprecationWarning, match="wheelbase_m"):
        old = vdamp.check("fixtures/logs/intact.csv", wheelbase=2.7)
    assert old.to_dict() == vdamp.check("fixtures/logs/intact.csv", wheelbase_m=2.7).to_dict()
    with pytest.raises(vdamp.ParameterError, match="give `wheelbase_m` only"):
        vdamp.check("fixtures/logs/intact.csv", wheelbase=2.7, wheelbase_m=2.7)
