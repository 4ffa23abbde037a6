"""Tasks for the campaign tests' run hosts (imported by the hosts: the tests put this folder on
their PYTHONPATH).  Each takes a dict and answers as a run's report would, in miniature."""

from __future__ import annotations

import os
import subprocess
import time
from pathlib import Path
from typing import Any


def report(**more: Any) -> dict[str, Any]:
    return {"invariant_violations": [], "falls": 0, "collisions": 0, **more}


def echo(p: dict[str, Any]) -> dict[str, Any]:
    Path(p["dir"], f"ran-{p['run']}-{time.monotonic_ns()}").touch()  # one file per call
    return report(value=p["run"] * 10, checks={"a": True}, pid=os.getpid())


def crash(p: dict[str, Any]) -> dict[str, Any]:
    os._exit(3)


def boom(p: dict[str, Any]) -> dict[str, Any]:
    raise ValueError(f"boom in run {p['run']}")


def flaky(p: dict[str, Any]) -> dict[str, Any]:
    """Crashes the first time it is called for a run, works the second time."""
    mark = Path(p["dir"], f"flaky-{p['run']}")
    if not mark.exists():
        mark.touch()
        os._exit(5)
    return echo(p)


def hang(p: dict[str, Any]) -> dict[str, Any]:
    """Starts a child (as a run starts its nodes), writes its pid, and never answers."""
    child = subprocess.Popen(["sleep", "600"])
    Path(p["dir"], f"child-{p['run']}-{child.pid}").touch()
    while True:
        time.sleep(1.0)


def fails_twice(p: dict[str, Any]) -> dict[str, Any]:
    """Raises on its first two calls for a run (one campaign's try and retry), then works."""
    calls = len(list(Path(p["dir"]).glob(f"fails-{p['run']}-*")))
    Path(p["dir"], f"fails-{p['run']}-{calls}").touch()
    if calls < 2:
        raise RuntimeError(f"not yet ({calls + 1})")
    return echo(p)
