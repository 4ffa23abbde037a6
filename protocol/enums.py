"""Python names for the DBC value tables (``VAL_``), so host code is typed.

``tests/test_protocol.py`` checks that every enum here equals its value table in the DBC.
"""

from __future__ import annotations

import enum


class NodeState(enum.IntEnum):
    BOOT = 0
    IDLE = 1
    CENTRING = 2
    MOVING = 3
    CLAMPING = 4
    RELEASING = 5
    HOMING = 6
    STOPPED = 7
    ESTOP = 8
    FAULT = 9


class ClampState(enum.IntEnum):
    UNKNOWN = 0
    OPEN = 1
    CLOSING = 2
    CLOSED_CONFIRMED = 3
    OPENING = 4
    FAULT = 5


class Role(enum.IntEnum):
    NONE = 0
    GAIT_MASTER = 1
    FOLLOWER = 2


class Command(enum.IntEnum):
    NONE = 0
    CLIMB = 1
    DESCEND = 2
    STOP = 3
    HOME = 4
    ESTOP = 5
    RESUME = 6
    REPORT = 7


class Target(enum.IntEnum):
    NODE1 = 1
    NODE2 = 2
    ALL = 15


class AckResult(enum.IntEnum):
    OK = 0
    REFUSED_STATE = 1
    BAD_ARG = 2
    UNKNOWN_COMMAND = 3
    BUSY = 4
    INTERLOCK = 5
    FAULT_ACTIVE = 6
    NOT_MASTER = 7


class ClampAction(enum.IntEnum):
    NONE = 0
    CLOSE = 1
    OPEN = 2


class ParamOp(enum.IntEnum):
    GET = 0
    SET = 1
    GET_BY_INDEX = 2


class ParamStatus(enum.IntEnum):
    OK = 0
    UNKNOWN_ID = 1
    OUT_OF_RANGE = 2
    READ_ONLY = 3
    REFUSED_MOVING = 4
    BAD_OP = 5
    STORE_FAILED = 6
    REFUSED_UNCLAMPED = 7


class RejectReason(enum.IntEnum):
    NONE = 0
    LENGTH = 1
    CRC = 2
    COUNTER = 3
    RANGE = 4
    STATE = 5
    UNKNOWN_ID = 6
    TARGET = 7


class FaultCode(enum.IntEnum):
    NONE = 0
    PEER_TIMEOUT = 1
    SENSOR_NO_ECHO = 2
    SENSOR_RANGE = 3
    CLAMP_TIMEOUT = 4
    CLAMP_SWITCH_MISMATCH = 5
    LEG_TRACKING = 6
    LEG_LIMIT = 7
    IK_UNREACHABLE = 8
    SINGULARITY = 9
    CLEARANCE = 10
    INTERLOCK = 11
    E2E_CRC = 12
    E2E_COUNTER = 13
    FRAME_LENGTH = 14
    VALUE_RANGE = 15
    PARAM_STORE = 16
    SIM_TIMEOUT = 17
    ESTOP = 18
    WATCHDOG = 19
    PARAM_LOST = 20
    POSE_UNKNOWN = 21


class FaultBit(enum.IntFlag):
    """Bits of Heartbeat.Faults."""

    PEER_TIMEOUT = 1 << 0
    SENSOR = 1 << 1
    CLAMP = 1 << 2
    LEG = 1 << 3
    IK = 1 << 4
    INTERLOCK = 1 << 5
    E2E = 1 << 6
    PARAM = 1 << 7
    SIM_TIMEOUT = 1 << 8
    WATCHDOG = 1 << 9
    ESTOP = 1 << 10


class FitStatus(enum.IntEnum):
    OK = 0
    TOO_FEW_READINGS = 1
    DEGENERATE = 2
    OUT_OF_RANGE = 3
    NOT_RUN = 4


class FitMethod(enum.IntEnum):
    PLAIN = 0
    BEAM_AWARE = 1


class IkVerdict(enum.IntEnum):
    OK = 0
    STROKE_MIN = 1
    STROKE_MAX = 2
    JOINT_ANGLE = 3
    SINGULAR = 4
    CLEARANCE = 5
    OVERFLOW = 6
    NOT_RUN = 7


class PoseFrame(enum.IntEnum):
    B_IN_A = 0
    A_IN_B = 1


#: (message name pattern, signal) → enum, for the consistency test and for decoding.
SIGNAL_ENUMS: dict[tuple[str, str], type[enum.IntEnum]] = {
    ("Heartbeat", "State"): NodeState,
    ("Heartbeat", "Role"): Role,
    ("Heartbeat", "Clamp"): ClampState,
    ("Status", "LastReject"): RejectReason,
    ("HostCommand", "Target"): Target,
    ("HostCommand", "Command"): Command,
    ("CommandAck", "Command"): Command,
    ("CommandAck", "Result"): AckResult,
    ("CommandAck", "State"): NodeState,
    ("ClampRequest", "Request"): ClampAction,
    ("ClampState", "State"): ClampState,
    ("FaultReport", "Code"): FaultCode,
    ("ParamRequest", "Op"): ParamOp,
    ("ParamReply", "Op"): ParamOp,
    ("ParamReply", "Status"): ParamStatus,
    ("Centring", "FitStatus"): FitStatus,
    ("Centring", "Method"): FitMethod,
    ("IkPose", "Verdict"): IkVerdict,
    ("IkPose", "Frame"): PoseFrame,
    ("IkLegs", "Verdict"): IkVerdict,
    ("SimStepDone", "State"): NodeState,
}
