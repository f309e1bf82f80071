"""fleet records against `vdamp fleet --format json`."""

from __future__ import annotations

from pathlib import Path

import pytest

import vdamp
from conftest import run_cli


def test_records_equal_the_cli_json(cli: Path) -> None:
    report = run_cli(cli, "fleet", "--format", "json", "--top", "50")
    records = vdamp.fleet(top=50)
    assert isinstance(records, list) and len(records) == len(report["sets"]) == 50
    for record, s in zip(records, report["sets"]):
        expected = {"rank": s["rank"], **s["values"]}
        for key in ("track_rear_m", "tire_aspect_ratio", "front_axle", "rear_axle"):
            expected[key] = s[key]
        for key, value in s["estimated"].items():
            if isinstance(value, dict):
                expected.update({f"{key}_{level}": v for level, v in value.items()})
            else:
                expected[key] = value
        for key in ("vehicle_count", "model_count", "share", "cumulative_share"):
            expected[key] = s[key]
        assert record == expected


def test_top_and_registry() -> None:
    assert [r["rank"] for r in vdamp.fleet(top=3)] == [1, 2, 3]
    assert vdamp.fleet("fixtures/fleet/registry.csv", 5) == vdamp.fleet(top=5)


def test_to_pandas() -> None:
    pandas = pytest.importorskip("pandas")
    frame = vdamp.fleet(top=7).to_pandas()
    assert isinstance(frame, pandas.DataFrame) and frame.shape[0] == 7
    assert list(frame["rank"]) == list(range(1, 8)) and "damping_rear_ns_per_m_max" in frame.columns
