"""End-to-end (E2E) protection of the safety-relevant frames.

Definition (the C side, ``firmware/src/rc_e2e.c``, implements exactly the same):

* A message is protected when its DBC attribute ``E2EDataId`` is 1..255 (the data id is
  distinct per message, so a frame delivered under the wrong identifier fails its CRC).
* Byte 0 of the payload is the CRC, bits 0..3 of byte 1 are the 4-bit alive counter
  (bits 4..7 of byte 1 and bytes 2.. belong to the message's own signals).
* CRC = CRC-8/AUTOSAR (polynomial 0x2F, init 0xFF, final xor 0xFF, not reflected; check value
  0xDF over ``b"123456789"``) computed over the byte sequence
  ``[data_id, 0x00, payload[1], ..., payload[len-1]]``: the data id followed by every payload
  byte of the message's DBC length, with the CRC byte counted as zero.
* The length of a received frame must equal the DBC length, otherwise it is rejected before
  the CRC is looked at.
* The sender increments its counter by 1 (mod 16) for every transmission of that message.
  The receiver accepts a counter that moved by 1..``E2EMaxDeltaCounter`` (mod 16) since the last
  accepted frame; a delta of 0 is a repeated frame, a larger delta a wrong sequence (frames lost
  or stale). A wrong-sequence frame is rejected but becomes the new reference, so the next
  frame in sequence is accepted again. The first frame after start or reset is accepted and
  reported as ``INITIAL`` (a consumer that needs proven freshness waits for an ``OK``).
* Frames failing length or CRC never change the receiver's state.
"""

from __future__ import annotations

import enum
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import can
import crc
from cantools.database.can import Database

from ringclimb.protocol.db import (
    E2E_COUNTER_BYTE,
    E2E_COUNTER_MASK,
    E2E_CRC_BYTE,
    E2EInfo,
    check_ranges,
    database,
    e2e_info,
    e2e_table,
)

CRC8_CHECK = 0xDF  #: CRC-8/AUTOSAR of b"123456789"

_CALC = crc.Calculator(crc.Crc8.AUTOSAR, optimized=True)


class Verdict(enum.Enum):
    """Outcome of checking one received frame."""

    OK = "ok"
    INITIAL = "initial"  #: CRC fine, first frame since start/reset (no freshness proven yet)
    NOT_PROTECTED = "not-protected"  #: the message has no E2E protection
    UNKNOWN_ID = "unknown-id"
    BAD_LENGTH = "bad-length"
    BAD_CRC = "bad-crc"
    REPEATED = "repeated"  #: counter did not move
    WRONG_SEQUENCE = "wrong-sequence"  #: counter moved by more than the allowed delta

    @property
    def accepted(self) -> bool:
        """True when the frame may be acted on."""
        return self in (Verdict.OK, Verdict.INITIAL, Verdict.NOT_PROTECTED)


def crc8_autosar(data: bytes) -> int:
    """Plain CRC-8/AUTOSAR of ``data``."""
    return int(_CALC.checksum(bytes(data)))


def e2e_crc(data_id: int, payload: bytes) -> int:
    """The E2E CRC of ``payload`` (its byte 0 is treated as zero) for ``data_id``."""
    if not 0 < data_id <= 0xFF:
        raise ValueError(f"data id must be 1..255, not {data_id}")
    if len(payload) < 2:
        raise ValueError("an E2E payload has at least 2 bytes (CRC and counter)")
    return crc8_autosar(bytes((data_id, 0)) + bytes(payload[1:]))


def protect_bytes(data_id: int, payload: bytes, counter: int) -> bytes:
    """Return ``payload`` with the counter (low nibble of byte 1) and CRC (byte 0) filled in."""
    buf = bytearray(payload)
    if len(buf) < 2:
        raise ValueError("an E2E payload has at least 2 bytes (CRC and counter)")
    buf[E2E_COUNTER_BYTE] = (buf[E2E_COUNTER_BYTE] & ~E2E_COUNTER_MASK & 0xFF) | (
        counter & E2E_COUNTER_MASK
    )
    buf[E2E_CRC_BYTE] = e2e_crc(data_id, bytes(buf))
    return bytes(buf)


def protect(
    msg_name: str, payload: Mapping[str, Any], counter: int, db: Database | None = None
) -> bytes:
    """Encode ``payload`` (signal values, no Crc/Counter) as ``msg_name`` and protect it.

    Raises ValueError when the message is not E2E protected or a value is outside its DBC
    range.
    """
    db = db or database()
    msg = db.get_message_by_name(msg_name)
    info = e2e_info(msg, db)
    if info is None:
        raise ValueError(f"{msg_name} is not an E2E protected message")
    values = dict(payload)
    values["Crc"] = 0
    values["Counter"] = counter & E2E_COUNTER_MASK
    check_ranges(msg, values)
    raw = msg.encode(values, scaling=False, strict=True)
    return protect_bytes(info.data_id, raw, counter)


def counter_of(payload: bytes) -> int:
    """Alive counter of a protected payload."""
    return payload[E2E_COUNTER_BYTE] & E2E_COUNTER_MASK


def check_bytes(info: E2EInfo, payload: bytes) -> Verdict:
    """Stateless check of length and CRC (OK or BAD_LENGTH / BAD_CRC)."""
    if len(payload) != info.length:
        return Verdict.BAD_LENGTH
    if payload[E2E_CRC_BYTE] != e2e_crc(info.data_id, payload):
        return Verdict.BAD_CRC
    return Verdict.OK


def _frame_parts(frame: can.Message | tuple[int, bytes]) -> tuple[int, bytes]:
    if isinstance(frame, can.Message):
        return frame.arbitration_id, bytes(frame.data)
    frame_id, data = frame
    return int(frame_id), bytes(data)


def check(frame: can.Message | tuple[int, bytes], db: Database | None = None) -> Verdict:
    """Stateless E2E check of one frame: UNKNOWN_ID, NOT_PROTECTED, BAD_LENGTH, BAD_CRC or OK.

    ``frame`` is a python-can message or ``(arbitration_id, data)``. Freshness of the counter is
    a receiver's business: see :class:`CounterChecker` and :class:`E2EReceiver`.
    """
    frame_id, data = _frame_parts(frame)
    table = e2e_table(db)
    info = table.get(frame_id)
    if info is None:
        known = db or database()
        try:
            known.get_message_by_frame_id(frame_id)
        except KeyError:
            return Verdict.UNKNOWN_ID
        return Verdict.NOT_PROTECTED
    return check_bytes(info, data)


@dataclass
class CounterChecker:
    """Freshness of one message's alive counter (one instance per message and sender)."""

    max_delta: int = 2
    last: int | None = None

    def __post_init__(self) -> None:
        if not 1 <= self.max_delta <= 14:
            raise ValueError("max_delta must be 1..14")

    def update(self, counter: int) -> Verdict:
        """Judge ``counter`` and update the reference: INITIAL, OK, REPEATED or WRONG_SEQUENCE."""
        counter &= E2E_COUNTER_MASK
        if self.last is None:
            self.last = counter
            return Verdict.INITIAL
        delta = (counter - self.last) & E2E_COUNTER_MASK
        if delta == 0:
            return Verdict.REPEATED
        self.last = counter
        if delta > self.max_delta:
            return Verdict.WRONG_SEQUENCE
        return Verdict.OK

    def reset(self) -> None:
        """Forget the reference (e.g. after a reception timeout): the next frame is INITIAL."""
        self.last = None


@dataclass
class E2EReceiver:
    """Full receive-side check (length, CRC, counter freshness) for every protected message."""

    db: Database | None = None
    _checkers: dict[int, CounterChecker] = field(default_factory=dict, init=False)
    _table: Mapping[int, E2EInfo] = field(default_factory=dict, init=False)

    def __post_init__(self) -> None:
        self._table = e2e_table(self.db)

    def receive(self, frame: can.Message | tuple[int, bytes]) -> Verdict:
        """Verdict for one received frame; only CRC-valid frames move the counter state."""
        frame_id, data = _frame_parts(frame)
        info = self._table.get(frame_id)
        if info is None:
            return check((frame_id, data), self.db)
        verdict = check_bytes(info, data)
        if verdict is not Verdict.OK:
            return verdict
        checker = self._checkers.get(frame_id)
        if checker is None:
            checker = self._checkers[frame_id] = CounterChecker(info.max_delta)
        return checker.update(counter_of(data))

    def reset(self, frame_id: int | None = None) -> None:
        """Reset the freshness state of one message (or all)."""
        if frame_id is None:
            self._checkers.clear()
        else:
            self._checkers.pop(frame_id, None)


@dataclass
class E2ESender:
    """Transmit-side alive counters: one per message, +1 (mod 16) per frame."""

    db: Database | None = None
    _counters: dict[str, int] = field(default_factory=dict, init=False)

    def protect(self, msg_name: str, payload: Mapping[str, Any]) -> bytes:
        """Encode, stamp the next counter value and CRC."""
        counter = self._counters.get(msg_name, -1)
        counter = (counter + 1) & E2E_COUNTER_MASK
        data = protect(msg_name, payload, counter, self.db)
        self._counters[msg_name] = counter
        return data
