"""Where the hub listens: on 127.0.0.1 unless an address is given explicitly.

The address is read back from the kernel (/proc/net/tcp of the hub process's own listening
socket), not from what the hub prints, for both entry points (`ringclimb hub` and
`python -m ringclimb.hil.bus.hub`)."""

from __future__ import annotations

import os
import shutil
import signal
import socket
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _ringclimb() -> list[str]:
    exe = Path(sys.executable).parent / "ringclimb"
    if exe.exists():
        return [str(exe)]
    found = shutil.which("ringclimb")
    if found is None:
        pytest.fail("the ringclimb command is not installed (make venv)")
    return [found]


ENTRIES = {"ringclimb hub": [*_ringclimb(), "hub"],
           "python -m ringclimb.hil.bus.hub": [sys.executable, "-m", "ringclimb.hil.bus.hub"]}


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env.pop("LD_PRELOAD", None)
    env["PYTHONPATH"] = str(ROOT)
    return env


def listening(pid: int) -> set[tuple[str, int]]:
    """(address, port) of every TCP socket of process `pid` in the LISTEN state."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for table, family in (("tcp", socket.AF_INET), ("tcp6", socket.AF_INET6)):
        path = Path("/proc/net") / table
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            f = line.split()
            local, state, inode = f[1], f[3], f[9]
            if state != "0A" or inode not in inodes:  # 0A: LISTEN
                continue
            hexaddr, hexport = local.split(":")
            raw = bytes.fromhex(hexaddr)
            # /proc prints the address as 32-bit words in host byte order
            raw = b"".join(raw[i:i + 4][::-1] for i in range(0, len(raw), 4))
            found.add((socket.inet_ntop(family, raw), int(hexport, 16)))
    return found


@contextmanager
def hub_process(cmd: list[str]) -> Iterator[tuple[subprocess.Popen[str], int]]:
    proc = subprocess.Popen([*cmd, "--port", "0"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=_env())
    try:
        assert proc.stdout is not None
        line = proc.stdout.readline()
        assert line.startswith("listening "), (line, proc.stderr.read() if proc.stderr else "")
        yield proc, int(line.rsplit(":", 1)[1])
    finally:
        proc.send_signal(signal.SIGTERM)
        assert proc.wait(10) == 0


def outside_address() -> str | None:
    """A local address that is not loopback (no packet is sent), or None."""
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("192.0.2.1", 9))  # TEST-NET-1: routing only
        except OSError:
            return None
        addr = s.getsockname()[0]
    return None if addr.startswith("127.") or addr == "0.0.0.0" else addr


@pytest.mark.parametrize("entry", list(ENTRIES))
def test_hub_binds_loopback_unless_told(entry: str) -> None:
    with hub_process(ENTRIES[entry]) as (proc, port):
        assert listening(proc.pid) == {("127.0.0.1", port)}
        with socket.create_connection(("127.0.0.1", port), timeout=5):
            pass
        outside = outside_address()
        if outside is not None:  # not reachable from another interface
            with pytest.raises(OSError), socket.create_connection((outside, port), timeout=2):
                pass


@pytest.mark.parametrize("host", ["0.0.0.0", "127.0.0.2"])
def test_hub_binds_the_address_given(host: str) -> None:
    with hub_process([*ENTRIES["ringclimb hub"], "--host", host]) as (proc, port):
        assert listening(proc.pid) == {(host, port)}
