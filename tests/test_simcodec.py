"""The lock-step runner's compiled codecs (hil.sim.simcodec) against cantools and protocol.e2e: the
same signal values, payloads, range errors, E2E verdicts and telemetry objects."""

from __future__ import annotations

import random

import pytest

from ringclimb.hil.sim.simcodec import Codec, FastE2EReceiver, FastTelemetryDecoder, crc8_autosar
from ringclimb.host.telemetry import TelemetryDecoder
from ringclimb.protocol.db import database, raw_range
from ringclimb.protocol.e2e import CRC8_CHECK, E2EReceiver, E2ESender, Verdict

DB = database()


def test_every_message_is_compiled() -> None:
    c = Codec(DB)
    assert set(c.by_id) == {m.frame_id for m in DB.messages}


def test_decode_matches_cantools_on_random_payloads() -> None:
    c = Codec(DB)
    rnd = random.Random(3)
    for msg in DB.messages:
        for _ in range(300):
            data = bytes(rnd.getrandbits(8) for _ in range(msg.length))
            try:
                want: object = {k: int(v) for k, v in msg.decode(
                    data, decode_choices=False, scaling=False).items()}
            except Exception as exc:  # noqa: BLE001 - the same failure is what is compared
                want = type(exc)
            try:
                got: object = c.decode(msg.frame_id, data)
            except Exception as exc:  # noqa: BLE001
                got = type(exc)
            assert got == want, (msg.name, data.hex())


def test_encode_matches_cantools_and_refuses_out_of_range_values() -> None:
    c = Codec(DB)
    rnd = random.Random(4)
    for msg in DB.messages:
        mux = next((s for s in msg.signals if s.is_multiplexer), None)
        for _ in range(100):
            values: dict[str, int] = {}
            sel = None
            if mux is not None:
                choices = sorted({i for s in msg.signals for i in (s.multiplexer_ids or [])})
                sel = rnd.choice(choices)
                values[mux.name] = sel
            for s in msg.signals:
                if s.is_multiplexer or (s.multiplexer_ids and sel not in s.multiplexer_ids):
                    continue
                values[s.name] = rnd.randint(*raw_range(s))
            assert c.encode(msg.name, values) == msg.encode(values, strict=True,
                                                            scaling=False), msg.name
    sig = DB.get_message_by_name("SimLegPos123_N1")
    ok = {"Leg1Pos_10um": 1, "Leg2Pos_10um": 2, "Leg3Pos_10um": 3, "TickLow": 4, "EndStop": 0,
          "DriveFault": 0}
    assert c.encode(sig.name, ok) == sig.encode(ok, scaling=False)
    with pytest.raises(ValueError, match="Leg2Pos_10um = 65536 outside 0..65535"):
        c.encode(sig.name, ok | {"Leg2Pos_10um": 65536})
    with pytest.raises(ValueError, match="EndStop = -1"):
        c.encode(sig.name, ok | {"EndStop": -1})


def test_packer_gives_the_payload_and_the_errors_of_encode() -> None:
    c = Codec(DB)
    rnd = random.Random(6)
    for msg in DB.messages:
        if msg.name not in c.by_name or any(s.is_multiplexer for s in msg.signals):
            continue
        names = [s.name for s in msg.signals]
        rnd.shuffle(names)
        pack = c.by_name[msg.name].packer(*names)
        for _ in range(20):
            values = {s.name: rnd.randint(*raw_range(s)) for s in msg.signals}
            assert pack(*(values[n] for n in names)) == c.encode(msg.name, values), msg.name
    legs = c.by_name["SimLegPos123_N1"].packer("Leg1Pos_10um", "Leg2Pos_10um", "Leg3Pos_10um",
                                               "TickLow", "EndStop", "DriveFault")
    with pytest.raises(ValueError, match="Leg2Pos_10um = 65536 outside 0..65535"):
        legs(1, 65536, 3, 4, 0, 0)
    with pytest.raises(ValueError, match="signals"):
        c.by_name["SimLegPos123_N1"].packer("Leg1Pos_10um", "TickLow")


def test_crc8_and_e2e_receiver_give_the_reference_verdicts() -> None:
    assert crc8_autosar(b"123456789") == CRC8_CHECK
    rnd = random.Random(5)
    sender = E2ESender(DB)
    ref, fast = E2EReceiver(DB), FastE2EReceiver(DB)
    seen: set[Verdict] = set()
    names = ["SimLegSet123_N1", "SimLegSet456_N1", "SimClampOut_N1", "SimClampOut_N2",
             "HostCommand"]
    for _ in range(3000):
        name = rnd.choice(names)
        msg = DB.get_message_by_name(name)
        payload = {s.name: rnd.randint(*raw_range(s)) for s in msg.signals
                   if s.name not in ("Crc", "Counter")}
        data = bytearray(sender.protect(name, payload))
        fate = rnd.random()
        if fate < 0.1:
            data[rnd.randrange(len(data))] ^= 1 << rnd.randrange(8)  # a bit flip
        elif fate < 0.15:
            data = data[:-1]  # short frame
        elif fate < 0.25:
            sender.protect(name, payload)  # a frame lost: the counter jumps
        elif fate < 0.3:
            ref.receive((msg.frame_id, bytes(data)))  # a repeat of the same frame
            fast.receive((msg.frame_id, bytes(data)))
        frame = (msg.frame_id, bytes(data))
        want, got = ref.receive(frame), fast.receive(frame)
        assert got == want, (name, bytes(data).hex())
        seen.add(want)
    assert {Verdict.OK, Verdict.INITIAL, Verdict.BAD_CRC, Verdict.BAD_LENGTH,
            Verdict.REPEATED, Verdict.WRONG_SEQUENCE} <= seen
    assert fast.receive((0x081, bytes(8))) == ref.receive((0x081, bytes(8)))  # not protected
    assert fast.receive((0x3FF, bytes(8))) == Verdict.UNKNOWN_ID


def test_telemetry_decoder_gives_the_same_objects() -> None:
    c = Codec(DB)
    rnd = random.Random(6)
    ref, fast = TelemetryDecoder(DB), FastTelemetryDecoder(DB)
    sets = {"Centring_N2": 6, "IkPose_N1": 13, "IkLegs_N1": 6}
    frames: list[tuple[int, bytes]] = []
    for interval in range(20):
        for name, size in sets.items():
            msg = DB.get_message_by_name(name)
            mux = next(s for s in msg.signals if s.is_multiplexer)
            common = {s.name: rnd.randint(*raw_range(s)) for s in msg.signals
                      if not s.multiplexer_ids and not s.is_multiplexer}
            common["Interval"] = interval
            for index in range(size):
                values = dict(common, **{mux.name: index})
                for s in msg.signals:
                    if s.multiplexer_ids and index in s.multiplexer_ids:
                        values[s.name] = rnd.randint(-(1 << 30), 1 << 30)
                frames.append((msg.frame_id, c.encode(name, values)))
        hb = DB.get_message_by_name("Heartbeat_N1")
        frames.append((hb.frame_id, hb.encode(
            {s.name: rnd.randint(*raw_range(s)) if s.name not in ("State", "Role", "Clamp") else 1
             for s in hb.signals}, scaling=False)))
    objs = 0
    for fid, data in frames:
        want = ref.decode(fid, data, 1.5)
        assert fast.decode(fid, data, 1.5) == want
        objs += len(want)
    assert objs == 20 * (3 + 1)
    with pytest.raises(KeyError):
        fast.decode(0x3FF, bytes(8))
    with pytest.raises(ValueError, match="Heartbeat_N1: 7 bytes, DBC says 8"):
        fast.decode(0x081, bytes(7))
