"""vdamp.sweep against `vdamp sweep`: the same rows (bytes of crossings.csv, values of every column) and the
same limits.json; shards join to the whole and give its limits."""

from __future__ import annotations

import csv
import json
import math
import pickle
import subprocess
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import vdamp
from conftest import ROOT

# 4 sets x 2 angles x 2 draws x 3 levels x (3 + 3 partial + both + 4 single cases) x 2 speeds = 1056 crossings.
OPTIONS: dict[str, Any] = {
    "top": 4, "speeds_kmh": (7.0, 9.5), "angles_deg": (85.0, 90.0), "partial": (0.5,), "single": True, "draws": 2
}
CLI_ARGS = [
    "--top", "4", "--speeds-kmh", "7,9.5", "--angles-deg", "85,90", "--partial", "0.5", "--single", "--draws", "2"
]


def cli_sweep(cli: Path, out: Path, *args: str) -> Path:
    done = subprocess.run(
        [str(cli), "--quiet", "sweep", "--out", str(out), *args], cwd=ROOT, capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    return out


@pytest.fixture(scope="module")
def whole() -> vdamp.SweepResult:
    return vdamp.sweep(**OPTIONS)


def assert_same_rows(a: vdamp.SweepResult, b: vdamp.SweepResult) -> None:
    assert list(a.columns) == list(b.columns)
    for name in a.columns:
        np.testing.assert_array_equal(a.columns[name], b.columns[name], err_msg=name)
        assert a.columns[name].dtype == b.columns[name].dtype, name


def test_rows_and_limits_equal_the_cli(cli: Path, whole: vdamp.SweepResult, tmp_path: Path) -> None:
    out = cli_sweep(cli, tmp_path / "cli", *CLI_ARGS)
    whole.to_csv(tmp_path / "py.csv")
    assert (tmp_path / "py.csv").read_bytes() == (out / "crossings.csv").read_bytes()
    assert whole.limits == json.loads((out / "limits.json").read_text())
    with open(out / "crossings.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == len(whole) == whole.total == 1056
    assert list(rows[0]) == vdamp.SWEEP_CSV_HEADER.split(",") == list(whole.columns)
    for name, column in whole.columns.items():
        for cell, value in zip((r[name] for r in rows), column.tolist()):
            if column.dtype.kind in "iU":
                assert str(value) == cell, name
            elif cell == "":
                assert math.isnan(value), name
            else:
                assert value == float(cell), name  # float-exact: the CSV holds shortest round-trip text


def test_shards_join_to_the_whole_and_its_limits(cli: Path, whole: vdamp.SweepResult, tmp_path: Path) -> None:
    shards = [vdamp.sweep(**OPTIONS, shard=(i, 3), threads=1) for i in range(3)]
    assert [s.limits for s in shards] == [None, None, None]
    assert [len(s) for s in shards] == [352, 352, 352] and shards[1].start == 352
    joined = vdamp.concat(shards)
    assert_same_rows(joined, whole)
    assert joined.limits == whole.limits == joined.derive_limits() == vdamp.derive_limits(joined)
    cli_sweep(cli, tmp_path / "shard", *CLI_ARGS, "--shard", "1/3")
    shards[1].to_csv(tmp_path / "shard.csv")
    assert (tmp_path / "shard.csv").read_bytes() == (tmp_path / "shard" / "crossings.csv").read_bytes()
    with pytest.raises(vdamp.ParameterError, match="whole sweep"):
        shards[0].derive_limits()
    with pytest.raises(vdamp.ParameterError, match="followed by"):
        vdamp.SweepResult.concat([shards[0], shards[2]])


def test_pickles_threads_progress_and_pandas(whole: vdamp.SweepResult) -> None:
    assert_same_rows(pickle.loads(pickle.dumps(whole)), whole)
    calls: list[tuple[int, int]] = []
    part = vdamp.sweep(**OPTIONS, shard=(0, 2), threads=2, progress=lambda done, total: calls.append((done, total)))
    assert calls and calls[-1] == (528, 528) and all(a[0] < b[0] for a, b in zip(calls, calls[1:]))
    np.testing.assert_array_equal(part["front_k"], whole["front_k"][:528])  # NaN for refused rows
    pandas = pytest.importorskip("pandas")
    frame = whole.to_pandas()
    assert isinstance(frame, pandas.DataFrame) and frame.shape == (1056, len(vdamp.SWEEP_CSV_HEADER.split(",")))
    assert set(frame["case"]) >= {"intact", "front_50pct", "rr_oil_empty"}


def test_a_paper_esd_sweep_has_the_papers_limits_and_no_model(cli: Path, tmp_path: Path) -> None:
    small: dict[str, Any] = {
        "top": 3, "speeds_kmh": (8.73,), "angles_deg": (90.0,), "both": False, "noise_seed": None, "conditions_seed": None
    }
    paper = vdamp.sweep(**small, method="paper_esd")
    combined = vdamp.sweep(**small)
    assert paper.limits is not None and combined.limits is not None
    assert paper.limits["method"] == "paper_esd" and "combined" not in paper.limits
    assert "combined_rear" not in paper.limits["selection"]
    assert (paper.limits["front"], paper.limits["rear"]) == (combined.limits["front"], combined.limits["rear"])
    args = ["--top", "3", "--speeds-kmh", "8.73", "--angles-deg", "90", "--no-both", "--ideal-box"]
    out = cli_sweep(cli, tmp_path / "cli", *args, "--nominal-conditions", "--method", "paper_esd")
    assert paper.limits == json.loads((out / "limits.json").read_text())
    assert paper.derive_limits() == paper.limits
    judged = vdamp.check(ROOT / "fixtures/logs/front_degraded.csv", limits=paper.limits)
    assert judged.method == "paper_esd" and judged.front.score is None
    with pytest.raises(vdamp.ParameterError, match="paper_esd"):
        vdamp.check(ROOT / "fixtures/logs/intact.csv", limits=paper.limits, method="combined")


def test_bad_options_raise_parameter_error() -> None:
    for kwargs, name in [
        ({"top": 0}, "top"),
        ({"shard": (3, 3)}, "shard"),
        ({"levels": ("huge",)}, "levels"),
        ({"bump": "square"}, "bump"),
        ({"method": "neural"}, "method"),
    ]:
        with pytest.raises(vdamp.ParameterError) as info:
            vdamp.sweep(**{"top": 1, **kwargs})
        assert info.value.name == name, kwargs
    with pytest.raises(vdamp.ParameterError, match="partial"):
        vdamp.sweep(top=1, partial=(1.5,))
    with pytest.raises(vdamp.ParameterError, match="false_fail_weight"):
        vdamp.sweep(top=1, false_fail_weight=0)
    with pytest.raises(vdamp.ParameterError, match="speed"):
        vdamp.sweep(top=1, speeds_kmh=(-3.0,))
    # A bump of one's own replaces the stations' bumps only under nominal conditions.
    with pytest.raises(vdamp.ParameterError, match="nominal conditions") as info:
        vdamp.sweep(top=1, bump="cosine")
    assert info.value.name == "bump"
    cosine = vdamp.sweep(top=1, bump="cosine", conditions_seed=None, speeds_kmh=(8.73,), angles_deg=(90.0,))
    assert len(cosine) == 3 * 4

    def interrupt(done: int, total: int) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        vdamp.sweep(top=2, progress=interrupt)
