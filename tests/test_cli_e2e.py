"""What README.md shows a newcomer, run for real: a hub, two nodes from `ringclimb node`, then
`ringclimb status/param/climb/stop`, `ringclimb monitor`, `ringclimb console`, python-can's own
logger, and `cantools decode` on the hub's log."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import can
import pytest

from ringclimb.hil.bindings.core import ROOT
from ringclimb.host.canlink import open_bus

# the command line against a hub and both nodes, end to end: seconds per test
pytestmark = pytest.mark.slow

PY = sys.executable
BUS = "vcan0"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@dataclass
class Setup:
    port: int
    log: Path
    consoles: dict[int, str]

    def cli(self, *args: str, timeout: float = 20) -> subprocess.CompletedProcess[str]:
        return subprocess.run(
            [PY, "-m", "ringclimb", *args, "--host", "127.0.0.1", "--port", str(self.port)],
            capture_output=True,
            text=True,
            timeout=timeout,
            cwd=ROOT,
        )


@pytest.fixture
def setup(tmp_path: Path, ringfw: Path) -> Iterator[Setup]:
    port = free_port()
    log = tmp_path / "hub.log"
    hub = subprocess.Popen(
        [PY, "-m", "ringclimb", "hub", "--port", str(port), "--log", str(log)],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        cwd=ROOT,
    )
    time.sleep(0.5)
    env = dict(os.environ, RINGCLIMB_FW=str(ringfw))
    nodes = subprocess.Popen(
        [PY, "-m", "ringclimb", "node", "--hub-port", str(port), "--params-dir", str(tmp_path)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        cwd=ROOT,
        env=env,
    )
    consoles: dict[int, str] = {}
    assert nodes.stdout is not None
    for _ in range(2):
        line = nodes.stdout.readline()
        m = re.match(r"node (\d): pid \d+, console (\S+), bus socketcand:", line)
        assert m, line
        consoles[int(m.group(1))] = m.group(2)
    try:
        yield Setup(port, log, consoles)
    finally:
        nodes.terminate()
        assert nodes.wait(10) == 0
        hub.terminate()
        hub.wait(10)


def test_status_param_and_motion_from_the_cli(
    setup: Setup, clamp_inputs: Callable[[can.BusABC, dict[int, bool]], None]
) -> None:
    out = setup.cli("status")
    assert out.returncode == 0, out.stderr
    assert "node 1" in out.stdout and "GAIT_MASTER" in out.stdout and "node 2" in out.stdout
    out = setup.cli("param", "set", "--node", "2", "step_um", "41000")
    assert out.returncode == 1 and "REFUSED_UNCLAMPED" in out.stderr, out  # no clamp confirmed
    bus = open_bus("socketcand", host="127.0.0.1", port=setup.port)
    try:
        clamp_inputs(bus, {1: True, 2: True})  # as the plant would say
    finally:
        bus.shutdown()
    out = setup.cli("param", "set", "--node", "2", "step_um", "41000")
    assert out.returncode == 0, out.stderr
    out = setup.cli("param", "get", "--node", "2", "step_um")
    assert out.returncode == 0 and "41000" in out.stdout, out
    out = setup.cli("param", "set", "--node", "2", "step_um", "1")  # refused before sending
    assert out.returncode == 2 and "out of range: 5000..60000 um" in out.stderr, out
    out = setup.cli("climb", "300")
    assert out.returncode == 0, out.stderr
    # without a plant ring A never reports open after its release: the gait faults within the
    # clamp timeout, so a second climb finds it busy or faulted
    out = setup.cli("climb", "300")
    assert out.returncode == 1 and ("busy" in out.stderr or "a fault is active" in out.stderr), out
    deadline = time.monotonic() + 10.0
    while "node 1, state FAULT" not in (out := setup.cli("status")).stdout:
        assert time.monotonic() < deadline, out.stdout
        time.sleep(0.2)
    assert "faults CLAMP," in out.stdout, out.stdout
    out = setup.cli("resume")
    assert out.returncode == 0, out.stderr
    out = setup.cli("stop")
    assert out.returncode == 0, out.stderr


def test_console_command_drives_a_node(setup: Setup) -> None:
    for crc in ([], ["--crc"]):
        out = subprocess.run(
            [PY, "-m", "ringclimb", "console", setup.consoles[1], *crc],
            input="status\nfit 140 140 140\nget cond_max\n",
            capture_output=True,
            text=True,
            timeout=20,
            cwd=ROOT,
        )
        assert out.returncode == 0, out.stderr
        lines = out.stdout.splitlines()
        assert lines[0].startswith("ok node=1 role=gait_master")
        assert lines[1] == "ok dx_um=0 dy_um=0 r_um=100000"
        assert lines[2].startswith("ok cond_max=10 ")


def test_monitor_and_stock_tools_decode_heartbeats(setup: Setup, tmp_path: Path) -> None:
    out = setup.cli("monitor", "--duration", "1.5", "--only", "Heartbeat*", timeout=30)
    assert out.returncode == 0, out.stderr
    assert "Heartbeat_N1" in out.stdout and "Heartbeat_N2" in out.stdout
    logfile = tmp_path / "pycan.log"
    proc = subprocess.Popen(
        [
            PY,
            "-m",
            "can.logger",
            "-i",
            "socketcand",
            "-c",
            BUS,
            "--bus-kwargs",
            "host=127.0.0.1",
            f"port={setup.port}",
            "tcp_tune=True",
            "-f",
            str(logfile),
        ],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    time.sleep(3.0)
    proc.send_signal(signal.SIGINT)  # the logger closes its file on Ctrl-C
    proc.wait(10)
    text = logfile.read_text()
    assert re.search(r" 081#", text) and re.search(r" 082#", text), text[:400]
    dec = subprocess.run(
        [PY, "-m", "cantools", "decode", "--single-line", str(ROOT / "protocol" / "ringclimb.dbc")],
        input=setup.log.read_text(),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert dec.returncode == 0, dec.stderr
    assert "Heartbeat_N1(" in dec.stdout and "Heartbeat_N2(" in dec.stdout
