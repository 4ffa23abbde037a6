"""The socketcand codec (hil.bus.socketcand) that the hub and the lock-step runner's bus share: the
elements it writes, the send elements it reads and the faults it finds in a stream."""

from __future__ import annotations

import random

import pytest

from ringclimb.hil.bus import socketcand as sc


def test_frame_elements_as_a_client_reads_them() -> None:
    assert sc.frame_element(sc.id_text(0x7E0), 12, 34, b"0A0B") == b"< frame 7E0 12.000034 0A0B >"
    assert sc.frame_element(sc.id_text(0x1ABCDEF0, extended=True), 0, 0, b"") == (
        b"< frame 1ABCDEF0 0.000000  >")  # DLC 0: no data, two spaces
    assert sc.stamp(61_000_020) == b"61.000020"
    rng = random.Random(3)
    frames = [(rng.randrange(0x800), bytes(rng.randrange(256) for _ in range(rng.randrange(9))))
              for _ in range(500)]
    t_us = 1_234_567_890
    secs, usecs = divmod(t_us, 1_000_000)
    assert sc.frame_elements(frames, sc.stamp(t_us)) == [
        sc.frame_element(sc.id_text(fid), secs, usecs, data.hex().upper().encode())
        for fid, data in frames]


def test_send_elements_in_the_firmwares_form_parse_back() -> None:
    assert sc.send_element(0x7E1, bytes([1, 0, 0, 0, 2])) == b"< send 7E1 5 01 00 00 00 02 >"
    assert sc.send_element(0x1F, b"") == b"< send 01F 0 >"
    assert sc.send_element(0x123, b"\xff", extended=True) == b"< send 00000123 1 FF >"
    rng = random.Random(4)
    for _ in range(2000):
        ext = rng.random() < 0.3
        fid = rng.randrange(0x20000000 if ext else 0x800)
        data = bytes(rng.randrange(256) for _ in range(rng.randrange(9)))
        elem = sc.send_element(fid, data, ext)
        items, used = sc.scan(elem, 256)
        assert used == len(elem)
        assert len(items) == 1 and isinstance(items[0], bytes)
        assert sc.parse_send(items[0].split()) == (fid, ext, data)


@pytest.mark.parametrize(("body", "reason"), [
    (b"send 123", "send needs ID LEN [DATA]"),
    (b"send 800 0", "standard id above 7FF"),
    (b"send 3FFFFFFF 0", "extended id above 1FFFFFFF"),
    (b"send 1234 0", "bad id"),
    (b"send 1_2 0", "bad id"),
    (b"send 123 9 1 2 3 4 5 6 7 8 9", "bad length"),
    (b"send 123 A", "bad length"),
    (b"send 123 2 1", "length does not match data"),
    (b"send 123 1 100", "bad data byte"),
    (b"send 123 1 +1", "bad data byte"),
])
def test_a_bad_send_element_names_its_fault(body: bytes, reason: str) -> None:
    with pytest.raises(sc.ElementError, match=reason.replace("[", r"\[").replace("]", r"\]")):
        sc.parse_send(body.split())


def test_one_digit_bytes_and_lower_case_are_accepted() -> None:
    assert sc.parse_send(b"send 7f 3 1 f2 AB".split()) == (0x7F, False, b"\x01\xf2\xab")


def test_scan_reports_faults_in_stream_order_and_keeps_an_unfinished_element() -> None:
    buf = b"  < open vcan0 >xx< rawmode >< send < send 123 0 >< send 1"
    items, used = sc.scan(buf, 256)
    assert items == [b" open vcan0 ", sc.GARBAGE, b" rawmode ", sc.NESTED, b" send 123 0 "]
    assert buf[used:] == b"< send 1"
    assert sc.scan(b"< a >< b >< c", 256, limit=2) == ([b" a ", b" b "], 10)
    assert sc.scan(b"   ", 256) == ([], 3)  # whitespace between elements is no fault


def test_an_element_longer_than_the_limit_stops_the_scan() -> None:
    items, used = sc.scan(b"< ok >< send 123 8 " + b"00 " * 100, 64)
    assert items == [b" ok ", sc.TOO_LONG] and items[-1].fatal
    assert used == 6
    assert sc.scan(b"< " + b"x" * 100 + b" >< ok >", 64)[0] == [sc.TOO_LONG]


def test_an_error_reply_cannot_open_or_close_an_element() -> None:
    assert sc.error_element("bad <id> é") == b"< error bad ?id? ? >"
    assert sc.open_element("vcan0") == b"< open vcan0 >"
