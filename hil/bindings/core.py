"""ctypes binding of the firmware core (`libringcore.so`) for tests, oracles and benchmarks.

The library path comes from ``RINGCLIMB_CORE`` (the test build sets it to the sanitizer build),
else ``build/host/libringcore.so`` under the project root.  Struct layouts mirror
``firmware/src/rc_*.h``; ``tests/test_facts.py`` compares them with the C layouts.
"""

from __future__ import annotations

import ctypes as ct
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from ringclimb.host import artifacts

ROOT = Path(__file__).resolve().parents[2]
Q30 = float(1 << 30)

# error codes of rc_types.h
RC_OK = 0
RC_ERR_ARG = -1
RC_ERR_RANGE = -2
RC_ERR_DEGENERATE = -3
RC_ERR_OVERFLOW = -4
RC_ERR_BEAM = -5
RC_ERR_LEG_SHORT = -10
RC_ERR_LEG_LONG = -11
RC_ERR_JOINT_A = -12
RC_ERR_JOINT_B = -13
RC_ERR_SINGULAR = -14

ERROR_NAMES = {
    RC_OK: "ok",
    RC_ERR_ARG: "arg",
    RC_ERR_RANGE: "range",
    RC_ERR_DEGENERATE: "degenerate",
    RC_ERR_OVERFLOW: "overflow",
    RC_ERR_BEAM: "beam",
    RC_ERR_LEG_SHORT: "leg_too_short",
    RC_ERR_LEG_LONG: "leg_too_long",
    RC_ERR_JOINT_A: "joint_angle_a",
    RC_ERR_JOINT_B: "joint_angle_b",
    RC_ERR_SINGULAR: "singular",
}


class RobotT(ct.Structure):
    _fields_ = [
        ("a_um", (ct.c_int32 * 3) * 6),
        ("b_um", (ct.c_int32 * 3) * 6),
        ("joint_radius_um", ct.c_int32),
        ("leg_min_um", ct.c_int32),
        ("leg_max_um", ct.c_int32),
        ("joint_angle_max_mdeg", ct.c_int32),
        ("cos_joint_max_q30", ct.c_int32),
        ("cond_max", ct.c_int32),
        ("sensor_radius_um", ct.c_int32),
        ("sensor_min_um", ct.c_int32),
        ("sensor_max_um", ct.c_int32),
        ("fit_max_radius_um", ct.c_int32),
    ]


class PoseT(ct.Structure):
    _fields_ = [("p_um", ct.c_int32 * 3), ("r", ct.c_int32 * 9)]


class IkOutT(ct.Structure):
    _fields_ = [("len_um", ct.c_int32 * 6), ("len_q8", ct.c_int32 * 6), ("leg", ct.c_int32)]


class FitOutT(ct.Structure):
    _fields_ = [
        ("dx_um", ct.c_int32),
        ("dy_um", ct.c_int32),
        ("r_um", ct.c_int32),
        ("dx_q8", ct.c_int32),
        ("dy_q8", ct.c_int32),
        ("r_q8", ct.c_int32),
    ]


def library_path() -> Path:
    """``$RINGCLIMB_CORE``, the installed package's, or the checkout's build."""
    return artifacts.locate(artifacts.CORE_LIB)


@dataclass(frozen=True)
class IkResult:
    code: int
    leg: int
    len_um: NDArray[np.int64]
    len_q8: NDArray[np.int64]

    @property
    def reason(self) -> str:
        return ERROR_NAMES.get(self.code, str(self.code))


@dataclass(frozen=True)
class FitResult:
    code: int
    dx_um: int
    dy_um: int
    r_um: int
    dx_q8: int
    dy_q8: int
    r_q8: int


class Core:
    """The firmware core loaded in-process.  One instance holds one robot definition."""

    def __init__(self, path: Path | None = None) -> None:
        self.path = path or library_path()
        if not self.path.exists():
            raise FileNotFoundError(f"{self.path} not found: run `make firmware` first")
        lib = ct.CDLL(str(self.path))
        self.lib = lib
        i32, u32, i64, u64 = ct.c_int32, ct.c_uint32, ct.c_int64, ct.c_uint64
        sig = {
            "rc_isqrt64": (u32, [u64]),
            "rc_isqrt64_floor": (u32, [u64]),
            "rc_udeg_to_bam": (u32, [i64]),
            "rc_sincos": (None, [u32, ct.POINTER(i32), ct.POINTER(i32)]),
            "rc_mul64x32_shr": (i64, [i64, i32, ct.c_uint]),
            "rc_div_round": (i64, [i64, i64]),
            "rc_robot_default": (None, [ct.POINTER(RobotT)]),
            "rc_robot_derive": (ct.c_int, [ct.POINTER(RobotT)]),
            "rc_ik": (ct.c_int, [ct.POINTER(RobotT), ct.POINTER(PoseT), ct.POINTER(IkOutT)]),
            "rc_ik_guard": (ct.c_int, [ct.POINTER(RobotT), ct.POINTER(PoseT)]),
            "rc_fit_circle3": (
                ct.c_int,
                [ct.POINTER(RobotT), ct.POINTER(i32 * 3), ct.POINTER(FitOutT)],
            ),
            "rc_pose_step": (ct.c_int, [ct.POINTER(PoseT), i32, i32, i32, ct.POINTER(PoseT)]),
            "rc_pose_from_euler": (None, [ct.POINTER(i32 * 3), i64, i64, i64, ct.POINTER(PoseT)]),
            "rc_vec_normalise": (ct.c_int, [ct.POINTER(i64 * 3), ct.POINTER(i32 * 3)]),
            "rc_batch_ik": (None, [ct.POINTER(RobotT), ct.c_size_t] + [ct.c_void_p] * 6),
            "rc_batch_fit": (None, [ct.POINTER(RobotT), ct.c_size_t] + [ct.c_void_p] * 3),
            "rc_batch_sincos": (None, [ct.c_size_t] + [ct.c_void_p] * 3),
            "rc_batch_isqrt": (None, [ct.c_size_t] + [ct.c_void_p] * 2),
            "rc_batch_pose_step": (None, [ct.c_size_t] + [ct.c_void_p] * 6),
            "rc_batch_euler": (None, [ct.c_size_t] + [ct.c_void_p] * 2),
        }
        for name, (res, args) in sig.items():
            fn = getattr(lib, name)
            fn.restype = res
            fn.argtypes = args
        self.robot = RobotT()
        lib.rc_robot_default(ct.byref(self.robot))

    # -- configuration -------------------------------------------------------------------------
    def set_limit(self, name: str, value: int) -> int:
        setattr(self.robot, name, int(value))
        return int(self.lib.rc_robot_derive(ct.byref(self.robot)))

    def a_um(self) -> NDArray[np.int64]:
        return np.array([[self.robot.a_um[i][c] for c in range(3)] for i in range(6)], np.int64)

    def b_um(self) -> NDArray[np.int64]:
        return np.array([[self.robot.b_um[i][c] for c in range(3)] for i in range(6)], np.int64)

    # -- arithmetic ------------------------------------------------------------------------------
    def isqrt(self, x: int) -> int:
        return int(self.lib.rc_isqrt64(x))

    def isqrt_floor(self, x: int) -> int:
        return int(self.lib.rc_isqrt64_floor(x))

    def udeg_to_bam(self, udeg: int) -> int:
        return int(self.lib.rc_udeg_to_bam(udeg))

    def sincos_bam(self, bam: int) -> tuple[int, int]:
        s, c = ct.c_int32(), ct.c_int32()
        self.lib.rc_sincos(bam & 0xFFFFFFFF, ct.byref(s), ct.byref(c))
        return s.value, c.value

    def mul64x32_shr(self, a: int, b: int, s: int) -> int:
        return int(self.lib.rc_mul64x32_shr(a, b, s))

    def normalise(self, v: tuple[int, int, int]) -> tuple[int, tuple[int, int, int]]:
        vin = (ct.c_int64 * 3)(*v)
        out = (ct.c_int32 * 3)()
        rc = int(self.lib.rc_vec_normalise(ct.byref(vin), ct.byref(out)))
        return rc, (out[0], out[1], out[2])

    # -- kinematics ----------------------------------------------------------------------------
    @staticmethod
    def pose(p_um: NDArray[np.integer] | list[int], r_q30: NDArray[np.integer]) -> PoseT:
        pose = PoseT()
        for c in range(3):
            pose.p_um[c] = int(p_um[c])
        flat = np.asarray(r_q30).reshape(9)
        for k in range(9):
            pose.r[k] = int(flat[k])
        return pose

    @staticmethod
    def pose_arrays(pose: PoseT) -> tuple[NDArray[np.int64], NDArray[np.int64]]:
        p = np.array(list(pose.p_um), dtype=np.int64)
        r = np.array(list(pose.r), dtype=np.int64).reshape(3, 3)
        return p, r

    def ik(self, pose: PoseT) -> IkResult:
        out = IkOutT()
        rc = int(self.lib.rc_ik(ct.byref(self.robot), ct.byref(pose), ct.byref(out)))
        return IkResult(
            rc, out.leg, np.array(list(out.len_um), np.int64), np.array(list(out.len_q8), np.int64)
        )

    def guard(self, pose: PoseT) -> int:
        return int(self.lib.rc_ik_guard(ct.byref(self.robot), ct.byref(pose)))

    def pose_from_euler(
        self, p_um: list[int], roll_udeg: int, pitch_udeg: int, yaw_udeg: int
    ) -> PoseT:
        out = PoseT()
        p = (ct.c_int32 * 3)(*[int(v) for v in p_um])
        self.lib.rc_pose_from_euler(ct.byref(p), roll_udeg, pitch_udeg, yaw_udeg, ct.byref(out))
        return out

    def pose_step(self, pose: PoseT, dx_um: int, dy_um: int, delta_um: int) -> tuple[int, PoseT]:
        out = PoseT()
        rc = int(self.lib.rc_pose_step(ct.byref(pose), dx_um, dy_um, delta_um, ct.byref(out)))
        return rc, out

    def fit(self, d_um: tuple[int, int, int] | list[int]) -> FitResult:
        d = (ct.c_int32 * 3)(*[int(v) for v in d_um])
        out = FitOutT()
        rc = int(self.lib.rc_fit_circle3(ct.byref(self.robot), ct.byref(d), ct.byref(out)))
        return FitResult(rc, out.dx_um, out.dy_um, out.r_um, out.dx_q8, out.dy_q8, out.r_q8)

    # -- batch kernels (firmware/test/rc_batch.c) ---------------------------------------------
    def ik_batch(
        self, p_um: NDArray[np.integer], r_q30: NDArray[np.integer]
    ) -> tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int32], NDArray[np.int32]]:
        """IK of n poses: returns (len_um (n,6), len_q8 (n,6), code (n,), leg (n,))."""
        p = _i32(p_um).reshape(-1, 3)
        r = _i32(r_q30).reshape(-1, 9)
        n = p.shape[0]
        len_um = np.zeros((n, 6), np.int32)
        len_q8 = np.zeros((n, 6), np.int32)
        code = np.zeros(n, np.int32)
        leg = np.zeros(n, np.int32)
        self.lib.rc_batch_ik(
            ct.byref(self.robot),
            n,
            _ptr(p),
            _ptr(r),
            _ptr(len_um),
            _ptr(len_q8),
            _ptr(code),
            _ptr(leg),
        )
        return len_um, len_q8, code, leg

    def fit_batch(self, d_um: NDArray[np.integer]) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
        """Circle fits of n reading triples: (out (n,6) = dx,dy,r µm then q8, code (n,))."""
        d = _i32(d_um).reshape(-1, 3)
        n = d.shape[0]
        out = np.zeros((n, 6), np.int32)
        code = np.zeros(n, np.int32)
        self.lib.rc_batch_fit(ct.byref(self.robot), n, _ptr(d), _ptr(out), _ptr(code))
        return out, code

    def sincos_batch(self, bam: NDArray[np.integer]) -> tuple[NDArray[np.int32], NDArray[np.int32]]:
        b = np.ascontiguousarray(np.asarray(bam, dtype=np.uint64) & 0xFFFFFFFF, dtype=np.uint32)
        s = np.zeros(b.shape[0], np.int32)
        c = np.zeros(b.shape[0], np.int32)
        self.lib.rc_batch_sincos(b.shape[0], _ptr(b), _ptr(s), _ptr(c))
        return s, c

    def isqrt_batch(self, x: NDArray[np.uint64]) -> NDArray[np.uint32]:
        xs = np.ascontiguousarray(x, dtype=np.uint64)
        out = np.zeros(xs.shape[0], np.uint32)
        self.lib.rc_batch_isqrt(xs.shape[0], _ptr(xs), _ptr(out))
        return out

    def pose_step_batch(
        self, p_um: NDArray[np.integer], r_q30: NDArray[np.integer], step_um: NDArray[np.integer]
    ) -> tuple[NDArray[np.int32], NDArray[np.int32], NDArray[np.int32]]:
        p = _i32(p_um).reshape(-1, 3)
        r = _i32(r_q30).reshape(-1, 9)
        st = _i32(step_um).reshape(-1, 3)
        n = p.shape[0]
        op = np.zeros((n, 3), np.int32)
        orr = np.zeros((n, 9), np.int32)
        code = np.zeros(n, np.int32)
        self.lib.rc_batch_pose_step(n, _ptr(p), _ptr(r), _ptr(st), _ptr(op), _ptr(orr), _ptr(code))
        return op, orr.reshape(n, 3, 3), code

    def euler_batch(self, angles_udeg: NDArray[np.integer]) -> NDArray[np.int32]:
        """Rotations (n,3,3) Q30 from (n,3) roll, pitch, yaw in micro-degrees."""
        a = np.ascontiguousarray(np.asarray(angles_udeg, dtype=np.int64).reshape(-1, 3))
        out = np.zeros((a.shape[0], 9), np.int32)
        self.lib.rc_batch_euler(a.shape[0], _ptr(a), _ptr(out))
        return out.reshape(-1, 3, 3)


def _i32(a: NDArray[np.integer]) -> NDArray[np.int32]:
    arr = np.asarray(a)
    if arr.size and (arr.max() > np.iinfo(np.int32).max or arr.min() < np.iinfo(np.int32).min):
        raise OverflowError("value does not fit int32")
    return np.ascontiguousarray(arr, dtype=np.int32)


def _ptr(a: NDArray[np.generic]) -> int:
    return int(a.ctypes.data)


def to_q30(r: NDArray[np.floating]) -> NDArray[np.int64]:
    """Round a float rotation (..., 3, 3) to Q30 integers."""
    return np.rint(np.asarray(r) * Q30).astype(np.int64)
