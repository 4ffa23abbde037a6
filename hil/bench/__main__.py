"""``make bench``: every benchmark of the project, each writing ``<name>.json`` in ``--out`` and
printing it.  ``python -m ringclimb.hil.bench [--only NAME ...] [--out DIR]``."""

from __future__ import annotations

import argparse
import importlib
import logging
import sys
from pathlib import Path

log = logging.getLogger(__name__)

# name -> module with a main(argv) that writes <out>/<name>.json and prints it
BENCHES = {
    "accuracy": "ringclimb.hil.bench.accuracy",
    "bus": "ringclimb.hil.bench.bus",
    "target": "ringclimb.hil.target.bench",
    "climb": "ringclimb.hil.bench.climb",
    "sim": "ringclimb.hil.bench.sim",
    "soak": "ringclimb.hil.campaign.soak",
    "hardening": "ringclimb.hil.bench.hardening",
    "campaign": "ringclimb.hil.bench.campaign",
}


# these take --out FILE; the others --out DIR
FILE_OUT = {"bus"}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ringclimb.hil.bench",
                                 description="run the project's benchmarks")
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    ap.add_argument("--only", nargs="*", choices=sorted(BENCHES), help="run just these")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    failed = []
    for name in args.only or list(BENCHES):
        print(f"== bench {name} ==", flush=True)
        try:
            mod = importlib.import_module(BENCHES[name])
        except ModuleNotFoundError as exc:
            print(f"bench {name}: not available ({exc})", file=sys.stderr)
            failed.append(name)
            continue
        out = args.out / f"{name}.json" if name in FILE_OUT else args.out
        rc = mod.main(["--out", str(out)])
        if rc:
            failed.append(name)
    if failed:
        print(f"benchmarks failed: {', '.join(failed)}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
