"""E2E alive counters that survive across host processes.

Each ``ringclimb`` command is its own process; were each to start its HostCommand counter at 0,
a few commands in a row would repeat or jump the counter the node last saw (rejected as
REPEATED or SEQUENCE, counted, and answered only on the retry).  The counter of each protected
message the host sends is therefore kept in a small JSON file per user (``$RINGCLIMB_STATE_DIR``,
else ``$XDG_STATE_HOME/ringclimb``, else ``~/.local/state/ringclimb``; ``e2e-counters.json``),
one entry per bus, read and stepped under an exclusive ``flock`` for every frame.

Why this is safe with E2E: the counter proves order and freshness of one sender's stream, it
is no secret and no authentication.  Successive host processes on one bus are one logical
sender (the node even resets its HostCommand state after 1 s without one), and the file makes
them produce exactly the sequence one long-lived process would: every frame steps the counter by
one, under the lock also when two processes send at once.  A random start would instead land
in the node's accepted window (1..2 ahead) only 2 times in 16.  Entries older than
``max_age_s`` are dropped (the node has long reset its freshness state by then); a file that
cannot be read or written only costs the first frame a rejection and a retry, as before.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import logging
import os
import time
from dataclasses import dataclass
from pathlib import Path

log = logging.getLogger(__name__)

COUNTER_MASK = 0x0F


def state_dir() -> Path:
    env = os.environ.get("RINGCLIMB_STATE_DIR")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_STATE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".local" / "state") / "ringclimb"


@dataclass
class CounterStore:
    """The persisted alive counters of one bus (``key``: ``socketcand:HOST:PORT:BUS``, ...)."""

    key: str
    path: Path | None = None
    max_age_s: float = 60.0

    def __post_init__(self) -> None:
        if self.path is None:
            self.path = state_dir() / "e2e-counters.json"

    def next(self, msg_name: str, fallback: int) -> int:
        """The counter for the next ``msg_name`` frame (stored); ``fallback`` + 1 when the file
        cannot be used."""
        assert self.path is not None
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            with self.path.open("a+", encoding="utf-8") as f:
                fcntl.flock(f, fcntl.LOCK_EX)
                f.seek(0)
                try:
                    doc = json.loads(f.read() or "{}")
                except json.JSONDecodeError:
                    doc = {}
                if not isinstance(doc, dict):
                    doc = {}
                now = time.time()
                doc = {k: v for k, v in doc.items()
                       if isinstance(v, dict) and now - float(v.get("t", 0)) <= self.max_age_s}
                entry = doc.setdefault(self.key, {"t": now, "c": {}})
                counters = entry.setdefault("c", {})
                last = counters.get(msg_name)
                value = ((int(last) if isinstance(last, int) else fallback) + 1) & COUNTER_MASK
                counters[msg_name] = value
                entry["t"] = now
                f.seek(0)
                f.truncate()
                f.write(json.dumps(doc))
                f.flush()
                return value
        except OSError as exc:
            log.debug("alive counters not persisted (%s): %s", self.path, exc)
            return (fallback + 1) & COUNTER_MASK

    def forget(self) -> None:
        """Drop this bus's entry (tests)."""
        with contextlib.suppress(OSError):
            assert self.path is not None
            self.path.unlink()
