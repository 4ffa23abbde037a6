"""Generated C (firmware/gen) is fresh and builds freestanding; C and Python E2E agree."""

from __future__ import annotations

import ctypes
import random
import shutil
import subprocess
from pathlib import Path

import pytest

from ringclimb.protocol import CounterChecker, Verdict, database, e2e_crc, e2e_table, protect_bytes
from ringclimb.protocol import generate as gen

ROOT = Path(__file__).resolve().parent.parent
GEN = ROOT / "firmware" / "gen"
SRC = ROOT / "firmware" / "src"
CC = shutil.which("cc") or shutil.which("gcc")

# The firmware core's flags (Makefile: WARN + CORE_FLAGS + X86_NOFP).
CORE_FLAGS = [
    "-std=c11", "-Wall", "-Wextra", "-Werror", "-Wconversion", "-Wshadow", "-Wdouble-promotion",
    "-Wundef", "-Wstrict-prototypes", "-Wmissing-prototypes", "-Wvla", "-ffreestanding",
    "-fno-builtin", "-nostdinc", "-isystem", str(ROOT / "firmware" / "include-freestanding"),
    f"-I{SRC}", f"-I{GEN}", "-mgeneral-regs-only", "-O2",
]

# A few wrappers around the generated pack/unpack, so ctypes can call them with scalars.
HARNESS = r"""
#include "ringclimb.h"
#include "ringclimb_e2e_ids.h"
#include "rc_e2e.h"

int t_pack_host_command(uint8_t *out, uint8_t target, uint8_t command, uint8_t seq,
                        int32_t arg, uint8_t counter);
int t_unpack_centring_n2(const uint8_t *in, uint8_t len, int32_t *value, uint8_t *index);
int t_lookup(uint32_t frame_id, uint8_t *data_id, uint8_t *length, uint8_t *max_delta);

int t_pack_host_command(uint8_t *out, uint8_t target, uint8_t command, uint8_t seq,
                        int32_t arg, uint8_t counter)
{
    struct ringclimb_host_command_t m;
    int n;

    if (ringclimb_host_command_init(&m) != 0) {
        return -100;
    }
    m.target = target;
    m.command = command;
    m.seq = seq;
    m.arg = arg;
    if (!ringclimb_host_command_command_is_in_range(m.command)) {
        return -101;
    }
    n = ringclimb_host_command_pack(out, &m, 8u);
    if (n != (int)RINGCLIMB_HOST_COMMAND_LENGTH) {
        return -102;
    }
    return rc_e2e_protect(RINGCLIMB_HOST_COMMAND_E2E_DATA_ID, out, (uint8_t)n, counter);
}

int t_unpack_centring_n2(const uint8_t *in, uint8_t len, int32_t *value, uint8_t *index)
{
    struct ringclimb_centring_n2_t m;
    int rc = ringclimb_centring_n2_unpack(&m, in, len);

    if (rc != 0) {
        return rc;
    }
    *index = m.index;
    switch (m.index) {
    case RINGCLIMB_CENTRING_N2_INDEX_DX_CHOICE: *value = m.dx_q8; break;
    case RINGCLIMB_CENTRING_N2_INDEX_DY_CHOICE: *value = m.dy_q8; break;
    case RINGCLIMB_CENTRING_N2_INDEX_RADIUS_CHOICE: *value = m.radius_q8; break;
    case RINGCLIMB_CENTRING_N2_INDEX_US1_CHOICE: *value = m.us1_um; break;
    case RINGCLIMB_CENTRING_N2_INDEX_US2_CHOICE: *value = m.us2_um; break;
    case RINGCLIMB_CENTRING_N2_INDEX_US3_CHOICE: *value = m.us3_um; break;
    default: return -1;
    }
    return 0;
}

int t_lookup(uint32_t frame_id, uint8_t *data_id, uint8_t *length, uint8_t *max_delta)
{
    ringclimb_e2e_info_t info;

    if (!ringclimb_e2e_lookup(frame_id, &info)) {
        return -1;
    }
    *data_id = info.data_id;
    *length = info.length;
    *max_delta = info.max_delta;
    return 0;
}
"""


def test_generated_files_are_fresh(tmp_path: Path) -> None:
    gen.write(tmp_path)
    stale = []
    for name in gen.FILES:
        committed = ROOT / name
        fresh = (tmp_path / name).read_text(encoding="utf-8")
        if not committed.exists() or committed.read_text(encoding="utf-8") != fresh:
            stale.append(name)
    assert not stale, f"stale generated files {stale}: run `python -m ringclimb.protocol.generate`"
    assert gen.stale() == []


def test_generated_code_has_no_float_or_libc() -> None:
    for name in gen.FILES:
        if not name.startswith(f"{gen.GEN_DIR}/"):
            continue
        text = (ROOT / name).read_text(encoding="utf-8")
        for word in ("double", "float ", "memset", "memcpy", "#include <string.h>",
                     "#include <math.h>"):
            assert word not in text, (name, word)


@pytest.fixture(scope="module")
def clib(tmp_path_factory: pytest.TempPathFactory) -> ctypes.CDLL:
    if CC is None:
        pytest.skip("no C compiler")
    out = tmp_path_factory.mktemp("e2e")
    harness = out / "harness.c"
    harness.write_text(HARNESS, encoding="ascii")
    objs = []
    for src in (SRC / "rc_e2e.c", GEN / "ringclimb.c", harness):
        obj = out / (src.stem + ".o")
        subprocess.run([CC, *CORE_FLAGS, "-fPIC", "-c", str(src), "-o", str(obj)], check=True,
                       capture_output=True, text=True)
        objs.append(str(obj))
    lib = out / "libe2e.so"
    subprocess.run([CC, "-shared", *objs, "-o", str(lib)], check=True)
    dll = ctypes.CDLL(str(lib))
    u8p = ctypes.POINTER(ctypes.c_uint8)
    dll.rc_e2e_crc8.argtypes = [u8p, ctypes.c_size_t]
    dll.rc_e2e_crc8.restype = ctypes.c_uint8
    dll.rc_e2e_crc.argtypes = [ctypes.c_uint8, u8p, ctypes.c_uint8]
    dll.rc_e2e_crc.restype = ctypes.c_uint8
    dll.rc_e2e_protect.argtypes = [ctypes.c_uint8, u8p, ctypes.c_uint8, ctypes.c_uint8]
    dll.rc_e2e_check.argtypes = [ctypes.c_uint8, u8p, ctypes.c_uint8, ctypes.c_uint8]
    dll.rc_e2e_rx_init.argtypes = [ctypes.c_void_p, ctypes.c_uint8]
    dll.rc_e2e_rx_counter.argtypes = [ctypes.c_void_p, ctypes.c_uint8]
    dll.rc_e2e_rx_check.argtypes = [ctypes.c_void_p, ctypes.c_uint8, u8p, ctypes.c_uint8,
                                    ctypes.c_uint8]
    dll.t_pack_host_command.argtypes = [u8p, ctypes.c_uint8, ctypes.c_uint8, ctypes.c_uint8,
                                        ctypes.c_int32, ctypes.c_uint8]
    dll.t_unpack_centring_n2.argtypes = [u8p, ctypes.c_uint8, ctypes.POINTER(ctypes.c_int32),
                                         u8p]
    dll.t_lookup.argtypes = [ctypes.c_uint32, u8p, u8p, u8p]
    return dll


def _buf(data: bytes, size: int = 8) -> ctypes.Array[ctypes.c_uint8]:
    return (ctypes.c_uint8 * max(size, len(data), 1))(*data)


def test_c_crc_check_value(clib: ctypes.CDLL) -> None:
    assert clib.rc_e2e_crc8(_buf(b"123456789", 9), 9) == 0xDF
    assert clib.rc_e2e_crc8(None, 0) == 0x00  # init ^ xorout: empty input


def test_c_and_python_crc_agree_on_random_payloads(clib: ctypes.CDLL) -> None:
    rng = random.Random(20240601)
    for _ in range(12_000):
        n = rng.randint(2, 8)
        payload = bytes(rng.randrange(256) for _ in range(n))
        data_id = rng.randint(1, 255)
        buf = _buf(payload)
        assert clib.rc_e2e_crc(data_id, buf, n) == e2e_crc(data_id, payload)
        counter = rng.randrange(16)
        assert clib.rc_e2e_protect(data_id, buf, n, counter) == 0
        expect = protect_bytes(data_id, payload, counter)
        assert bytes(buf[:n]) == expect
        assert clib.rc_e2e_check(data_id, buf, n, n) == 0


def test_c_check_errors(clib: ctypes.CDLL) -> None:
    payload = protect_bytes(0x31, bytes(6), 3)
    buf = _buf(payload)
    assert clib.rc_e2e_check(0x31, buf, 6, 6) == 0
    assert clib.rc_e2e_check(0x32, buf, 6, 6) == -32  # RC_E2E_ERR_CRC
    assert clib.rc_e2e_check(0x31, buf, 5, 6) == -31  # RC_E2E_ERR_LEN
    assert clib.rc_e2e_check(0x31, buf, 9, 6) == -31
    assert clib.rc_e2e_check(0x31, None, 6, 6) == -30  # RC_E2E_ERR_ARG
    assert clib.rc_e2e_check(0, buf, 6, 6) == -30
    assert clib.rc_e2e_protect(0x31, buf, 1, 0) == -31
    assert clib.rc_e2e_protect(0x31, buf, 9, 0) == -31
    buf[3] ^= 0x10
    assert clib.rc_e2e_check(0x31, buf, 6, 6) == -32


def test_c_freshness_matches_python(clib: ctypes.CDLL) -> None:
    rng = random.Random(7)
    codes = {0: (Verdict.OK, Verdict.INITIAL), -33: (Verdict.REPEATED,),
             -34: (Verdict.WRONG_SEQUENCE,)}
    for max_delta in (1, 2, 3, 14):
        state = ctypes.create_string_buffer(8)
        assert clib.rc_e2e_rx_init(state, max_delta) == 0
        py = CounterChecker(max_delta)
        counter = rng.randrange(16)
        for _ in range(2000):
            counter = (counter + rng.choice((0, 1, 1, 1, 2, 3, 5, 15))) & 0xF
            rc = clib.rc_e2e_rx_counter(state, counter)
            assert py.update(counter) in codes[rc]
    assert clib.rc_e2e_rx_init(ctypes.create_string_buffer(8), 0) == -30
    assert clib.rc_e2e_rx_init(ctypes.create_string_buffer(8), 15) == -30


def test_c_rx_check_only_valid_frames_move_state(clib: ctypes.CDLL) -> None:
    state = ctypes.create_string_buffer(8)
    clib.rc_e2e_rx_init(state, 2)
    f0 = _buf(protect_bytes(0x21, bytes(3), 0))
    f1 = _buf(protect_bytes(0x21, bytes(3), 1))
    bad = _buf(protect_bytes(0x21, bytes(3), 2))
    bad[2] ^= 1
    assert clib.rc_e2e_rx_check(state, 0x21, f0, 3, 3) == 0
    assert clib.rc_e2e_rx_check(state, 0x21, f0, 3, 3) == -33
    assert clib.rc_e2e_rx_check(state, 0x21, bad, 3, 3) == -32
    assert clib.rc_e2e_rx_check(state, 0x21, f1, 3, 3) == 0


def test_generated_pack_matches_cantools(clib: ctypes.CDLL) -> None:
    db = database()
    msg = db.get_message_by_name("HostCommand")
    rng = random.Random(3)
    for _ in range(500):
        target, command = rng.choice((1, 2, 15)), rng.randint(1, 7)
        seq, arg, counter = rng.randrange(256), rng.randint(-(2**31), 2**31 - 1), rng.randrange(16)
        buf = _buf(b"")
        assert clib.t_pack_host_command(buf, target, command, seq, arg, counter) == 0
        expect = protect_bytes(0x10, msg.encode({"Crc": 0, "Counter": counter, "Target": target,
                                                "Command": command, "Seq": seq, "Arg": arg},
                                               scaling=False),
                               counter)
        assert bytes(buf[:8]) == expect
    buf = _buf(b"")
    assert clib.t_pack_host_command(buf, 1, 0, 0, 0, 0) == -101  # range check from the DBC


def test_generated_unpack_multiplexed(clib: ctypes.CDLL) -> None:
    msg = database().get_message_by_name("Centring_N2")
    names = ["Dx_q8", "Dy_q8", "Radius_q8", "Us1_um", "Us2_um", "Us3_um"]
    rng = random.Random(5)
    for _ in range(300):
        index = rng.randrange(6)
        value = rng.randint(-(2**31), 2**31 - 1)
        data = msg.encode({"Interval": 1, "Index": index, names[index]: value, "FitStatus": 0,
                           "Method": 1, "Valid": 7, "Used": 5}, scaling=False)
        out = ctypes.c_int32()
        idx = ctypes.c_uint8()
        assert clib.t_unpack_centring_n2(_buf(data), 8, ctypes.byref(out), ctypes.byref(idx)) == 0
        assert (idx.value, out.value) == (index, value)


def test_e2e_ids_header_matches_dbc(clib: ctypes.CDLL) -> None:
    table = e2e_table()
    for frame_id in range(0x800):
        d, n, m = ctypes.c_uint8(), ctypes.c_uint8(), ctypes.c_uint8()
        rc = clib.t_lookup(frame_id, ctypes.byref(d), ctypes.byref(n), ctypes.byref(m))
        info = table.get(frame_id)
        if info is None:
            assert rc == -1
        else:
            assert rc == 0
            assert (d.value, n.value, m.value) == (info.data_id, info.length, info.max_delta)


def test_generate_check_command(tmp_path: Path) -> None:
    assert gen.main(["--check"]) == 0
    assert gen.main(["--check", "--root", str(tmp_path)]) == 1
    assert gen.main(["--root", str(tmp_path)]) == 0
    assert gen.main(["--check", "--root", str(tmp_path)]) == 0
    assert gen.write(tmp_path) == []  # unchanged files are not rewritten
