"""Host side of ringclimb: the library that drives the robot (CAN or serial) and the CLI."""

from ringclimb.host.link import (
    Ack,
    CommandRefusedError,
    Link,
    LinkError,
    LinkTimeoutError,
    NodeStatus,
    ParamError,
)

__all__ = [
    "Ack",
    "CommandRefusedError",
    "Link",
    "LinkError",
    "LinkTimeoutError",
    "NodeStatus",
    "ParamError",
]
