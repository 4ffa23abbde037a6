"""Where a campaign's runs execute: local run hosts, or the workers of a Dask cluster; the
retries.

Both executors run each task in a run host (:class:`hil.campaign.host.RunHost`): a process of
its own per worker slot, so a run that hangs or crashes takes nothing else down.  :func:`run_jobs`
keeps the executor busy, tries a failed run once more (a crash, a hang past its budget, a lost
worker: :data:`RETRIES`), then hands it on as an error with the reason.

* :class:`LocalExecutor` — ``--workers N`` run hosts on this machine.  One host: the run places
  its own processes (the runner and its nodes on one CPU, the oracles on the others,
  :func:`hil.sim.simulation.placement`); several: none is pinned, the scheduler spreads them
  (pinned as one run would pin itself, they would all pile onto the same CPU; pinned each to a
  CPU of its own, a run's oracle process, which runs under SCHED_IDLE, waits behind its loop and
  whatever else runs there: on this 2-CPU machine, busy, two workers each on its own CPU took
  2.5–3.5× as long as unpinned).  The runs' results do not depend on where they run.
* :class:`hil.campaign.cluster.DaskExecutor` — ``--dask ADDRESS``: the runs as Dask tasks.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import queue
import subprocess
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any

from ringclimb.hil.campaign.host import Attempt, RunHost

log = logging.getLogger(__name__)

#: what a run host imports before its first run (the simulation: a second or two)
PRELOAD = "ringclimb.hil.campaign.runs"
RETRIES = 1  # a run that fails is tried this many more times before it is recorded as an error


class CampaignError(RuntimeError):
    """A campaign that cannot start or go on; the message is one line for the user."""


@dataclass(frozen=True)
class Job:
    """One run of a campaign."""

    run: int  # its number in the campaign
    task: str  # "module:function" a run host calls with the payload
    payload: Any
    budget_s: float
    inputs: dict[str, Any]  # what the run was given, as record columns
    #: why the run cannot be built (a combination the scenario loader refuses): recorded as an
    #: error without running
    refused: str | None = None


@dataclass(frozen=True)
class Outcome:
    """How a run ended: its value, or the error it was recorded with."""

    job: Job
    value: Any
    error: str | None
    attempts: int
    worker: str
    wall_s: float


@dataclass(frozen=True)
class Done:
    """A finished try, as an executor reports it."""

    handle: Any
    attempt: Attempt
    worker: str
    wall_s: float


class Executor(ABC):
    """Runs jobs' tasks; :func:`run_jobs` drives it."""

    #: whether a run may place its own processes (:class:`hil.campaign.runs.RunPayload`)
    colocate: bool = False

    @abstractmethod
    def window(self) -> int:
        """How many tries to keep submitted."""

    @abstractmethod
    def submit(self, job: Job, attempt: int) -> Any:
        """Start one try of ``job``; a handle for :meth:`wait`."""

    @abstractmethod
    def wait(self, handles: list[Any], timeout_s: float) -> list[Done]:
        """The tries of ``handles`` that have finished (waits up to ``timeout_s`` for one)."""

    @abstractmethod
    def describe(self) -> str:
        """One line on where the runs go."""

    def close(self, abort: bool = False) -> None:  # noqa: B027 - nothing to release by default
        """Release the workers (``abort``: end the runs under way rather than wait)."""


class LocalExecutor(Executor):
    """``workers`` run hosts on this machine (module docstring)."""

    def __init__(self, workers: int, log_path: Path | None = None,
                 env: dict[str, str] | None = None,
                 preload: tuple[str, ...] = (PRELOAD,)) -> None:
        if workers < 1:
            raise CampaignError("--workers must be at least 1")
        self.workers = workers
        self.colocate = workers == 1
        self._log: IO[Any] | None = log_path.open("ab") if log_path is not None else None
        stderr: Any = self._log if self._log is not None else subprocess.DEVNULL
        self._hosts = [RunHost(name=f"worker{k + 1}", stderr=stderr, env=env, preload=preload)
                       for k in range(workers)]
        for h in self._hosts:
            h.start()  # they import the simulation side by side
        self._free: queue.SimpleQueue[RunHost] = queue.SimpleQueue()
        for h in self._hosts:
            self._free.put(h)
        self._pool = cf.ThreadPoolExecutor(workers, thread_name_prefix="ringclimb-run")

    def window(self) -> int:
        return self.workers

    def _try(self, job: Job) -> tuple[Attempt, str, float]:
        host = self._free.get()
        t0 = time.perf_counter()
        try:
            attempt = host.call(job.task, job.payload, job.budget_s)
        finally:
            self._free.put(host)
        return attempt, host.name, time.perf_counter() - t0

    def submit(self, job: Job, attempt: int) -> cf.Future[tuple[Attempt, str, float]]:
        return self._pool.submit(self._try, job)

    def wait(self, handles: list[Any], timeout_s: float) -> list[Done]:
        done, _ = cf.wait(handles, timeout=timeout_s, return_when=cf.FIRST_COMPLETED)
        out = []
        for f in done:
            try:
                attempt, worker, wall = f.result()
            except Exception as exc:  # the host could not even be started
                attempt, worker, wall = Attempt(error=f"could not start a run host: {exc}"), "", 0
            out.append(Done(f, attempt, worker, wall))
        return out

    def describe(self) -> str:
        where = "placed by the run" if self.colocate else "placed by the scheduler"
        n = self.workers
        return f"{n} local worker{'s' if n > 1 else ''} ({where})"

    def close(self, abort: bool = False) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)
        for h in self._hosts:
            h.close(timeout_s=0.0 if abort else 10.0)
        if self._log is not None:
            self._log.close()
            self._log = None


def run_jobs(jobs: Iterator[Job], executor: Executor, on_outcome: Callable[[Outcome], None],
             retries: int = RETRIES) -> None:
    """Run every job, at most ``executor.window()`` tries at a time, in the jobs' order; each
    failed try is tried again up to ``retries`` times, then the run is an error
    (``on_outcome`` is called once per run, in the order they end)."""
    inflight: dict[Any, tuple[Job, int, list[str]]] = {}
    exhausted = False
    while True:
        while not exhausted and len(inflight) < executor.window():
            job = next(jobs, None)
            if job is None:
                exhausted = True
                break
            if job.refused is not None:
                on_outcome(Outcome(job, None, job.refused, 0, "", 0.0))
                continue
            inflight[executor.submit(job, 1)] = (job, 1, [])
        if not inflight:
            if exhausted:
                return
            continue
        for done in executor.wait(list(inflight), timeout_s=1.0):
            job, n, errors = inflight.pop(done.handle)
            a = done.attempt
            if a.ok:
                on_outcome(Outcome(job, a.value, None, n, done.worker, done.wall_s))
                continue
            assert a.error is not None
            errors.append(a.error)
            if n <= retries:
                log.warning("run %d (%s): %s; trying it again", job.run, done.worker, a.error)
                inflight[executor.submit(job, n + 1)] = (job, n + 1, errors)
                continue
            reason = errors[-1] if len(set(errors)) == 1 else "; ".join(
                f"try {k + 1}: {e}" for k, e in enumerate(errors))
            log.warning("run %d (%s): %s; recorded as an error", job.run, done.worker, a.error)
            on_outcome(Outcome(job, None, reason, n, done.worker, done.wall_s))
