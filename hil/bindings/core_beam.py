"""ctypes add-on of :mod:`hil.core` for the beam-aware centring estimate (``rc_centring.h``).

Functions take a loaded :class:`hil.core.Core` and call ``rc_fit_beam3`` / ``rc_batch_fit_beam``
(``firmware/test/rc_batch_beam.c``) through ``core.lib``, against ``core.robot``.
"""

from __future__ import annotations

import ctypes as ct

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.bindings.core import Core, FitOutT, FitResult, RobotT, _i32, _ptr

RC_ERR_BEAM = -5  # rc_centring.h
DEFAULT_HALF_ANGLE_MDEG = 12_000  # brief §2
HALF_ANGLE_MIN_MDEG = 1
HALF_ANGLE_MAX_MDEG = 25_000


def _bind(core: Core) -> ct.CDLL:
    """Set the signatures of the beam entry points on ``core.lib`` (idempotent)."""
    lib = core.lib
    fit = lib.rc_fit_beam3
    if fit.argtypes is None:
        fit.restype = ct.c_int
        fit.argtypes = [
            ct.POINTER(RobotT),
            ct.POINTER(ct.c_int32 * 3),
            ct.c_int32,
            ct.POINTER(FitOutT),
        ]
        batch = lib.rc_batch_fit_beam
        batch.restype = None
        batch.argtypes = [
            ct.POINTER(RobotT),
            ct.c_size_t,
            ct.c_void_p,
            ct.c_int32,
            ct.c_void_p,
            ct.c_void_p,
        ]
    return lib


def fit_beam(
    core: Core,
    d_um: tuple[int, int, int] | list[int],
    half_angle_mdeg: int = DEFAULT_HALF_ANGLE_MDEG,
) -> FitResult:
    """One beam-aware fit of three readings (µm)."""
    lib = _bind(core)
    d = (ct.c_int32 * 3)(*[int(v) for v in d_um])
    out = FitOutT()
    rc = int(
        lib.rc_fit_beam3(ct.byref(core.robot), ct.byref(d), int(half_angle_mdeg), ct.byref(out))
    )
    return FitResult(rc, out.dx_um, out.dy_um, out.r_um, out.dx_q8, out.dy_q8, out.r_q8)


def fit_beam_null(core: Core, which: str) -> int:
    """``rc_fit_beam3`` with one pointer NULL (``robot``, ``d`` or ``out``): the return code."""
    lib = _bind(core)
    d = (ct.c_int32 * 3)(150_000, 150_000, 150_000)
    out = FitOutT()
    args = {"robot": ct.byref(core.robot), "d": ct.byref(d), "out": ct.byref(out)}
    args[which] = None
    return int(lib.rc_fit_beam3(args["robot"], args["d"], DEFAULT_HALF_ANGLE_MDEG, args["out"]))


def fit_beam_batch(
    core: Core, d_um: NDArray[np.integer], half_angle_mdeg: int = DEFAULT_HALF_ANGLE_MDEG
) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
    """Beam-aware fits of n reading triples: (out (n,6) = dx, dy, r µm then q8, code (n,))."""
    lib = _bind(core)
    d = _i32(d_um).reshape(-1, 3)
    n = d.shape[0]
    out = np.zeros((n, 6), np.int32)
    code = np.zeros(n, np.int32)
    lib.rc_batch_fit_beam(
        ct.byref(core.robot), n, _ptr(d), int(half_angle_mdeg), _ptr(out), _ptr(code)
    )
    return out, code
