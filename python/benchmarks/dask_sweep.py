"""The sweep on all cores of this machine against the same sweep sharded over a Dask `LocalCluster` of worker
processes, side by side in one run: the same crossings, the same limits, the wall time of each.

Local: `vdamp.sweep(**options, threads=W)`, the crossings on W threads and the fit. Dask: `W` worker processes
of one thread each, `shards` shards of the sweep (`vdamp.sweep(..., shard=(i, shards), threads=1)`), gathered and
joined with `vdamp.concat`, which fits the limits on the joined rows (on the client, with all its cores). Both are checked equal (every column, the limits
file's text). Each side runs `--repeat` times in turn; the medians and their ratio are printed.

Run (from the repository root, with `pip install '.[dask]'`):

    python python/benchmarks/dask_sweep.py --top 20 --workers 2 --shards 8 --repeat 3
"""

from __future__ import annotations

import argparse
import statistics
import time
from typing import Any

import numpy as np
from distributed import Client, LocalCluster

import vdamp


def run_shard(options: dict[str, Any], i: int, n: int) -> vdamp.SweepResult:
    return vdamp.sweep(**options, shard=(i, n), threads=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--top", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--shards", type=int, default=8)
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    options: dict[str, Any] = {"top": args.top}
    local_s, dask_s = [], []
    with LocalCluster(
        n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None
    ) as cluster, Client(cluster) as client:
        client.submit(vdamp.fleet, top=1).result()  # the workers import vdamp before the clock starts
        for _ in range(args.repeat):
            start = time.perf_counter()
            whole = vdamp.sweep(**options, threads=args.workers)
            local_s.append(time.perf_counter() - start)
            start = time.perf_counter()
            parts = client.gather(client.map(run_shard, [options] * args.shards, range(args.shards), n=args.shards))
            joined = vdamp.concat(parts)  # the whole sweep's shards: concat derives the limits
            limits = joined.limits
            dask_s.append(time.perf_counter() - start)
            for name, column in whole.columns.items():
                np.testing.assert_array_equal(joined.columns[name], column, err_msg=name)
            assert limits == whole.limits, "the sharded sweep's limits differ"
    rows = len(next(iter(whole.columns.values())))
    local, dask = statistics.median(local_s), statistics.median(dask_s)
    print(f"{rows} crossings, top {args.top}, {args.workers} cores; {args.shards} shards on Dask")
    print(f"local sweep ({args.workers} threads): median {local:.2f} s of {[round(s, 2) for s in local_s]}")
    print(f"Dask LocalCluster ({args.workers} processes): median {dask:.2f} s of {[round(s, 2) for s in dask_s]}")
    print(f"Dask / local: {dask / local:.3f}")


if __name__ == "__main__":
    main()
