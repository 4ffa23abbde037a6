"""``ringclimb soak``: the safety soak (:mod:`hil.sim.soak`) as a campaign.

``ringclimb soak [SPEC.toml] [--runs N] [--seed S] [--out DIR] [--workers N | --dask ADDRESS]
[--resume]``: the runs are drawn in order from one RNG (:func:`hil.sim.soak.draw`) and handed
to the workers as they free up, so each run's record is the same however and wherever it runs.
Prints the soak's figures as JSON (:func:`hil.sim.soak.soak_totals`); with ``--out``, the
folder is a campaign folder (:mod:`hil.campaign.campaign`: records, the scenario files of the
worst runs, a summary by structure and by fault kind) with ``soak.json``, and ``--resume``
goes on with it.

A spec file sets what the flags set (the flags win)::

    [soak]
    description = "the safety case: 20,000 randomised climbs"
    runs = 20000
    seed = 1
    budget_s = 600.0

Exit code 0 when no run fell, collided or broke an invariant and at least 99 % of the runs
reached their target or stopped safely; 1 otherwise; 2 for bad arguments or files.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import sys
import time
import tomllib
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ringclimb.hil.campaign.campaign import Campaign, run_campaign
from ringclimb.hil.campaign.command import add_execution_arguments, make_executor
from ringclimb.hil.campaign.execute import CampaignError, Executor, Job, LocalExecutor
from ringclimb.hil.campaign.runs import SIMULATE, RunPayload
from ringclimb.hil.campaign.store import Record, json_field
from ringclimb.hil.campaign.summary import summarize, write_summary
from ringclimb.hil.sim.scenario import Scenario
from ringclimb.hil.sim.soak import classify, draw, soak_totals
from ringclimb.host import cliargs

log = logging.getLogger(__name__)

DEFAULT_RUNS = 20
DEFAULT_SEED = 1
DEFAULT_BUDGET_S = 300.0
SPEC_KEYS = ("description", "runs", "seed", "budget_s")
INPUTS = ("name", "scenario", "seed", "noise_mm", "height_mm", "fault_kinds")
BENCH_RUNS = 200


@dataclass(frozen=True)
class SoakSpec:
    runs: int = DEFAULT_RUNS
    seed: int = DEFAULT_SEED
    budget_s: float = DEFAULT_BUDGET_S
    description: str = ""


def load_soak_spec(path: Path) -> SoakSpec:
    """A soak spec file (module docstring); CampaignError naming the table, key and reason."""
    if not path.exists():
        raise CampaignError(f"{path}: no such soak spec")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise CampaignError(f"{path}: not valid TOML: {exc}") from None
    for key in data:
        if key != "soak":
            raise CampaignError(f"{path}: unknown table [{key}]; a soak spec has [soak] only")
    table = data.get("soak")
    if not isinstance(table, dict):
        raise CampaignError(f"{path}: missing table [soak] (runs, seed, budget_s)")
    for key in table:
        if key not in SPEC_KEYS:
            raise CampaignError(f"{path}: [soak] unknown key {key!r}; allowed keys: "
                                + ", ".join(SPEC_KEYS))
    spec = SoakSpec()
    for key, lo in (("runs", 1), ("seed", 0)):
        v = table.get(key, getattr(spec, key))
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise CampaignError(f"{path}: [soak] {key} must be an integer ≥ {lo}, got {v!r}")
    budget = table.get("budget_s", spec.budget_s)
    if isinstance(budget, bool) or not isinstance(budget, int | float) or not budget > 0:
        raise CampaignError(f"{path}: [soak] budget_s must be a number > 0 (seconds per run), "
                            f"got {budget!r}")
    desc = table.get("description", "")
    if not isinstance(desc, str):
        raise CampaignError(f"{path}: [soak] description must be a string")
    return SoakSpec(runs=table.get("runs", spec.runs), seed=table.get("seed", spec.seed),
                    budget_s=float(budget), description=desc)


def base_name(sc: Scenario) -> str:
    return sc.name.rsplit("-soak", 1)[0]


class SoakCampaign(Campaign):
    kind = "soak"
    axes = ("scenario", "fault_kind")
    sim_flags = "--auto-resume"

    def __init__(self, runs: int, seed: int, budget_s: float = DEFAULT_BUDGET_S) -> None:
        self.runs, self.seed, self.budget_s = runs, seed, budget_s

    @property
    def total(self) -> int:
        return self.runs

    def definition(self) -> dict[str, Any]:
        return {"runs": self.runs, "seed": self.seed}

    @staticmethod
    def inputs(sc: Scenario) -> dict[str, Any]:
        return {"name": sc.name, "scenario": base_name(sc), "seed": sc.seed,
                "noise_mm": sc.sensors.noise_mm, "height_mm": sc.target_height_mm,
                "fault_kinds": ",".join(f.kind for f in sc.faults),
                "faults": [dataclasses.asdict(f) for f in sc.faults]}

    def jobs(self, skip: set[int], colocate: bool) -> Iterator[Job]:
        for k, sc in enumerate(draw(self.runs, self.seed)):
            if k not in skip:
                yield Job(k, SIMULATE, RunPayload(sc, auto_resume=True, colocate=colocate),
                          self.budget_s, self.inputs(sc))

    def judge(self, inputs: dict[str, Any], report: dict[str, Any]) -> dict[str, Any]:
        outcome = classify(report, inputs["height_mm"])
        return {"ok": outcome != "unrecovered", "outcome": outcome}

    def axis_values(self, record: Record, axis: str) -> list[Any]:
        if axis == "fault_kind":
            return str(record.get("fault_kinds") or "").split(",")
        return [record.get(axis)]


def totals_of(records: list[Record]) -> dict[str, Any]:
    """The soak's figures (:func:`hil.sim.soak.soak_totals`) from a campaign's records."""
    judged = []
    for r in records:
        if r["status"] != "ok":
            continue
        judged.append((str(r["outcome"]), {
            "faults_injected": json_field(r, "faults_injected") or [],
            "falls": int(r["falls"]), "collisions": int(r["collisions"]),
            "invariant_violations": json_field(r, "invariant_violations") or []}))
    return soak_totals(judged, errors=sum(1 for r in records if r["status"] == "error"))


def soak_campaign(runs: int, seed: int, executor: Executor, out: Path | None = None,
                  resume: bool = False, progress: bool = True,
                  budget_s: float = DEFAULT_BUDGET_S) -> tuple[dict[str, Any], list[Record]]:
    """The soak on ``executor``: its figures (with ``wall_time_s``) and every run's record."""
    c = SoakCampaign(runs, seed, budget_s)
    t0 = time.perf_counter()
    records = run_campaign(c, lambda: executor, out, resume, progress)
    totals = totals_of(records)
    totals["wall_time_s"] = round(time.perf_counter() - t0, 1)
    if out is not None:
        write_summary(summarize(c, records, out, INPUTS), out,
                      f"soak: {runs} runs, seed {seed}")
    return totals, records


def _safe(totals: dict[str, Any]) -> bool:
    return totals["falls"] == totals["collisions"] == totals["invariant_violations"] == 0


def run(args: argparse.Namespace) -> int:
    try:
        spec = load_soak_spec(Path(args.spec)) if args.spec else SoakSpec()
        runs = args.runs if args.runs is not None else spec.runs
        seed = args.seed if args.seed is not None else spec.seed
        budget = args.budget if args.budget is not None else spec.budget_s
        if runs < 1:
            raise CampaignError("--runs must be at least 1")
        out = Path(args.out) if args.out else None
        c = SoakCampaign(runs, seed, budget)
        t0 = time.perf_counter()
        records = run_campaign(c, lambda: make_executor(args, out), out, args.resume,
                               progress=not args.quiet)
    except CampaignError as exc:
        print(f"ringclimb soak: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        where = f" in {args.out}; go on with --resume" if args.out else ""
        print(f"ringclimb soak: stopped{where}", file=sys.stderr)
        return 130
    totals = totals_of(records)
    totals["wall_time_s"] = round(time.perf_counter() - t0, 1)
    text = json.dumps(totals, indent=2)
    print(text)
    if out is not None:
        (out / "soak.json").write_text(text + "\n")
        write_summary(summarize(c, records, out, INPUTS), out,
                      f"soak: {runs} runs, seed {seed}")
        print(f"summary: {out / 'summary.md'}", file=sys.stderr)
    return 0 if _safe(totals) and totals["ok_share"] >= 0.99 else 1


def register(sub: Any) -> None:
    p = sub.add_parser("soak", help="randomised climbs with random faults: the safety soak",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", nargs="?", default=None, metavar="SPEC.toml",
                   help="a soak spec ([soak] runs, seed, budget_s), e.g. "
                   "hil/campaigns/soak-20k.toml")
    p.add_argument("--runs", type=cliargs.positive_int("runs"), default=None,
                   help=f"number of runs (default {DEFAULT_RUNS})")
    p.add_argument("--seed", type=cliargs.non_negative_int("seed"), default=None,
                   help=f"seed of the draw (default {DEFAULT_SEED})")
    p.add_argument("--out", type=cliargs.writable_dir, default=None, metavar="DIR",
                   help="the campaign's folder: records, summary, soak.json")
    add_execution_arguments(p)
    p.set_defaults(func=run)


def main(argv: list[str] | None = None) -> int:
    """``python -m ringclimb.hil.campaign.soak [--runs N] [--seed S] [--out DIR]`` (``make
    bench``: N = 200, sequential): writes ``DIR/soak.json`` only."""
    ap = argparse.ArgumentParser(prog="python -m ringclimb.hil.campaign.soak")
    ap.add_argument("--runs", type=int, default=BENCH_RUNS)
    ap.add_argument("--seed", type=int, default=DEFAULT_SEED)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    args = ap.parse_args(argv)
    try:
        totals, _ = soak_campaign(args.runs, args.seed, LocalExecutor(args.workers),
                                  progress=False)
    except CampaignError as exc:
        print(f"soak: {exc}", file=sys.stderr)
        return 2
    text = json.dumps(totals, indent=2)
    print(text)
    args.out.mkdir(parents=True, exist_ok=True)
    (args.out / "soak.json").write_text(text + "\n")
    return 0 if _safe(totals) and totals["ok_share"] >= 0.99 else 1


if __name__ == "__main__":
    logging.basicConfig(level=logging.WARNING)
    sys.exit(main(sys.argv[1:]))
