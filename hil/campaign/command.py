"""What ``ringclimb soak`` and ``ringclimb sweep`` share on the command line: where the runs go
(``--workers N``, ``--dask ADDRESS``), ``--resume``, ``--budget``, ``--quiet``."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ringclimb.hil.campaign.campaign import HOSTS_LOG
from ringclimb.hil.campaign.execute import CampaignError, Executor, LocalExecutor
from ringclimb.hil.sim.simulation import firmware_path


def positive_int(text: str) -> int:
    try:
        v = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, not {text!r}") from None
    if v < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, not {v}")
    return v


def positive_float(text: str) -> float:
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, not {text!r}") from None
    if not v > 0:
        raise argparse.ArgumentTypeError(f"must be more than 0, not {text}")
    return v


def add_execution_arguments(p: argparse.ArgumentParser) -> None:
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", type=positive_int, default=1, metavar="N",
                       help="run N runs at a time on this machine, each a whole HIL pipeline "
                       "in a process of its own (default 1)")
    where.add_argument("--dask", default=None, metavar="ADDRESS",
                       help="run the runs as tasks of the Dask scheduler at ADDRESS "
                       "(tcp://HOST:8786); needs ringclimb[campaign] and the firmware on "
                       "every worker")
    p.add_argument("--resume", action="store_true",
                   help="go on with the campaign in --out: skip the runs recorded there "
                   "(a run recorded as an error is run again)")
    p.add_argument("--budget", type=positive_float, default=None, metavar="S",
                   help="wall-clock seconds a run may take before it counts as hung "
                   "(it is tried once more, then recorded as an error)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")


def make_executor(args: argparse.Namespace, out: Path | None) -> Executor:
    """The executor the arguments ask for (CampaignError: why there is none)."""
    if args.dask is not None:
        from ringclimb.hil.campaign.cluster import DaskExecutor

        return DaskExecutor(args.dask)
    fw = firmware_path()
    if not (fw.is_file() and os.access(fw, os.X_OK)):
        raise CampaignError(f"{fw} not found: run `make firmware` first (or set RINGCLIMB_FW)")
    return LocalExecutor(args.workers, log_path=out / HOSTS_LOG if out is not None else None)
