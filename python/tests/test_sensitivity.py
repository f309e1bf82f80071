"""vdamp.sensitivity against `vdamp sensitivity --format json`."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

import vdamp
from conftest import run_cli


def flatten(report: dict[str, Any]) -> list[dict[str, Any]]:
    records = []
    for study in report["conditions"]:
        for p in study["parameters"]:
            record = {
                "condition": study["condition"],
                "parameter": p["name"],
                "unit": p["unit"],
                "note": p["note"],
                "base_value": p["base_value"],
                "error": p["error"],
            }
            sides = {"base": study["base"], "low": p["low"], "high": p["high"], "effect": p["effect"]}
            for side, values in sides.items():
                for metric in report["metrics"]:
                    record[f"{side}_{metric['name']}"] = None if values is None else values[metric["name"]]
            records.append(record)
    return records


def test_records_equal_the_cli_json(cli: Path) -> None:
    report = run_cli(cli, "sensitivity", "--format", "json", "--condition", "intact,rear_degraded", "--speed-kmh", "8")
    records = vdamp.sensitivity(["intact", "rear_degraded"], speed_kmh=8.0)
    assert len(records) == 2 * 46
    assert records == flatten(report)


def test_options_and_errors() -> None:
    with pytest.raises(vdamp.ParameterError) as info:
        vdamp.sensitivity(step=0.0)
    assert info.value.name == "step"
    with pytest.raises(vdamp.ParameterError) as info:
        vdamp.sensitivity("leaking")
    assert info.value.name == "condition"
    pandas = pytest.importorskip("pandas")
    frame = vdamp.sensitivity(step=0.05).to_pandas()
    assert isinstance(frame, pandas.DataFrame) and frame.shape[0] == 46 and "effect_k_front" in frame.columns
