"""The ringclimb CAN protocol: the DBC, the parameter table, end-to-end protection and the
generator.

``protocol/ringclimb.dbc`` defines every frame and value table; Python encodes and decodes it
with cantools (:func:`database`), its value tables are :mod:`protocol.enums`, the firmware uses
C generated from it (:mod:`protocol.generate`). ``protocol/params.toml`` defines the node's
parameters (:mod:`protocol.params`; the firmware's table is generated from it too).
Safety-relevant frames are E2E protected (:mod:`protocol.e2e`, definition in README.md).
"""

from ringclimb.protocol.db import (
    DBC_PATH,
    E2E_COUNTER_BYTE,
    E2E_CRC_BYTE,
    NODE_RING_A,
    NODE_RING_B,
    NODES,
    SIM_ID_FIRST,
    SIM_ID_LAST,
    TARGET_ALL,
    E2EInfo,
    check_ranges,
    database,
    e2e_info,
    e2e_table,
    encode,
    is_sim_id,
    load_database,
    node_message,
    protocol_version,
    raw_range,
)
from ringclimb.protocol.e2e import (
    CRC8_CHECK,
    CounterChecker,
    E2EReceiver,
    E2ESender,
    Verdict,
    check,
    check_bytes,
    counter_of,
    crc8_autosar,
    e2e_crc,
    protect,
    protect_bytes,
)

__all__ = [
    "CRC8_CHECK",
    "DBC_PATH",
    "E2E_COUNTER_BYTE",
    "E2E_CRC_BYTE",
    "NODES",
    "NODE_RING_A",
    "NODE_RING_B",
    "SIM_ID_FIRST",
    "SIM_ID_LAST",
    "TARGET_ALL",
    "CounterChecker",
    "E2EInfo",
    "E2EReceiver",
    "E2ESender",
    "Verdict",
    "check",
    "check_bytes",
    "check_ranges",
    "counter_of",
    "crc8_autosar",
    "database",
    "e2e_crc",
    "e2e_info",
    "e2e_table",
    "encode",
    "is_sim_id",
    "load_database",
    "node_message",
    "protect",
    "protect_bytes",
    "protocol_version",
    "raw_range",
]
