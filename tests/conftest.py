"""Shared fixtures: the firmware core (sanitizer build under `make test`), the robot, and clamp
switch inputs for nodes running without a plant."""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path

import can
import pytest

from ringclimb.hil.bindings.core import ROOT, Core
from ringclimb.hil.robot import DEFAULT_ROBOT, Robot
from ringclimb.protocol.db import database
from ringclimb.protocol.enums import ClampState

# `make test` preloads the AddressSanitizer runtime so this Python process can load the sanitizer
# build of the core.  It has done its work once the process runs; child processes (the cantools
# and python-can tools, the sanitizer build of ringfw, which links its own runtime) must not
# inherit it.
_PRELOAD = os.environ.pop("LD_PRELOAD", None)


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_setupnodes(config: pytest.Config, specs: list[object]) -> None:
    """``pytest -n`` (``make test-fast``): the workers are test processes too and load the
    sanitizer build, so they start with the preload (each then drops it for its children)."""
    if _PRELOAD is not None:
        os.environ["LD_PRELOAD"] = _PRELOAD


@pytest.fixture(scope="session")
def core() -> Core:
    return Core()


@pytest.fixture(scope="session")
def robot() -> Robot:
    return DEFAULT_ROBOT


@pytest.fixture(scope="session")
def ringfw() -> Path:
    """The firmware executable (sanitizer build under `make test`)."""
    env = os.environ.get("RINGCLIMB_FW")
    path = Path(env) if env else ROOT / "build" / "host" / "ringfw"
    if not path.exists():
        pytest.fail(f"{path} not found: run `make firmware`")
    return path


def require_target() -> None:
    """Skip (loudly) without the Cortex-M4 toolchain and qemu; under CI=true that is a failure."""
    import logging

    from ringclimb.hil.target import qemu
    reason = qemu.toolchain_missing()
    if reason is None:
        return
    logging.getLogger(__name__).warning("%s", reason)
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI=true and the target toolchain is missing: {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def build_dir() -> Path:
    """The target images, built once per module (requires the toolchain)."""
    from ringclimb.hil.target import qemu
    require_target()
    return qemu.build()


ClampInputs = Callable[[can.BusABC, dict[int, bool]], None]


def _clamp_inputs(bus: can.BusABC, closed: dict[int, bool]) -> None:
    """Tell nodes their clamp switches as the plant's SimClampIn frames would (closed: closed
    switch and all pads in contact; else the open switch), then wait until each of those nodes
    has sent two ClampState frames saying so: the other node then holds a fresh one."""
    db = database()
    while bus.recv(0.0) is not None:
        pass  # what was queued before describes the old state
    want: dict[int, int] = {}
    for n, shut in closed.items():
        msg = db.get_message_by_name(f"SimClampIn_N{n}")
        data = msg.encode({"PadContact": 7 if shut else 0, "ClosedSw": int(shut),
                           "OpenSw": int(not shut), "TickLow": 0}, scaling=False)
        bus.send(can.Message(arbitration_id=msg.frame_id, data=data, is_extended_id=False))
        want[db.get_message_by_name(f"ClampState_N{n}").frame_id] = (
            ClampState.CLOSED_CONFIRMED if shut else ClampState.OPEN)
    seen = dict.fromkeys(want, 0)
    deadline = time.monotonic() + 10.0
    while min(seen.values()) < 2:
        assert time.monotonic() < deadline, f"no ClampState confirms {closed}"
        m = bus.recv(0.2)
        if m is not None and m.arbitration_id in want:
            state = db.decode_message(m.arbitration_id, bytes(m.data), decode_choices=False,
                                      scaling=False)
            if state["State"] == want[m.arbitration_id]:
                seen[m.arbitration_id] += 1
    time.sleep(0.05)  # the other node has read the last one too


@pytest.fixture
def clamp_inputs() -> ClampInputs:
    return _clamp_inputs
