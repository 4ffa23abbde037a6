"""The oracles of a lock-step run in a second process, fed in batches.

The centring and IK oracles (:class:`hil.sim.oracles.Oracles`) recompute every interval's result in
float64: the largest share of the runner's work per tick, and none of it is needed before the
end of the run. :class:`OracleWorker` collects the raw oracle frames (``Centring*``,
``IkPose*``, ``IkLegs*``: id, payload, simulated time) and hands them over every ``batch``
frames to a forked process that decodes them with the same decoder and feeds the same oracles
in the same order, so every interval is checked, with the same tolerances, and the figures and
failures are those an in-process check gives. :meth:`OracleWorker.finish` returns the
statistics (and raises what the decoder or the oracles raised, if anything).

Without ``fork`` (not Linux/BSD), or with ``process=False``, the batches are checked in the
calling process.
"""

from __future__ import annotations

import logging
import multiprocessing as mp
import os
import sys
from multiprocessing.connection import Connection
from typing import Any

from ringclimb.hil.robot import Robot
from ringclimb.hil.sim.oracles import Oracles, OracleStats
from ringclimb.hil.sim.simcodec import FastTelemetryDecoder

log = logging.getLogger(__name__)

Frame = tuple[int, bytes, float]


def set_policy(pid: int, name: str) -> None:
    """Put a process under scheduling policy ``name`` (``"SCHED_IDLE"``, ``"SCHED_OTHER"``;
    Linux). Elsewhere, or when refused, the policy stays as it is."""
    policy = getattr(os, name, None)
    if policy is None:
        return
    try:
        os.sched_setscheduler(pid, policy, os.sched_param(0))
    except OSError as exc:
        log.debug("%s for pid %d refused (%s)", name, pid, exc)


def _check(decoder: FastTelemetryDecoder, oracles: Oracles, frames: list[Frame]) -> None:
    for fid, data, t in frames:
        for obj in decoder.decode(fid, data, t):
            oracles.feed(obj, t)


def _serve(conn: Connection, decoder: FastTelemetryDecoder, oracles: Oracles) -> None:
    error: BaseException | None = None
    while True:
        try:
            frames = conn.recv()
        except EOFError:
            return  # the runner went away
        if frames is None:
            break
        if error is None:
            try:
                _check(decoder, oracles, frames)
            except Exception as exc:  # handed to the runner at the end
                error = exc
    conn.send((oracles.stats, error))
    conn.close()


class OracleWorker:
    """Oracle checks in batches, off the runner's process (module docstring)."""

    def __init__(self, robot: Robot, db: Any, batch: int = 256, process: bool = True) -> None:
        self.decoder = FastTelemetryDecoder(db)
        self.oracles = Oracles(robot)
        self.batch = batch
        self._pending: list[Frame] = []
        self._conn: Connection | None = None
        self._proc: Any = None
        if process and "fork" in mp.get_all_start_methods():
            ctx = mp.get_context("fork")
            sys.stdout.flush()  # the child flushes its copies of the buffers when it ends
            sys.stderr.flush()
            parent, child = ctx.Pipe()
            self._proc = ctx.Process(target=_serve, args=(child, self.decoder, self.oracles),
                                     name="ringclimb-oracles", daemon=True)
            self._proc.start()
            # The oracles' work is not urgent: under SCHED_IDLE the process only takes a CPU
            # that neither the runner nor a node wants (when it lags, the pipe fills and the
            # runner's send waits: it never falls behind by more than the pipe holds).
            set_policy(self._proc.pid, "SCHED_IDLE")
            child.close()
            self._conn = parent

    def pin(self, cpus: set[int]) -> None:
        """Keep the oracle process on ``cpus``, CPUs the run's loop does not use (Linux;
        elsewhere, or when refused, it stays where it may run, under SCHED_IDLE). There it
        takes nothing from the loop, so it runs under the normal policy: under SCHED_IDLE,
        any other work on those CPUs would starve it, and the runner would wait on the full
        pipe."""
        if self._proc is None or not hasattr(os, "sched_setaffinity"):
            return
        try:
            os.sched_setaffinity(self._proc.pid, cpus)
        except OSError as exc:
            log.debug("affinity %s for the oracle process refused (%s)", sorted(cpus), exc)
            return
        set_policy(self._proc.pid, "SCHED_OTHER")

    @property
    def in_process(self) -> bool:
        return self._conn is None

    def add(self, fid: int, data: bytes, t: float) -> None:
        """One oracle frame (in the order the trace has them)."""
        self._pending.append((fid, data, t))
        if len(self._pending) >= self.batch:
            self.flush()

    def flush(self) -> None:
        """Hand the collected frames over (checked at once when in process)."""
        if not self._pending:
            return
        frames, self._pending = self._pending, []
        if self._conn is None:
            _check(self.decoder, self.oracles, frames)
        else:
            self._conn.send(frames)

    def finish(self, timeout_s: float = 300.0) -> OracleStats:
        """Check what is left and return the run's statistics (also in ``oracles.stats``)."""
        self.flush()
        if self._conn is not None:
            conn, self._conn = self._conn, None
            set_policy(self._proc.pid, "SCHED_OTHER")  # the run waits for it now
            conn.send(None)
            if not conn.poll(timeout_s):
                self._proc.kill()
                raise TimeoutError("the oracle process did not answer")
            stats, error = conn.recv()
            conn.close()
            self._proc.join(5.0)
            self.oracles.stats = stats
            if error is not None:
                raise error
        return self.oracles.stats

    def close(self) -> None:
        """Stop the process without waiting for its figures (an aborted run)."""
        if self._conn is not None:
            self._conn.close()
            self._conn = None
        if self._proc is not None:
            self._proc.join(2.0)
            if self._proc.is_alive():
                self._proc.kill()
                self._proc.join()
