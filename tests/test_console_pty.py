"""The firmware's console on a pseudo-terminal, opened with pyserial like any serial port, and its
machine mode (CRC-16/IBM-3740 on every line); the parameter store and text import/export."""

from __future__ import annotations

import subprocess
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import serial
from crc import Calculator, Crc16

from ringclimb.host.params import nv_read_store

CRC16 = Calculator(Crc16.IBM_3740)


def with_crc(text: str) -> str:
    return f"{text}*{CRC16.checksum(text.encode()):04X}"


def check_crc(line: str) -> str:
    body, _, tail = line.rpartition("*")
    assert len(tail) == 4 and int(tail, 16) == CRC16.checksum(body.encode()), line
    return body


class PtyNode:
    def __init__(self, ringfw: Path, *args: str) -> None:
        self.proc = subprocess.Popen(
            [str(ringfw), "--console", "pty", *args],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        assert self.proc.stdout is not None
        first = self.proc.stdout.readline().strip()
        assert first.startswith("console: /dev/pts/"), first
        self.path = first.split(": ", 1)[1]
        self.port = serial.Serial(self.path, 115200, timeout=5)

    def ask(self, line: str) -> str:
        """The reply to ``line`` (its echo in human mode skipped)."""
        self.port.write(line.encode() + b"\r")
        reply = self.port.readline().decode("ascii")
        if reply == line + "\r\n":  # the echo of a human-mode line
            reply = self.port.readline().decode("ascii")
        assert reply.endswith("\r\n"), repr(reply)
        return reply[:-2]

    def close(self) -> int:
        self.port.close()
        self.proc.terminate()
        return self.proc.wait(timeout=10)


@pytest.fixture
def node(ringfw: Path) -> Iterator[PtyNode]:
    n = PtyNode(ringfw)
    yield n
    assert n.close() == 0


def test_pty_console_answers(node: PtyNode) -> None:
    assert node.ask("fit 140 140 140") == "ok dx_um=0 dy_um=0 r_um=100000"
    assert node.ask("version").startswith("ok ringclimb-fw ")
    assert node.ask("status").startswith("ok node=1 role=gait_master state=idle")
    assert node.ask("ik 0 0 450 0 0 0") == "ok legs_um=494583,494583,494583,494583,494583,494583"


def test_machine_mode(node: PtyNode) -> None:
    assert check_crc(node.ask("crc on")) == "ok crc on"
    assert check_crc(node.ask("status")).startswith("err crc")
    assert check_crc(node.ask("fit 140 140 140*0000")).startswith("err crc")
    good = node.ask(with_crc("fit 140 140 140"))
    assert check_crc(good) == "ok dx_um=0 dy_um=0 r_um=100000"
    assert check_crc(node.ask(with_crc("get cond_max"))).startswith("ok cond_max=10 ")
    # a corrupted command is refused and not executed
    cmd = with_crc("set step_um 40000")
    bad = cmd.replace("40000", "50000")
    assert check_crc(node.ask(bad)).startswith("err crc")
    assert check_crc(node.ask(with_crc("get step_um"))).startswith("ok step_um=30000 ")
    assert check_crc(node.ask(with_crc("crc off"))) == "ok crc off"
    assert node.ask("get step_um").startswith("ok step_um=30000 ")


def test_garbage_on_the_pty(node: PtyNode) -> None:
    node.port.write(bytes(range(256)) + b"\r" + b"A" * 1000 + b"\r")
    lines: list[str] = []
    while not (lines and lines[-1].startswith("err line_too_long")):
        line = node.port.readline().decode("ascii", errors="replace")
        assert line and len(lines) < 20, lines
        lines.append(line)
    # the echo of what was typed (Ctrl-C: "^C"), and one error per line: LF, CR, CR, and the
    # long line
    errors = [ln.split(" (")[0] for ln in lines if ln.startswith(("ok", "err"))]
    assert errors == ["err bad_character"] * 3 + ["err line_too_long max=120\r\n"], lines
    assert lines[0] == "^C\r\n" and lines[-2] == "A" * 120 + "\r\n", lines
    assert node.ask("status").startswith("ok node=1")


def test_a_person_typing_sees_an_echo_and_can_edit_the_line(node: PtyNode) -> None:
    """As in miniterm: the typed characters come back, backspace erases, arrow keys are ignored,
    Ctrl-C drops the line; in machine mode nothing is echoed."""
    port = node.port
    port.write(b"verx\x7fsion\r")
    assert port.readline() == b"verx\x08 \x08sion\r\n"
    assert port.readline().startswith(b"ok ringclimb-fw ")
    port.write(b"\x1b[A\x1b[D\x1bOPstatus\r")  # up, left, F1, then a command
    assert port.readline() == b"status\r\n"
    assert port.readline().startswith(b"ok node=1 role=gait_master state=idle")
    port.write(b"climb 300\x03")
    assert port.readline() == b"climb 300^C\r\n"
    assert node.ask("status").startswith("ok node=1 role=gait_master state=idle")  # no climb
    port.write(b"crc on\r")
    assert port.readline() == b"crc on\r\n"
    assert check_crc(port.readline().decode().rstrip()) == "ok crc on"
    port.write(with_crc("version").encode() + b"\r")
    assert check_crc(port.readline().decode().rstrip()).startswith("ok ringclimb-fw ")


def test_motion_commands_and_parameter_interlock(node: PtyNode) -> None:
    assert node.ask("climb 0").startswith("err out_of_range")
    assert node.ask("climb 20001").startswith("err out_of_range")
    assert node.ask("climb 1.5").startswith("err bad_number")
    assert node.ask("climb 300") == "ok climb state=releasing"
    assert node.ask("set step_um 20000").startswith("err refused")
    assert node.ask("climb 300").startswith("err busy")
    # no plant and no other node: ring B's clamp is never confirmed, so the gait must not
    # release anything and must end in a reported fault within the peer timeout (200 ms)
    deadline = time.monotonic() + 3.0
    while "state=fault" not in (st := node.ask("status")):
        assert time.monotonic() < deadline, st
        time.sleep(0.05)
    assert "gait_fault=peer_timeout" in st and "faults=0x00000001" in st, st
    assert node.ask("climb 10").startswith("err fault_active")
    assert node.ask("resume") == "ok resume state=idle"
    assert node.ask("set step_um 20000").startswith("ok step_um=20000")
    assert node.ask("estop") == "ok estop state=estop"
    assert node.ask("climb 10").startswith("err fault_active")
    assert node.ask("resume") == "ok resume state=idle"


def test_node_2_is_not_the_gait_master(ringfw: Path) -> None:
    n = PtyNode(ringfw, "--node", "2")
    try:
        assert n.ask("status").startswith("ok node=2 role=follower")
        assert n.ask("climb 100").startswith("err not_master")
    finally:
        assert n.close() == 0


def run(ringfw: Path, *args: str, stdin: bytes = b"") -> subprocess.CompletedProcess[bytes]:
    return subprocess.run([str(ringfw), *args], input=stdin, capture_output=True, timeout=20)


def test_params_store_round_trip(ringfw: Path, tmp_path: Path) -> None:
    f = tmp_path / "node1.params"
    out = run(ringfw, "--console", "stdio", "--params", str(f), stdin=b"set step_um 45000\n")
    assert out.returncode == 0 and out.stdout.startswith(b"ok step_um=45000"), out
    stored = nv_read_store(f.read_bytes())
    assert stored is not None and stored["step_um"] == 45000
    assert not (tmp_path / "node1.params.tmp").exists()
    out = run(ringfw, "--console", "stdio", "--params", str(f), stdin=b"get step_um\nstatus\n")
    assert out.stdout.startswith(b"ok step_um=45000")
    assert b" params=stored " in out.stdout and b"faults=0x00000000" in out.stdout


def test_params_import_and_export(ringfw: Path, tmp_path: Path) -> None:
    text = tmp_path / "in.txt"
    text.write_text("# a comment\nstep_um = 41000\nheartbeat_ms=90\n")
    f = tmp_path / "node1.params"
    out = run(ringfw, "--params", str(f), "--params-import", str(text),
              "--params-export", str(tmp_path / "out.txt"))
    assert out.returncode == 0, out.stderr
    exported = (tmp_path / "out.txt").read_text()
    assert "step_um=41000\n" in exported and "heartbeat_ms=90\n" in exported
    stored = nv_read_store(f.read_bytes())
    assert stored is not None and stored["step_um"] == 41000 and stored["heartbeat_ms"] == 90
    # the exported text imports again (a user edits it)
    out = run(ringfw, "--console", "stdio", "--params-import", str(tmp_path / "out.txt"),
              stdin=b"get heartbeat_ms\n")
    assert out.stdout.startswith(b"ok heartbeat_ms=90")


@pytest.mark.parametrize(
    ("content", "message"),
    [
        ("step_um=45000\nbogus=1\n", "unknown parameter 'bogus'"),
        ("step_um=fast\n", "not an integer"),
        ("step_um=1\n", "outside 5000..60000"),
        ("leg_min_um=590000\n", "inconsistent"),
        ("just words\n", "expected name=value"),
        ("step_um=" + "9" * 400 + "\n", "line too long"),
    ],
)
def test_broken_params_text_is_refused(
    ringfw: Path, tmp_path: Path, content: str, message: str
) -> None:
    f = tmp_path / "bad.txt"
    f.write_text(content)
    out = run(ringfw, "--console", "stdio", "--params", str(tmp_path / "s.params"),
              "--params-import", str(f))
    assert out.returncode == 2
    assert message in out.stderr.decode(), out.stderr
    assert nv_read_store((tmp_path / "s.params").read_bytes()) is None  # nothing stored


def test_a_text_file_given_as_the_store_is_named_and_left_unchanged(ringfw: Path,
                                                                   tmp_path: Path) -> None:
    f = tmp_path / "node1.params"
    f.write_text("step_um=45000\n")
    out = run(ringfw, "--console", "stdio", "--params", str(f))
    assert out.returncode == 0  # the node boots, on defaults with PARAM_LOST
    assert "looks like a name=value text file: load it with --params-import" in out.stderr.decode()
    assert f.read_text() == "step_um=45000\n"


@pytest.mark.parametrize(
    "args",
    [
        ["--console", "tty"],
        ["--node", "3", "--console", "stdio"],
        ["--console", "stdio", "--clock", "sim"],
        ["--console", "stdio", "--can", "udp:1.2.3.4"],
        ["--console", "stdio", "--can", "socketcand:127.0.0.1:notaport:x"],
        ["--console", "stdio", "--bogus"],
    ],
)
def test_bad_command_lines(ringfw: Path, args: list[str]) -> None:
    out = run(ringfw, *args)
    assert out.returncode == 2
    assert out.stderr.startswith(b"ringfw: ")
