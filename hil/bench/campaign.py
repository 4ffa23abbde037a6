"""Campaign throughput: the same soak runs one after the other, on two local workers and on a
two-worker Dask cluster on this machine (``distributed.LocalCluster``, processes, 127.0.0.1).

``python -m ringclimb.hil.bench.campaign [--runs N] [--seed S] [--out DIR]`` writes and prints
``campaign.json``: ``runs_per_min_sequential``, ``runs_per_min_workers2``, ``runs_per_min_dask``,
``scaling_ratio`` (two workers against one), ``dask_scaling_ratio``, each way's wall time (from
starting its workers to the last record; the Dask cluster's own start is
``dask_cluster_start_s``), and ``records_identical``: whether every run's record (but how it
executed) is the same all three ways.  The load average at the start says how busy the machine
was: the figures are of a shared 2-CPU machine.
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from ringclimb.hil.campaign.campaign import run_campaign, without_execution
from ringclimb.hil.campaign.execute import Executor, LocalExecutor
from ringclimb.hil.campaign.soak import SoakCampaign
from ringclimb.hil.campaign.store import Record

log = logging.getLogger(__name__)

RUNS = 10
SEED = 1


def _timed(c: SoakCampaign, factory: Callable[[], Executor]) -> tuple[float, list[Record]]:
    t0 = time.perf_counter()
    records = run_campaign(c, factory, progress=False)
    return time.perf_counter() - t0, records


def campaign_figures(runs: int, seed: int) -> dict[str, Any]:
    from distributed import LocalCluster

    from ringclimb.hil.campaign.cluster import DaskExecutor

    c = SoakCampaign(runs, seed)
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    wall: dict[str, float] = {}
    records: dict[str, list[Record]] = {}
    wall["sequential"], records["sequential"] = _timed(c, lambda: LocalExecutor(1))
    log.info("campaign bench: sequential %.1f s", wall["sequential"])
    wall["workers2"], records["workers2"] = _timed(c, lambda: LocalExecutor(2))
    log.info("campaign bench: 2 workers %.1f s", wall["workers2"])
    t0 = time.perf_counter()
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None,
                      scheduler_kwargs={"dashboard_address": "127.0.0.1:0"}) as cluster:
        cluster_s = time.perf_counter() - t0
        wall["dask"], records["dask"] = _timed(c, lambda: DaskExecutor(cluster.scheduler_address))
    log.info("campaign bench: dask %.1f s", wall["dask"])
    per_min = {k: 60.0 * runs / v for k, v in wall.items()}
    base = [without_execution(r) for r in records["sequential"]]
    identical = all([without_execution(r) for r in rs] == base for rs in records.values())
    errors = sum(1 for rs in records.values() for r in rs if r["status"] == "error")
    return {
        "runs": runs,
        "seed": seed,
        "runs_per_min_sequential": round(per_min["sequential"], 2),
        "runs_per_min_workers2": round(per_min["workers2"], 2),
        "runs_per_min_dask": round(per_min["dask"], 2),
        "scaling_ratio": round(per_min["workers2"] / per_min["sequential"], 3),
        "dask_scaling_ratio": round(per_min["dask"] / per_min["sequential"], 3),
        "wall_s_sequential": round(wall["sequential"], 2),
        "wall_s_workers2": round(wall["workers2"], 2),
        "wall_s_dask": round(wall["dask"], 2),
        "dask_cluster_start_s": round(cluster_s, 2),
        "records_identical": identical,
        "errors": errors,
        "cpus": len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
        "load_average_at_start": None if load is None else round(load, 2),
    }


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ringclimb.hil.bench.campaign",
                                 description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=RUNS, help=f"soak runs (default {RUNS})")
    ap.add_argument("--seed", type=int, default=SEED, help=f"the soak's seed (default {SEED})")
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    args = ap.parse_args(argv)
    logging.getLogger("distributed").setLevel(logging.WARNING)  # the cluster's start and stop
    try:
        figures = campaign_figures(args.runs, args.seed)
    except ImportError as exc:
        print(f"bench campaign: {exc}: pip install 'ringclimb[campaign]'", file=sys.stderr)
        return 2
    text = json.dumps(figures, indent=2)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "campaign.json").write_text(text + "\n")
    return 0 if figures["records_identical"] and not figures["errors"] else 1


if __name__ == "__main__":
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    sys.exit(main())
