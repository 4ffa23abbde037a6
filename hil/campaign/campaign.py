"""A campaign: many runs in the loop, their records, the folder that holds them, resuming.

A :class:`Campaign` (the soak, :mod:`hil.campaign.soak`, or a sweep, :mod:`hil.campaign.sweep`)
says what its runs are (:meth:`Campaign.jobs`, in run order, every run's inputs fixed before it
is handed out: the records do not depend on where or in which order the runs execute) and how a
run is judged.  :func:`run_campaign` hands the runs to an executor (:mod:`hil.campaign.execute`),
records each as it ends and shows the progress.

The output folder (``--out DIR``):

* ``campaign.json`` — what the campaign is (its kind and definition); ``--resume`` goes on only
  with the same campaign and skips every run recorded without an error;
* ``records/part-*.parquet`` while it runs, ``records.parquet`` once it is done
  (:mod:`hil.campaign.store`): one record per run, its inputs and its ``report.json`` fields;
* ``runs/run-NNNNN.toml`` — the scenario of every run that ended in an error, a fall, a
  collision or an invariant violation, and of the worst runs: ``ringclimb sim`` runs it alone;
* ``summary.json``, ``summary.md`` (:mod:`hil.campaign.summary`); ``hosts.log``: what the run
  hosts printed.

A record's columns: ``run``, ``status`` (``ok``: the run ended and was judged; ``error``: it
crashed, hung or lost its worker twice, or its scenario was refused — ``error`` says why),
``ok`` (the campaign's verdict on the run), the run's inputs (``name``, ``scenario``, ``seed``
and the campaign's own), its report's fields (the report's ``faults``, what the nodes reported,
as ``reported_faults``), ``n_invariant_violations``, and how it executed (:data:`EXECUTION_FIELDS`:
the only columns that differ between two executions of the same campaign).
"""

from __future__ import annotations

import heapq
import json
import logging
import sys
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from ringclimb import __version__
from ringclimb.hil.campaign.execute import CampaignError, Executor, Job, Outcome, run_jobs
from ringclimb.hil.campaign.runs import RunPayload, scenario_toml
from ringclimb.hil.campaign.store import Record, RecordStore, finite, flat

log = logging.getLogger(__name__)

#: the columns that say how a run executed (where, how long, how many tries), not what it did
EXECUTION_FIELDS = ("attempts", "worker", "run_wall_s", "wall_time_s", "realtime_factor")
WORST_RUNS = 10
FLUSH_RECORDS = 100
FLUSH_S = 15.0


class Campaign(ABC):
    """What a campaign runs and how it judges a run."""

    kind: str
    #: the record columns the summary breaks the runs down by
    axes: tuple[str, ...] = ()
    #: what ``ringclimb sim`` needs besides a run's scenario file to run it as the campaign did
    sim_flags: str = ""

    @property
    @abstractmethod
    def total(self) -> int:
        """How many runs."""

    @abstractmethod
    def definition(self) -> dict[str, Any]:
        """What the campaign is (JSON), compared by ``--resume``."""

    @abstractmethod
    def jobs(self, skip: set[int], colocate: bool) -> Iterator[Job]:
        """Every run not in ``skip``, in run order."""

    @abstractmethod
    def judge(self, inputs: dict[str, Any], report: dict[str, Any]) -> dict[str, Any]:
        """The campaign's verdict on a run that ended: at least ``ok``."""

    def axis_values(self, record: Record, axis: str) -> list[Any]:
        """The values of ``axis`` a record counts for (one, as a rule)."""
        return [record.get(axis)]


def make_record(c: Campaign, o: Outcome) -> Record:
    job = o.job
    rec: Record = {"run": job.run, "status": "ok" if o.error is None else "error",
                   "ok": False, "error": o.error}
    rec |= job.inputs
    if o.error is None:
        report = o.value
        rec |= c.judge(job.inputs, report)
        for k, v in report.items():
            if k in ("scenario", "seed"):  # the inputs' name and seed
                continue
            rec["reported_faults" if k == "faults" else k] = v
        rec["n_invariant_violations"] = len(report["invariant_violations"])
    rec |= {"attempts": o.attempts, "worker": o.worker, "run_wall_s": round(o.wall_s, 3)}
    return {k: flat(v) for k, v in rec.items()}


def without_execution(record: Record) -> Record:
    """A record less the columns of how it executed (equal for every execution of a run)."""
    return {k: v for k, v in record.items() if k not in EXECUTION_FIELDS}


def safety_count(record: Record) -> int:
    return sum(int(record.get(k) or 0)
               for k in ("falls", "collisions", "n_invariant_violations"))


def badness(record: Record) -> tuple[int, int, int, float]:
    """Worse runs sort higher: an error, then falls + collisions + invariant violations, then a
    failed verdict, then the largest centring error."""
    return (int(record["status"] == "error"), safety_count(record), int(not record["ok"]),
            finite(record.get("max_centring_error_mm")) or 0.0)


def run_file(out: Path, run: int) -> Path:
    return out / "runs" / f"run-{run:05d}.toml"


def rerun_command(c: Campaign, out: Path, run: int) -> str:
    return f"ringclimb sim {run_file(out, run)}{' ' + c.sim_flags if c.sim_flags else ''}"


class _Reruns:
    """Writes the scenario files of the notable and the worst runs as they are recorded."""

    def __init__(self, c: Campaign, out: Path, previous: list[Record]) -> None:
        self.c, self.out = c, out
        self._worst: list[tuple[tuple[int, int, int, float], int]] = []
        for r in previous:
            self._enters(r)
        self.unwritable: str | None = None

    def _enters(self, r: Record) -> bool:
        item = (badness(r), -int(r["run"]))
        if len(self._worst) < WORST_RUNS:
            heapq.heappush(self._worst, item)
            return True
        if item > self._worst[0]:
            heapq.heapreplace(self._worst, item)
            return True
        return False

    def consider(self, r: Record, job: Job) -> None:
        notable = r["status"] == "error" or safety_count(r) > 0
        if not (self._enters(r) or notable) or not isinstance(job.payload, RunPayload):
            return
        if self.unwritable is not None:
            return
        header = (f"run {job.run} of {self.c.kind} campaign {self.out}\n"
                  f"re-run alone: {rerun_command(self.c, self.out, job.run)}")
        try:
            text = scenario_toml(job.payload.scenario, header)
        except ImportError:
            self.unwritable = ("the runs' scenario files need tomli-w: "
                               "pip install 'ringclimb[campaign]'")
            log.warning("%s", self.unwritable)
            return
        path = run_file(self.out, job.run)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)


HOSTS_LOG = "hosts.log"


def _check_folder(c: Campaign, out: Path, resume: bool) -> bool:
    """Whether ``out`` holds this campaign already (CampaignError: it cannot take it)."""
    meta = out / "campaign.json"
    definition = json.loads(json.dumps(c.definition()))
    if meta.exists():
        try:
            saved = json.loads(meta.read_text())
        except ValueError as exc:
            raise CampaignError(f"{meta}: not a campaign file ({exc})") from None
        if not resume:
            raise CampaignError(f"{out} already holds a {saved.get('kind', '?')} campaign: add "
                                "--resume to go on with it, or choose another --out")
        if saved.get("kind") != c.kind or saved.get("definition") != definition:
            keys = sorted(k for k in set(definition) | set(saved.get("definition") or {})
                          if (saved.get("definition") or {}).get(k) != definition.get(k))
            what = f"its {saved.get('kind')} campaign" if saved.get("kind") != c.kind else \
                "its campaign differs in " + ", ".join(keys)
            raise CampaignError(f"{out} holds another campaign ({what}): --resume goes on "
                                "with the same one only")
        return True
    # what a start that failed may have left: the run hosts' log
    if out.exists() and any(p.name != HOSTS_LOG for p in out.iterdir()):
        raise CampaignError(f"{out} is not empty and holds no campaign: choose another --out")
    return False


def _write_definition(c: Campaign, out: Path) -> None:
    (out / "campaign.json").write_text(json.dumps({
        "kind": c.kind, "runs": c.total, "ringclimb": __version__,
        "created": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
        "definition": json.loads(json.dumps(c.definition()))}, indent=1) + "\n")


def run_campaign(c: Campaign, executor_factory: Callable[[], Executor], out: Path | None = None,
                 resume: bool = False, progress: bool = True) -> list[Record]:
    """Run the campaign (module docstring) on the executor ``executor_factory`` makes once the
    folder is ready (and closes at the end); every run's record, by run number."""
    store: RecordStore | None = None
    previous: list[Record] = []
    known = False
    if out is not None:
        known = _check_folder(c, out, resume)
        out.mkdir(parents=True, exist_ok=True)
        store = RecordStore(out)
        previous = store.read() if known else []
    elif resume:
        raise CampaignError("--resume needs the campaign's folder: --out DIR")
    records = {int(r["run"]): r for r in previous}
    done = {k for k, r in records.items() if r["status"] == "ok"}
    reruns = _Reruns(c, out, list(records.values())) if out is not None else None
    executor = executor_factory()  # may fail (no cluster, no firmware): nothing written yet
    if out is not None and not known:
        _write_definition(c, out)
    try:
        result = _run(c, executor, out, store, records, done, reruns, progress)
    except BaseException:  # stopped (Ctrl-C) or failed: end the runs under way at once
        executor.close(abort=True)
        raise
    executor.close()
    return result


def _run(c: Campaign, executor: Executor, out: Path | None, store: RecordStore | None,
         records: dict[int, Record], done: set[int], reruns: _Reruns | None,
         progress: bool) -> list[Record]:
    bar = None
    if progress:
        from tqdm import tqdm

        print(f"{c.kind}: {c.total} runs on {executor.describe()}"
              + (f"; {len(done)} done before" if done else ""), file=sys.stderr, flush=True)
        bar = tqdm(total=c.total, initial=len(done), unit="run", desc=c.kind, file=sys.stderr,
                   dynamic_ncols=True, smoothing=0.05)
    counts = {"ok": sum(1 for r in records.values() if r["ok"]),
              "errors": sum(1 for r in records.values() if r["status"] == "error")}
    last_flush = time.monotonic()

    def on_outcome(o: Outcome) -> None:
        nonlocal last_flush
        rec = make_record(c, o)
        old = records.get(o.job.run)
        if old is not None:  # an error recorded before, run again
            counts["ok"] -= int(bool(old["ok"]))
            counts["errors"] -= int(old["status"] == "error")
        records[o.job.run] = rec
        counts["ok"] += int(bool(rec["ok"]))
        counts["errors"] += int(rec["status"] == "error")
        if reruns is not None:
            reruns.consider(rec, o.job)
        if store is not None:
            store.add(rec)
            if store.pending >= FLUSH_RECORDS or time.monotonic() - last_flush > FLUSH_S:
                store.flush()
                last_flush = time.monotonic()
        if bar is not None:
            n = len(records)
            bar.set_postfix_str(f"pass {counts['ok'] / n:.1%}"
                                + (f", {counts['errors']} errors" if counts["errors"] else ""),
                                refresh=False)
            bar.update(1)

    try:
        run_jobs(c.jobs(done, executor.colocate), executor, on_outcome)
    finally:
        if bar is not None:
            bar.close()
        if store is not None:
            store.flush()
    ordered = [records[k] for k in sorted(records)]
    if store is None:
        return ordered
    store.compact(ordered)
    return store.read()  # as the file has them: every column in every record
