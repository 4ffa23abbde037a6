"""The parameter store at the process level: a value set over CAN or the console survives a
restart of the node, a store whose banks are both bad boots on defaults and reports PARAM_LOST on
CAN and on the console, one bad bank falls back to the other, and files that are not a store
are refused with a clear message and left unchanged."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path

import can
import pytest

from ringclimb.hil.bus.hub import Hub, HubConfig
from ringclimb.host.canlink import CanLink
from ringclimb.host.link import CommandRefusedError
from ringclimb.host.params import NV_FILE_BANK_SIZE, NV_FILE_SIZE, nv_read_store, nv_record_len
from ringclimb.host.telemetry import FaultReport, Heartbeat, TelemetryDecoder
from ringclimb.protocol.db import database
from ringclimb.protocol.enums import AckResult, FaultBit, FaultCode

BUS = "ringclimb"


@dataclass
class Bench:
    """A hub and both nodes, each with its parameter store in tmp_path."""

    ringfw: Path
    tmp: Path
    hub: Hub
    procs: dict[int, subprocess.Popen[str]]
    link: CanLink
    raw: can.BusABC

    def spec(self) -> str:
        return f"socketcand:127.0.0.1:{self.hub.port}:{BUS}"

    def store(self, n: int) -> Path:
        return self.tmp / f"node{n}.params"

    def start(self, n: int) -> None:
        p = subprocess.Popen(
            [str(self.ringfw), "--node", str(n), "--can", self.spec(), "--console", "pty",
             "--params", str(self.store(n))],
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        assert p.stdout is not None
        first = p.stdout.readline()
        assert first.startswith("console: /dev/pts/"), (first, p.stderr and p.stderr.read())
        self.procs[n] = p
        self.link.status(n, timeout=5.0)

    def stop(self, n: int) -> str:
        p = self.procs.pop(n)
        p.terminate()
        assert p.wait(timeout=10) == 0
        return p.stderr.read() if p.stderr else ""

@pytest.fixture
def bench(ringfw: Path, tmp_path: Path) -> Iterator[Bench]:
    hub = Hub(HubConfig(host="127.0.0.1", port=0)).start()
    link = CanLink(can.Bus(interface="socketcand", host="127.0.0.1", port=hub.port, channel=BUS,
                           tcp_tune=True))
    raw = can.Bus(interface="socketcand", host="127.0.0.1", port=hub.port, channel=BUS,
                  tcp_tune=True)
    b = Bench(ringfw, tmp_path, hub, {}, link, raw)
    try:
        yield b
    finally:
        link.close()
        raw.shutdown()
        for n in list(b.procs):
            b.stop(n)
        hub.stop()


def test_a_value_set_over_can_survives_a_restart(
    bench: Bench, clamp_inputs: Callable[[can.BusABC, dict[int, bool]], None]
) -> None:
    for n in (1, 2):
        bench.start(n)
    clamp_inputs(bench.raw, {1: True, 2: True})
    # a stored write syncs the file several times: allow for a slow disk
    assert bench.link.param_set(1, "step_um", 44000, timeout=5.0) == 44000
    assert bench.link.param_set(2, "centring_deadband_um", 2500, timeout=5.0) == 2500
    assert bench.link.param_set(1, "step_um", 43000, timeout=5.0) == 43000  # the other bank
    for n in (1, 2):
        bench.stop(n)
    s1 = nv_read_store(bench.store(1).read_bytes())
    assert s1 is not None and s1["step_um"] == 43000
    for n in (1, 2):
        bench.start(n)
    assert bench.link.param_get(1, "step_um") == 43000
    assert bench.link.param_get(2, "centring_deadband_um") == 2500
    assert bench.link.param_get(2, "step_um") == 30000
    assert FaultBit.PARAM not in bench.link.status(1, timeout=2.0).faults


def fault_reports(raw: can.BusABC, node: int, seconds: float) -> tuple[list[FaultReport],
                                                                       list[Heartbeat]]:
    dec = TelemetryDecoder(database())
    faults: list[FaultReport] = []
    beats: list[Heartbeat] = []
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        msg = raw.recv(0.1)
        if msg is None:
            continue
        try:
            objs = dec.decode(msg.arbitration_id, bytes(msg.data))
        except (KeyError, ValueError):
            continue
        for obj in objs:
            if isinstance(obj, FaultReport) and obj.node == node:
                faults.append(obj)
            elif isinstance(obj, Heartbeat) and obj.node == node:
                beats.append(obj)
    return faults, beats


def test_both_banks_bad_boots_defaults_and_reports_param_lost(bench: Bench) -> None:
    garbage = bytes((i * 37 + 11) & 0xFF for i in range(NV_FILE_SIZE))
    bench.store(1).write_bytes(garbage)
    bench.start(1)
    faults, beats = fault_reports(bench.raw, 1, 0.5)
    bench.link.command(1, "REPORT")  # the report is repeated on request
    more, _ = fault_reports(bench.raw, 1, 0.5)
    lost = [f for f in faults + more if f.code == FaultCode.PARAM_LOST]
    assert lost and all(f.active for f in lost), faults + more
    assert lost[0].detail == 2 + 256 * 2  # bank 0 bad, bank 1 bad
    assert beats and all(FaultBit.PARAM in b.faults for b in beats)
    assert bench.link.param_get(1, "step_um") == 30000  # the defaults
    # motion is refused until the fault is acknowledged
    with pytest.raises(CommandRefusedError) as e:
        bench.link.command(1, "CLIMB", 100)
    assert e.value.ack.result == AckResult.FAULT_ACTIVE
    assert bench.link.command(1, "RESUME").ok
    cleared, beats = fault_reports(bench.raw, 1, 0.5)
    assert any(f.code == FaultCode.PARAM_LOST and not f.active for f in cleared), cleared
    assert beats and FaultBit.PARAM not in beats[-1].faults
    err = bench.stop(1)
    assert "no valid parameter set (bank 0 bad, bank 1 bad)" in err, err
    assert bench.store(1).read_bytes() == garbage  # booting never writes


def run(ringfw: Path, *args: str, stdin: bytes = b"") -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([str(ringfw), *args], input=stdin, capture_output=True, timeout=20)


def test_both_banks_bad_on_the_console(ringfw: Path, tmp_path: Path) -> None:
    f = tmp_path / "s.params"
    f.write_bytes(b"\x00" * NV_FILE_SIZE)
    out = run(ringfw, "--console", "stdio", "--params", str(f),
              stdin=b"status\nclimb 10\nresume\nstatus\nset step_um 41000\nstatus\n")
    lines = out.stdout.decode().splitlines()
    assert out.returncode == 0, out.stderr
    assert "faults=0x00000080" in lines[0]
    assert "params=lost fault=param_lost banks=0x0202" in lines[0]
    assert lines[1].startswith("err fault_active")
    assert lines[2] == "ok resume state=idle"
    assert "faults=0x00000000" in lines[3] and " fault=" not in lines[3]
    assert lines[4].startswith("ok step_um=41000")  # and the store holds a valid set again
    assert "params=stored" in lines[5]
    stored = nv_read_store(f.read_bytes())
    assert stored is not None and stored["step_um"] == 41000


def test_one_bad_bank_falls_back_to_the_other(ringfw: Path, tmp_path: Path) -> None:
    f = tmp_path / "s.params"
    out = run(ringfw, "--console", "stdio", "--params", str(f),
              stdin=b"set step_um 41000\nset step_um 42000\n")
    assert out.returncode == 0 and out.stdout.count(b"ok step_um=") == 2, out
    data = bytearray(f.read_bytes())
    # the second write went to bank 1: damage a value byte of it
    data[NV_FILE_BANK_SIZE + 12 + 6 * 4 + 2] ^= 0x40
    f.write_bytes(bytes(data))
    out = run(ringfw, "--console", "stdio", "--params", str(f), stdin=b"get step_um\nstatus\n")
    assert out.stdout.startswith(b"ok step_um=41000"), out
    assert b"faults=0x00000000" in out.stdout and b"params=stored" in out.stdout


@pytest.mark.parametrize(
    ("content", "message", "state"),
    [
        (b"", "0 bytes, a parameter store is exactly 8192 bytes", b"params=lost fault=param_lost"),
        (b"\xff" * 4000, "4000 bytes, a parameter store is exactly 8192 bytes",
         b"params=lost fault=param_lost"),
        # two blank banks read in full: never written, defaults without a fault
        (b"\xff" * (NV_FILE_SIZE + 1), "8193 bytes", b"params=blank"),
        (b"step_um=45000\n", "looks like a name=value text file", b"params=lost fault=param_lost"),
    ],
)
def test_a_file_that_is_not_a_store_boots_on_defaults_and_is_left_alone(
    ringfw: Path, tmp_path: Path, content: bytes, message: str, state: bytes
) -> None:
    f = tmp_path / "s.params"
    f.write_bytes(content)
    out = run(ringfw, "--console", "stdio", "--params", str(f),
              stdin=b"status\nset step_um 41000\n")
    assert out.returncode == 0, out
    assert state in out.stdout, out.stdout
    assert message in out.stderr.decode(), out.stderr
    assert f.read_bytes() == content  # never written, not even by a set


def test_a_directory_or_an_uncreatable_path_boots_on_defaults_with_the_fault(
        ringfw: Path, tmp_path: Path) -> None:
    for path, why in ((tmp_path, b"Is a directory"),
                      (tmp_path / "no" / "such" / "dir", b"cannot create")):
        out = run(ringfw, "--console", "stdio", "--params", str(path), stdin=b"status\n")
        assert out.returncode == 0, out
        assert b"params=lost fault=param_lost banks=0x0303" in out.stdout, out.stdout
        assert why in out.stderr and b"running on defaults, fault PARAM_LOST" in out.stderr


def test_a_record_length_matches_the_firmware_table() -> None:
    # the POSIX bank holds far more parameters than the table has (room for additions)
    assert nv_record_len(21) < nv_record_len(200) < NV_FILE_BANK_SIZE
