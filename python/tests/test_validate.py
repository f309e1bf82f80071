"""vdamp.validate against `vdamp validate --format json`, and its errors."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

import vdamp
from conftest import ROOT, run_cli


def test_fixture_set_equals_the_cli_json(cli: Path) -> None:
    result = vdamp.validate("fixtures/validation")
    report = run_cli(cli, "validate", "fixtures/validation", "--format", "json")
    assert result.to_dict() == report
    assert (result.logs, result.judged, result.refused) == (report["logs"], report["judged"], report["refused"])
    assert result.confusion == report["confusion"] and result.schema == "vdamp-validate-1"
    assert "accuracy (verdict = truth, of judged logs)" in result.to_text()
    # Every rate carries its exact 95 % interval (Clopper-Pearson): for all hits, the closed form 0.025^(1/n).
    rate = result.axles["front"]["specificity"]
    low, high = rate["interval_95"]
    assert low <= rate["rate"] <= high <= 1.0
    if rate["hits"] == rate["total"]:
        assert abs(low - 0.025 ** (1 / rate["total"])) < 1e-12 and high == 1.0


def test_breakdown_by_a_labels_column_equals_the_cli_json(cli: Path) -> None:
    result = vdamp.validate("fixtures/validation", by="speed_kmh", bins=2)
    report = run_cli(cli, "validate", "fixtures/validation", "--format", "json", "--by", "speed_kmh", "--bins", "2")
    assert result.to_dict() == report
    assert result.by is not None and [g["label"] for g in result.by["groups"]] == ["7.079–7.247", "7.947–10.814"]
    assert sum(g["judged"] for g in result.by["groups"]) == result.judged
    assert "by speed_kmh (bins of equal counts, judged logs):" in result.to_text()
    assert vdamp.validate("fixtures/validation").by is None
    with pytest.raises(vdamp.LogFormatError) as info:
        vdamp.validate("fixtures/validation", by="colour")
    assert (info.value.row, info.value.column) == (1, 1) and "no `colour` column" in str(info.value)
    with pytest.raises(vdamp.ParameterError) as bad:
        vdamp.validate("fixtures/validation", by="speed_kmh", bins=0)
    assert bad.value.name == "bins"


def test_random_set_and_options_equal_the_cli_json(cli: Path, tmp_path: Path) -> None:
    done = subprocess.run(
        [str(cli), "--quiet", "simulate", "--random", "8", "--seed", "7", "--out", str(tmp_path)],
        cwd=ROOT,
        capture_output=True,
    )
    assert done.returncode == 0, done.stderr
    for method in ("paper_esd", "combined"):
        result = vdamp.validate(tmp_path, method=method, limits="fixtures/limits/default.json")
        report = run_cli(
            cli, "validate", str(tmp_path), "--method", method, "--limits", "fixtures/limits/default.json",
            "--format", "json",
        )
        assert result.to_dict() == report and result.logs == 8


def test_bad_labels_raise_log_format_error(tmp_path: Path) -> None:
    (tmp_path / "labels.csv").write_text("file,condition\na.csv,broken\n")
    with pytest.raises(vdamp.LogFormatError) as info:
        vdamp.validate(tmp_path)
    assert (info.value.row, info.value.column, info.value.kind) == (2, 2, "Labels")
    assert str(info.value).startswith(f"{tmp_path / 'labels.csv'}:2:2: unknown condition")
    (tmp_path / "labels.csv").write_text("file,condition\nmissing.csv,intact\n")
    with pytest.raises(vdamp.LogFormatError) as info:
        vdamp.validate(tmp_path)
    assert (info.value.row, info.value.column, info.value.kind) == (2, 1, "MissingLog")
    with pytest.raises(FileNotFoundError):
        vdamp.validate(tmp_path / "nowhere")
    with pytest.raises(vdamp.ParameterError):
        vdamp.validate("fixtures/validation", method="best")
