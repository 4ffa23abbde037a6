"""``ringclimb sweep SPEC.toml --out DIR``: runs over scenarios × seeds × parameter values.

The spec (:mod:`hil.campaign.spec`) names the scenarios, the seeds and the values of sensor,
structure, control and node parameters; the runs are their cross product, or a sample of it.
Each run's record (its inputs and its ``report.json`` fields) goes to ``DIR/records.parquet``
as the runs finish (:mod:`hil.campaign.campaign`); at the end ``DIR/summary.md`` (printed) and
``summary.json`` give, per value of each parameter, the pass share, the worst centring error,
the falls, collisions and invariant violations, and list the worst runs by their inputs with the
command that runs each alone (``ringclimb sim DIR/runs/run-NNNNN.toml``).

A run passes when its scenario's expectations hold (``report.json``'s ``result``).  Exit code 0
when every run was recorded without an error, 1 when some were errors, 2 for a bad spec or
arguments.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from ringclimb.hil.campaign.campaign import Campaign, run_campaign
from ringclimb.hil.campaign.command import add_execution_arguments, make_executor
from ringclimb.hil.campaign.execute import CampaignError, Executor, Job
from ringclimb.hil.campaign.runs import SIMULATE, RunPayload
from ringclimb.hil.campaign.spec import SpecError, SweepSpec, load_spec
from ringclimb.hil.campaign.store import Record, RecordStore
from ringclimb.hil.campaign.summary import summarize, write_summary
from ringclimb.hil.sim.scenario import ScenarioError
from ringclimb.host import cliargs

log = logging.getLogger(__name__)


class SweepCampaign(Campaign):
    kind = "sweep"

    def __init__(self, spec: SweepSpec, budget_s: float | None = None) -> None:
        self.spec = spec
        self.budget_s = spec.budget_s if budget_s is None else budget_s
        self.axes = ("scenario", *(a.column for a in spec.axes))
        self.sim_flags = "--auto-resume" if spec.auto_resume else ""

    @property
    def total(self) -> int:
        return self.spec.total

    @property
    def input_columns(self) -> tuple[str, ...]:
        return ("name", "scenario", "seed", *(a.column for a in self.spec.axes))

    def definition(self) -> dict[str, Any]:
        return self.spec.definition()

    def jobs(self, skip: set[int], colocate: bool) -> Iterator[Job]:
        spec = self.spec
        for run, index in enumerate(spec.indices()):
            if run in skip:
                continue
            inputs = spec.inputs(index)
            name = f"{inputs['scenario']}-run{run:05d}"
            inputs = {"name": name, **inputs}
            try:
                sc = spec.build(index, run)
            except ScenarioError as exc:
                yield Job(run, SIMULATE, None, self.budget_s, inputs,
                          refused=f"refused: {exc}")
                continue
            yield Job(run, SIMULATE, RunPayload(sc, auto_resume=spec.auto_resume,
                                                colocate=colocate), self.budget_s, inputs)

    def judge(self, inputs: dict[str, Any], report: dict[str, Any]) -> dict[str, Any]:
        return {"ok": report["result"] == "pass"}


def sweep(spec: SweepSpec, executor: Executor, out: Path, resume: bool = False,
          progress: bool = True) -> tuple[list[Record], dict[str, Any]]:
    """Run the sweep on ``executor`` into ``out``: every run's record and the summary."""
    c = SweepCampaign(spec)
    records = run_campaign(c, lambda: executor, out, resume, progress)
    summary = summarize(c, records, out, c.input_columns)
    write_summary(summary, out, _title(spec))
    return records, summary


def _title(spec: SweepSpec) -> str:
    return f"sweep {spec.path.name}" + (f": {spec.description}" if spec.description else "")


def run(args: argparse.Namespace) -> int:
    out = Path(args.out)
    try:
        spec = load_spec(args.spec)
        c = SweepCampaign(spec, args.budget)
        records = run_campaign(c, lambda: make_executor(args, out), out, args.resume,
                               progress=not args.quiet)
    except (SpecError, CampaignError) as exc:
        print(f"ringclimb sweep: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"ringclimb sweep: stopped; the runs so far are in {out}: go on with --resume",
              file=sys.stderr)
        return 130
    summary = summarize(c, records, out, c.input_columns)
    print(write_summary(summary, out, _title(spec)), end="")
    print(f"records: {RecordStore(out).compacted}", file=sys.stderr)
    return 1 if summary["errors"] else 0


def register(sub: Any) -> None:
    p = sub.add_parser("sweep", help="runs over scenarios × seeds × parameter values",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("spec", metavar="SPEC.toml", help="the sweep spec (hil/campaigns/*.toml)")
    p.add_argument("--out", type=cliargs.writable_dir, required=True, metavar="DIR",
                   help="the campaign's folder")
    add_execution_arguments(p)
    p.set_defaults(func=run)
