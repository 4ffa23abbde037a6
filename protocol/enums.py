"""Python names for the DBC value tables (``VAL_``) and the heartbeat's fault bits.

Generated from ``protocol/ringclimb.dbc`` by ``protocol/generate.py``; do not edit: run
``python -m ringclimb.protocol.generate`` (``make protocol``) after changing the DBC. The
firmware's constants (``firmware/gen/rc_proto_enums.h``) come from the same tables.
"""

from __future__ import annotations

import enum


class NodeState(enum.IntEnum):
    """Node states (Heartbeat.State, CommandAck.State, SimStepDone.State)."""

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
    """Clamp states (Heartbeat.Clamp, ClampState.State)."""

    UNKNOWN = 0
    OPEN = 1
    CLOSING = 2
    CLOSED_CONFIRMED = 3
    OPENING = 4
    FAULT = 5


class Role(enum.IntEnum):
    """Node roles (Heartbeat.Role)."""

    NONE = 0
    GAIT_MASTER = 1
    FOLLOWER = 2


class Command(enum.IntEnum):
    """Host commands (HostCommand.Command, CommandAck.Command)."""

    NONE = 0
    CLIMB = 1
    DESCEND = 2
    STOP = 3
    HOME = 4
    ESTOP = 5
    RESUME = 6
    REPORT = 7


class Target(enum.IntEnum):
    """Nodes a host command addresses (HostCommand.Target)."""

    NODE1 = 1
    NODE2 = 2
    ALL = 15


class AckResult(enum.IntEnum):
    """Command results (CommandAck.Result)."""

    OK = 0
    REFUSED_STATE = 1
    BAD_ARG = 2
    UNKNOWN_COMMAND = 3
    BUSY = 4
    INTERLOCK = 5
    FAULT_ACTIVE = 6
    NOT_MASTER = 7


class ClampAction(enum.IntEnum):
    """Clamp actions one node asks of the other (ClampRequest.Request)."""

    NONE = 0
    CLOSE = 1
    OPEN = 2


class ParamOp(enum.IntEnum):
    """Parameter operations (ParamRequest.Op, ParamReply.Op)."""

    GET = 0
    SET = 1
    GET_BY_INDEX = 2


class ParamStatus(enum.IntEnum):
    """Parameter access status (ParamReply.Status)."""

    OK = 0
    UNKNOWN_ID = 1
    OUT_OF_RANGE = 2
    READ_ONLY = 3
    REFUSED_MOVING = 4
    BAD_OP = 5
    STORE_FAILED = 6
    REFUSED_UNCLAMPED = 7


class RejectReason(enum.IntEnum):
    """Reasons a received frame was rejected (Status.LastReject)."""

    NONE = 0
    LENGTH = 1
    CRC = 2
    COUNTER = 3
    RANGE = 4
    STATE = 5
    UNKNOWN_ID = 6
    TARGET = 7


class FaultCode(enum.IntEnum):
    """Fault codes (FaultReport.Code)."""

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
    PARAM_FALLBACK = 22
    DUPLICATE_NODE = 23


class FitStatus(enum.IntEnum):
    """Centring fit results (Centring.FitStatus)."""

    OK = 0
    TOO_FEW_READINGS = 1
    DEGENERATE = 2
    OUT_OF_RANGE = 3
    NOT_RUN = 4


class FitMethod(enum.IntEnum):
    """Centring methods (Centring.Method)."""

    PLAIN = 0
    BEAM_AWARE = 1


class IkVerdict(enum.IntEnum):
    """IK and contour check results (IkPose.Verdict, IkLegs.Verdict)."""

    OK = 0
    STROKE_MIN = 1
    STROKE_MAX = 2
    JOINT_ANGLE = 3
    SINGULAR = 4
    CLEARANCE = 5
    OVERFLOW = 6
    NOT_RUN = 7


class PoseFrame(enum.IntEnum):
    """Frames of the pose fed to IK (IkPose.Frame)."""

    B_IN_A = 0
    A_IN_B = 1


class CentringIndex(enum.IntEnum):
    """Values of a centring set (multiplexer) (Centring.Index)."""

    DX = 0
    DY = 1
    RADIUS = 2
    US1 = 3
    US2 = 4
    US3 = 5


class IkPoseIndex(enum.IntEnum):
    """Values of an IK pose set (multiplexer) (IkPose.Index)."""

    POS_X = 0
    POS_Y = 1
    POS_Z = 2
    R11 = 3
    R12 = 4
    R13 = 5
    R21 = 6
    R22 = 7
    R23 = 8
    R31 = 9
    R32 = 10
    R33 = 11
    STEP = 12


class IkLegsIndex(enum.IntEnum):
    """Values of an IK legs set (multiplexer) (IkLegs.Index)."""

    LEG1 = 0
    LEG2 = 1
    LEG3 = 2
    LEG4 = 3
    LEG5 = 4
    LEG6 = 5


class FaultBit(enum.IntFlag):
    """Active-fault bits (Heartbeat.Faults)."""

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


#: (message name without node suffix, signal) → enum, for decoding and the tests.
SIGNAL_ENUMS: dict[tuple[str, str], type[enum.IntEnum]] = {
    ("Heartbeat", "State"): NodeState,
    ("CommandAck", "State"): NodeState,
    ("SimStepDone", "State"): NodeState,
    ("Heartbeat", "Clamp"): ClampState,
    ("ClampState", "State"): ClampState,
    ("Heartbeat", "Role"): Role,
    ("HostCommand", "Command"): Command,
    ("CommandAck", "Command"): Command,
    ("HostCommand", "Target"): Target,
    ("CommandAck", "Result"): AckResult,
    ("ClampRequest", "Request"): ClampAction,
    ("ParamRequest", "Op"): ParamOp,
    ("ParamReply", "Op"): ParamOp,
    ("ParamReply", "Status"): ParamStatus,
    ("Status", "LastReject"): RejectReason,
    ("FaultReport", "Code"): FaultCode,
    ("Centring", "FitStatus"): FitStatus,
    ("Centring", "Method"): FitMethod,
    ("IkPose", "Verdict"): IkVerdict,
    ("IkLegs", "Verdict"): IkVerdict,
    ("IkPose", "Frame"): PoseFrame,
    ("Centring", "Index"): CentringIndex,
    ("IkPose", "Index"): IkPoseIndex,
    ("IkLegs", "Index"): IkLegsIndex,
}
