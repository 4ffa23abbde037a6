"""Decoded CAN frames as typed Python objects.

:class:`TelemetryDecoder` turns raw frames into the dataclasses below. Single-frame messages
decode directly; the multiplexed telemetry sets (Centring, IkPose, IkLegs: one value per frame,
all frames of one interval carrying the same ``Interval``) are assembled and produced once the
whole set of an interval has arrived.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Any, Final

from cantools.database.can import Database, Message

from ringclimb.protocol import database
from ringclimb.protocol.enums import (
    AckResult,
    ClampAction,
    ClampState,
    Command,
    FaultBit,
    FaultCode,
    FitMethod,
    FitStatus,
    IkVerdict,
    NodeState,
    ParamOp,
    ParamStatus,
    PoseFrame,
    RejectReason,
    Role,
)

_NODE_SUFFIX = re.compile(r"^(?P<base>\w+?)_N(?P<node>[12])$")


def split_name(name: str) -> tuple[str, int | None]:
    """``Heartbeat_N2`` → ("Heartbeat", 2); ``HostCommand`` → ("HostCommand", None)."""
    m = _NODE_SUFFIX.match(name)
    if m is None:
        return name, None
    return m.group("base"), int(m.group("node"))


@dataclass(frozen=True)
class Heartbeat:
    node: int
    state: NodeState
    role: Role
    free: bool
    sim_clock: bool
    clamp: ClampState
    faults: FaultBit
    uptime_s: int
    rejected_low: int
    interval_low: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class Status:
    node: int
    rx_frames: int
    rejected: int
    last_reject: RejectReason
    last_reject_id: int
    protocol_version: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class Progress:
    node: int
    travel_um: int
    target_um: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class ClampReport:
    """ClampState_Nn."""

    node: int
    state: ClampState
    pad_contact: int
    closed_sw: bool
    open_sw: bool
    release: bool
    req_seq: int
    time_in_state_ms: int
    counter: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class ClampRequest:
    node: int  #: the requesting node
    request: ClampAction
    seq: int
    counter: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class HostCommandFrame:
    target: int
    command: Command
    seq: int
    arg: int
    counter: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class CommandAck:
    node: int
    seq: int
    command: Command
    result: AckResult
    state: NodeState
    detail: int
    counter: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class FaultReport:
    node: int
    active: bool
    code: FaultCode
    count: int
    detail: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class ParamRequest:
    target: int
    op: ParamOp
    seq: int
    param_id: int
    value: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class ParamReply:
    node: int
    seq: int
    op: ParamOp
    status: ParamStatus
    param_id: int
    value: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class CentringResult:
    """One interval's circle fit, at the firmware's precision (µm/256) and the readings used."""

    node: int
    interval: int
    dx_q8: int
    dy_q8: int
    radius_q8: int
    readings_um: tuple[int, int, int]
    fit_status: FitStatus
    method: FitMethod
    valid_mask: int
    used_mask: int
    timestamp: float = 0.0

    @property
    def dx_um(self) -> float:
        return self.dx_q8 / 256.0

    @property
    def dy_um(self) -> float:
        return self.dy_q8 / 256.0

    @property
    def radius_um(self) -> float:
        return self.radius_q8 / 256.0


@dataclass(frozen=True)
class IkPose:
    """The pose fed to IK in one interval (position µm, rotation Q30 row-major, step µm)."""

    node: int
    interval: int
    pos_um: tuple[int, int, int]
    rot_q30: tuple[int, ...]
    step_um: int
    verdict: IkVerdict
    frame: PoseFrame
    timestamp: float = 0.0


@dataclass(frozen=True)
class IkLegs:
    """The six leg lengths commanded in one interval (µm/256)."""

    node: int
    interval: int
    legs_q8: tuple[int, ...]
    verdict: IkVerdict
    limit_mask: int
    timestamp: float = 0.0


@dataclass(frozen=True)
class SimFrame:
    """Any simulation I/O frame (0x700-0x7EF): name and raw signal values."""

    name: str
    node: int | None
    signals: dict[str, int]
    timestamp: float = 0.0


Telemetry = (
    Heartbeat | Status | Progress | ClampReport | ClampRequest | HostCommandFrame | CommandAck
    | FaultReport | ParamRequest | ParamReply | CentringResult | IkPose | IkLegs | SimFrame
)

#: values per telemetry set (one frame each, indexed 0..size-1), by the set's message base name
SET_SIZES: Final[dict[str, int]] = {"Centring": 6, "IkPose": 13, "IkLegs": 6}


@dataclass
class _SetState:
    interval: int = -1
    values: dict[int, int] = field(default_factory=dict)
    common: dict[str, int] = field(default_factory=dict)


def _mux_value(msg: Message, signals: dict[str, Any]) -> int:
    """The multiplexed value of a set frame (the only signal starting at bit 16)."""
    for sig in msg.signals:
        if sig.multiplexer_ids and sig.name in signals:
            return int(signals[sig.name])
    raise KeyError("no multiplexed value in frame")


@dataclass
class TelemetryDecoder:
    """Frame → typed objects. Keeps per-set assembly state; one decoder per receiver."""

    db: Database | None = None
    _sets: dict[str, _SetState] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        if self.db is None:
            self.db = database()

    def message(self, frame_id: int) -> Message | None:
        assert self.db is not None
        try:
            return self.db.get_message_by_frame_id(frame_id)
        except KeyError:
            return None

    def decode(self, frame_id: int, data: bytes, timestamp: float = 0.0) -> list[Telemetry]:
        """Objects produced by one frame: usually one, none while a set is incomplete.

        Raises ``KeyError`` for an unknown id and cantools' ``DecodeError`` for a bad payload.
        """
        msg = self.message(frame_id)
        if msg is None:
            raise KeyError(f"unknown frame id 0x{frame_id:03X}")
        if len(data) != msg.length:
            raise ValueError(f"{msg.name}: {len(data)} bytes, DBC says {msg.length}")
        sig = msg.decode(data, decode_choices=False, scaling=False)
        values = {k: int(v) for k, v in sig.items()}
        base, node = split_name(msg.name)
        return self.from_values(msg, base, node, values, timestamp)

    def from_values(self, msg: Message, base: str, node: int | None, values: dict[str, int],
                    timestamp: float = 0.0) -> list[Telemetry]:
        """The objects of one frame of ``msg`` from its raw (unscaled) signal values; ``base``
        and ``node`` are ``split_name(msg.name)``.  What :meth:`decode` does once the payload
        is unpacked, for a decoder that unpacks frames its own way."""
        if base in SET_SIZES:
            obj = self._assemble(msg, base, node or 1, values, timestamp)
            return [obj] if obj is not None else []
        return [self._single(msg.name, base, node, values, timestamp)]

    def _single(self, name: str, base: str, node: int | None, v: dict[str, int],
                ts: float) -> Telemetry:
        n = node or 0
        if base == "Heartbeat":
            return Heartbeat(n, NodeState(v["State"]), Role(v["Role"]), bool(v["Free"]),
                             bool(v["SimClock"]), ClampState(v["Clamp"]), FaultBit(v["Faults"]),
                             v["Uptime_s"], v["RejectedLow"], v["IntervalLow"], ts)
        if base == "Status":
            return Status(n, v["RxFrames"], v["Rejected"], RejectReason(v["LastReject"]),
                          v["LastRejectId"], v["ProtocolVersion"], ts)
        if base == "Progress":
            return Progress(n, v["Travel_um"], v["Target_um"], ts)
        if base == "ClampState":
            return ClampReport(n, ClampState(v["State"]), v["PadContact"], bool(v["ClosedSw"]),
                               bool(v["OpenSw"]), bool(v["Release"]), v["ReqSeq"],
                               v["TimeInState_ms"], v["Counter"], ts)
        if base == "ClampRequest":
            return ClampRequest(n, ClampAction(v["Request"]), v["Seq"], v["Counter"], ts)
        if base == "HostCommand":
            return HostCommandFrame(v["Target"], Command(v["Command"]), v["Seq"], v["Arg"],
                                    v["Counter"], ts)
        if base == "CommandAck":
            return CommandAck(n, v["Seq"], Command(v["Command"]), AckResult(v["Result"]),
                              NodeState(v["State"]), v["Detail"], v["Counter"], ts)
        if base == "FaultReport":
            return FaultReport(n, bool(v["Active"]), FaultCode(v["Code"]), v["Count"],
                               v["Detail"], ts)
        if base == "ParamRequest":
            return ParamRequest(v["Target"], ParamOp(v["Op"]), v["Seq"], v["ParamId"],
                                v["Value"], ts)
        if base == "ParamReply":
            return ParamReply(n, v["Seq"], ParamOp(v["Op"]), ParamStatus(v["Status"]),
                              v["ParamId"], v["Value"], ts)
        return SimFrame(name, node, v, ts)

    def _assemble(self, msg: Message, base: str, node: int, v: dict[str, int],
                  ts: float) -> Telemetry | None:
        st = self._sets.setdefault(msg.name, _SetState())
        interval = v["Interval"]
        index = v["Index"]
        if interval != st.interval:
            st.interval = interval
            st.values.clear()
        st.values[index] = _mux_value(msg, v)
        st.common = {k: val for k, val in v.items() if k in
                     ("FitStatus", "Method", "Valid", "Used", "Verdict", "Frame", "LimitMask")}
        size = SET_SIZES[base]
        if len(st.values) < size or any(i not in st.values for i in range(size)):
            return None
        vals = [st.values[i] for i in range(size)]
        c = st.common
        st.values.clear()
        st.interval = -1
        if base == "Centring":
            return CentringResult(node, interval, vals[0], vals[1], vals[2],
                                  (vals[3], vals[4], vals[5]), FitStatus(c["FitStatus"]),
                                  FitMethod(c["Method"]), c["Valid"], c["Used"], ts)
        if base == "IkPose":
            return IkPose(node, interval, (vals[0], vals[1], vals[2]), tuple(vals[3:12]),
                          vals[12], IkVerdict(c["Verdict"]), PoseFrame(c["Frame"]), ts)
        return IkLegs(node, interval, tuple(vals), IkVerdict(c["Verdict"]), c["LimitMask"], ts)
