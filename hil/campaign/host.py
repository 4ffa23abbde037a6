"""A run host: one process that runs a campaign's runs one at a time, each a whole HIL pipeline.

:class:`RunHost` starts ``python -m ringclimb.hil.campaign.host`` in a session of its own and
hands it tasks (``"module:function"``, a payload, a time budget) over a pipe; the host imports
the module once, calls the function and sends the result back.  The run's processes (both
firmware nodes, the oracle process) are the host's children, in its process group, so the
parent can end all of them at once:

* a task that raises is answered with the exception (the host goes on);
* a task that has not answered when its budget is spent is *hung*: the parent kills the host's
  process group and starts a new host for the next task;
* a host that dies (a crash, a signal) is noticed by the closed pipe; its group is killed too.

The host watches its parent: when it goes away (a Dask worker lost, the campaign killed), or a
task overruns its budget by :data:`GRACE_S`, the host ends its own process group.

Frames on the pipes are an 8-byte big-endian length and a pickle: to the host, the task; back,
``("started", None)`` as it takes it (the budget counts from there, not from the host's start),
then ``("ok", value)`` or ``("error", text)``.  The host keeps its stdin
and stdout for them and gives its children ``/dev/null`` and its stderr instead, so nothing a
run prints can reach the parent's channel.
"""

from __future__ import annotations

import argparse
import contextlib
import importlib
import logging
import os
import pickle
import select
import signal
import struct
import subprocess
import sys
import threading
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, BinaryIO

log = logging.getLogger(__name__)

GRACE_S = 10.0  # the host ends itself this long after a task's budget (the parent kills first)
START_TIMEOUT_S = 120.0  # a host must take a task within this (a new one imports its preloads)
_HEADER = struct.Struct(">Q")


@dataclass(frozen=True)
class Attempt:
    """One try of a task: its value, or why it did not give one."""

    value: Any = None
    error: str | None = None

    @property
    def ok(self) -> bool:
        return self.error is None


# --------------------------------------------------------------------------------------------
# framing


def write_frame(f: BinaryIO, obj: Any) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    f.write(_HEADER.pack(len(data)) + data)
    f.flush()


def _read_exact(fd: int, n: int, deadline: float | None) -> bytes | None:
    """``n`` bytes from ``fd``; None at end of file; TimeoutError past ``deadline``."""
    buf = bytearray()
    while len(buf) < n:
        if deadline is not None:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError
            ready, _, _ = select.select([fd], [], [], left)
            if not ready:
                continue
        chunk = os.read(fd, n - len(buf))
        if not chunk:
            return None
        buf += chunk
    return bytes(buf)


def read_frame(fd: int, deadline: float | None = None) -> Any:
    """The next object on ``fd`` (None at end of file)."""
    head = _read_exact(fd, _HEADER.size, deadline)
    if head is None:
        return None
    body = _read_exact(fd, _HEADER.unpack(head)[0], deadline)
    if body is None:
        return None
    return pickle.loads(body)


def resolve(task: str) -> Any:
    """The function a task names (``"package.module:function"``)."""
    module, _, name = task.partition(":")
    return getattr(importlib.import_module(module), name)


def describe_exit(returncode: int | None) -> str:
    if returncode is None:
        return "still running"
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exit code {returncode}"


def describe_exception(exc: BaseException) -> str:
    """``Type: message (at file:line)``, the innermost frame of the traceback."""
    where = ""
    tb = traceback.extract_tb(exc.__traceback__)
    if tb:
        last = tb[-1]
        where = f" (at {Path(last.filename).name}:{last.lineno})"
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}{where}"


# --------------------------------------------------------------------------------------------
# the parent's side


class RunHost:
    """A host process, started on first use and again after it was lost (module docstring)."""

    def __init__(self, name: str = "host",
                 stderr: int | IO[Any] | None = subprocess.DEVNULL,
                 env: dict[str, str] | None = None, preload: tuple[str, ...] = ()) -> None:
        self.name = name
        #: modules the host imports as it starts, before its first task
        self.preload = preload
        self._stderr = stderr
        self._env = env
        self._proc: subprocess.Popen[bytes] | None = None
        self._lock = threading.Lock()
        self.started = 0  # how many host processes this has started

    def start(self) -> None:
        """Start the host process now (it imports its preloads while the caller goes on)."""
        if self._proc is None:
            self._proc = self._start()

    def _start(self) -> subprocess.Popen[bytes]:
        cmd = [sys.executable, "-m", "ringclimb.hil.campaign.host"]
        for module in self.preload:
            cmd += ["--preload", module]
        proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                stderr=self._stderr, env=self._env, start_new_session=True)
        self.started += 1
        return proc

    def call(self, task: str, payload: Any, budget_s: float) -> Attempt:
        """Run ``task(payload)`` in the host, within ``budget_s`` seconds of wall time."""
        proc = self._proc
        if proc is None or _exited_unreaped(proc.pid):
            if proc is not None:
                self._end(proc)
            proc = self._proc = self._start()
        assert proc.stdin is not None and proc.stdout is not None
        try:
            write_frame(proc.stdin, (task, payload, budget_s))
        except (BrokenPipeError, OSError):
            return self._lost(proc, "")
        fd = proc.stdout.fileno()
        try:  # the host says when it has the task: the budget counts from there
            started = read_frame(fd, time.monotonic() + START_TIMEOUT_S)
        except TimeoutError:
            self._end(proc)
            self._proc = None
            return Attempt(error=f"its run host did not take the task within "
                           f"{START_TIMEOUT_S:g} s")
        except (pickle.UnpicklingError, EOFError, OSError, ValueError) as exc:
            return self._lost(proc, f"; its answer could not be read ({exc})")
        if started is None:
            return self._lost(proc, "")
        try:
            reply = read_frame(fd, time.monotonic() + budget_s) if started[0] == "started" \
                else started
        except TimeoutError:
            self._end(proc)
            self._proc = None
            return Attempt(error=f"hung: no result within its time budget of {budget_s:g} s")
        except (pickle.UnpicklingError, EOFError, OSError, ValueError) as exc:
            return self._lost(proc, f"; its answer could not be read ({exc})")
        if reply is None:
            return self._lost(proc, "")
        status, value = reply
        if status == "ok":
            return Attempt(value=value)
        return Attempt(error=f"raised {value}")

    def _lost(self, proc: subprocess.Popen[bytes], more: str) -> Attempt:
        self._end(proc)
        self._proc = None
        return Attempt(error=f"its worker process died ({describe_exit(proc.returncode)}){more}")

    def _end(self, proc: subprocess.Popen[bytes]) -> None:
        """Kill the host's whole process group (the host, its run's nodes and oracle process)
        while the host is not yet reaped, so the group's id is still its own; then reap it."""
        with self._lock:  # the campaign's thread may stop a host its worker thread waits on
            if proc.returncode is None:  # not reaped: the group's id is still the host's
                with contextlib.suppress(ProcessLookupError, PermissionError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
            for f in (proc.stdin, proc.stdout):
                if f is not None:
                    f.close()

    def close(self, timeout_s: float = 10.0) -> None:
        """Let the host finish (end of its input) and end what is left of its group."""
        proc, self._proc = self._proc, None
        if proc is None:
            return
        if not _exited_unreaped(proc.pid) and proc.stdin is not None:
            with contextlib.suppress(OSError):
                proc.stdin.close()
            deadline = time.monotonic() + timeout_s
            while time.monotonic() < deadline and not _exited_unreaped(proc.pid):
                time.sleep(0.02)
        self._end(proc)


def _exited_unreaped(pid: int) -> bool:
    """Whether ``pid`` (a child) has ended, without reaping it."""
    try:
        info = os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT)
    except ChildProcessError:
        return True
    return info is not None


# --------------------------------------------------------------------------------------------
# the host's side


class _Watchdog(threading.Thread):
    """Ends the host's process group when its parent goes away or a task overruns."""

    def __init__(self) -> None:
        super().__init__(name="ringclimb-host-watchdog", daemon=True)
        self._parent = os.getppid()
        self._deadline: float | None = None
        self._lock = threading.Lock()

    def arm(self, budget_s: float) -> None:
        with self._lock:
            self._deadline = time.monotonic() + budget_s + GRACE_S

    def disarm(self) -> None:
        with self._lock:
            self._deadline = None

    def run(self) -> None:
        while True:
            time.sleep(0.5)
            with self._lock:
                overdue = self._deadline is not None and time.monotonic() > self._deadline
            if overdue or os.getppid() != self._parent:
                os.killpg(os.getpgrp(), signal.SIGKILL)


def serve(preload: list[str]) -> int:
    requests = os.fdopen(os.dup(0), "rb", buffering=0)
    replies = os.fdopen(os.dup(1), "wb", buffering=0)
    null = os.open(os.devnull, os.O_RDONLY)
    os.dup2(null, 0)
    os.close(null)
    os.dup2(2, 1)  # what the runs print goes to stderr, never to the replies
    watchdog = _Watchdog()
    watchdog.start()
    for module in preload:
        try:
            importlib.import_module(module)
        except ImportError as exc:  # the first task that needs it says so
            log.warning("host: cannot import %s (%s)", module, exc)
    functions: dict[str, Any] = {}
    while True:
        try:
            msg = read_frame(requests.fileno())
        except (pickle.UnpicklingError, EOFError, AttributeError, ImportError) as exc:
            write_frame(replies, ("error", f"the task could not be read: {exc}"))
            continue
        if msg is None:
            return 0
        task, payload, budget_s = msg
        write_frame(replies, ("started", None))
        watchdog.arm(budget_s)
        try:
            fn = functions.get(task) or functions.setdefault(task, resolve(task))
            reply: tuple[str, Any] = ("ok", fn(payload))
        except Exception as exc:  # handed to the parent, which records it
            reply = ("error", describe_exception(exc))
        watchdog.disarm()
        try:
            write_frame(replies, reply)
        except (pickle.PicklingError, TypeError, AttributeError) as exc:
            write_frame(replies, ("error", f"its result could not be sent: {exc}"))
        except BrokenPipeError:
            return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog="python -m ringclimb.hil.campaign.host",
                                 description="a campaign's run host (started by RunHost)")
    ap.add_argument("--preload", action="append", default=[], metavar="MODULE",
                    help="import MODULE before the first task")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(name)s: %(message)s")
    return serve(args.preload)


if __name__ == "__main__":
    sys.exit(main())
