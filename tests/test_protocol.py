"""The DBC and the Python E2E helpers."""

from __future__ import annotations

import random
import subprocess
import sys
from pathlib import Path

import can
import pytest
from cantools.database.can import Message, Signal
from hypothesis import given, settings
from hypothesis import strategies as st

from ringclimb import protocol
from ringclimb.protocol import (
    CRC8_CHECK,
    CounterChecker,
    E2EReceiver,
    E2ESender,
    Verdict,
    check,
    crc8_autosar,
    database,
    e2e_crc,
    e2e_table,
    protect,
    protect_bytes,
    raw_range,
)
from ringclimb.protocol.enums import SIGNAL_ENUMS

SAFETY_MESSAGES = {
    "HostCommand", "CommandAck_N1", "CommandAck_N2", "ClampRequest_N1", "ClampRequest_N2",
    "ClampState_N1", "ClampState_N2", "SimLegSet123_N1", "SimLegSet456_N1", "SimClampOut_N1",
    "SimClampOut_N2",
}
PER_NODE = ("Heartbeat", "Status", "Centring", "ClampRequest", "ClampState", "CommandAck",
            "FaultReport", "ParamReply", "SimStepDone", "SimUltrasonic", "SimClampOut",
            "SimClampIn")


def _signal_range(sig: Signal) -> tuple[int, int]:
    return raw_range(sig)


def _random_values(msg: Message, rng: random.Random) -> dict[str, int]:
    values: dict[str, int] = {}
    mux_value = None
    for sig in msg.signals:
        if sig.is_multiplexer:
            choices = sorted({i for s in msg.signals for i in (s.multiplexer_ids or [])})
            mux_value = rng.choice(choices)
            values[sig.name] = mux_value
    for sig in msg.signals:
        if sig.is_multiplexer:
            continue
        if sig.multiplexer_ids and mux_value not in sig.multiplexer_ids:
            continue
        lo, hi = _signal_range(sig)
        values[sig.name] = rng.randint(lo, hi)
    return values


def test_dbc_loads_strict_and_is_integer_only() -> None:
    db = database()
    assert db.messages
    names = {m.name for m in db.messages}
    for base in PER_NODE:
        assert {f"{base}_N1", f"{base}_N2"} <= names, base
    for msg in db.messages:
        assert not msg.is_extended_frame, msg.name
        assert 0 < msg.frame_id <= 0x7FF
        assert 1 <= msg.length <= 8
        assert msg.comment, msg.name
        for sig in msg.signals:
            assert sig.offset == 0, (msg.name, sig.name)
            assert not sig.is_float
            assert sig.byte_order == "little_endian"
            assert sig.minimum is not None and sig.maximum is not None
            assert sig.comment, (msg.name, sig.name)


#: the raw unit a signal's name ends in → (factor, physical unit) of its DBC definition
RAW_UNITS = {"_um": (1e-3, "mm"), "_q8": (1 / 256_000, "mm"), "_10um": (1e-2, "mm"),
             "_q30": (2.0**-30, ""), "_ms": (1e-3, "s"), "_us": (1e-6, "s"), "_s": (1, "s")}


def test_signals_are_in_physical_units_with_the_raw_unit_in_their_name() -> None:
    """DBC tools show millimetres and seconds; the name keeps the firmware's integer unit."""
    for msg in database().messages:
        for sig in msg.signals:
            suffix = next((s for s in RAW_UNITS if sig.name.endswith(s)), None)
            factor, unit = RAW_UNITS[suffix] if suffix else (1, sig.unit or "")
            assert sig.scale == factor and (sig.unit or "") == unit, (msg.name, sig.name)
            if suffix is None:
                assert (sig.unit or "") in ("", "count", "mm"), (msg.name, sig.name)
            lo, hi = raw_range(sig)
            width = (1 << sig.length) - 1
            assert (-width - 1) // 2 <= lo <= hi <= width, (msg.name, sig.name)


def test_raw_and_physical_values_are_the_same_frame() -> None:
    db = database()
    legs = db.get_message_by_name("SimLegPos123_N1")
    raw = {"Leg1Pos_10um": 45_123, "Leg2Pos_10um": 38_000, "Leg3Pos_10um": 58_000,
           "TickLow": 7, "EndStop": 0, "DriveFault": 0}
    data = legs.encode(raw, scaling=False)
    phys = legs.decode(data)
    assert phys["Leg1Pos_10um"] == pytest.approx(451.23)
    assert legs.decode(data, scaling=False) == raw
    centring = db.get_message_by_name("Centring_N1")
    data = centring.encode({"Interval": 1, "Index": 0, "Dx_q8": -256_000, "FitStatus": 0,
                            "Method": 0, "Valid": 7, "Used": 7}, scaling=False)
    assert centring.decode(data)["Dx_q8"] == -1.0  # mm


def test_sim_range_and_senders() -> None:
    for msg in database().messages:
        sim = msg.name.startswith("Sim")
        assert sim == protocol.is_sim_id(msg.frame_id), msg.name
        if sim:
            assert 0x700 <= msg.frame_id <= 0x7EF
            assert "Plant" in msg.senders or any("Plant" in s.receivers for s in msg.signals)
        else:
            assert "Plant" not in msg.senders


def test_node_specific_ids_are_base_plus_node() -> None:
    db = database()
    for base in PER_NODE:
        n1 = db.get_message_by_name(f"{base}_N1").frame_id
        n2 = db.get_message_by_name(f"{base}_N2").frame_id
        assert n2 == n1 + 1 and n1 & 0xF == 1, base


def test_safety_messages_share_the_e2e_layout() -> None:
    table = e2e_table()
    assert {info.name for info in table.values()} == SAFETY_MESSAGES
    ids = [info.data_id for info in table.values()]
    assert len(set(ids)) == len(ids) and all(0 < i <= 255 for i in ids)
    db = database()
    for info in table.values():
        msg = db.get_message_by_frame_id(info.frame_id)
        crc_sig = msg.get_signal_by_name("Crc")
        cnt_sig = msg.get_signal_by_name("Counter")
        assert (crc_sig.start, crc_sig.length) == (0, 8)
        assert (cnt_sig.start, cnt_sig.length) == (8, 4)
        assert 1 <= info.max_delta <= 14


def test_enums_match_value_tables() -> None:
    db = database()
    checked = 0
    for msg in db.messages:
        base = msg.name.split("_N")[0]
        for sig in msg.signals:
            enum_cls = SIGNAL_ENUMS.get((base, sig.name))
            if sig.choices and sig.name != "Index":
                assert enum_cls is not None, (msg.name, sig.name)
            if enum_cls is None:
                continue
            dbc = {int(k): str(v) for k, v in sig.choices.items()}
            assert dbc == {int(e): e.name for e in enum_cls}, (msg.name, sig.name)
            checked += 1
    assert checked >= 20


def test_every_message_round_trips() -> None:
    rng = random.Random(1)
    db = database()
    for msg in db.messages:
        for _ in range(50):
            values = _random_values(msg, rng)
            data = msg.encode(values, strict=True, scaling=False)
            assert len(data) == msg.length
            decoded = msg.decode(data, decode_choices=False, scaling=False)
            assert {k: int(v) for k, v in decoded.items()} == values, msg.name


def test_out_of_range_is_refused_on_encode() -> None:
    msg = database().get_message_by_name("HostCommand")
    with pytest.raises(Exception, match="Command"):
        msg.encode({"Crc": 0, "Counter": 0, "Target": 1, "Command": 99, "Seq": 0, "Arg": 0},
                   scaling=False)


def test_crc8_autosar_check_value() -> None:
    assert crc8_autosar(b"123456789") == CRC8_CHECK == 0xDF
    # known AUTOSAR E2E profile vectors for CRC-8 0x2F
    assert crc8_autosar(bytes(4)) == 0x12
    assert crc8_autosar(b"\xf2\x01\x83") == 0xC2
    assert crc8_autosar(b"\xff\xff\xff\xff") == 0x6C


def test_protect_definition() -> None:
    data = protect("HostCommand", {"Target": 1, "Command": 1, "Seq": 7, "Arg": 250}, 5)
    assert len(data) == 8
    assert data[1] & 0x0F == 5 and data[1] >> 4 == 1
    assert data[0] == crc8_autosar(bytes([0x10, 0]) + data[1:])
    assert check((0x010, data)) is Verdict.OK
    msg = can.Message(arbitration_id=0x010, data=data, is_extended_id=False)
    assert check(msg) is Verdict.OK


def test_check_rejects_bad_crc_and_length_and_wrong_id() -> None:
    data = bytearray(protect("ClampState_N1", {"State": 3, "PadContact": 7, "ClosedSw": 1,
                                               "OpenSw": 0, "Release": 0, "ReqSeq": 1,
                                               "TimeInState_ms": 10}, 1))
    for i in range(len(data)):
        for bit in range(8):
            bad = bytearray(data)
            bad[i] ^= 1 << bit
            assert check((0x031, bytes(bad))) is Verdict.BAD_CRC
    assert check((0x031, bytes(data[:-1]))) is Verdict.BAD_LENGTH
    assert check((0x031, bytes(data) + b"\0")) is Verdict.BAD_LENGTH
    # the same payload under the other node's id: its data id differs, so the CRC fails
    assert check((0x032, bytes(data))) is Verdict.BAD_CRC
    assert check((0x081, bytes(8))) is Verdict.NOT_PROTECTED
    assert check((0x3FF, bytes(8))) is Verdict.UNKNOWN_ID


def test_protect_refuses_unprotected_and_out_of_range() -> None:
    with pytest.raises(ValueError):
        protect("Heartbeat_N1", {}, 0)
    with pytest.raises(Exception, match="Leg1Set"):
        protect("SimLegSet123_N1", {"Enable": 1, "Leg1Set_10um": 10, "Leg2Set_10um": 40000,
                                    "Leg3Set_10um": 40000}, 0)


def test_counter_checker() -> None:
    c = CounterChecker(max_delta=2)
    assert c.update(3) is Verdict.INITIAL
    assert c.update(4) is Verdict.OK
    assert c.update(4) is Verdict.REPEATED
    assert c.update(6) is Verdict.OK
    assert c.update(10) is Verdict.WRONG_SEQUENCE  # too many lost: rejected, new reference
    assert c.update(11) is Verdict.OK
    assert c.update(15) is Verdict.WRONG_SEQUENCE
    assert c.update(0) is Verdict.OK  # wrap-around
    assert c.update(15) is Verdict.WRONG_SEQUENCE  # stale (delta 15)
    c.reset()
    assert c.update(9) is Verdict.INITIAL
    with pytest.raises(ValueError):
        CounterChecker(max_delta=15)


@given(st.integers(1, 14), st.integers(0, 15), st.lists(st.integers(0, 15), max_size=40))
def test_counter_checker_properties(max_delta: int, first: int, seq: list[int]) -> None:
    c = CounterChecker(max_delta)
    assert c.update(first) is Verdict.INITIAL
    last = first
    for value in seq:
        verdict = c.update(value)
        delta = (value - last) % 16
        if delta == 0:
            assert verdict is Verdict.REPEATED
        elif delta <= max_delta:
            assert verdict is Verdict.OK
            last = value
        else:
            assert verdict is Verdict.WRONG_SEQUENCE
            last = value


def test_receiver_and_sender() -> None:
    tx = E2ESender()
    rx = E2EReceiver()
    payload = {"Request": 1, "Seq": 9}
    frames = [tx.protect("ClampRequest_N1", payload) for _ in range(20)]
    assert [f[1] & 0xF for f in frames] == [i % 16 for i in range(20)]
    assert rx.receive((0x021, frames[0])) is Verdict.INITIAL
    assert rx.receive((0x021, frames[1])) is Verdict.OK
    assert rx.receive((0x021, frames[1])) is Verdict.REPEATED  # replayed
    bad = bytes([frames[2][0] ^ 0xFF]) + frames[2][1:]
    assert rx.receive((0x021, bad)) is Verdict.BAD_CRC  # does not move the state
    assert rx.receive((0x021, frames[2])) is Verdict.OK
    assert rx.receive((0x021, frames[0])) is Verdict.WRONG_SEQUENCE  # stale, 14 behind
    assert rx.receive((0x021, frames[1])) is Verdict.OK
    assert rx.receive((0x081, bytes(8))) is Verdict.NOT_PROTECTED
    rx.reset()
    assert rx.receive((0x021, frames[5])) is Verdict.INITIAL


@settings(max_examples=200)
@given(st.integers(1, 255), st.binary(min_size=2, max_size=8), st.integers(0, 15))
def test_protect_bytes_properties(data_id: int, payload: bytes, counter: int) -> None:
    out = protect_bytes(data_id, payload, counter)
    assert out[1] & 0xF == counter
    assert out[1] >> 4 == payload[1] >> 4
    assert out[2:] == payload[2:]
    assert out[0] == e2e_crc(data_id, out)
    # the CRC does not depend on what byte 0 held
    assert protect_bytes(data_id, bytes([out[0] ^ 0x5A]) + out[1:], counter) == out


def test_cantools_decode_of_a_trace_shows_millimetres_and_seconds(tmp_path: Path) -> None:
    """What a user runs on a trace.log (candump format): physical values with their units."""
    db = database()
    legs = db.get_message_by_name("SimLegPos123_N1")
    clamp = db.get_message_by_name("ClampState_N1")
    frames = [
        (legs.frame_id, legs.encode({"Leg1Pos_10um": 45_123, "Leg2Pos_10um": 38_000,
                                     "Leg3Pos_10um": 58_000, "TickLow": 7, "EndStop": 0,
                                     "DriveFault": 0}, scaling=False)),
        (clamp.frame_id, clamp.encode({"Crc": 0, "Counter": 1, "State": 3, "PadContact": 7,
                                       "ClosedSw": 1, "OpenSw": 0, "Release": 0, "ReqSeq": 2,
                                       "TimeInState_ms": 1500}, scaling=False)),
    ]
    log = "".join(f"(0.{k:06d}) vcan0 {fid:03X}#{bytes(data).hex().upper()}\n"
                  for k, (fid, data) in enumerate(frames))
    proc = subprocess.run([sys.executable, "-m", "cantools", "decode", "--single-line",
                           str(protocol.DBC_PATH)], input=log, capture_output=True, text=True,
                          timeout=60, check=False)
    assert proc.returncode == 0, proc.stderr
    assert "Leg1Pos_10um: 451.23 mm" in proc.stdout, proc.stdout
    assert "Leg3Pos_10um: 580.0 mm" in proc.stdout, proc.stdout
    assert "TimeInState_ms: 1.5 s" in proc.stdout, proc.stdout
