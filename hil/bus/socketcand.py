"""The socketcand rawmode text protocol: the elements a server and its clients exchange.

Both servers of the harness speak it through this module: the hub (:mod:`hil.bus.hub`, for any
number of clients) and the lock-step runner's own bus (:class:`hil.sim.runner.SimBus`, for the two
firmware nodes).  Every message is one element ``< ... >``; whitespace between elements is
ignored.

* Handshake: the server greets with :data:`HELLO` (``< hi >``); the client opens a bus by name
  (``< open BUS >``, :func:`open_element`) and the server answers :data:`OK`; the client asks for
  raw mode (:data:`RAWMODE`, ``< rawmode >``) and the server answers :data:`OK`.
* Client to server: ``< send ID LEN B0 B1 ... >`` (:func:`parse_send`): hexadecimal; an ID of 1..3
  digits is a standard 11-bit identifier, of 8 digits an extended 29-bit one; LEN is 0..8; each
  byte is one or two hex digits.  The firmware writes ``< send %03X %u`` (``%08X`` extended) then
  `` %02X`` per byte and `` >`` (:func:`send_element`); the runner reads that form on a short
  path and checks it against :func:`parse_send`.
* Server to client: ``< frame ID SECS.USECS DATA >`` (:func:`frame_element`,
  :func:`frame_elements`): ID as 3 or 8 upper-case hex digits, DATA one run of upper-case hex
  digits (empty for DLC 0, which leaves two spaces before the ``>``).
* ``< echo >`` is answered :data:`ECHO`; a refusal is ``< error REASON >`` (:func:`error_element`).

:func:`scan` splits a client's byte stream into element bodies and the faults between them
(text outside elements, an element that opens inside another, one longer than the limit).
"""

from __future__ import annotations

import re
from binascii import hexlify
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Final

HELLO: Final = b"< hi >"
OK: Final = b"< ok >"
ECHO: Final = b"< echo >"
RAWMODE: Final = b"< rawmode >"

STANDARD_ID_MAX: Final = 0x7FF
EXTENDED_ID_MAX: Final = 0x1FFFFFFF

_ID_STD_RE = re.compile(rb"[0-9A-Fa-f]{1,3}")
_ID_EXT_RE = re.compile(rb"[0-9A-Fa-f]{8}")
_HEX_DIGITS = b"0123456789abcdefABCDEF"


def _hex_byte_table() -> dict[bytes, int]:
    table: dict[bytes, int] = {}
    for a in _HEX_DIGITS:
        table[bytes((a,))] = int(chr(a), 16)
        for b in _HEX_DIGITS:
            table[bytes((a, b))] = int(chr(a) + chr(b), 16)
    return table


_HEX_BYTE: Final = _hex_byte_table()  # one or two hex digits -> the byte
_DLC: Final = {bytes((d,)): int(chr(d)) for d in b"012345678"}
#: b"< frame ID " of every standard identifier
_FRAME_HEADS: Final = {fid: b"< frame %03X " % fid for fid in range(STANDARD_ID_MAX + 1)}


class ElementError(ValueError):
    """An element the protocol does not allow; ``str(exc)`` is the reason a server reports."""


@dataclass(frozen=True, slots=True)
class Malformed:
    """A fault in a client's byte stream found by :func:`scan`."""

    reason: str
    fatal: bool = False  #: an element longer than the limit: the stream cannot go on


GARBAGE: Final = Malformed("garbage outside messages")
NESTED: Final = Malformed("malformed message")
TOO_LONG: Final = Malformed("line too long", fatal=True)


# ---------------------------------------------------------------------- handshake and replies
def open_element(bus: str) -> bytes:
    """``< open BUS >``."""
    return b"< open " + bus.encode("ascii") + b" >"


def error_element(reason: str) -> bytes:
    """``< error REASON >`` (the reason in ASCII, any ``<`` or ``>`` in it as ``?``)."""
    text = reason.encode("ascii", "replace").replace(b"<", b"?").replace(b">", b"?")
    return b"< error " + text + b" >"


# ---------------------------------------------------------------------- frames
def id_text(can_id: int, extended: bool = False) -> bytes:
    """The identifier as a frame element writes it: 3 or 8 upper-case hex digits."""
    return b"%08X" % can_id if extended else b"%03X" % can_id


def stamp(t_us: int) -> bytes:
    """``SECS.USECS`` of a time in microseconds."""
    secs, usecs = divmod(t_us, 1_000_000)
    return b"%d.%06d" % (secs, usecs)


def frame_element(id_txt: bytes, secs: int, usecs: int, data_hex: bytes) -> bytes:
    """``< frame ID SECS.USECS DATA >``; ``id_txt`` from :func:`id_text`, ``data_hex`` the
    payload in upper-case hex digits."""
    return b"< frame %b %d.%06d %b >" % (id_txt, secs, usecs, data_hex)


def frame_elements(frames: Iterable[tuple[int, bytes]], stamp_text: bytes) -> list[bytes]:
    """``< frame ID STAMP DATA >`` per (standard id, data) frame, all with one time stamp
    (``stamp_text`` from :func:`stamp`)."""
    heads = _FRAME_HEADS
    out = []
    for fid, data in frames:
        head = heads.get(fid) or b"< frame %03X " % fid
        out.append(b"%s%s %s >" % (head, stamp_text, hexlify(data).upper()))
    return out


def send_element(can_id: int, data: bytes, extended: bool = False) -> bytes:
    """``< send ID LEN B0 .. >`` in the firmware's form (``sc_format_send``)."""
    head = b"< send %08X %u" % (can_id, len(data)) if extended else (
        b"< send %03X %u" % (can_id, len(data)))
    return head + b"".join(b" %02X" % b for b in data) + b" >"


def parse_send(words: list[bytes]) -> tuple[int, bool, bytes]:
    """A send element's words (its body split at whitespace, ``send`` first) as (identifier,
    extended, data); raises :class:`ElementError` with the reason otherwise."""
    if len(words) < 3:
        raise ElementError("send needs ID LEN [DATA]")
    id_tok = words[1]
    if _ID_STD_RE.fullmatch(id_tok):
        can_id = int(id_tok, 16)
        if can_id > STANDARD_ID_MAX:
            raise ElementError("standard id above 7FF")
        extended = False
    elif _ID_EXT_RE.fullmatch(id_tok):
        can_id = int(id_tok, 16)
        if can_id > EXTENDED_ID_MAX:
            raise ElementError("extended id above 1FFFFFFF")
        extended = True
    else:
        raise ElementError("bad id")
    dlc = _DLC.get(words[2])
    if dlc is None:
        raise ElementError("bad length")
    if len(words) - 3 != dlc:
        raise ElementError("length does not match data")
    try:
        data = bytes([_HEX_BYTE[w] for w in words[3:]])
    except KeyError:
        raise ElementError("bad data byte") from None
    return can_id, extended, data


# ---------------------------------------------------------------------- stream
def scan(buf: bytes | bytearray, max_line: int,
         limit: int | None = None) -> tuple[list[bytes | Malformed], int]:
    """The complete elements at the start of ``buf``: each one's body (the bytes between its
    ``<`` and ``>``) or the :class:`Malformed` fault found before it, in stream order; and how
    many bytes they took (the rest waits for more input).  At most ``limit`` bodies; scanning
    stops at a fatal fault (an element, or an unfinished one, longer than ``max_line`` bytes from
    ``<`` to ``>``)."""
    items: list[bytes | Malformed] = []
    bodies = 0
    pos = 0
    end = len(buf)
    while pos < end and (limit is None or bodies < limit):
        lt = buf.find(b"<", pos)
        if lt < 0:
            if bytes(buf[pos:]).strip():
                items.append(GARBAGE)
            pos = end
            break
        if lt > pos and bytes(buf[pos:lt]).strip():
            items.append(GARBAGE)
        gt = buf.find(b">", lt)
        if gt < 0:
            if end - lt > max_line:
                items.append(TOO_LONG)
                return items, pos
            pos = lt
            break
        if gt - lt > max_line:
            items.append(TOO_LONG)
            return items, pos
        inner = buf.find(b"<", lt + 1, gt)
        if inner >= 0:
            items.append(NESTED)
            pos = inner
            continue
        items.append(bytes(buf[lt + 1 : gt]))
        bodies += 1
        pos = gt + 1
    return items, pos
