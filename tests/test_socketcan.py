"""The firmware's SocketCAN backend on a real Linux CAN interface (vcan or a real adapter).

Runs where the kernel has SocketCAN: it uses $RINGCLIMB_SOCKETCAN_IFACE, or creates a vcan
interface when it may (root and the vcan module).  Elsewhere it is skipped and says why."""

from __future__ import annotations

import os
import socket
import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest

IFACE_ENV = "RINGCLIMB_SOCKETCAN_IFACE"


def socketcan_unavailable() -> str | None:
    if not hasattr(socket, "AF_CAN"):
        return "this Python has no AF_CAN"
    try:
        s = socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW)
    except OSError as exc:
        return f"the kernel has no SocketCAN (socket(AF_CAN) failed: {exc.strerror})"
    s.close()
    return None


@pytest.fixture
def iface() -> Iterator[str]:
    why = socketcan_unavailable()
    if why:
        pytest.skip(f"SocketCAN backend not testable here: {why}")
    name = os.environ.get(IFACE_ENV)
    if name:
        yield name
        return
    name = "rcvcan0"
    made = subprocess.run(["ip", "link", "add", "dev", name, "type", "vcan"], capture_output=True)
    if made.returncode != 0:
        pytest.skip(
            f"no CAN interface: set {IFACE_ENV}, or allow creating vcan "
            f"({made.stderr.decode().strip()})"
        )
    subprocess.run(["ip", "link", "set", "up", name], check=True)
    try:
        yield name
    finally:
        subprocess.run(["ip", "link", "del", name], check=False)


def test_node_on_socketcan(iface: str, ringfw: Path) -> None:
    import can

    from ringclimb.host.canlink import CanLink

    node = subprocess.Popen(
        [str(ringfw), "--node", "1", "--can", f"socketcan:{iface}", "--console", "pty"],
        stdout=subprocess.PIPE,
        text=True,
    )
    try:
        link = CanLink(can.Bus(interface="socketcan", channel=iface))
        try:
            st = link.status(1, timeout=5.0)
            assert st.node == 1
            assert link.param_get(1, "cond_max") == 10
            assert link.command(1, "CLIMB", 100).ok
            assert link.command(1, "STOP").ok
        finally:
            link.close()
        time.sleep(0.1)
        assert node.poll() is None
    finally:
        node.terminate()
        assert node.wait(10) == 0
