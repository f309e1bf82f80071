"""The streaming Evaluator gives the batch check's numbers."""

from __future__ import annotations

from pathlib import Path
from typing import Optional

import pytest

import vdamp
from conftest import ROOT

LOGS = sorted(ROOT.glob("fixtures/logs/*.csv"))


def channels(log: vdamp.Log) -> list:  # type: ignore[type-arg]
    columns = [log.t, log.ax, log.ay, log.az, log.wx, log.wy, log.wz]
    assert all(c is not None for c in columns)
    return columns


def without_file(result: vdamp.CheckResult) -> dict:  # type: ignore[type-arg]
    d = result.to_dict()
    del d["file"]
    return d


@pytest.mark.parametrize("path", LOGS, ids=lambda p: p.stem)
def test_streaming_one_sample_at_a_time_equals_batch(path: object) -> None:
    log = vdamp.read_log(str(path))
    assert log.wheelbase_m is not None
    evaluator = vdamp.Evaluator(log.wheelbase_m)
    results: list[vdamp.CheckResult] = []
    for sample in zip(*channels(log)):
        r = evaluator.push(*(float(v) for v in sample))
        if r is not None:
            results.append(r)
    assert len(results) == 1 and evaluator.finished
    assert without_file(results[0]) == without_file(vdamp.check(log))
    assert results[0].spectra is not None and results[0].file is None


@pytest.mark.parametrize("method", ["paper_esd", "combined"])
@pytest.mark.parametrize("path", LOGS, ids=lambda p: p.stem)
def test_push_many_equals_batch_and_reset_starts_over(path: object, method: str) -> None:
    log = vdamp.read_log(str(path))
    assert log.wheelbase_m is not None
    evaluator = vdamp.Evaluator(log.wheelbase_m, capacity=2000, method=method)
    assert evaluator.method == method
    batch = without_file(vdamp.check(log, method=method))
    first: Optional[vdamp.CheckResult] = evaluator.push_many(*channels(log))
    assert first is not None and without_file(first) == batch
    assert evaluator.push_many(*channels(log)) is None  # finished: further samples are ignored
    evaluator.reset()
    assert len(evaluator) == 0 and not evaluator.finished
    again = evaluator.push_many(*channels(log))
    assert again is not None and without_file(again) == batch


def test_streaming_refusal_returns_or_raises() -> None:
    log = vdamp.read_log("fixtures/bad/too_fast.csv")
    assert log.wheelbase_m is not None
    result = vdamp.Evaluator(log.wheelbase_m).push_many(*channels(log))
    assert result is not None and result.refused and isinstance(result.error, vdamp.RefusedCrossing)
    with pytest.raises(vdamp.RefusedCrossing) as e:
        vdamp.Evaluator(log.wheelbase_m, raise_on_refusal=True).push_many(*channels(log))
    assert e.value.kind == "SpeedOutOfRange"


def test_a_pushed_sample_that_breaks_the_readers_rules_is_refused() -> None:
    log = vdamp.read_log("fixtures/logs/rear_degraded.csv")
    assert log.wheelbase_m is not None
    columns = [c.copy() for c in channels(log)]
    columns[5][400] = float("nan")  # one wy sample after the rear arrival
    with pytest.raises(vdamp.RefusedCrossing) as e:
        vdamp.Evaluator(log.wheelbase_m, raise_on_refusal=True).push_many(*columns)
    assert e.value.kind == "BadSample" and "sample 400" in str(e.value) and "`wy`" in str(e.value)
    in_ms = [c.copy() for c in channels(log)]
    in_ms[0] = in_ms[0] * 1000.0
    result = vdamp.Evaluator(log.wheelbase_m).push_many(*in_ms)
    assert result is not None and result.refused and "gap" in (result.reason or "")


def test_push_many_checks_lengths() -> None:
    with pytest.raises(vdamp.ParameterError):
        vdamp.Evaluator(2.791).push_many([0.0, 0.01], [0.0], [0.0], [0.0], [0.0], [0.0], [0.0])


def test_finish_judges_a_stream_that_ends_inside_the_rear_range_as_check_does(tmp_path: Path) -> None:
    log = vdamp.read_log("fixtures/logs/intact.csv")
    whole = vdamp.check(log)
    assert whole.instants is not None and log.wheelbase_m is not None
    start, end = whole.instants.rear_oscillation
    last_t = start + 0.9 * (end - start)
    # The same log ending at 90 % of its rear range, as a file for check and as a stream.
    lines = log.to_csv().splitlines()
    body = [line for line in lines if line[:1].isdigit()]
    head = [line for line in lines if not line[:1].isdigit()]
    path = tmp_path / "cut.csv"
    path.write_text("\n".join(head + [row for row in body if float(row.split(",")[0]) <= last_t]) + "\n")
    cut = vdamp.read_log(str(path))
    batch = vdamp.check(cut)
    assert any("rear oscillation range" in w for w in batch.warnings)
    evaluator = vdamp.Evaluator(log.wheelbase_m)
    assert evaluator.push_many(*channels(cut)) is None and not evaluator.finished
    finished = evaluator.finish()
    assert finished is not None and evaluator.finished
    assert without_file(finished) == without_file(batch)
    assert evaluator.finish() is None
