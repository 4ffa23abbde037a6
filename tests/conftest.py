"""Shared fixtures: the firmware core (sanitizer build under `make test`) and the robot."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from hil.core import ROOT, Core
from hil.robot import DEFAULT_ROBOT, Robot

# `make test` preloads the AddressSanitizer runtime so this Python process can load the sanitizer
# build of the core.  It has done its work once the process runs; child processes (the cantools
# and python-can tools, the sanitizer build of ringfw, which links its own runtime) must not
# inherit it.
os.environ.pop("LD_PRELOAD", None)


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

    from hil import target as tgt

    reason = tgt.toolchain_missing()
    if reason is None:
        return
    logging.getLogger(__name__).warning("%s", reason)
    if os.environ.get("CI") == "true":
        pytest.fail(f"CI=true and the target toolchain is missing: {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def build_dir() -> Path:
    """The target images, built once per module (requires the toolchain)."""
    from hil import target as tgt

    require_target()
    return tgt.build()
