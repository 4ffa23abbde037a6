"""Write the seed corpus of the fuzz harnesses (firmware/fuzz/corpus/<harness>/seed-*).

Valid frames come from the DBC through cantools and protocol.e2e, console lines from the
console's commands; each seed is laid out in its harness's input format (see the comment at the
top of firmware/fuzz/fuzz_<harness>.c).  Run from the repository root:

    .venv/bin/python firmware/fuzz/make_corpus.py

Only seed-* files are rewritten; regress-* files (inputs that once found a bug) are kept.
"""

from __future__ import annotations

import struct
from pathlib import Path

from ringclimb.protocol.db import database, e2e_table, raw_range
from ringclimb.protocol.e2e import protect

ROOT = Path(__file__).resolve().parents[2]

CORPUS = ROOT / "firmware" / "fuzz" / "corpus"


def crc16(data: bytes) -> int:
    """CRC-16/IBM-3740 (the console's machine mode)."""
    crc = 0xFFFF
    for b in data:
        crc ^= b << 8
        for _ in range(8):
            crc = ((crc << 1) ^ 0x1021) & 0xFFFF if crc & 0x8000 else (crc << 1) & 0xFFFF
    return crc


def machine(line: str) -> bytes:
    return f"{line}*{crc16(line.encode()):04X}\n".encode()


# ---------------------------------------------------------------- console
def console_seeds() -> dict[str, bytes]:
    human = 0x00
    s: dict[str, bytes] = {}

    def add(name: str, flags: int, seed: int, text: bytes) -> None:
        s[name] = bytes([flags, seed]) + text

    add("help", human, 0, b"help\nhelp ik\nhelp nothing\nhelp a b\n")
    add("ik", human, 0, b"ik 0 0 480 0 0 0\nik 10.5 -3 450 1.5 -2 30\nik 0 0 100 0 0 0\n"
        b"ik 0 0 9999 0 0 0\nik 1 2 3\n")
    add("fit", human, 0, b"fit 90 90 90\nfit 50 120 200.5\nfit 10 10 10\nfit 400 400 400\n")
    add("info", human, 0, b"version\nstatus\nparams\nstatus extra\n")
    add("get-set", human, 0, b"get step_um\nset step_um 42000\nget step_um\nset step_um 1\n"
        b"set nothing 1\nset step_um x\nget\n")
    add("motion", human, 0, b"climb 500\nclimb 500\nstatus\nstop\nestop\nclimb 10\nresume\n"
        b"home\ndescend 0\ndescend 20001\nclimb abc\n")
    add("motion-node2", 0x04, 0, b"climb 500\nhome\nstatus\nestop\nresume\n")
    add("moving-set", 0x08, 0, b"climb 500\nset step_um 40000\nstatus\nresume\nstop\nstatus\n")
    add("store-fails", 0x02, 0, b"set step_um 42000\nget step_um\n")
    add("crlf", 0x10, 0, b"status\r\nversion\rhelp\r\n\r\n")
    add("chunked", human, 1, b"sta" b"tus\nver" b"sion\n")
    add("editing", human, 0, b"statuz\x08s\nhelpp\x7f\n\x08\x08\n\t status \t\n")
    add("bad-bytes", human, 0, b"\x01status\nsta\x1btus\n\xffhelp\n")
    add("long", human, 0, b"x" * 130 + b"\nstatus " + b"a " * 60 + b"\n" + b" " * 125 + b"\n")
    add("many-args", human, 0, b"ik 1 2 3 4 5 6 7 8 9\n")
    add("partial", human, 0, b"status\nvers")
    add("empty", human, 0, b"\n\n   \n\r\n")
    # machine mode: the harness adds the CRCs (flags bit 0) ...
    add("machine", 0x01, 0, b"status\nget step_um\nset step_um 41000\nclimb 500\nstop\n"
        b"help\ncrc off\nstatus\n")
    add("machine-node2", 0x05, 2, b"status\nestop\nresume\n")
    # ... or the lines carry their own
    add("machine-own-crc", human, 0, b"crc on\n" + machine("status") + machine("version")
        + b"status\n" + b"status*0000\n" + machine("") + machine("crc off") + b"status\n")
    return s


# ---------------------------------------------------------------- text
def text_seeds() -> dict[str, bytes]:
    def seed(op: int, arg: int, value: int, prefix: int, s: bytes) -> bytes:
        return bytes([op, arg]) + struct.pack("<q", value) + bytes([prefix]) + s

    lo_hi = struct.unpack("<q", struct.pack("<ii", 1, 20000))[0]
    return {
        "fixed-mm": seed(0, 3, 0, 0, b"480.5"),
        "fixed-deg": seed(0, 6, 0, 0, b"-12.3456785"),
        "fixed-long": seed(0, 6, 0, 0, b"999999999999.999999"),
        "int-range": seed(1, 0, lo_hi, 0, b"20000"),
        "int-out": seed(1, 0, lo_hi, 0, b"-7"),
        "text-int": seed(2, 0, -9223372036854775807 - 1, 0, b""),
        "text-hex": seed(3, 8, 0x29B1, 250, b""),
        "text-fixed": seed(4, 3, -1234567, 100, b""),
        "text-str": seed(5, 0, 0, 200, b"err unknown command 'x' (try help)"),
        "str-eq": seed(6, 0, 0, 0, b"help help"),
    }


# ---------------------------------------------------------------- socketcand client
def sc_proto_seeds() -> dict[str, bytes]:
    stream = b"< hi >< ok >< ok >< frame 010 1700000000.123456 0011223344556677 >\n" \
             b"< frame 1FFFFFFF 0.000001 >< error no such bus >< echo >"
    return {
        "stream": b"\x00" + stream,
        "overlong": b"\x00< frame " + b"1" * 120 + b" >< hi >",
        "stray": b"\x00x< hi >\t\r\n<>< frame 800 1.5 00 >",
        "elem-frame": b"\x01< frame 7FF 12.345678 DEADBEEF >",
        "elem-bad-hex": b"\x01< frame 123 1.0 ABC >",
        "elem-ext": b"\x03< frame 00000123 1.0 01 >",
    }


def e2e(name: str, values: dict[str, int], counter: int) -> bytes:
    return protect(name, values, counter=counter)


# ---------------------------------------------------------------- can_io
def can_io_seeds() -> dict[str, bytes]:
    def element(kind: int) -> bytes:  # op 1: well-formed element, kind 0 hi, 1 ok, 2 error
        return bytes([1 | (kind << 2)])

    def frame(frame_id: int, data: bytes) -> bytes:  # op 1, kind 3: a frame element
        return bytes([1 | (3 << 2)]) + struct.pack("<H", frame_id) + bytes([len(data)]) + data

    def chunk(text: bytes) -> bytes:  # op 0: raw bytes, length (op >> 2) * 4 + 1
        out = b""
        while text:
            n = min(len(text), 61 * 4 + 1)
            k = (n - 1) // 4
            n = k * 4 + 1
            out += bytes([k << 2]) + text[:n]
            text = text[n:]
        return out

    tick = bytes([2 | (10 << 2)])  # 71 ms pass
    estop = e2e("HostCommand", {"Target": 1, "Command": 5, "Seq": 1, "Arg": 0}, 1)
    resume = e2e("HostCommand", {"Target": 15, "Command": 6, "Seq": 2, "Arg": 0}, 2)
    handshake = element(0) + element(1) + element(1)
    return {
        "handshake-frames": b"\x00" + handshake + frame(0x010, estop) + tick
        + frame(0x010, resume) + tick + frame(0x081, bytes(8)) + tick * 3,
        "raw-text": b"\x00" + chunk(b"< hi >< ok >< ok >< frame 010 1.0 " + estop.hex().encode()
                                    + b" >< frame 060 2.5 0100000000000000 >") + tick,
        "refused": b"\x02" + element(0) + element(2) + tick * 4 + element(0) + element(1)
        + element(1) + tick,
        "hang-up": b"\x00" + handshake + tick + bytes([3]) + tick * 4 + handshake + tick,
        "socketcan": b"\x01" + bytes([1, 0]) + struct.pack("<I", 0x010) + bytes([8]) + estop
        + bytes([2 | (20 << 2)]) + bytes([0, 0xF3]) + bytes(13)
        + bytes([0, 0]) + struct.pack("<I", 0x80000010) + bytes([9]) + bytes(8) + tick,
    }


# ---------------------------------------------------------------- node
def node_seeds() -> dict[str, bytes]:
    db = database()
    table = e2e_table(db)
    protected_order = sorted(table)  # the X-macro order of the generated header is by id too
    s: dict[str, bytes] = {}

    def raw(frame_id: int, data: bytes) -> bytes:  # op 0 with sel >= 24: explicit id
        return bytes([0 | (24 << 3)]) + struct.pack("<H", frame_id) + bytes([len(data)]) + data

    def command(target_sel: int, cmd: int, seq: int, arg_byte: int) -> bytes:
        return bytes([2 | (target_sel << 3), cmd, seq, arg_byte])

    def param(sel: int, seq: int, index: int, value: int) -> bytes:
        return bytes([3 | (sel << 3), seq, index]) + struct.pack("<i", value)

    wall = bytes([4 | (2 << 3), 25])  # 2 x 101 ms
    tick = bytes([5, 19])  # 20 ms
    plant = bytes([6 | (16 << 3), 0])  # one ideal plant step (and its tick)

    # every DBC message once, valid values, as raw frames (E2E ones protected, counter 1)
    every = b""
    for msg in db.messages:
        values = {sig.name: raw_range(sig)[0] for sig in msg.signals}
        if msg.frame_id in table:
            values.pop("Crc")
            values.pop("Counter")
            if "Target" in values:
                values["Target"] = 15
            every += raw(msg.frame_id, protect(msg.name, values, counter=1))
        else:
            if msg.is_multiplexed():  # the signals of multiplexer value 0 only
                values = {sig.name: raw_range(sig)[0] for sig in msg.signals
                          if sig.multiplexer_ids is None or 0 in sig.multiplexer_ids}
            every += raw(msg.frame_id, bytes(msg.encode(values, strict=True, scaling=False)))
    assert len(protected_order) == 11
    for cfg in (0, 1, 2, 3):
        s[f"every-frame-{cfg}"] = bytes([cfg]) + every + wall + tick

    commands = b"".join(command(t, c, seq, 15) for seq, (t, c) in enumerate(
        [(0, 1), (0, 1), (1, 1), (2, 3), (0, 5), (0, 1), (0, 6), (0, 4), (0, 3), (0, 7),
         (3, 5), (4, 5), (0, 9), (0, 2)]))
    for cfg in (0, 1):
        s[f"commands-{cfg}"] = bytes([cfg]) + commands + wall * 3
    s["retry-and-stale"] = bytes([0]) + command(0, 1, 7, 15) + command(0, 1, 7, 15) \
        + bytes([2 | (16 << 3), 5, 8, 0, 5]) + wall * 12 + command(0, 3, 9, 0)
    params = b"".join(param(sel, i, idx, val) for i, (sel, idx, val) in enumerate(
        [(0, 4, 0), (4, 4, 0), (4, 4, 1), (8, 0, 0), (8, 30, 0), (1, 4, 0),
         (16 | 4, 4, -5)]))
    s["params"] = bytes([0]) + params + command(0, 1, 1, 15) + param(4, 9, 4, 0)
    s["params-store-fails"] = bytes([4]) + params
    # the ideal plant: climb 500 mm, then descend and home (node 1 in the loop)
    climb = bytes([2]) + plant * 3 + command(0, 1, 1, 15) + plant * 300
    s["climb"] = climb
    s["climb-stop"] = climb + command(0, 3, 2, 0) + plant * 60 + command(0, 4, 3, 0) + plant * 200
    s["climb-estop-resume"] = bytes([2]) + plant * 3 + command(0, 2, 1, 12) + plant * 80 \
        + command(0, 5, 2, 0) + plant * 5 + command(0, 6, 3, 0) + plant * 5
    s["node2-follower"] = bytes([3]) + b"".join(bytes([6 | ((16 | (4 if i % 40 < 20 else 0))
                                                           << 3), i]) for i in range(120))
    # interlock: clamp states with good, repeated and skipped counters; requests to node 2
    peer = b"".join(bytes([7 | (4 << 3), st, 0, mode]) for st, mode in
                    [(3, 0), (3, 0), (3, 5), (3, 6), (3, 0), (1, 0), (3, 4)])
    s["interlock-1"] = bytes([2]) + peer + tick * 3 + bytes([6 | (7 << 3)]) \
        + bytes([40] * 6) + bytes([0x0F]) + struct.pack("<HHH", 15000, 15000, 15000) + tick
    s["interlock-2"] = bytes([3]) + peer + bytes([7 | (1 << 3), 2, 1]) + tick * 3
    s["centring-set"] = bytes([2]) + bytes([7 | (1 << 3), 4, 0, 0x10, 0, 0xF0, 0xFF]) \
        + bytes([7 | (3 << 3), 5, 0, 0, 0, 0, 0, 1, 2, 3, 3, 6, 5, 4]) + tick
    s["sim-io-on-wall"] = bytes([0]) + bytes([6 | (7 << 3)]) + bytes([40] * 6) + bytes([0x0F]) \
        + struct.pack("<HHH", 15000, 15000, 15000) + wall + tick
    return s


# ---------------------------------------------------------------- e2e
def e2e_seeds() -> dict[str, bytes]:
    good = e2e("HostCommand", {"Target": 1, "Command": 5, "Seq": 7, "Arg": 0}, 3)
    clamp = e2e("ClampState_N2", {"State": 3, "PadContact": 7, "ClosedSw": 1, "OpenSw": 0,
                                  "Release": 0, "ReqSeq": 0, "TimeInState_ms": 0}, 9)
    return {
        "sequence": bytes([2]) + bytes([0x10, 8, 8, 0]) + good
        + bytes([0x10, 8, 8, 0]) + good + bytes([0x10, 8, 8, 1 | (4 << 1)]) + good + bytes([17]),
        "clamp": bytes([2]) + bytes([0x32, 6, 6, 1 | (10 << 1)]) + clamp + bytes([3])
        + bytes([0x32, 6, 6, 1 | (14 << 1)]) + clamp + bytes([40]),
        "lengths": bytes([14]) + bytes([0x21, 3, 3, 1, 0, 0, 0, 0x21, 2, 3, 0, 0, 0,
                                        0x00, 3, 3, 0, 1, 2, 3, 0x21, 9, 9, 0x80]) + bytes(9),
    }


def main() -> int:
    sets = {
        "console": console_seeds(),
        "text": text_seeds(),
        "sc_proto": sc_proto_seeds(),
        "can_io": can_io_seeds(),
        "node": node_seeds(),
        "e2e": e2e_seeds(),
    }
    total = 0
    for harness, seeds in sets.items():
        d = CORPUS / harness
        d.mkdir(parents=True, exist_ok=True)
        for old in d.glob("seed-*"):
            old.unlink()
        for name, data in seeds.items():
            assert len(data) <= 4096, (harness, name, len(data))
            (d / f"seed-{name}").write_bytes(data)
        total += len(list(d.iterdir()))
        print(f"{harness}: {len(seeds)} seeds, {len(list(d.iterdir()))} files")
    print(f"total {total} files")
    return 0 if total < 200 else 1


if __name__ == "__main__":
    raise SystemExit(main())
