"""Per-tick frame codecs of the lock-step run, compiled from the DBC into integer bit operations.

cantools' ``encode``/``decode`` cost 10–40 µs per frame (signal objects, range checks, choice
handling); the lock-step runner handles ~18 frames per 20 ms tick, so they alone would use up its
budget. :class:`Codec` reads the same DBC once and packs/unpacks raw integer signals with shifts
and masks on one little-endian integer per frame. It covers what the sim frames and the telemetry
use: little-endian integer signals, raw (the DBC's factor and offset, the physical units, are
left to the tools that display them), and simple multiplexing (one multiplexer signal); any other
message is handed to cantools unchanged. Encoding checks every
value against its DBC range and raises ``ValueError`` as cantools' strict encoding does (tests
cross-check both codecs on random frames of every message).

:class:`FastE2EReceiver` is :class:`protocol.e2e.E2EReceiver` with a table-driven CRC-8/AUTOSAR
(same verdicts, tested against it), and :class:`FastTelemetryDecoder` is
:class:`host.telemetry.TelemetryDecoder` on this codec.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from cantools.database.can import Database, Message

from ringclimb.host.telemetry import Telemetry, TelemetryDecoder, split_name
from ringclimb.protocol.db import (
    E2E_COUNTER_BYTE,
    E2E_COUNTER_MASK,
    E2E_CRC_BYTE,
    database,
    e2e_table,
    raw_range,
)
from ringclimb.protocol.e2e import CounterChecker, E2EReceiver, Verdict


@dataclass(frozen=True)
class _Sig:
    name: str
    start: int
    mask: int
    sign_bit: int  # 0 for unsigned signals
    lo: int
    hi: int
    mux_ids: tuple[int, ...] | None


def _plain(msg: Message) -> bool:
    for s in msg.signals:
        if s.byte_order != "little_endian" or s.is_float:
            return False
        if s.multiplexer_ids is not None and len(s.multiplexer_ids) == 0:
            return False
    muxers = [s for s in msg.signals if s.is_multiplexer]
    if len(muxers) > 1:
        return False
    # nested multiplexing (a muxed signal that is itself a multiplexer) is not handled
    return not any(s.is_multiplexer and s.multiplexer_ids for s in msg.signals)


class MessageCodec:
    """Encode/decode of one plain message (see the module docstring)."""

    def __init__(self, msg: Message) -> None:
        self.msg = msg
        self.name = msg.name
        self.frame_id = msg.frame_id
        self.length = msg.length
        sigs = []
        for s in msg.signals:
            lo, hi = raw_range(s)
            sigs.append(_Sig(s.name, s.start, (1 << s.length) - 1,
                             (1 << (s.length - 1)) if s.is_signed else 0, lo, hi,
                             tuple(s.multiplexer_ids) if s.multiplexer_ids else None))
        self.signals = tuple(sigs)
        mux = [s for s in sigs if s.name in {x.name for x in msg.signals if x.is_multiplexer}]
        self.mux = mux[0] if mux else None
        self._common = tuple(s for s in sigs if s.mux_ids is None)
        self._by_mux: dict[int, tuple[_Sig, ...]] = {}
        for s in sigs:
            for m in s.mux_ids or ():
                self._by_mux.setdefault(m, ())
                self._by_mux[m] = (*self._by_mux[m], s)
        self._decode: Callable[[bytes], dict[str, int]] = self._compile_decoder()
        if self.mux is None:
            self.encode = self._compile_encoder()  # type: ignore[method-assign]

    def _compile_decoder(self) -> Callable[[bytes], dict[str, int]]:
        # Non-multiplexed: one generated function (no loop, no attribute look-ups).
        if self.mux is not None:
            return self._decode_muxed
        parts = []
        for s in self._common:
            expr = f"(x >> {s.start}) & {s.mask:#x}" if s.start else f"x & {s.mask:#x}"
            if s.sign_bit:
                expr = f"(({expr}) ^ {s.sign_bit:#x}) - {s.sign_bit:#x}"
            parts.append(f"{s.name!r}: {expr}")
        src = ("def decode(data, _from=int.from_bytes):\n"
               "    x = _from(data, 'little')\n"
               f"    return {{{', '.join(parts)}}}\n")
        env: dict[str, Any] = {}
        exec(compile(src, f"<codec {self.name}>", "exec"), env)  # noqa: S102 - generated above
        fn: Callable[[bytes], dict[str, int]] = env["decode"]
        return fn

    def _compile_encoder(self, order: tuple[str, ...] | None = None
                         ) -> Callable[..., bytes]:
        # Non-multiplexed: the range checks and the packing unrolled into one function (of a
        # dict of values, or with ``order``: of the values as arguments in that order).
        by_name = {s.name: s for s in self._common}
        sigs = self._common if order is None else tuple(by_name[n] for n in order)
        if order is None:
            lines = ["def encode(values):", "    x = 0"]
        else:
            lines = [f"def encode({', '.join(f'v{i}' for i in range(len(sigs)))}):", "    x = 0"]
        for i, s in enumerate(sigs):
            if order is None:
                lines.append(f"    v{i} = values[{s.name!r}]")
            lines += [f"    if not {s.lo} <= v{i} <= {s.hi}:",
                      f"        raise ValueError(f'{self.name}.{s.name} = {{v{i}}} outside "
                      f"{s.lo}..{s.hi}')",
                      f"    x |= (int(v{i}) & {s.mask:#x}) << {s.start}"]
        lines.append(f"    return x.to_bytes({self.length}, 'little')")
        env: dict[str, Any] = {}
        exec(compile("\n".join(lines) + "\n", f"<codec {self.name}>", "exec"), env)  # noqa: S102
        fn: Callable[..., bytes] = env["encode"]
        return fn

    def packer(self, *names: str) -> Callable[..., bytes]:
        """``encode`` with the signal values as arguments, in the order of ``names`` (every
        signal of a message without multiplexing): the same payload and the same errors,
        without building a dict per frame."""
        if self.mux is not None:
            raise ValueError(f"{self.name}: multiplexed, no packer")
        if sorted(names) != sorted(s.name for s in self._common):
            raise ValueError(f"{self.name}: signals {sorted(s.name for s in self._common)}, "
                             f"got {list(names)}")
        return self._compile_encoder(names)

    @staticmethod
    def _value(x: int, s: _Sig) -> int:
        v = (x >> s.start) & s.mask
        if s.sign_bit:
            v = (v ^ s.sign_bit) - s.sign_bit
        return v

    def _decode_muxed(self, data: bytes) -> dict[str, int]:
        x = int.from_bytes(data, "little")
        assert self.mux is not None
        m = self._value(x, self.mux)
        extra = self._by_mux.get(m)
        if extra is None:
            # not a multiplexer value the DBC knows: cantools' own handling (and error)
            return {k: int(v) for k, v in self.msg.decode(
                data, decode_choices=False, scaling=False).items()}
        out = {s.name: self._value(x, s) for s in self._common}
        for s in extra:
            out[s.name] = self._value(x, s)
        return out

    def decode(self, data: bytes) -> dict[str, int]:
        """Raw signal values of a payload of the DBC length (shorter payloads: cantools)."""
        if len(data) != self.length:
            return {k: int(v) for k, v in self.msg.decode(
                data, decode_choices=False, scaling=False).items()}
        return self._decode(data)

    def encode(self, values: dict[str, int]) -> bytes:
        """Payload of these signal values (every signal of the message, or of the selected
        multiplexer value); ``ValueError`` for a value outside its DBC range or a missing one."""
        sigs = self._common
        if self.mux is not None:
            extra = self._by_mux.get(int(values[self.mux.name]))
            if extra is None:
                raise ValueError(f"{self.name}: unknown multiplexer value "
                                 f"{values[self.mux.name]}")
            sigs = sigs + extra
        x = 0
        for s in sigs:
            v = values[s.name]
            if not s.lo <= v <= s.hi:
                raise ValueError(f"{self.name}.{s.name} = {v} outside {s.lo}..{s.hi}")
            x |= (int(v) & s.mask) << s.start
        return x.to_bytes(self.length, "little")


class Codec:
    """Codecs of every plain message of a DBC, by name and by frame id (:meth:`of` shares one
    per database: compiling them takes a few tens of ms)."""

    _shared: dict[int, tuple[Database, Codec]] = {}

    @classmethod
    def of(cls, db: Database | None = None) -> Codec:
        db = db or database()
        hit = cls._shared.get(id(db))
        if hit is None or hit[0] is not db:
            hit = cls._shared[id(db)] = (db, cls(db))  # holds db: its id stays unique
        return hit[1]

    def __init__(self, db: Database | None = None) -> None:
        self.db = db or database()
        self.by_name: dict[str, MessageCodec] = {}
        self.by_id: dict[int, MessageCodec] = {}
        for msg in self.db.messages:
            if _plain(msg):
                c = MessageCodec(msg)
                self.by_name[msg.name] = c
                self.by_id[msg.frame_id] = c

    def decode(self, frame_id: int, data: bytes) -> dict[str, int]:
        c = self.by_id.get(frame_id)
        if c is None:
            return {k: v for k, v in self.db.decode_message(
                frame_id, data, decode_choices=False, scaling=False).items()}
        return c.decode(data)

    def encode(self, name: str, values: dict[str, int]) -> bytes:
        c = self.by_name.get(name)
        if c is None:
            return bytes(self.db.get_message_by_name(name).encode(values, scaling=False))
        return c.encode(values)


def _crc8_table() -> tuple[int, ...]:
    table = []
    for b in range(256):
        c = b
        for _ in range(8):
            c = ((c << 1) ^ 0x2F) & 0xFF if c & 0x80 else (c << 1) & 0xFF
        table.append(c)
    return tuple(table)


_CRC8 = _crc8_table()


def crc8_autosar(data: bytes, crc: int = 0xFF) -> int:
    """CRC-8/AUTOSAR (poly 0x2F, init 0xFF, xorout 0xFF), table driven."""
    t = _CRC8
    for b in data:
        crc = t[crc ^ b]
    return crc ^ 0xFF


class FastE2EReceiver:
    """:class:`protocol.e2e.E2EReceiver` (length, CRC, counter freshness) with the table CRC;
    frames of unprotected or unknown ids get the reference receiver's verdict."""

    def __init__(self, db: Database | None = None) -> None:
        self.db = db
        self._ref = E2EReceiver(db)
        self._table = e2e_table(db)
        # CRC state after the data id and the zeroed CRC byte, per protected id
        self._seed = {fid: _CRC8[_CRC8[0xFF ^ info.data_id]] for fid, info in self._table.items()}
        self._checkers: dict[int, CounterChecker] = {}

    def receive(self, frame: tuple[int, bytes]) -> Verdict:
        frame_id, data = frame
        info = self._table.get(frame_id)
        if info is None:
            return self._ref.receive((frame_id, data))
        if len(data) != info.length:
            return Verdict.BAD_LENGTH
        crc = self._seed[frame_id]
        t = _CRC8
        for b in data[1:]:
            crc = t[crc ^ b]
        if data[E2E_CRC_BYTE] != crc ^ 0xFF:
            return Verdict.BAD_CRC
        checker = self._checkers.get(frame_id)
        if checker is None:
            checker = self._checkers[frame_id] = CounterChecker(info.max_delta)
        return checker.update(data[E2E_COUNTER_BYTE] & E2E_COUNTER_MASK)


class FastTelemetryDecoder(TelemetryDecoder):
    """:class:`host.telemetry.TelemetryDecoder` with the compiled codec (same objects, same
    errors for unknown ids and wrong lengths)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        self._codec = Codec.of(self.db)
        self._split: dict[int, tuple[Message, str, int | None]] = {}

    def decode(self, frame_id: int, data: bytes, timestamp: float = 0.0) -> list[Telemetry]:
        entry = self._split.get(frame_id)
        if entry is None:
            msg = self.message(frame_id)
            if msg is None:
                raise KeyError(f"unknown frame id 0x{frame_id:03X}")
            base, node = split_name(msg.name)
            entry = self._split[frame_id] = (msg, base, node)
        msg, base, node = entry
        if len(data) != msg.length:
            raise ValueError(f"{msg.name}: {len(data)} bytes, DBC says {msg.length}")
        return self.from_values(msg, base, node, self._codec.decode(frame_id, data), timestamp)
