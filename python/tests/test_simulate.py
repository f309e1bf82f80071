"""simulate → check round trips, and simulate as `vdamp simulate` does."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import vdamp
from conftest import ROOT


# The method is not accurate enough yet (README, "Accuracy"):
# known misses are marked strictly, so that a fix shows up as an unexpected pass.
# Crossings the default method is known to misjudge (strict xfail): none at present.
KNOWN_MISSES: dict[tuple[int, str], str] = {}
CASES = [
    pytest.param(seed, condition, marks=[pytest.mark.xfail(strict=True, reason=KNOWN_MISSES[(seed, condition)])])
    if (seed, condition) in KNOWN_MISSES
    else pytest.param(seed, condition)
    for seed in [None, 1, 2]
    for condition in ["intact", "front_degraded", "rear_degraded", "both_degraded"]
]


@pytest.mark.parametrize(("seed", "condition"), CASES)
def test_simulated_crossings_get_their_verdict(seed: int | None, condition: str) -> None:
    log = vdamp.simulate(condition=condition, seed=seed)
    assert log.meta["condition"] == condition
    assert vdamp.check(log).verdict == condition


def test_the_example_log_is_what_simulate_makes() -> None:
    # fixtures/logs/front_degraded.csv was made by `vdamp simulate --noise --seed 2 --condition front_degraded`.
    log = vdamp.simulate(condition="front_degraded", seed=2)
    assert log.to_csv() == (ROOT / "fixtures/logs/front_degraded.csv").read_text()


def test_simulated_log_arrays() -> None:
    log = vdamp.simulate()
    assert log.path is None and log.wheelbase_m == 2.791 and log.meta["sensor"] == "ideal"
    np.testing.assert_allclose(np.diff(log.t), 0.01, atol=1e-9)
    assert log.az is not None and abs(float(log.az[0]) - 9.81) < 0.05
    assert float(np.abs(log.wy[:100]).max()) < 1e-6
    truth = float(log.meta["truth_front_axle_at_bump_s"])
    result = vdamp.check(log)
    assert result.instants is not None and abs(result.instants.front_axle_s - truth) < 0.03


def test_vehicle_as_dict_or_json_and_other_bumps() -> None:
    vehicle = vdamp.example_vehicle()
    assert vehicle["wheelbase_m"] == 2.791
    assert vdamp.simulate(vehicle=vehicle).to_csv() == vdamp.simulate().to_csv()
    heavier = {**vehicle, "name": "heavier", "mass_kg": vehicle["mass_kg"] + 100.0}
    log = vdamp.simulate(vehicle=json.dumps(heavier), speed_kmh=8.0, angle_deg=85.0)
    assert log.vehicle == "heavier" and log.meta["angle_deg"] == "85"
    assert not np.array_equal(log.wy, vdamp.simulate(speed_kmh=8.0, angle_deg=85.0).wy)
    assert not vdamp.check(log).refused
    table = [(0.0, 0.0), (0.2, 0.05), (0.3, 0.05), (0.5, 0.0)]
    for bump in ("trapezoid", "cosine", table, np.array(table)):
        assert vdamp.check(vdamp.simulate(bump=bump)).verdict == "intact"
    partial = vdamp.simulate(damper=[0.0, 1.0, 1.0, 1.0], duration_s=9.0)
    assert partial.meta["condition"] == "damper 0,1,1,1" and len(partial) == 901


def test_simulate_runs_in_threads() -> None:
    from concurrent.futures import ThreadPoolExecutor

    with ThreadPoolExecutor(2) as pool:
        logs = list(pool.map(lambda seed: vdamp.simulate(seed=seed), [5, 6, 7, 8]))
    assert [log.meta["sensor"] for log in logs] == [f"envelope seed {s}" for s in (5, 6, 7, 8)]
