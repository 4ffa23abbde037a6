"""Fixed-point arithmetic of the firmware core against exact integer and float64 references."""

from __future__ import annotations

import ctypes as ct
import math

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from ringclimb.hil.bindings.core import Core

Q30 = 1 << 30


def exact_round_sqrt(x: int) -> int:
    r = math.isqrt(x)
    # round half up: sqrt(x) >= r + 1/2  <=>  4x >= (2r+1)^2
    return r + 1 if 4 * x >= (2 * r + 1) ** 2 else r


def test_isqrt_edges(core: Core) -> None:
    cases = [0, 1, 2, 3, 4, 5, 8, 9, 15, 16, 17, (1 << 32) - 1, 1 << 32, (1 << 62), (1 << 64) - 1]
    for r in [1, 2, 1000, 65535, 65536, 1 << 31, (1 << 32) - 2]:
        cases += [r * r - 1, r * r, r * r + 1, r * r + r, r * r + r + 1]
    for x in cases:
        want = min(exact_round_sqrt(x), (1 << 32) - 1)
        assert core.isqrt(x) == want, x
        assert core.isqrt_floor(x) == math.isqrt(x), x


def test_isqrt_random(core: Core) -> None:
    rng = np.random.default_rng(1)
    bits = rng.integers(1, 65, size=100_000)
    x = np.array([int(rng.integers(0, 1 << 62)) >> max(0, 62 - int(b)) for b in bits], np.uint64)
    x[:1000] = rng.integers(0, 1 << 63, size=1000, dtype=np.int64).astype(np.uint64) * 2 + 1
    got = core.isqrt_batch(x)
    want = np.array([min(exact_round_sqrt(int(v)), (1 << 32) - 1) for v in x], np.uint64)
    assert np.array_equal(got.astype(np.uint64), want)


def sincos_err(core: Core, bam: np.ndarray) -> tuple[float, float]:
    s, c = core.sincos_batch(bam)
    ang = bam.astype(np.float64) * (2.0 * np.pi / 2.0**32)
    es = np.max(np.abs(s.astype(np.float64) - np.sin(ang) * Q30))
    ec = np.max(np.abs(c.astype(np.float64) - np.cos(ang) * Q30))
    return float(es), float(ec)


def test_sincos_whole_circle_within_one_lsb(core: Core) -> None:
    rng = np.random.default_rng(2)
    random = rng.integers(0, 1 << 32, size=200_000, dtype=np.uint64)
    edges = []
    for k in range(16):  # every octant boundary of the circle, and its neighbours
        b = k << 29
        edges += [(b + d) % (1 << 32) for d in (-2, -1, 0, 1, 2)]
    sweep = np.arange(0, 1 << 32, (1 << 32) // 65536, dtype=np.uint64)
    bam = np.concatenate(
        [random, np.array(edges, np.uint64), sweep, np.array([(1 << 32) - 1], np.uint64)]
    )
    es, ec = sincos_err(core, bam)
    assert es <= 1.0 and ec <= 1.0, (es, ec)


def test_sincos_exact_at_cardinal_angles(core: Core) -> None:
    assert core.sincos_bam(0) == (0, Q30)
    assert core.sincos_bam(1 << 30) == (Q30, 0)
    assert core.sincos_bam(2 << 30) == (0, -Q30)
    assert core.sincos_bam(3 << 30) == (-Q30, 0)


@given(st.integers(min_value=-(10**15), max_value=10**15))
def test_udeg_to_bam_rounds_and_wraps(udeg: int) -> None:
    core = Core()
    turn = 360_000_000
    m = udeg % turn
    want = ((m << 32) + turn // 2) // turn % (1 << 32)
    assert core.udeg_to_bam(udeg) == want


@given(
    st.integers(min_value=-(1 << 62), max_value=(1 << 62)),
    st.integers(min_value=-(1 << 31), max_value=(1 << 31) - 1),
    st.integers(min_value=1, max_value=62),
)
def test_mul64x32_shr_exact(a: int, b: int, s: int) -> None:
    prod = a * b
    if abs(prod) >= 1 << (62 + s):
        return  # outside the documented domain
    q, r = divmod(abs(prod), 1 << s)
    want = q + (1 if 2 * r >= (1 << s) else 0)
    want = -want if prod < 0 else want
    assert Core().mul64x32_shr(a, b, s) == want


def test_normalise(core: Core) -> None:
    rng = np.random.default_rng(3)
    for _ in range(5000):
        scale = 2.0 ** rng.integers(4, 60)
        v = rng.normal(size=3) * scale
        vi = tuple(int(x) for x in np.clip(v, -(2**61), 2**61))
        if max(abs(x) for x in vi) < 16:
            continue
        rc, u = core.normalise(vi)  # type: ignore[arg-type]
        assert rc == 0
        want = np.array(vi, float) / np.linalg.norm(np.array(vi, float))
        assert np.max(np.abs(np.array(u) / Q30 - want)) < 4e-9
    assert core.normalise((0, 0, 0))[0] == -3
    assert core.normalise((1, 0, 0))[0] == -3


def test_udiv64_exact(core: Core) -> None:
    """rc_udiv64 and rc_udiv64_32 (the kernels' 64-bit division on 32-bit hardware dividers, no
    libgcc) give the exact quotient and remainder, at the word-size edges and at random."""
    u64 = ct.c_uint64
    div = core.lib.rc_udiv64
    div.restype = u64
    div.argtypes = [u64, u64, ct.POINTER(u64)]
    div32 = core.lib.rc_udiv64_32
    div32.restype = ct.c_uint32
    div32.argtypes = [u64, ct.c_uint32, ct.POINTER(ct.c_uint32)]
    top = (1 << 64) - 1
    edges = [0, 1, 2, 3, (1 << 31) - 1, 1 << 31, (1 << 32) - 1, 1 << 32, (1 << 32) + 1,
             (1 << 62) - 1, 1 << 62, 1 << 63, top - 1, top]
    rng = np.random.default_rng(9)
    bits = rng.integers(1, 65, size=(20_000, 2))
    cases = [(n, d) for n in edges for d in edges if d > 0]
    cases += [(int(rng.integers(0, 1 << 62)) << 2 >> (64 - int(a)),
               max(1, int(rng.integers(0, 1 << 62)) << 2 >> (64 - int(b)))) for a, b in bits]
    rem = u64()
    rem32 = ct.c_uint32()
    for n, d in cases:
        assert (div(n, d, ct.byref(rem)), rem.value) == divmod(n, d), (n, d)
        d32 = d & 0xFFFFFFFF or 1
        n32 = n % (d32 << 32)  # the quotient fits 32 bits
        assert (div32(n32, d32, ct.byref(rem32)), rem32.value) == divmod(n32, d32), (n32, d32)
