"""Every exception class, raised by real bad input: the reader's fixtures (with the kind, row and column
fixtures/bad/README.md lists), the criterion's refusal fixtures, invalid parameters, missing files."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Optional

import numpy as np
import pytest

import vdamp
from conftest import ROOT


def reader_table() -> list[tuple[str, str, Optional[int], Optional[int]]]:
    """(file, kind, row, column) of the reader's table in fixtures/bad/README.md (read with defaults)."""
    rows = []
    for line in (ROOT / "fixtures/bad/README.md").read_text().splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) != 5 or cells[1] != "defaults" or not cells[0].startswith("`") or cells[2].startswith("reads"):
            continue
        kind = re.match(r"`(\w+)", cells[2])
        row = re.match(r"\d+", cells[3])
        column = re.match(r"\d+", cells[4])
        assert kind and row, line
        rows.append((cells[0].strip("`"), kind.group(1), int(row.group()), int(column.group()) if column else None))
    return rows


READER = reader_table()


def test_the_table_covers_the_reader_fixtures() -> None:
    assert len(READER) >= 25


@pytest.mark.parametrize(("name", "kind", "row", "column"), READER)
def test_reader_refusals_raise_log_format_error(name: str, kind: str, row: int, column: Optional[int]) -> None:
    path = f"fixtures/bad/{name}"
    with pytest.raises(vdamp.LogFormatError) as e:
        vdamp.read_log(path)
    err = e.value
    assert isinstance(err, vdamp.VdampError)
    assert (err.kind, err.row or 0, err.column, err.path) == (kind, row, column, path)
    assert str(err).startswith(f"{path}: ")
    if column is not None:
        assert err.column_name
    # check() refuses the same file, and raises the same on request.
    result = vdamp.check(path)
    assert result.verdict == "refused" and isinstance(result.error, vdamp.LogFormatError)
    with pytest.raises(vdamp.LogFormatError):
        vdamp.check(path, raise_on_refusal=True)


def test_no_wheelbase_is_a_log_format_error_unless_one_is_given() -> None:
    path = "fixtures/bad/no_wheelbase.csv"
    with pytest.raises(vdamp.LogFormatError) as e:
        vdamp.check(path, raise_on_refusal=True)
    assert e.value.kind == "NoWheelbase" and e.value.row is None
    assert vdamp.read_log(path).wheelbase_m is None


@pytest.mark.parametrize(
    ("name", "kind"),
    [
        ("truncated", "Truncated"),
        ("no_crossing", "NoCrossing"),
        ("only_one_axle", "OnlyOneAxle"),
        ("too_fast", "SpeedOutOfRange"),
        ("too_slow", "SpeedOutOfRange"),
        ("clipped_az", "Clipped"),
        ("flat_top_wy", "Clipped"),
        ("turned_about_z", "CrossingInRollAxis"),
        ("az_in_g", "AccelerometerAtRest"),
        ("z_down", "AccelerometerAtRest"),
        ("upside_down", "AccelerometerAtRest"),
        ("spike", "Spike"),
        ("gyro_in_deg_s", "NoisyApproach"),
    ],
)
def test_criterion_refusals_raise_refused_crossing(name: str, kind: str) -> None:
    path = f"fixtures/bad/{name}.csv"
    with pytest.raises(vdamp.RefusedCrossing) as e:
        vdamp.check(path, raise_on_refusal=True)
    assert (e.value.kind, e.value.path) == (kind, path)
    assert e.value.reason and str(e.value) == f"{path}: {e.value.reason}"
    result = vdamp.check(path)
    assert result.refused and result.reason == e.value.reason and isinstance(result.error, vdamp.RefusedCrossing)


def test_a_missing_file_raises_file_not_found() -> None:
    with pytest.raises(FileNotFoundError) as e:
        vdamp.read_log("fixtures/logs/absent.csv")
    assert e.value.filename == "fixtures/logs/absent.csv" and e.value.errno == 2
    assert str(e.value) == "[Errno 2] No such file or directory: 'fixtures/logs/absent.csv'"
    with pytest.raises(FileNotFoundError):
        vdamp.check("fixtures/logs/intact.csv", limits="fixtures/limits/absent.json")
    result = vdamp.check("fixtures/logs/absent.csv")
    assert result.refused and (result.reason or "").startswith("cannot read: ")


def test_invalid_parameters_raise_parameter_error(tmp_path: Path) -> None:
    cases = [
        (lambda: vdamp.simulate(speed_kmh=-1.0), "speed_kmh"),
        (lambda: vdamp.simulate(condition="worn"), "condition"),
        (lambda: vdamp.simulate(bump="square"), "bump"),
        (lambda: vdamp.simulate(step_ms=3.0), "step_s"),
        (lambda: vdamp.simulate(vehicle={**vdamp.example_vehicle(), "mass_kg": -5.0}), "mass_kg"),
        (lambda: vdamp.check("fixtures/logs/intact.csv", wheelbase_m=9.0), "wheelbase_m"),
        (lambda: vdamp.check("fixtures/logs/intact.csv", gyro_unit="rpm"), "gyro unit"),
        (lambda: vdamp.check("fixtures/logs/intact.csv", time_unit="h"), "time unit"),
        (lambda: vdamp.read_log("fixtures/logs/intact.csv", delimiter="."), "delimiter"),
        (lambda: vdamp.check("fixtures/logs/intact.csv", columns="wy"), "column mapping"),
        (lambda: vdamp.read_log("fixtures/logs/intact.csv", columns={"wy": "a", "wx": "a"}), "column mapping"),
        (lambda: vdamp.Evaluator(0.5), "wheelbase_m"),
        (lambda: vdamp.Evaluator(2.7, capacity=10), "capacity"),
        (lambda: vdamp.fleet(top=0), "top"),
        (lambda: vdamp.fleet(top=-1), "top"),
        (lambda: vdamp.esd([0.0, 1.0], n=-4), "n"),
        (lambda: vdamp.Evaluator(2.7, capacity=-1), "capacity"),
        (lambda: vdamp.validate("fixtures/validation", by="speed_kmh", bins=-2), "bins"),
        (lambda: vdamp.sweep(top=-3), "top"),
        (lambda: vdamp.sweep(top=1, threads=-1), "threads"),
        (lambda: vdamp.sweep(top=1, threads=100_000), "threads"),
        (lambda: vdamp.sweep(top=1, shard=(-1, 3)), "shard"),
        (lambda: vdamp.check("fixtures/logs/intact.csv", columns="az=wy"), "column mapping"),
        (lambda: vdamp.check("fixtures/logs/intact.csv", method="decay"), "method"),
    ]
    for call, name in cases:
        with pytest.raises(vdamp.ParameterError) as e:
            call()
        assert e.value.name == name, (name, str(e.value))
    without_name = [
        lambda: vdamp.check("fixtures/logs/intact.csv", limits={"front": 1.0}),
        lambda: vdamp.check("fixtures/logs/intact.csv", limits={"front": 1.0, "rear": -1.0}),
        lambda: vdamp.check("fixtures/logs/intact.csv", limits={"method": "decay", "front": 1.0, "rear": 1.0}),
        lambda: vdamp.check("fixtures/logs/intact.csv", limits={"method": "combined", "front": 1.0, "rear": 1.0}),
        lambda: vdamp.check("fixtures/logs/intact.csv", limits={"method": "paper_esd", "front": 1.0, "rear": 1.0, "x": 0}),
        lambda: vdamp.check(
            "fixtures/logs/intact.csv", limits={"method": "paper_esd", "front": 1.0, "rear": 1.0}, method="combined"
        ),
        lambda: vdamp.simulate(vehicle="{not json"),
        lambda: vdamp.simulate(condition="front_degraded", damper=[1, 1, 1, 1]),
        lambda: vdamp.simulate(damper=[1, 1, 1]),
        lambda: vdamp.simulate(bump=np.zeros((3, 3))),
        lambda: vdamp.check(42),  # type: ignore[call-overload]
        lambda: vdamp.read_log("fixtures/logs/intact.csv", columns=5),  # type: ignore[arg-type]
    ]
    for call in without_name:
        with pytest.raises(vdamp.ParameterError):
            call()


def test_a_bad_registry_raises_parameter_error_with_file_row_and_column(tmp_path: Path) -> None:
    lines = (ROOT / "fixtures/fleet/registry.csv").read_text().splitlines()[:3]
    lines[2] = lines[2].replace(" R1", " Q1", 1)
    path = tmp_path / "bad.csv"
    path.write_text("\n".join(lines))
    with pytest.raises(vdamp.ParameterError) as e:
        vdamp.fleet(path)
    assert str(e.value).startswith(f"{path}:3:11: ") and e.value.name == "tire_sizes"
    with pytest.raises(FileNotFoundError):
        vdamp.fleet(tmp_path / "absent.csv")


def test_the_tree() -> None:
    for cls in (vdamp.LogFormatError, vdamp.RefusedCrossing, vdamp.ParameterError):
        assert issubclass(cls, vdamp.VdampError) and cls.__module__ == "vdamp"
    assert issubclass(vdamp.VdampError, Exception)
    # Raised by hand, the attributes still exist.
    assert vdamp.LogFormatError("x").row is None and vdamp.RefusedCrossing("x").reason is None
