"""Non-volatile parameters (``firmware/src/rc_nv.c``) over a simulated flash: a power cut at every
byte of a write leaves exactly the old set or the new one, bit flips fall back to the other bank,
garbage never crashes and gives defaults with a fault, and the record agrees byte for byte with
the independent Python reference in ``host/params.py``."""

from __future__ import annotations

import random
import struct

import pytest

from ringclimb.hil.bindings.core import Core
from ringclimb.hil.bindings.core_nv import (
    BANK_BAD,
    BANK_BLANK,
    BANK_VALID,
    RC_NV_BLANK,
    RC_NV_ERR_NONE_VALID,
    NvSim,
)
from ringclimb.host.params import PARAM_IDS, nv_decode_bank, nv_read_store, nv_record, nv_record_len

BANK = 256  # small banks keep the exhaustive erase short; the core is generic over the size


@pytest.fixture(scope="module")
def sim() -> NvSim:
    return NvSim(Core(), BANK)


def blank() -> bytearray:
    return bytearray(b"\xff" * (2 * BANK))


def a_set(sim: NvSim, k: int) -> tuple[int, ...]:
    """A valid set that differs from the defaults and from every other k."""
    v = list(sim.table.defaults)
    for name, value in (("step_um", 6000 + 1000 * k), ("heartbeat_ms", 21 + k),
                        ("clearance_min_um", 100 * k + 7), ("leg_max_um", 600000 + k)):
        v[sim.table.ids.index(PARAM_IDS[name])] = value
    return tuple(v)


def image(sim: NvSim, recs: list[tuple[int, tuple[int, ...]] | None]) -> bytearray:
    mem = blank()
    for bank, rec in enumerate(recs):
        if rec is not None:
            data = sim.encode(*rec)
            mem[bank * BANK:bank * BANK + len(data)] = data
    return mem


def cut_every_byte(sim: NvSim, mem: bytearray, writes: list[tuple[int, ...]]) -> bytearray:
    """Each write in turn: cut the power after every possible number of bytes; boot must give
    exactly the old set, the active bank must be untouched, and a later write must succeed.
    Returns the image after all writes complete."""
    for new in writes:
        before = sim.boot(mem)
        done = bytearray(mem)
        rc, total = sim.write(done, new)
        assert rc == 0
        after = sim.boot(done)
        assert after.rc == 0 and after.values == new
        assert after.seq == (before.seq + 1) & 0xFFFFFFFF
        assert after.active == (1 if before.active == 0 else 0)
        # the erase of the whole bank is part of every write (cut during the erase)
        assert total >= BANK + nv_record_len(sim.n)
        for cut in range(total):
            img = bytearray(mem)
            rc, used = sim.write(img, new, cut)
            assert rc != 0 and used == cut
            got = sim.boot(img)
            assert got.values == before.values, f"cut after {cut} of {total} bytes"
            assert (got.rc, got.active, got.seq) == (before.rc, before.active, before.seq) or (
                before.rc == RC_NV_BLANK and got.rc == RC_NV_ERR_NONE_VALID)
            if before.active >= 0:
                a = before.active
                assert img[a * BANK:(a + 1) * BANK] == mem[a * BANK:(a + 1) * BANK]
            rc, _ = sim.write(img, new)
            assert rc == 0 and sim.boot(img).values == new
        mem = done
    return mem


def test_power_cut_at_every_byte_of_successive_writes(sim: NvSim) -> None:
    mem = blank()
    first = sim.boot(mem)
    assert first.rc == RC_NV_BLANK and first.values == sim.table.defaults
    mem = cut_every_byte(sim, mem, [a_set(sim, k) for k in range(5)])
    b = sim.boot(mem)
    assert b.seq == 5 and b.active == 0 and b.banks == (BANK_VALID, BANK_VALID)


def test_power_cut_across_the_sequence_wrap(sim: NvSim) -> None:
    mem = image(sim, [(0xFFFFFFFE, a_set(sim, 1)), (0xFFFFFFFF, a_set(sim, 2))])
    b = sim.boot(mem)
    assert b.active == 1 and b.seq == 0xFFFFFFFF and b.values == a_set(sim, 2)
    mem = cut_every_byte(sim, mem, [a_set(sim, 3), a_set(sim, 4), a_set(sim, 5)])
    b = sim.boot(mem)
    assert b.seq == 2 and b.active == 0 and b.values == a_set(sim, 5)


@pytest.mark.parametrize(
    ("seq0", "seq1", "active"),
    [(5, 4, 0), (4, 5, 1), (0, 0xFFFFFFFF, 0), (0xFFFFFFFF, 0, 1), (0x7FFFFFFF, 0x80000000, 1),
     (7, 7, 0), (0x80000000, 0, 0), (0, 0x80000000, 0)],
)
def test_boot_takes_the_newer_seq_modulo_2_32(sim: NvSim, seq0: int, seq1: int,
                                              active: int) -> None:
    b = sim.boot(image(sim, [(seq0, a_set(sim, 0)), (seq1, a_set(sim, 1))]))
    assert b.rc == 0 and b.active == active and b.values == a_set(sim, active)


def test_the_record_matches_the_python_reference(sim: NvSim, tmp_path) -> None:
    for seq in (1, 0xFFFFFFFF, 0x12345678):
        values = a_set(sim, seq & 7)
        rec = sim.encode(seq, values)
        assert rec == nv_record(seq, dict(zip(sim.table.ids, values, strict=True)))
        assert nv_decode_bank(rec + b"\xff" * 8) == (seq, dict(zip(sim.table.ids, values,
                                                                    strict=True)))
    store = bytearray(b"\xff" * 8192)
    store[:len(rec)] = sim.encode(9, a_set(sim, 2))
    store[4096:4096 + len(rec)] = sim.encode(10, a_set(sim, 3))
    got = nv_read_store(bytes(store))
    assert got is not None and got["step_um"] == a_set(sim, 3)[sim.table.ids.index(5)]
    with pytest.raises(ValueError, match="8192 bytes"):
        nv_read_store(bytes(store[:100]))


def test_a_bit_flip_in_either_bank_falls_back_to_the_other(sim: NvSim) -> None:
    old, new = a_set(sim, 1), a_set(sim, 2)
    mem = image(sim, [(7, old), (8, new)])
    n = nv_record_len(sim.n)
    checked_end = 12 + 6 * sim.n + 2  # bytes after the CRC up to the marker are padding
    for bank, survivor in ((1, old), (0, new)):
        for byte in range(n):
            for bit in range(8):
                img = bytearray(mem)
                img[bank * BANK + byte] ^= 1 << bit
                got = sim.boot(img)
                if checked_end <= byte < n - 8:
                    assert got.values == new  # unchecked padding: the bank stays valid
                else:
                    assert got.values == survivor, (bank, byte, bit)
                    assert got.banks[bank] == BANK_BAD and got.rc == 0


def test_both_banks_bad_gives_defaults_and_a_fault(sim: NvSim) -> None:
    mem = image(sim, [(7, a_set(sim, 1)), (8, a_set(sim, 2))])
    mem[20] ^= 0x10
    mem[BANK + 30] ^= 0x01
    got = sim.boot(mem)
    assert got.rc == RC_NV_ERR_NONE_VALID and got.values == sim.table.defaults
    assert got.banks == (BANK_BAD, BANK_BAD) and got.active == -1
    # the next write goes to bank 0 and is then the one set booted
    rc, _ = sim.write(mem, a_set(sim, 3))
    assert rc == 0
    got = sim.boot(mem)
    assert got.rc == 0 and got.active == 0 and got.values == a_set(sim, 3)


def test_one_bank_blank_the_other_bad_is_a_fault_not_a_blank_store(sim: NvSim) -> None:
    mem = image(sim, [None, (3, a_set(sim, 0))])
    mem[BANK + 40] ^= 0x80
    got = sim.boot(mem)
    assert got.rc == RC_NV_ERR_NONE_VALID and got.banks == (BANK_BLANK, BANK_BAD)


def test_garbage_banks_never_crash_and_never_load(sim: NvSim) -> None:
    rng = random.Random(1234)
    for _ in range(300):
        mem = bytearray(rng.randbytes(2 * BANK))
        if rng.random() < 0.5:  # a plausible header with a garbage count
            mem[0:12] = b"RCNV" + struct.pack("<BBHI", 1, 0, rng.randrange(65536), 1)
        got = sim.boot(mem)
        assert got.rc == RC_NV_ERR_NONE_VALID and got.values == sim.table.defaults


def test_records_of_other_firmware_versions(sim: NvSim) -> None:
    ids = sim.table.ids
    s = a_set(sim, 4)
    # an older firmware knew fewer parameters, a newer one has an id this one does not
    older = {ids[k]: s[k] for k in range(8)} | {999: 12345}
    mem = blank()
    rec = nv_record(3, older)
    mem[:len(rec)] = rec
    got = sim.boot(mem)
    assert got.rc == 0
    assert got.values == tuple(s[k] if k < 8 else sim.table.defaults[k] for k in range(sim.n))
    # a CRC-valid record whose values are out of range is not a valid set
    k = ids.index(PARAM_IDS["step_um"])
    mem = blank()
    rec = nv_record(3, {ids[k]: sim.table.maxima[k] + 1})
    mem[:len(rec)] = rec
    assert sim.boot(mem).rc == RC_NV_ERR_NONE_VALID
    # a record that claims more entries than the bank holds
    mem = blank()
    mem[:12] = b"RCNV" + struct.pack("<BBHI", 1, 0, BANK // 6, 1)
    assert sim.boot(mem).banks[0] == BANK_BAD
