"""Loading the ringclimb CAN database (``ringclimb.dbc``, next to this module).

The DBC is the single definition of every frame. This module only loads it and answers the
questions every user asks of it (which messages are E2E protected, with which data id).
"""

from __future__ import annotations

import functools
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from types import MappingProxyType

import cantools
from cantools.database.can import Database, Message, Signal

DBC_PATH: Path = Path(__file__).resolve().parent / "ringclimb.dbc"

#: First and last identifier of the simulation I/O range (never used by a real robot).
SIM_ID_FIRST = 0x700
SIM_ID_LAST = 0x7EF

#: Byte positions shared by every E2E-protected message.
E2E_CRC_BYTE = 0
E2E_COUNTER_BYTE = 1
E2E_COUNTER_MASK = 0x0F

#: Node numbers (a hardware strap on the real robot).
NODE_RING_A = 1
NODE_RING_B = 2
NODES = (NODE_RING_A, NODE_RING_B)
TARGET_ALL = 15


@dataclass(frozen=True)
class E2EInfo:
    """End-to-end protection parameters of one message, from the DBC attributes."""

    frame_id: int
    name: str
    data_id: int
    length: int
    max_delta: int


def load_database(path: Path | None = None) -> Database:
    """Load a DBC (default: the project's). Use :func:`database` for the cached default."""
    db = cantools.database.load_file(str(path or DBC_PATH), strict=True)
    if not isinstance(db, Database):  # pragma: no cover - a DBC always yields a CAN database
        raise TypeError(f"{path}: not a CAN database")
    return db


@functools.cache
def database() -> Database:
    """The project's CAN database, loaded once per process (read-only by convention)."""
    return load_database()


def _int_attribute(msg: Message, name: str, default: int) -> int:
    attrs = msg.dbc.attributes if msg.dbc is not None else {}
    attr = attrs.get(name)
    if attr is None:
        return default
    return int(attr.value)


def _attribute_default(db: Database, name: str, fallback: int) -> int:
    spec = db.dbc.attribute_definitions.get(name) if db.dbc is not None else None
    if spec is None or spec.default_value is None:
        return fallback
    return int(spec.default_value)


def e2e_info(msg: Message, db: Database | None = None) -> E2EInfo | None:
    """E2E parameters of ``msg`` or None when it is not protected (E2EDataId 0 or absent)."""
    db = db or database()
    data_id = _int_attribute(msg, "E2EDataId", 0)
    if data_id == 0:
        return None
    default_delta = _attribute_default(db, "E2EMaxDeltaCounter", 2)
    return E2EInfo(
        frame_id=msg.frame_id,
        name=msg.name,
        data_id=data_id,
        length=msg.length,
        max_delta=_int_attribute(msg, "E2EMaxDeltaCounter", default_delta),
    )


@functools.cache
def _e2e_table() -> dict[int, E2EInfo]:
    db = database()
    table: dict[int, E2EInfo] = {}
    for msg in db.messages:
        info = e2e_info(msg, db)
        if info is not None:
            table[msg.frame_id] = info
    return table


def e2e_table(db: Database | None = None) -> Mapping[int, E2EInfo]:
    """Frame id → E2E parameters, for every protected message of ``db`` (read-only)."""
    if db is None:
        return MappingProxyType(_e2e_table())
    table: dict[int, E2EInfo] = {}
    for msg in db.messages:
        info = e2e_info(msg, db)
        if info is not None:
            table[msg.frame_id] = info
    return table


def protocol_version(db: Database | None = None) -> int:
    """The DBC's ProtocolVersion attribute."""
    db = db or database()
    attr = db.dbc.attributes.get("ProtocolVersion") if db.dbc is not None else None
    return int(attr.value) if attr is not None else 0


def raw_range(sig: Signal) -> tuple[int, int]:
    """The raw integer limits of a signal: its DBC [min|max] (physical) turned back through
    factor and offset, else the limits of its bit width."""
    if sig.is_signed:
        lo, hi = -(1 << (sig.length - 1)), (1 << (sig.length - 1)) - 1
    else:
        lo, hi = 0, (1 << sig.length) - 1
    conv = sig.conversion
    if sig.minimum is not None:
        lo = round(conv.numeric_scaled_to_raw(sig.minimum))
    if sig.maximum is not None:
        hi = round(conv.numeric_scaled_to_raw(sig.maximum))
    return lo, hi


def check_ranges(msg: Message, values: Mapping[str, int]) -> None:
    """Raise ValueError for a raw value outside its signal's DBC [min|max].

    cantools skips the range check for values that are in a value table; the firmware's
    generated ``*_is_in_range()`` does not, so neither does this.
    """
    for name, value in values.items():
        lo, hi = raw_range(msg.get_signal_by_name(name))
        if not lo <= value <= hi:
            raise ValueError(f"{msg.name}.{name} = {value} outside [{lo}, {hi}] (raw)")


def encode(msg_name: str, values: Mapping[str, int], db: Database | None = None) -> bytes:
    """Encode raw integer signal values, range-checked like the firmware checks them."""
    msg = (db or database()).get_message_by_name(msg_name)
    check_ranges(msg, values)
    return bytes(msg.encode(dict(values), scaling=False, strict=True))


def is_sim_id(frame_id: int) -> bool:
    """True for identifiers of the simulation I/O range."""
    return SIM_ID_FIRST <= frame_id <= SIM_ID_LAST


def node_message(base_name: str, node: int) -> str:
    """Name of per-node message ``base_name`` for ``node`` (Heartbeat, 1 → Heartbeat_N1)."""
    if node not in NODES:
        raise ValueError(f"node must be 1 or 2, not {node}")
    return f"{base_name}_N{node}"
