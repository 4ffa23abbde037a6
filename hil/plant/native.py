"""The plant's compiled hot paths (``hil/plant/native/plantgeo.c``, built by ``make firmware``
into ``build/host/libplantgeo.so``; ``RINGCLIMB_PLANT_LIB`` overrides the path), bound with
ctypes.

Each function is a float64 translation of a Python reference that stays the definition:
local-tube signed distance and ray hits (:class:`hil.plant.structures.LocalTube`), the cone
sensor (:meth:`hil.plant.sensors.UltrasonicModel._cone_range`), the ring-gap sampling
(:meth:`hil.plant.plant.Plant._gap`) and the per-tick forward kinematics
(:meth:`hil.plant.kinematics.PoseSolver.solve`). ``tests/test_plant_native.py`` compares them
over random states. A plant uses them when ``PlantConfig.native`` is set (the default) and the
library is built; otherwise it runs the Python reference (a log line says so).

On a rough structure the cone evaluates the bark only on the rays that can be the nearest echo
(rigorous bounds on the others, no trigonometry or a polynomial cosine); ``pg_cone_range_all``
evaluates it on every ray, the definition the pruned reading equals bit for bit (the tests
compare them; ``python -m ringclimb.hil.bench.plant`` times both).
"""

# ruff: noqa: N803, N806

from __future__ import annotations

import ctypes as ct
import functools
import logging
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.plant.structures import LocalTube, PalmTrunk, Structure
from ringclimb.host import artifacts

FloatArray = NDArray[np.float64]
log = logging.getLogger(__name__)

ROOT = Path(__file__).resolve().parents[2]
ABI_VERSION = 3
FK_REASONS = {1: "singular Jacobian", 2: "no convergence", 3: "crossed a singularity (sign of "
              "det J)", 4: "moved too far in one step", 5: "turned too far in one step"}

_P = ct.c_void_p
_I = ct.c_int
_D = ct.c_double


def library_path() -> Path:
    """``$RINGCLIMB_PLANT_LIB``, the installed package's, or the checkout's build."""
    return artifacts.locate(artifacts.PLANT_LIB)


def _addr(a: np.ndarray) -> int:
    return int(a.ctypes.data)


def bark_modes(structure: Structure) -> FloatArray | None:
    """The bark as ``amp, m, kz, phase`` rows ``(4, n)`` (``n = 0``: smooth), or None for a
    roughness the compiled code does not know (then the Python reference runs)."""
    if structure.roughness_amplitude == 0.0:
        return np.zeros((4, 0))
    if type(structure) is PalmTrunk:
        amp, m, kz, ph = structure._modes()
        return np.stack([amp, m, kz, ph]).astype(np.float64)
    return None


class Native:
    """The loaded library (use :func:`load`)."""

    def __init__(self, path: Path) -> None:
        lib = ct.CDLL(str(path))
        if lib.pg_abi_version() != ABI_VERSION:
            raise OSError(f"{path}: ABI {lib.pg_abi_version()}, expected {ABI_VERSION} "
                          "(rebuild with make firmware)")
        self.path = path
        lib.pg_signed_distance.argtypes = [_P, _P, _I, _I, _P]
        lib.pg_signed_distance.restype = None
        lib.pg_ray_hit.argtypes = [_P, _P, _I, _P, _I, _I, _P]
        lib.pg_ray_hit.restype = None
        lib.pg_cone_range.argtypes = [_P, _P, _P, _P, _P, _I, _P, _I, _P, _I, _D, _I]
        lib.pg_cone_range.restype = _D
        lib.pg_cone_range_all.argtypes = lib.pg_cone_range.argtypes
        lib.pg_cone_range_all.restype = _D
        lib.pg_ring_gap.argtypes = [_P, _P, _P, _P, _I, _D]
        lib.pg_ring_gap.restype = _D
        lib.pg_fk_solve.argtypes = [_P, _P, _D, _P, _P, _P, _D, _I, _D, _D, _P, _P, _P, _P, _P]
        lib.pg_fk_solve.restype = _I
        lib.pg_sensor_range.argtypes = [_P, _P, _P, _D, _I, _I, _P, _I, _P, _I, _P, _I, _D, _I]
        lib.pg_sensor_range.restype = _D
        lib.pg_pad_gaps.argtypes = [_P, _P, _P, _I, _D, _P]
        lib.pg_pad_gaps.restype = None
        lib.pg_pose_gap.argtypes = [_P, _P, _P, _I, _D]
        lib.pg_pose_gap.restype = _D
        lib.pg_section.argtypes = [_P, _P, _D, _P]
        lib.pg_section.restype = _I
        lib.pg_place_free.argtypes = [_P, _P, _P, _I, _P, _P, _D, _P, _D, _I, _D, _D, _P, _P,
                                      _P, _P, _P]
        lib.pg_place_free.restype = _I
        lib.pg_step_layout.argtypes = [_P, _I]
        lib.pg_step_layout.restype = _I
        lib.pg_plant_step.argtypes = [_P, _P, ct.c_int64, _P, _I, _I, _I]
        lib.pg_plant_step.restype = _I
        lib.pg_plant_finish.argtypes = [_P, _P]
        lib.pg_plant_finish.restype = None
        lib.pg_plant_refresh.argtypes = [_P, _P]
        lib.pg_plant_refresh.restype = None
        _L = ct.c_int64
        lib.pg_plant_step_10um.argtypes = [_P, _P, _L, _I, _L, _L, _L, _L, _L, _L, _I, _I, _I]
        lib.pg_plant_step_10um.restype = _I
        lib.pg_plant_frames.argtypes = [_P, _P, _I]
        lib.pg_plant_frames.restype = _I
        lib.pg_plant_all_hold.argtypes = [_P, _P, _D, _D, _D]
        lib.pg_plant_all_hold.restype = _I
        lib.pg_bus_layout.argtypes = []
        lib.pg_bus_layout.restype = _I
        lib.pg_bus_take.argtypes = [_P, _I, ct.c_char_p, _I]
        lib.pg_bus_take.restype = _I
        self.lib = lib

    # ---- local tubes ---------------------------------------------------------------------------
    def tube(self, tube: LocalTube) -> tuple[FloatArray, int] | None:
        """The packed tube (cached on the tube) and its address; None when unsupported."""
        cached: tuple[FloatArray, int] | None = tube.__dict__.get("_native")
        if cached is not None:
            return cached
        modes = bark_modes(tube.structure)  # once per tube: tubes are re-anchored every ~cm
        if modes is None:
            return None
        head = np.concatenate([tube.c0, tube.t0, tube.k0, tube.n1, tube.n2, [
            tube.r0, tube.dr0, tube.s0, tube._kk, 1.0 if tube.smooth_cylinder else 0.0,
            float(modes.shape[1])]])
        arr = np.ascontiguousarray(np.concatenate([head, modes.ravel()]), dtype=np.float64)
        cached = (arr, _addr(arr))
        object.__setattr__(tube, "_native", cached)
        return cached

    def signed_distance(self, tube: LocalTube, x: FloatArray, bark: bool = True) -> FloatArray:
        t = self.tube(tube)
        X = np.ascontiguousarray(x, dtype=np.float64)
        if t is None:
            return tube.signed_distance(X, bark)
        pts = X.reshape(-1, 3)
        out = np.empty(pts.shape[0])
        self.lib.pg_signed_distance(t[1], _addr(pts), pts.shape[0], int(bark), _addr(out))
        return out.reshape(X.shape[:-1])

    def ray_hit(self, tube: LocalTube, q: FloatArray, D: FloatArray,
                newton_steps: int = 2) -> FloatArray:
        t = self.tube(tube)
        if t is None:
            return tube.ray_hit(q, D, newton_steps)
        Q = np.ascontiguousarray(q, dtype=np.float64)
        Dr = np.ascontiguousarray(D, dtype=np.float64).reshape(-1, 3)
        n = Dr.shape[0]
        per_ray = Q.ndim > 1
        if per_ray and Q.reshape(-1, 3).shape[0] != n:
            raise ValueError("q must be one point or one per ray")
        out = np.empty(n)
        self.lib.pg_ray_hit(t[1], _addr(Q), int(per_ray), _addr(Dr), n, newton_steps, _addr(out))
        return out


class ConeKernel:
    """The cone sensor's constant ray sets, packed for :meth:`Native.lib.pg_cone_range`."""

    def __init__(self, native: Native, interior: FloatArray, boundary_rough: FloatArray,
                 boundary: FloatArray, cos_half: float) -> None:
        self.native = native
        self._keep = [np.ascontiguousarray(a, dtype=np.float64)
                      for a in (interior, boundary_rough, boundary)]
        self._args = [(_addr(a), a.shape[0]) for a in self._keep]
        self.cos_half = cos_half

    def range(self, tube: LocalTube, q: FloatArray, b: FloatArray, z: FloatArray,
              rough: bool, pruned: bool = True) -> float | None:
        """The cone's reading, or None when the tube is unsupported. ``pruned=False`` runs
        ``pg_cone_range_all``, which evaluates the bark on every ray of the rough cone: the
        definition the pruned ``pg_cone_range`` equals bit for bit."""
        t = self.native.tube(tube)
        if t is None:
            return None
        Q = np.ascontiguousarray(q, dtype=np.float64)
        B = np.ascontiguousarray(b, dtype=np.float64)
        Z = np.ascontiguousarray(z, dtype=np.float64)
        (ia, ni), (ra, nr), (ba, nb) = self._args
        fn = self.native.lib.pg_cone_range if pruned else self.native.lib.pg_cone_range_all
        return float(fn(
            t[1], _addr(Q), _addr(B), _addr(Z), ia, ni, ra, nr, ba, nb, self.cos_half,
            int(rough)))


class FKKernel:
    """:meth:`hil.plant.kinematics.PoseSolver.solve` in C: the solver's constants packed."""

    def __init__(self, native: Native, base: FloatArray, moving: FloatArray) -> None:
        self.lib = native.lib
        self._base = np.ascontiguousarray(base, dtype=np.float64)
        self._moving = np.ascontiguousarray(moving, dtype=np.float64)
        self._p = np.empty(3)
        self._R = np.empty((3, 3))
        self._det = np.zeros(1)
        self._it = np.zeros(1, dtype=np.intc)
        self._res = np.zeros(1)
        self._ptrs = [_addr(a) for a in (self._base, self._moving, self._det, self._p, self._R,
                                          self._it, self._res)]

    def solve(self, L: FloatArray, p0: FloatArray, R0: FloatArray, rho: float, tol: float,
              max_iter: int, max_step: float, max_step_cos: float,
              det_sign: float) -> tuple[int, FloatArray, FloatArray, int, float, float]:
        """``(status, p, R, iterations, residual, det_sign)``; status 0 = ok, else a key of
        :data:`FK_REASONS`."""
        Lc = np.ascontiguousarray(L, dtype=np.float64)
        P0 = np.ascontiguousarray(p0, dtype=np.float64)
        R0c = np.ascontiguousarray(R0, dtype=np.float64)
        pb, pm, pdet, pp, pR, pit, pres = self._ptrs
        self._det[0] = det_sign
        status = self.lib.pg_fk_solve(pb, pm, rho, _addr(Lc), _addr(P0), _addr(R0c), tol,
                                      max_iter, max_step, max_step_cos, pdet, pp, pR, pit, pres)
        return (int(status), self._p.copy(), self._R.copy(), int(self._it[0]),
                float(self._res[0]), float(self._det[0]))


class PoseBuffer:
    """A ring pose ``[p, R]`` (12 doubles, R row-major) at a fixed address, for the per-ring
    entry points (the addresses are taken once: numpy's ``ctypes.data`` costs microseconds)."""

    def __init__(self) -> None:
        self.a = np.zeros(12)
        self.addr = _addr(self.a)

    def set(self, p: FloatArray, R: FloatArray) -> None:
        self.a[:3] = p
        self.a[3:] = R.reshape(9)


class PlantKernels:
    """The per-tick entry points of one plant: its constants packed once, scratch buffers at
    fixed addresses (used by :class:`hil.plant.plant.Plant` when native)."""

    def __init__(self, native: Native, sensors: Any, circle: FloatArray, pad_dirs: FloatArray,
                 inner_m: float) -> None:
        self.native = native
        self.lib = native.lib
        keep = [np.ascontiguousarray(a, dtype=np.float64) for a in (
            sensors._interior, sensors._boundary_rough, sensors._boundary, sensors.directions,
            circle, pad_dirs)]
        self._keep = keep
        (self._int, self._ni), (self._brough, self._nbr), (self._bnd, self._nb) = (
            (_addr(a), a.shape[0]) for a in keep[:3])
        self._dirs = [_addr(keep[3][k]) for k in range(keep[3].shape[0])]
        self._circle, self._n_circle = _addr(keep[4]), keep[4].shape[1]
        self._pads, self._n_pads = _addr(keep[5]), keep[5].shape[0]
        self.inner_m = inner_m
        self.mount_m = float(sensors.mount_radius_m)
        self.cos_half = float(sensors.cos_half)
        self.interior_always = bool(sensors.config.interior_always)
        self._out = np.zeros(16)
        self._out_addr = _addr(self._out)
        self._L = np.zeros(6)
        self._L_addr = _addr(self._L)
        self._det = np.zeros(1)
        self._det_addr = _addr(self._det)
        self._it = np.zeros(1, dtype=np.intc)
        self._it_addr = _addr(self._it)
        self._res = np.zeros(1)
        self._res_addr = _addr(self._res)
        self._rel = [np.zeros(12), np.zeros(12)]  # the last two relative poses (swapped)
        self._rel_addr = [_addr(a) for a in self._rel]
        self._free = np.zeros(12)
        self._free_addr = _addr(self._free)
        self._solvers: list[tuple[FloatArray, FloatArray, int, int]] = []

    def tube_addr(self, tube: LocalTube) -> int | None:
        t = self.native.tube(tube)
        return None if t is None else t[1]

    def sensor_range(self, tube: LocalTube, pose: PoseBuffer, k: int, beam_axis: bool,
                     steps: int, rough: bool) -> float | None:
        t = self.tube_addr(tube)
        if t is None:
            return None
        return float(self.lib.pg_sensor_range(
            t, pose.addr, self._dirs[k], self.mount_m, int(beam_axis), steps, self._int,
            self._ni, self._brough, self._nbr, self._bnd, self._nb, self.cos_half, int(rough)))

    def pad_gaps(self, tube: LocalTube, pose: PoseBuffer) -> tuple[float, ...] | None:
        t = self.tube_addr(tube)
        if t is None:
            return None
        self.lib.pg_pad_gaps(t, pose.addr, self._pads, self._n_pads, self.inner_m,
                             self._out_addr)
        return tuple(self._out[:self._n_pads].tolist())

    def ring_gap(self, tube: LocalTube, pose: PoseBuffer) -> float | None:
        t = self.tube_addr(tube)
        if t is None:
            return None
        return float(self.lib.pg_pose_gap(t, pose.addr, self._circle, self._n_circle,
                                          self.inner_m))

    def section(self, tube: LocalTube, pose: PoseBuffer, u: float) -> tuple[float, float,
                                                                              float] | None:
        t = self.tube_addr(tube)
        if t is None:
            return None
        self.lib.pg_section(t, pose.addr, u, self._out_addr)
        u1, x, y = self._out[:3].tolist()
        return u1, x, y

    def add_solver(self, base: FloatArray, moving: FloatArray) -> int:
        a = np.ascontiguousarray(base, dtype=np.float64)
        b = np.ascontiguousarray(moving, dtype=np.float64)
        self._solvers.append((a, b, _addr(a), _addr(b)))
        return len(self._solvers) - 1

    def place_free(self, solver_index: int, base: PoseBuffer, free: PoseBuffer, use_prev: bool,
                   L: FloatArray, rho: float, tol: float, max_iter: int, max_step: float,
                   max_step_cos: float, det_sign: float) -> tuple[int, int, float, float]:
        """``(status, iterations, residual, det_sign)``; on status 0 the new free pose is in
        :attr:`free_pose` (``(p, R)`` copies). The relative pose before the move is kept for
        the next tick's seed (``use_prev``)."""
        _, _, a_addr, b_addr = self._solvers[solver_index]
        self._L[:] = L
        self._det[0] = det_sign
        prev_addr = self._rel_addr[0]
        self._rel.reverse()
        self._rel_addr.reverse()
        status = self.lib.pg_place_free(
            base.addr, free.addr, prev_addr, int(use_prev), a_addr, b_addr, rho, self._L_addr,
            tol, max_iter, max_step, max_step_cos, self._det_addr, self._rel_addr[0],
            self._free_addr, self._it_addr, self._res_addr)
        return int(status), int(self._it[0]), float(self._res[0]), float(self._det[0])

    @property
    def free_pose(self) -> tuple[FloatArray, FloatArray]:
        return self._free[:3].copy(), self._free[3:].reshape(3, 3).copy()


# The state layout of the whole-step kernel (hil/plant/native/plantstep.c), in the order
# pg_step_layout reports it: the doubles' offsets, then the int64s'.
_D_NAMES = ("SPEED", "STOP_LO", "STOP_HI", "LEG_Q", "REACH", "CTRAVEL", "INNER", "REANCHOR",
            "ROUGH", "MOUNT", "COS_HALF", "RMIN", "RMAX", "US_Q", "NOISE", "FK_RES", "RHO", "TOL",
            "MAX_STEP", "MAX_COS", "DET", "PAD_DIRS", "SENSOR_DIRS", "LEG_POS", "LEG_SP",
            "LEG_BEFORE", "POSE", "U", "SEC", "GAP", "PADG", "RANGE", "US_M", "REL_PREV",
            "SCRATCH", "SIZE")
_I_NAMES = ("FULL_US", "N_CIRCLE", "NI", "NBR", "NB", "BEAM_AXIS", "STEPS", "ROUGH", "PERIOD",
            "PHASE", "MAX_ITER", "P_INTERIOR", "P_BROUGH", "P_BOUNDARY", "P_CIRCLE",
            "P_SOLVER_A", "P_SOLVER_B", "P_TUBE", "T_US", "TICK", "FALLEN", "HAS_SP", "ENABLED",
            "STOP_MASK", "TRAVEL", "RELEASE", "BLOCKED", "ARMED", "GAP_OK", "PADG_OK",
            "RANGE_OK", "US_ECHO", "US_T", "US_UM", "CONTACT", "HAVE_LAST", "LAST_BASE",
            "LAST_TICK", "MOVED_BY_HAND", "KIN_STATUS", "FK_TOTAL", "NEED_ANCHOR", "FELL_NOW",
            "UPDATED", "LEG10", "P_NOISE", "NOISE_N", "NOISE_I", "P_EV", "EV_CAP", "N_EV", "T0",
            "SIZE")
EV_WIDTH = 6  # ring, sensor, t_us, value_um, echo, true_m


class StepState:
    """The state of :func:`pg_plant_step` (the whole plant step in C): ``D`` (float64) and
    ``I`` (int64) at the offsets ``d[NAME]``/``i[NAME]`` that the library reports, plus the
    noise and event buffers. :class:`hil.plant.plant.Plant` fills it from its own state and,
    in its fast mode, keeps its truth there."""

    def __init__(self, kernels: PlantKernels, events_capacity: int = 64) -> None:
        lib = kernels.lib
        self.lib = lib
        self.kernels = kernels
        n = len(_D_NAMES) + len(_I_NAMES)
        buf = np.zeros(n + 8, dtype=np.int64)
        got = int(lib.pg_step_layout(_addr(buf), n + 8))
        if got != n:
            raise OSError(f"{native_path(lib)}: step layout of {got} offsets, expected {n} "
                          "(rebuild with make firmware)")
        offs = buf[:n].tolist()
        self.d = dict(zip(_D_NAMES, offs[:len(_D_NAMES)], strict=True))
        self.i = dict(zip(_I_NAMES, offs[len(_D_NAMES):], strict=True))
        for names, table in ((_D_NAMES, self.d), (_I_NAMES, self.i)):
            vals = [table[k] for k in names]
            if vals != sorted(vals) or len(set(vals)) != len(vals):
                raise OSError("plant step layout out of order (rebuild with make firmware)")
        self.D = np.zeros(self.d["SIZE"])
        self.I = np.zeros(self.i["SIZE"], dtype=np.int64)
        self.D_addr, self.I_addr = _addr(self.D), _addr(self.I)
        self.events = np.zeros((events_capacity, EV_WIDTH))
        self.I[self.i["P_EV"]] = _addr(self.events)
        self.I[self.i["EV_CAP"]] = events_capacity
        self.noise = np.zeros(0)
        self.setpoints = np.zeros(6)
        self.sp_addr = _addr(self.setpoints)
        self.frames = np.zeros(64, dtype=np.uint8)  # pg_plant_frames' output
        self.frames_addr = _addr(self.frames)
        # filled by the plant (hil.plant.plant.Plant._fast_state): the per-step constants
        self.period_us = 1
        self.noisy = False
        self.o_noise_n = self.o_noise_i = 0
        self.o_step: tuple[int, ...] = ()
        self.o_out: tuple[int, ...] = ()
        self.sp_view = self.setpoints
        self.inv_lo = self.inv_hi = 0.0

    def set_noise(self, noise: FloatArray) -> None:
        """A new noise buffer (σ-scaled draws, consumed in order from the start)."""
        self.noise = np.ascontiguousarray(noise, dtype=np.float64)
        i = self.i
        self.I[i["P_NOISE"]] = _addr(self.noise)
        self.I[i["NOISE_N"]] = self.noise.shape[0]
        self.I[i["NOISE_I"]] = 0

    def pose_addr(self, r: int) -> int:
        return self.D_addr + 8 * (self.d["POSE"] + 12 * r)


class InputLatch:
    """The plant's inputs on the compiled path (``pg_bus_take``, hil/plant/native/plantstep.c):
    the node outputs SimLegSet123_N1, SimLegSet456_N1, SimClampOut_N1 and SimClampOut_N2 are
    E2E-checked (the firmware's ``rc_e2e_rx_check``, the protocol's definition) and decoded in
    C into ``E``: setpoints (10 µm), the mask of those received, the legs' enable and the
    clamps' release drives."""

    SP, HAVE, ENABLE, RELEASE, MSG, MSG_WIDTH = 0, 6, 7, 8, 10, 7
    NAMES = ("SimLegSet123_N1", "SimLegSet456_N1", "SimClampOut_N1", "SimClampOut_N2")

    def __init__(self, native: Native, db: Any) -> None:
        from ringclimb.protocol.db import e2e_table

        self.lib = native.lib
        n = int(self.lib.pg_bus_layout())
        if n != self.MSG + 4 * self.MSG_WIDTH:
            raise OSError("plant input latch layout differs (rebuild with make firmware)")
        self.E = np.zeros(n, dtype=np.int64)
        self.addr = _addr(self.E)
        table = e2e_table(db)
        msgs = {m.name: m for m in db.messages}
        for k, name in enumerate(self.NAMES):
            info = table[msgs[name].frame_id]
            base = self.MSG + self.MSG_WIDTH * k
            self.E[base:base + 4] = (info.frame_id, info.data_id, info.length, info.max_delta)
        self.frame_ids = frozenset(msgs[name].frame_id for name in self.NAMES)
        self._take = self.lib.pg_bus_take

    def take(self, fid: int, data: bytes) -> int:
        """1 accepted, 0 rejected (length, CRC or counter), -1 not a plant input."""
        return int(self._take(self.addr, fid, data, len(data)))


def native_path(lib: Any) -> str:
    return str(getattr(lib, "_name", "libplantgeo.so"))


@functools.cache
def _load(path: str) -> Native | None:
    p = Path(path)
    if not p.exists():
        log.warning("%s: the plant runs its Python reference, several times slower",
                    artifacts.missing_hint(artifacts.PLANT_LIB))
        return None
    try:
        return Native(p)
    except OSError as exc:
        log.warning("cannot load %s (%s): the plant runs its Python reference", p, exc)
        return None


def load() -> Native | None:
    """The library, or None when it is not built (or not loadable)."""
    return _load(str(library_path()))
