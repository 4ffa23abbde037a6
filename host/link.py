"""The transport-independent interface to the robot's nodes.

:class:`Link` is what callers program against; :class:`host.canlink.CanLink` implements it
over CAN (any python-can bus) and a ``SerialLink`` implements it over a node's console. Both
raise the exceptions below, so callers do not care which transport they use.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from types import TracebackType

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


class LinkError(Exception):
    """Base class of every error a Link raises."""


class LinkTimeoutError(LinkError, TimeoutError):
    """The node did not answer in time."""


#: the largest distance a CLIMB/DESCEND may ask for (the firmware's RC_CLIMB_MAX_MM; a refusal
#: for a bad distance carries it in the ack's detail)
CLIMB_MAX_MM = 20_000


def fault_names(bits: int) -> str:
    """Active fault bits by name (``PEER_TIMEOUT|ESTOP``), ``none`` for 0."""
    names = [f.name or "" for f in FaultBit if f.value & bits]
    unknown = bits & ~sum(f.value for f in FaultBit)
    if unknown:
        names.append(f"0x{unknown:x}")
    return "|".join(names) if names else "none"


def refusal_reason(ack: Ack) -> str:
    """Why a node refused a command, in words, with the limit that was hit."""
    res, cmd, state = ack.result, ack.command, ack.state.name
    if res is AckResult.BAD_ARG and cmd in (Command.CLIMB, Command.DESCEND):
        return f"distance must be 1..{ack.detail or CLIMB_MAX_MM} mm"
    if res is AckResult.FAULT_ACTIVE:
        return f"a fault is active ({fault_names(ack.detail)}, state {state}): resume first"
    if res is AckResult.BUSY:
        return f"the robot is busy (state {state}): stop it or wait"
    if res is AckResult.REFUSED_STATE:
        return f"not allowed in state {state}"
    if res is AckResult.INTERLOCK:
        return "clamp interlock: the other ring is not confirmed clamped"
    if res is AckResult.NOT_MASTER:
        return f"node {ack.node} is not the gait master (motion commands go to node 1)"
    if res is AckResult.UNKNOWN_COMMAND:
        return "the node does not know this command"
    return f"{res.name} (state {state}, detail {ack.detail})"


class CommandRefusedError(LinkError):
    """The node answered a command with a refusal (the ack says why)."""

    def __init__(self, ack: Ack) -> None:
        super().__init__(f"{ack.command.name.lower()} refused by node {ack.node}: "
                         f"{refusal_reason(ack)}")
        self.ack = ack


#: what a parameter status means, for messages
PARAM_STATUS_TEXT = {
    ParamStatus.UNKNOWN_ID: "no such parameter on the node",
    ParamStatus.OUT_OF_RANGE: "value out of range",
    ParamStatus.READ_ONLY: "read-only",
    ParamStatus.REFUSED_MOVING: "the robot is not idle (moving, stopped, e-stopped or in "
                                "fault): parameters change only while it is idle",
    ParamStatus.BAD_OP: "the node does not know this operation",
    ParamStatus.STORE_FAILED: "not stored (non-volatile write failed), nothing changed",
    ParamStatus.REFUSED_UNCLAMPED: "a ring is not confirmed clamped: parameters change only "
                                   "with both rings clamped",
}


class ParamError(LinkError):
    """A parameter request was answered with an error status."""

    def __init__(self, node: int, param: int | str, status: ParamStatus) -> None:
        text = PARAM_STATUS_TEXT.get(status, status.name)
        super().__init__(f"node {node} parameter {param}: {text} ({status.name})")
        self.node = node
        self.param = param
        self.status = status


@dataclass(frozen=True)
class Ack:
    """A node's acknowledgement of a command."""

    node: int
    seq: int
    command: Command
    result: AckResult
    state: NodeState
    detail: int = 0

    @property
    def ok(self) -> bool:
        return self.result is AckResult.OK


@dataclass(frozen=True)
class NodeStatus:
    """What a node reports about itself (heartbeat, plus counters when known)."""

    node: int
    state: NodeState
    role: Role
    clamp: ClampState
    faults: FaultBit
    free: bool = False
    sim_clock: bool = False
    uptime_s: int = 0
    interval: int = 0
    rejected: int = 0  #: rejected frames (low 8 bits from the heartbeat, 16 from Status)
    rx_frames: int | None = None
    last_reject: RejectReason | None = None
    age_s: float = 0.0  #: how old the newest information is

    def summary(self) -> str:
        faults = fault_names(int(self.faults))
        parts = [
            f"node {self.node}",
            f"state {self.state.name}",
            f"role {self.role.name}",
            f"clamp {self.clamp.name}",
            f"faults {faults}",
            f"free {int(self.free)}",
            f"uptime {self.uptime_s} s",
            f"interval {self.interval}",
            f"rejected {self.rejected}",
        ]
        if self.rx_frames is not None:
            parts.append(f"rx {self.rx_frames}")
        if self.last_reject not in (None, RejectReason.NONE):
            assert self.last_reject is not None
            parts.append(f"last reject {self.last_reject.name}")
        return ", ".join(parts)


class Link(abc.ABC):
    """One connection to the robot's nodes (node 1 = ring A, node 2 = ring B)."""

    @abc.abstractmethod
    def status(self, node: int, timeout: float = 1.0) -> NodeStatus:
        """The node's current status; LinkTimeoutError when it cannot be had within ``timeout``."""

    @abc.abstractmethod
    def param_get(self, node: int, param: int | str, timeout: float = 1.0) -> int:
        """Read a parameter (by name or id); ParamError / LinkTimeoutError on failure."""

    @abc.abstractmethod
    def param_set(self, node: int, param: int | str, value: int, timeout: float = 1.0) -> int:
        """Write a parameter; returns the value the node now holds."""

    @abc.abstractmethod
    def command(self, node: int, cmd: Command | str, arg: int = 0, timeout: float = 1.0,
                check: bool = True) -> Ack:
        """Send a command and wait for its acknowledgement.

        Raises LinkTimeoutError without an answer and, when ``check``, CommandRefusedError
        for a refusal.
        """

    @abc.abstractmethod
    def close(self) -> None:
        """Release the transport."""

    # conveniences, the same for every transport
    def climb(self, mm: int, node: int = 1, timeout: float = 1.0) -> Ack:
        return self.command(node, Command.CLIMB, mm, timeout)

    def descend(self, mm: int, node: int = 1, timeout: float = 1.0) -> Ack:
        return self.command(node, Command.DESCEND, mm, timeout)

    def stop(self, node: int = 1, timeout: float = 1.0) -> Ack:
        return self.command(node, Command.STOP, 0, timeout)

    def home(self, node: int = 1, timeout: float = 1.0) -> Ack:
        return self.command(node, Command.HOME, 0, timeout)

    def __enter__(self) -> Link:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()


def parse_command(cmd: Command | str | int) -> Command:
    """Command from an enum, its name (any case) or its number."""
    if isinstance(cmd, Command):
        return cmd
    if isinstance(cmd, int):
        return Command(cmd)
    try:
        return Command[cmd.strip().upper()]
    except KeyError as exc:
        raise ValueError(f"unknown command {cmd!r}") from exc
