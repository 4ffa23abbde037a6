"""The runs of a campaign as the tasks of a Dask ``distributed`` cluster (``--dask ADDRESS``).

Each worker process of the cluster keeps run hosts (:class:`hil.campaign.host.RunHost`, one per
task it runs at a time) in a worker plugin, :class:`HostPool`: a task takes a host, runs its
run there within the run's budget and gives the host back, so a hung or crashed run is ended
with its processes on that worker and the worker itself goes on.  A worker that is lost takes
its tasks with it: the scheduler gives them to other workers, and after too many losses the
campaign sees ``KilledWorker`` and tries the run once more (:func:`hil.campaign.execute.run_jobs`).

Before the first run every worker is asked whether it has the firmware
(:func:`firmware_status`); a worker without it is named, with what to do.  The plugin is removed
at the end, which stops the workers' run hosts.

Needs the ``campaign`` extra (``pip install 'ringclimb[campaign]'``).
"""

from __future__ import annotations

import logging
import os
import queue
import subprocess
import time
import urllib.request
from typing import Any

from ringclimb.hil.campaign.execute import PRELOAD, CampaignError, Done, Executor, Job
from ringclimb.hil.campaign.host import Attempt, RunHost, describe_exception

log = logging.getLogger(__name__)

PLUGIN = "ringclimb-run-hosts"
EXTRA = "pip install 'ringclimb[campaign]'"
CONNECT_TIMEOUT_S = 20.0
WORKERS_TIMEOUT_S = 60.0


def require_distributed() -> Any:
    """The ``distributed`` module, or a one-line CampaignError naming the extra."""
    try:
        import distributed
    except ImportError:
        raise CampaignError("--dask needs Dask's distributed scheduler, which is not "
                            f"installed: {EXTRA}") from None
    return distributed


def firmware_status() -> str | None:
    """On a worker: None when the firmware is there, else what is missing and what to do."""
    from ringclimb.hil.sim.simulation import firmware_path

    fw = firmware_path()
    if fw.is_file() and os.access(fw, os.X_OK):
        return None
    return (f"{fw} not found: build it there (`make firmware` in the repository) or point "
            "RINGCLIMB_FW at an installed ringfw")


def _plugin_class() -> type[Any]:
    from distributed import WorkerPlugin

    class HostPool(WorkerPlugin):  # type: ignore[misc]
        """Run hosts of one worker process (module docstring)."""

        idempotent = True

        def setup(self, worker: Any) -> None:
            self._free: queue.SimpleQueue[RunHost] = queue.SimpleQueue()
            self._all: list[RunHost] = []
            for _ in range(int(getattr(worker.state, "nthreads", 1))):  # warm hosts
                host = self._new()
                host.start()
                self._free.put(host)

        def _new(self) -> RunHost:
            host = RunHost(name=f"host{len(self._all) + 1}", stderr=subprocess.DEVNULL,
                           preload=(PRELOAD,))
            self._all.append(host)
            return host

        def take(self) -> RunHost:
            try:
                return self._free.get_nowait()
            except queue.Empty:
                return self._new()

        def give(self, host: RunHost) -> None:
            self._free.put(host)

        def teardown(self, worker: Any) -> None:
            for host in self._all:
                host.close()

    return HostPool


def try_on_worker(task: str, payload: Any, budget_s: float) -> tuple[Attempt, str, float]:
    """A Dask task: one try of a run in a run host of this worker."""
    from distributed import get_worker

    worker = get_worker()
    pool = worker.plugins[PLUGIN]
    host = pool.take()
    t0 = time.perf_counter()
    try:
        attempt = host.call(task, payload, budget_s)
    finally:
        pool.give(host)
    return attempt, str(worker.address), time.perf_counter() - t0


class DaskExecutor(Executor):
    """The workers of the scheduler at ``address`` (module docstring)."""

    colocate = False  # several runs per machine, where the worker processes share its CPUs

    def __init__(self, address: str, workers_timeout_s: float = WORKERS_TIMEOUT_S) -> None:
        distributed = require_distributed()
        self.address = address
        try:
            self.client = distributed.Client(address, timeout=CONNECT_TIMEOUT_S)
        except (OSError, TimeoutError, ValueError) as exc:
            raise CampaignError(f"no Dask scheduler answers at {address}: {exc}") from None
        try:
            self._prepare(workers_timeout_s)
        except BaseException:
            self.client.close()
            raise
        self._window = 1
        self._window_t = 0.0
        self._seq = 0

    def _prepare(self, workers_timeout_s: float) -> None:
        try:
            self.client.wait_for_workers(1, timeout=workers_timeout_s)
        except TimeoutError:
            raise CampaignError(f"no Dask worker joined the scheduler at {self.address} "
                                f"within {workers_timeout_s:g} s: start one with `dask worker "
                                f"{self.address}`") from None
        try:
            status = self.client.run(firmware_status, on_error="return")
        except Exception as exc:
            raise CampaignError(f"the Dask workers at {self.address} cannot run ringclimb: "
                                f"{describe_exception(exc)}; install it on them: {EXTRA}"
                                ) from None
        problems = []
        for worker, s in sorted(status.items()):
            if isinstance(s, BaseException):
                problems.append(f"{worker} cannot run ringclimb ({describe_exception(s)}): "
                                f"install it there: {EXTRA}")
            elif s is not None:
                problems.append(f"{worker} has no firmware: {s}")
        if problems:
            raise CampaignError("; ".join(problems))
        self.client.register_plugin(_plugin_class()(), name=PLUGIN)

    def window(self) -> int:
        now = time.monotonic()
        if now - self._window_t > 10.0:  # workers come and go
            self._window = max(2, 2 * sum(self.client.nthreads().values()))
            self._window_t = now
        return self._window

    def submit(self, job: Job, attempt: int) -> Any:
        self._seq += 1
        return self.client.submit(try_on_worker, job.task, job.payload, job.budget_s,
                                  key=f"ringclimb-run-{job.run}-try{attempt}-{self._seq}",
                                  pure=False)

    def wait(self, handles: list[Any], timeout_s: float) -> list[Done]:
        from distributed import wait

        try:
            done, _ = wait(handles, timeout=timeout_s, return_when="FIRST_COMPLETED")
        except TimeoutError:
            return []
        except Exception as exc:  # the scheduler is gone
            raise CampaignError(f"lost the Dask scheduler at {self.address} "
                                f"({describe_exception(exc)}): the runs recorded so far stay; "
                                "go on with --resume") from None
        out = []
        for f in done:
            if f.status == "finished":
                attempt, worker, wall = f.result()
                out.append(Done(f, attempt, worker, wall))
            elif f.status == "cancelled":
                out.append(Done(f, Attempt(error="cancelled on the cluster"), "", 0.0))
            else:
                exc = f.exception()
                if type(exc).__name__ == "KilledWorker":
                    reason = f"lost its worker ({exc})"
                else:
                    reason = f"failed on the cluster: {describe_exception(exc)}"
                out.append(Done(f, Attempt(error=reason), "", 0.0))
            f.release()
        return out

    def dashboard(self) -> str | None:
        """The scheduler's dashboard, when it serves one (it needs bokeh where the scheduler
        runs; without it, or with the dashboard off, the scheduler's web server has no page)."""
        if "dashboard" not in self.client.scheduler_info().get("services", {}):
            return None
        link = str(self.client.dashboard_link)
        try:
            with urllib.request.urlopen(link, timeout=3.0) as reply:
                return link if reply.status == 200 else None
        except (OSError, ValueError):
            return None

    def describe(self) -> str:
        nthreads = self.client.nthreads()
        link = self.dashboard()
        return (f"dask {self.address}: {len(nthreads)} workers, {sum(nthreads.values())} "
                "threads; " + (f"dashboard {link}" if link else
                               "no dashboard (bokeh, where the scheduler runs, serves one)"))

    def close(self, abort: bool = False) -> None:
        """Remove the plugin (its teardown ends the workers' hosts) and disconnect; the
        client's tasks are then released (a run under way on a worker ends with its host)."""
        try:
            self.client.unregister_worker_plugin(PLUGIN)
        except Exception as exc:  # the cluster is gone: its workers ended their hosts
            log.debug("removing the worker plugin: %s", exc)
        self.client.close()
