"""Shards of a sweep on a Dask cluster join to the single-process sweep: the same rows and limits."""

from __future__ import annotations

import numpy as np
from distributed import Client, LocalCluster

import vdamp

# 4 sets x 3 draws x 3 levels x 4 cases x 2 speeds, square on = 288 crossings.
OPTIONS = {"top": 4, "speeds_kmh": (7.0, 9.5), "angles_deg": (90.0,)}


def run_shard(i: int, n: int) -> vdamp.SweepResult:
    return vdamp.sweep(**OPTIONS, shard=(i, n), threads=1)


def test_shards_on_a_local_cluster_equal_the_whole_sweep() -> None:
    # Threads, not processes: quick to start and reliable in CI; a SweepResult pickles (test_sweep.py) for
    # clusters of processes or machines.
    with LocalCluster(
        n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None
    ) as cluster, Client(cluster) as client:
        futures = client.map(run_shard, range(3), n=3)
        parts = client.gather(futures)
    assert [p.start for p in parts] == [0, 96, 192] and all(p.limits is None for p in parts)
    joined = vdamp.concat(parts)
    whole = vdamp.sweep(**OPTIONS)
    assert list(joined.columns) == list(whole.columns)
    for name, column in whole.columns.items():
        np.testing.assert_array_equal(joined.columns[name], column, err_msg=name)
    assert whole.limits is not None
    assert joined.limits == whole.limits == joined.derive_limits()
