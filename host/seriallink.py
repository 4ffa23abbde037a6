"""The nodes over their serial consoles (pyserial), in machine mode.

:class:`SerialLink` implements :class:`host.link.Link`, so a caller drives the robot the same way
over a console as over CAN.  On opening, each port is switched to machine mode (``crc on``): every
command then carries a CRC-16/IBM-3740 and every reply's CRC is checked; a reply that fails it
is an error, never acted on.
"""

from __future__ import annotations

import logging
import re
import threading
import time
from collections.abc import Callable, Mapping

import serial
from crc import Calculator, Crc16

from ringclimb.host.link import (
    Ack,
    CommandRefusedError,
    Link,
    LinkError,
    LinkTimeoutError,
    NodeStatus,
    ParamError,
    parse_command,
)
from ringclimb.host.params import param_name
from ringclimb.protocol.enums import (
    AckResult,
    ClampState,
    Command,
    FaultBit,
    NodeState,
    ParamStatus,
    RejectReason,
    Role,
)

log = logging.getLogger(__name__)
_CRC16 = Calculator(Crc16.IBM_3740)
_CLAMP_NAMES = {"closed": ClampState.CLOSED_CONFIRMED}
_COMMAND_WORDS = {
    Command.CLIMB: "climb",
    Command.DESCEND: "descend",
    Command.STOP: "stop",
    Command.HOME: "home",
    Command.ESTOP: "estop",
    Command.RESUME: "resume",
}


def crc16(text: str) -> int:
    return int(_CRC16.checksum(text.encode("ascii")))


def with_crc(text: str) -> str:
    """A machine-mode line: the text, '*', its CRC-16/IBM-3740 in four hex digits."""
    return f"{text}*{crc16(text):04X}"


def strip_crc(line: str) -> str:
    """The text of a machine-mode reply; LinkError when its CRC is missing or wrong."""
    body, star, tail = line.rpartition("*")
    if not star or len(tail) != 4:
        raise LinkError(f"reply without a CRC: {line!r}")
    try:
        want = int(tail, 16)
    except ValueError:
        raise LinkError(f"reply with a malformed CRC: {line!r}") from None
    if crc16(body) != want:
        raise LinkError(f"reply CRC mismatch: {line!r}")
    return body


def _fields(text: str) -> dict[str, str]:
    return dict(m.groups() for m in re.finditer(r"(\w+)=(\S+)", text))


def skip_echo(readline: Callable[[], str], sent: str) -> str:
    """The reply to ``sent``: a console on a terminal echoes a human-mode line (and an empty one)
    before it answers, so the echo is skipped."""
    for _ in range(3):
        line = readline()
        if line not in ("", sent):
            return line
    return line


class SerialLink(Link):
    """Nodes reached through their consoles: ``SerialLink({1: "/dev/pts/3", 2: "/dev/pts/4"})``.

    ``ports`` maps node numbers to a port name (anything ``serial.serial_for_url`` opens) or an
    open ``serial.Serial``.
    """

    def __init__(self, ports: Mapping[int, str | serial.SerialBase], *, baudrate: int = 115200,
                 timeout: float = 1.0) -> None:
        self._ports: dict[int, serial.SerialBase] = {}
        self._locks: dict[int, threading.Lock] = {}
        self.timeout = timeout
        try:
            for node, port in ports.items():
                if isinstance(port, serial.SerialBase):
                    sp = port
                else:
                    sp = serial.serial_for_url(port, baudrate=baudrate, timeout=timeout)
                self._ports[node] = sp
                self._locks[node] = threading.Lock()
                self._enter_machine_mode(node)
        except Exception:
            self.close()
            raise

    def _enter_machine_mode(self, node: int) -> None:
        sp = self._ports[node]
        sp.reset_input_buffer()
        # a fresh line first (discards any half-typed input), then `crc on` in human mode
        sp.write(b"\r")
        time.sleep(0.05)
        sp.reset_input_buffer()
        sp.write(b"crc on\r")
        reply = skip_echo(lambda: self._readline(node, self.timeout), "crc on")
        if strip_crc(reply) != "ok crc on":
            raise LinkError(f"node {node}: could not enter machine mode: {reply!r}")

    def _readline(self, node: int, timeout: float) -> str:
        sp = self._ports[node]
        sp.timeout = timeout
        raw = sp.readline()
        if not raw.endswith(b"\n"):
            raise LinkTimeoutError(f"node {node}: no reply within {timeout:g} s")
        return raw.decode("ascii", errors="replace").rstrip("\r\n")

    def ask(self, node: int, text: str, timeout: float | None = None) -> str:
        """Send one console command and return its reply text (CRC checked and removed)."""
        if node not in self._ports:
            raise ValueError(f"no console for node {node} (have {sorted(self._ports)})")
        with self._locks[node]:
            sp = self._ports[node]
            sp.reset_input_buffer()
            sp.write(with_crc(text).encode("ascii") + b"\r")
            reply = strip_crc(self._readline(node, self.timeout if timeout is None else timeout))
        log.debug("node %d: %s -> %s", node, text, reply)
        return reply

    # ------------------------------------------------------------------ Link
    def status(self, node: int, timeout: float = 1.0) -> NodeStatus:
        reply = self.ask(node, "status", timeout)
        if not reply.startswith("ok "):
            raise LinkError(f"node {node}: status failed: {reply}")
        f = _fields(reply)
        clamp = _CLAMP_NAMES.get(f["clamp"]) or ClampState[f["clamp"].upper()]
        return NodeStatus(
            node=int(f["node"]),
            state=NodeState[f["state"].upper()],
            role=Role[f["role"].upper()],
            clamp=clamp,
            faults=FaultBit(int(f["faults"], 16) & 0xFFFF),
            free=clamp == ClampState.OPEN,
            sim_clock=f.get("clock") == "sim",
            rejected=int(f["rejected"]),
            rx_frames=int(f["rx"]),
            last_reject=RejectReason[f["last_reject"].upper()],
        )

    def _param_name(self, param: int | str) -> str:
        return param_name(param) if isinstance(param, int) else param

    @staticmethod
    def _param_error(node: int, param: int | str, reply: str) -> ParamError:
        if reply.startswith("err unknown_parameter"):
            status = ParamStatus.UNKNOWN_ID
        elif reply.startswith("err refused_unclamped"):
            status = ParamStatus.REFUSED_UNCLAMPED
        elif reply.startswith("err refused"):
            status = ParamStatus.REFUSED_MOVING
        elif reply.startswith("err store_failed"):
            status = ParamStatus.STORE_FAILED
        else:
            status = ParamStatus.OUT_OF_RANGE
        return ParamError(node, param, status)

    def param_get(self, node: int, param: int | str, timeout: float = 1.0) -> int:
        name = self._param_name(param)
        reply = self.ask(node, f"get {name}", timeout)
        m = re.match(rf"ok {re.escape(name)}=(-?\d+) ", reply)
        if not m:
            raise self._param_error(node, param, reply)
        return int(m.group(1))

    def param_set(self, node: int, param: int | str, value: int, timeout: float = 1.0) -> int:
        name = self._param_name(param)
        reply = self.ask(node, f"set {name} {int(value)}", timeout)
        m = re.match(rf"ok {re.escape(name)}=(-?\d+) ", reply)
        if not m:
            raise self._param_error(node, param, reply)
        return int(m.group(1))

    def command(self, node: int, cmd: Command | str, arg: int = 0, timeout: float = 1.0,
                check: bool = True) -> Ack:
        command = parse_command(cmd)
        if command not in _COMMAND_WORDS:
            raise ValueError(f"{command.name} is not available on the console")
        word = _COMMAND_WORDS[command]
        text = f"{word} {int(arg)}" if command in (Command.CLIMB, Command.DESCEND) else word
        reply = self.ask(node, text, timeout)
        m = re.fullmatch(r"(ok|err) (\w+) state=(\w+)", reply)
        if m:
            result = AckResult.OK if m.group(1) == "ok" else AckResult[m.group(2).upper()]
            state = NodeState[m.group(3).upper()]
        elif reply.startswith(("err out_of_range", "err bad_number")):
            result = AckResult.BAD_ARG
            state = self.status(node, timeout).state
        else:
            raise LinkError(f"node {node}: {text}: {reply}")
        ack = Ack(node=node, seq=0, command=command, result=result, state=state)
        if check and not ack.ok:
            raise CommandRefusedError(ack)
        return ack

    def close(self) -> None:
        for node, sp in list(self._ports.items()):
            try:
                if sp.is_open:
                    sp.write(with_crc("crc off").encode("ascii") + b"\r")
                    sp.flush()
                    sp.close()
            except (OSError, serial.SerialException) as exc:
                log.debug("node %d: close: %s", node, exc)
        self._ports.clear()
