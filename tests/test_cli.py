"""The command line explains itself: plain-text help with defaults and an example for every
command, bad arguments refused in one line with exit code 2 before anything is sent or started
(also under a fuzzer), refusals and faults by name, the [sim] extra named when it is missing,
and a node or hub that says when its bus is wrong."""

from __future__ import annotations

import argparse
import contextlib
import io
import logging
import os
import re
import select
import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ringclimb import cli
from ringclimb.hil.bus.hub import Hub, HubConfig
from ringclimb.host.link import Ack, CommandRefusedError, NodeStatus, fault_names
from ringclimb.protocol.enums import AckResult, ClampState, Command, FaultBit, NodeState, Role

ROOT = Path(__file__).resolve().parents[1]
PARSER = cli.build_parser()


def _env() -> dict[str, str]:
    env = {k: v for k, v in os.environ.items()
           if k not in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")}
    return env


def _commands(parser: argparse.ArgumentParser = PARSER) -> dict[str, argparse.ArgumentParser]:
    """prog → parser of every command and sub-command."""
    return {p.prog: p for p in [parser, *cli._subparsers(parser)]}


def _run(argv: list[str]) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            cli.parse(argv, PARSER)
            code = 0
        except SystemExit as exc:
            code = int(exc.code or 0)
    return code, out.getvalue(), err.getvalue()


def test_every_command_has_plain_help_with_its_defaults_and_an_example() -> None:
    commands = _commands()
    assert {"ringclimb sim", "ringclimb soak", "ringclimb doctor", "ringclimb param set",
            "ringclimb climb", "ringclimb node", "ringclimb hub"} <= set(commands)
    for prog in commands:
        code, out, err = _run([*prog.split()[1:], "--help"])
        assert code == 0 and not err, (prog, err)
        assert "``" not in out and not re.search(r":[a-z]+:`", out), (prog, out)
        assert f"example:\n  {cli.EXAMPLES[prog]}" in out, prog
        usage, _, rest = out.partition("\n\n")
        assert usage.startswith(f"usage: {prog}") and rest.strip(), (prog, "no description")
        parser = commands[prog]
        for action in parser._actions:
            if action.option_strings and action.default not in (None, False, argparse.SUPPRESS):
                assert "default" in (action.help or "").lower() or \
                    "(default: " in out, (prog, action.dest)
    code, out, _ = _run(["climb", "--help"])
    assert "--timeout TIMEOUT     seconds to wait for each answer (default: 1.0)" in out


def test_version() -> None:
    code, out, _ = _run(["--version"])
    assert code == 0 and re.fullmatch(r"ringclimb \S+\n", out)


BAD_ARGUMENTS = [
    (["climb", "-5"], "distance must be positive, not -5"),
    (["climb", "0"], "distance must be positive, not 0"),
    (["climb", "30000"], "distance must be 1..20000 mm, not 30000"),
    (["climb", "ten"], "distance must be an integer, not 'ten'"),
    (["descend", "-1"], "distance must be positive"),
    (["climb"], "the following arguments are required: mm"),
    (["stop", "--node", "3"], "invalid choice: 3 (choose from 1, 2)"),
    (["home", "--timeout", "0"], "timeout must be positive"),
    (["resume", "--timeout", "nan"], "timeout must be a finite number"),
    (["estop", "--retries", "-1"], "retries must be 0 or more"),
    (["status", "--port", "70000"], "port must be 1-65535, not 70000"),
    (["status", "--port", "0"], "port must be 1-65535, not 0"),
    (["status", "--bus-kwargs", "x"], "expected KEY=VALUE"),
    (["monitor", "--count", "0"], "count must be positive"),
    (["monitor", "--duration", "-2"], "duration must be positive"),
    (["param", "set", "step_um", "99999999"], "step_um = 99999999 is out of range: 5000..60000 um"),
    (["param", "get", "stepum"], "unknown parameter 'stepum' (did you mean step_um"),
    (["param", "set", "step_um", "1.5"], "invalid int value: '1.5'"),
    (["param"], "the following arguments are required: ACTION"),
    (["hub", "--port", "70000"], "port must be 1-65535 (0: any free port), not 70000"),
    (["hub", "--bitrate", "5"], "bitrate must be 1000-10000000, not 5"),
    (["hub", "--log", "/etc/passwd/x.log"], "cannot create /etc/passwd/x.log"),
    (["node", "--hub-port", "-1"], "port must be 1-65535, not -1"),
    (["node", "--node", "3"], "invalid choice: '3'"),
    (["node", "--fw", "/nonexistent/ringfw"], "/nonexistent/ringfw does not exist"),
    (["node", "--params-dir", "/etc/passwd/p"], "/etc/passwd is not a folder"),
    (["console", "/dev/pts/0", "--baudrate", "0"], "baud rate must be positive"),
    (["console"], "the following arguments are required: port"),
    (["sim", "--height", "-5"], "height cap must be positive, not -5"),
    (["sim", "--height", "0"], "height cap must be positive, not 0"),
    (["sim", "--out", "/etc/passwd/x"], "cannot create folder /etc/passwd/x"),
    (["sim", "--seed", "-3"], "seed must be 0 or more"),
    (["sim", "--fw", "/nonexistent"], "/nonexistent does not exist"),
    (["soak", "--runs", "0"], "runs must be positive, not 0"),
    (["soak", "--out", "/etc/passwd/y"], "cannot create folder /etc/passwd/y"),
    (["sweep"], "the following arguments are required: SPEC.toml, --out"),
    (["sweep", "hil/campaigns/centring-sweep.toml", "--out", "/etc/passwd/y"],
     "cannot create folder /etc/passwd/y"),
    (["fly"], "invalid choice: 'fly'"),
    ([], "the following arguments are required: COMMAND"),
]


@pytest.mark.parametrize(("argv", "message"), BAD_ARGUMENTS, ids=[" ".join(a) or "(none)"
                                                                 for a, _ in BAD_ARGUMENTS])
def test_a_bad_argument_is_refused_in_one_line_before_anything_runs(argv: list[str],
                                                                    message: str) -> None:
    code, out, err = _run(argv)
    assert code == 2 and not out
    lines = err.splitlines()
    assert len(lines) == 1, err
    assert message in lines[0] and lines[0].startswith("ringclimb"), lines[0]
    assert lines[0].endswith("--help)")


def test_every_command_has_a_bad_argument_test() -> None:
    tested = {" ".join(["ringclimb", *a[:1]]) for a, _ in BAD_ARGUMENTS}
    commands = {p for p in _commands() if len(p.split()) == 2}
    untested = commands - tested - {"ringclimb doctor"}  # doctor takes no argument but --help
    assert not untested, untested


def test_bad_arguments_through_the_real_command_line_print_no_traceback() -> None:
    for argv in (["hub", "--port", "70000"], ["sim", "straight_tube", "--out", "/etc/passwd/x"],
                 ["climb", "-5"], ["sim", "--height", "-5"]):
        proc = subprocess.run([sys.executable, "-m", "ringclimb", *argv], capture_output=True,
                              text=True, timeout=60, env=_env(), check=False)
        assert proc.returncode == 2, (argv, proc.stderr)
        assert len(proc.stderr.splitlines()) == 1 and "Traceback" not in proc.stderr, proc.stderr


def _tokens() -> list[str]:
    words = {"--help", "-h", "--version", "-v", "-5", "0", "1", "2", "70000", "nan", "inf",
             "1e309", "", "x", "/etc/passwd/x", "/dev/null", "step_um", "-", "--", "=", "a=b"}
    for prog, parser in _commands().items():
        words.update(prog.split()[1:])
        for action in parser._actions:
            words.update(action.option_strings)
            words.update(str(c) for c in (action.choices or ()) if isinstance(c, str | int))
    return sorted(words)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.one_of(st.sampled_from(_tokens()), st.text(max_size=12)), max_size=8))
def test_fuzzed_argument_lists_end_in_a_parse_or_a_one_line_usage_error(argv: list[str]) -> None:
    code, _out, err = _run(argv)
    assert code in (0, 2), (argv, code)
    if code == 2:
        assert len(err.splitlines()) == 1, (argv, err)


def test_refusals_and_faults_by_name() -> None:
    ack = Ack(1, 3, Command.CLIMB, AckResult.BAD_ARG, NodeState.IDLE, 20000)
    assert str(CommandRefusedError(ack)) == \
        "climb refused by node 1: distance must be 1..20000 mm"
    ack = Ack(1, 4, Command.CLIMB, AckResult.FAULT_ACTIVE, NodeState.FAULT,
              int(FaultBit.PEER_TIMEOUT | FaultBit.CLAMP))
    assert "a fault is active (PEER_TIMEOUT|CLAMP, state FAULT)" in str(CommandRefusedError(ack))
    assert fault_names(0) == "none" and fault_names(1 << 15) == "0x8000"
    st_ = NodeStatus(1, NodeState.IDLE, Role.GAIT_MASTER, ClampState.CLOSED_CONFIRMED,
                     FaultBit.PEER_TIMEOUT)
    assert "faults PEER_TIMEOUT," in st_.summary()


_NO_SIM = """
import sys
class Block:
    def find_spec(self, name, path=None, target=None):
        if name.split(".")[0] in ("numpy", "matplotlib", "tqdm"):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)
sys.meta_path.insert(0, Block())
from ringclimb.cli import main
sys.exit(main(sys.argv[1:]))
"""


def _without_sim(*argv: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-c", _NO_SIM, *argv], capture_output=True,
                          text=True, timeout=60, env=_env(), check=False)


def test_without_the_sim_extra_the_simulator_commands_name_it() -> None:
    for argv in (["sim", "straight_tube", "--height", "300"], ["soak", "--help"], ["sim"]):
        proc = _without_sim(*argv)
        assert proc.returncode == 2, proc.stderr
        assert proc.stderr.splitlines() == [
            f"ringclimb {argv[0]} needs the [sim] extra (numpy is not installed): "
            "pip install 'ringclimb[sim]'"], proc.stderr
    proc = _without_sim("--help")
    listing = " ".join(proc.stdout.split())
    assert proc.returncode == 0 and "sim run a scenario in the loop (plant + firmware nodes) " \
        "(needs the [sim] extra)" in listing, proc.stdout
    proc = _without_sim("status", "--help")
    assert proc.returncode == 0 and "example:" in proc.stdout
    proc = _without_sim("doctor")
    assert "missing [sim] extra: numpy, matplotlib, tqdm not installed" in proc.stdout


def test_doctor_reports_every_check() -> None:
    proc = subprocess.run([sys.executable, "-m", "ringclimb", "doctor"], capture_output=True,
                          text=True, timeout=60, env=_env(), check=False)
    names = [line[8:].split(":")[0] for line in proc.stdout.splitlines()]
    assert names == ["ringclimb", "ringfw", "libringcore.so", "libplantgeo.so", "[sim] extra",
                     "C compiler", "make", "Cortex-M4 compiler", "QEMU", "clang", "SocketCAN",
                     "hub"], proc.stdout
    env = _env() | {"RINGCLIMB_FW": "/nonexistent/ringfw"}
    proc = subprocess.run([sys.executable, "-m", "ringclimb", "doctor"], capture_output=True,
                          text=True, timeout=60, env=env, check=False)
    assert proc.returncode == 1
    assert "missing ringfw: the firmware node executable (ringfw) is not built" in proc.stdout


# ---------------------------------------------------------------------- a wrong bus
def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def _ringfw(spec: str) -> Iterator[subprocess.Popen[bytes]]:
    fw = os.environ.get("RINGCLIMB_FW", str(ROOT / "build" / "host" / "ringfw"))
    proc = subprocess.Popen([fw, "--node", "1", "--console", "stdio", "--can", spec],
                            stdin=subprocess.PIPE, stdout=subprocess.DEVNULL,
                            stderr=subprocess.PIPE)
    try:
        yield proc
    finally:
        proc.kill()
        proc.wait(10)


def _stderr_lines(proc: subprocess.Popen[bytes], pattern: str, count: int,
                  timeout: float) -> list[tuple[float, str]]:
    """The first ``count`` lines of the process's stderr that match, with when they came."""
    assert proc.stderr is not None
    fd = proc.stderr.fileno()
    found: list[tuple[float, str]] = []
    deadline = time.monotonic() + timeout
    buf = ""
    while len(found) < count and time.monotonic() < deadline:
        ready, _, _ = select.select([fd], [], [], max(0.0, deadline - time.monotonic()))
        if not ready:
            continue
        chunk = os.read(fd, 4096).decode(errors="replace")
        if not chunk:
            break  # the process ended
        buf += chunk
        *lines, buf = buf.split("\n")
        found += [(time.monotonic(), ln) for ln in lines if re.search(pattern, ln)]
    return found


def test_a_node_says_when_its_hub_is_unreachable() -> None:
    port = _free_port()
    with _ringfw(f"socketcand:127.0.0.1:{port}:vcan0") as proc:
        (line,) = _stderr_lines(proc, "bus unreachable", 1, 30)
    assert line[1] == (f"ringfw: bus unreachable: socketcand 127.0.0.1:{port} (Connection "
                       "refused), still trying")


def test_a_node_says_when_its_socketcan_interface_is_missing() -> None:
    with _ringfw("socketcan:nosuchcan0") as proc:
        (line,) = _stderr_lines(proc, "bus unreachable", 1, 30)
    assert line[1].startswith("ringfw: bus unreachable: SocketCAN interface nosuchcan0 (")


@pytest.mark.slow
def test_a_node_repeats_the_warning_every_few_seconds() -> None:
    with _ringfw(f"socketcand:127.0.0.1:{_free_port()}:vcan0") as proc:
        lines = _stderr_lines(proc, "bus unreachable", 2, 60)
    assert len(lines) == 2
    assert 4.0 <= lines[1][0] - lines[0][0] <= 30.0


def _open(port: int, bus: str) -> socket.socket:
    sock = socket.create_connection(("127.0.0.1", port), timeout=5)
    buf = b""
    sock.sendall(f"< open {bus} >".encode())
    while buf.count(b">") < 2:  # < hi > and < ok >
        chunk = sock.recv(1024)
        assert chunk, "hub closed the connection"
        buf += chunk
    assert b"< ok >" in buf
    return sock


def test_the_hub_warns_when_a_client_opens_a_bus_no_one_else_uses(
        caplog: pytest.LogCaptureFixture) -> None:
    hub = Hub(HubConfig(port=0)).start()
    try:
        with caplog.at_level(logging.WARNING, logger="ringclimb.hil.bus.hub"):
            a = _open(hub.port, "vcan0")
            b = _open(hub.port, "vcan0")
            assert not [r for r in caplog.records if "no other client" in r.message]
            c = _open(hub.port, "vcan1")
        warned = [r.message for r in caplog.records if "no other client" in r.message]
        assert len(warned) == 1 and "bus 'vcan1'" in warned[0] and "in use: vcan0" in warned[0]
    finally:
        for s in (a, b, c):
            s.close()
        hub.stop()


def test_a_failed_sim_run_says_which_expectations_it_missed() -> None:
    from ringclimb.hil.sim.simulation import summary

    keys = ("scenario", "result", "target_height_mm", "reached_height_mm",
            "returned_home_error_mm", "sim_time_s", "wall_time_s", "realtime_factor", "intervals",
            "max_centring_error_mm", "ik_max_err_um", "fit_max_err_um", "falls", "collisions")
    report: dict[str, object] = dict.fromkeys(keys, 0)
    report |= {"result": "fail", "invariant_violations": [],
               "checks": {"falls": True, "reach": False, "no_fault": False}}
    lines = summary(report).splitlines()
    assert lines[1].split() == ["result", "fail"]
    assert lines[2].split(None, 1) == ["failed_checks", "reach, no_fault"]
    report |= {"result": "pass", "checks": {"falls": True}}
    assert "failed_checks" not in summary(report)
