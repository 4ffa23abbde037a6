"""The robot on its structure: both rings' poses, legs, clamps, sensors, stepped in simulated time.

:class:`Plant` owns simulated time (integer microseconds; :attr:`Plant.t_us`). Each call of
:meth:`Plant.step` (or :meth:`Plant.step_us`) advances one control period:

1. the clamps travel toward their commanded state (``clamp_release[i]``: True = released/open);
2. which rings hold is decided (all pads in contact). Neither → the robot falls: flagged, and the
   plant stops simulating motion. Both → the legs are blocked (they stall against the clamps; a
   setpoint away from the position is the ``legs_driven_while_both_clamped`` violation);
3. the legs follow their setpoints (rate-limited); if they moved, the free ring is placed by
   forward kinematics from the holding ring, seeded with its previous pose (pose of B in A when A
   holds, of A in B when B holds: :func:`hil.plant.kinematics.swapped`). A step whose lengths no
   nearby pose satisfies is undone and flagged (``kinematics``);
4. the sensors due in ``(t − dt, t]`` fire, measuring from the ring poses at the end of the step;
5. the invariants are checked (:mod:`hil.plant.invariants`) and the outputs returned.

Geometry per ring is cached and recomputed only when the ring moved: the held ring costs nothing.
Each ring keeps a :class:`hil.plant.structures.LocalTube` anchored within ``reanchor_mm`` of the
centre line's crossing of its plane.
"""

# ruff: noqa: N803, N806

from __future__ import annotations

import logging
import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.plant import native as plant_native
from ringclimb.hil.plant.actuators import Clamp, ClampConfig, LegActuators, LegConfig, LegFaultHook
from ringclimb.hil.plant.invariants import InvariantMonitor, TickState, Violation
from ringclimb.hil.plant.kinematics import PoseSolver, swapped
from ringclimb.hil.plant.native import EV_WIDTH, PlantKernels, PoseBuffer, StepState
from ringclimb.hil.plant.params import param
from ringclimb.hil.plant.sensors import SensorConfig, UltrasonicModel
from ringclimb.hil.plant.structures import LocalTube, Structure, ring_frame_on
from ringclimb.hil.reference.ik import ik
from ringclimb.hil.robot import DEFAULT_ROBOT, UM, Robot

FloatArray = NDArray[np.float64]

log = logging.getLogger(__name__)

RING_A, RING_B = 0, 1


@dataclass(frozen=True)
class StartPose:
    """Where the robot is put on the structure (scenario table ``[start]``), both rings clamped.

    Ring A is centred on the centre line at ``s_m`` with its normal along the tangent and its x
    axis the structure's ``n1`` turned by ``yaw_deg``. Ring B is ``height_mm`` above A's plane:

    * ``mode = "neutral"`` (default): B at the neutral pose ``p = (0, 0, height)``, ``R = I`` in
      A: all legs equal, so a controller that takes its start pose from the leg lengths is exact
      (off the centre line where the structure already curves at the start: ~h²κ/2, 1.7 mm on
      the default palm; every shipped structure starts straight or nearly so);
    * ``mode = "centred"``: B centred where the centre line crosses the plane ``height_mm`` above
      A, its normal along the tangent there, its x axis A's x made normal to it (as the clamps
      would set it on a curve; the legs then differ).

    The legs are then rounded to the feedback quantum and B placed by forward kinematics, so the
    start agrees with the legs to the last micrometre."""

    mode: str = param("neutral", choices=("neutral", "centred"), doc="how ring B is placed")

    s_m: float = param(0.5, lo=0.0, hi=100.0, unit="m",
                       doc="ring A's centre along the centre line (arc length)")
    height_mm: float = param(350.0, lo=100.0, hi=1000.0, unit="mm",
                             doc="ring B above ring A along A's normal (neutral pose)")
    yaw_deg: float = param(0.0, lo=-180.0, hi=180.0, unit="deg",
                           doc="rotation of the rings about the centre line")


@dataclass(frozen=True)
class PlantConfig:
    robot: Robot = field(default_factory=lambda: DEFAULT_ROBOT)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    legs: LegConfig = field(default_factory=LegConfig)
    clamps: ClampConfig = field(default_factory=ClampConfig)
    start: StartPose = field(default_factory=StartPose)
    fk_solver: str = "fast"  # "fast" (hil.plant.kinematics) or "reference" (hil.reference.fk)
    reanchor_mm: float = 10.0  # re-anchor a ring's local model when its section moves this far
    gap_samples: int = 72  # points on a ring's inner circle for the contact check (+ parabola)
    check_invariants: bool = True
    native: bool = True  # the compiled hot paths (hil.plant.native) when built; else Python
    native_step: bool = True  # native: the whole step as one compiled call (plantstep.c)


@dataclass(frozen=True)
class SensorEvent:
    """One completed ultrasonic reading."""

    ring: int  # 0 = A, 1 = B
    sensor: int  # 0..2 (90°, 210°, 330°)
    t_us: int
    value_um: int  # quantised reading, 0 without echo
    echo: bool
    true_m: float  # noise-free geometric range (NaN: nothing in the beam)


@dataclass(frozen=True)
class PlantOutputs:
    """What the plant's sensors report after a step: the content of the sim I/O frames
    (``SimLegPos*``, ``SimClampIn_N*``, ``SimUltrasonic_N*``)."""

    tick: int
    t_us: int
    leg_pos_10um: tuple[int, ...]  # (6,) quantised lengths, 10 µm units
    leg_end_stop: int  # bit i = leg i+1 at a mechanical end stop
    leg_drive_fault: int  # bit i = leg i+1 drive fault (fault hook)
    pad_contact: tuple[int, int]  # per ring, bit k = pad k+1 contact switch
    closed_switch: tuple[bool, bool]
    open_switch: tuple[bool, bool]
    us_um: tuple[tuple[int, ...], tuple[int, ...]]  # latest reading per ring and sensor (µm)
    us_echo: tuple[tuple[bool, ...], tuple[bool, ...]]
    us_time_us: tuple[tuple[int, ...], tuple[int, ...]]  # when each latest reading fired (−1)
    us_updated: tuple[bool, bool]  # a reading of that ring completed in this step
    events: tuple[SensorEvent, ...]
    new_violations: tuple[Violation, ...]
    fallen: bool

    @property
    def leg_pos_m(self) -> FloatArray:
        return np.asarray(self.leg_pos_10um, dtype=np.float64) * 1e-5


@dataclass(frozen=True)
class PlantTruth:
    """The simulator's ground truth at the current tick (for oracles and reports)."""

    tick: int
    t_us: int
    p: FloatArray  # (2, 3) ring centres, world (m)
    R: FloatArray  # (2, 3, 3) ring axes, world (columns)
    holding: tuple[bool, bool]
    clamp_fraction: tuple[float, float]  # 0 open … 1 closed
    leg_lengths_m: FloatArray  # (6,) true lengths
    s_m: tuple[float, float]  # centre-line parameter of each ring's section
    section_m: FloatArray  # (2, 2) structure centre in each ring's plane, ring coordinates
    centring_error_m: tuple[float, float]  # |section|
    gap_m: tuple[float, float]  # min distance of each ring's inner circle to the surface (on a
    # rough structure: to the smooth surface minus the bark's bound, a safe lower bound)
    fallen: bool

    @property
    def b_in_a(self) -> tuple[FloatArray, FloatArray]:
        """Pose of ring B in ring A's frame (the firmware's pose when A is clamped)."""
        RA = self.R[0]
        return RA.T @ (self.p[1] - self.p[0]), RA.T @ self.R[1]

    @property
    def a_in_b(self) -> tuple[FloatArray, FloatArray]:
        """Pose of ring A in ring B's frame (the firmware's pose when only B is clamped)."""
        RB = self.R[1]
        return RB.T @ (self.p[0] - self.p[1]), RB.T @ self.R[0]


@dataclass
class _RingGeometry:
    p: FloatArray
    R: FloatArray
    tube: LocalTube
    u: float = 0.0  # section parameter relative to tube.s0
    section: FloatArray = field(default_factory=lambda: np.zeros(2))
    gap: float | None = None
    pad_gaps: tuple[float, ...] | None = None
    ranges: list[float | None] = field(default_factory=lambda: [None, None, None])
    pose: PoseBuffer | None = None  # p, R for the compiled kernels (native plants)


@dataclass(frozen=True)
class PlantInputs:
    """One step's commands (decoded ``SimLegSet*`` and ``SimClampOut_N*`` frames)."""

    leg_setpoints_m: tuple[float, ...] | None = None
    legs_enabled: bool = True
    clamp_release: tuple[bool, bool] = (False, False)

    @classmethod
    def from_frames(cls, leg_set_10um: Sequence[int] | None, legs_enabled: bool,
                    release_a: bool, release_b: bool) -> PlantInputs:
        sp = None if leg_set_10um is None else tuple(v * 1e-5 for v in leg_set_10um)
        return cls(sp, bool(legs_enabled), (bool(release_a), bool(release_b)))


class Plant:
    """The simulated robot on its structure (module docstring)."""

    def __init__(self, structure: Structure, config: PlantConfig | None = None, seed: int = 0,
                 fault_hook: LegFaultHook | None = None) -> None:
        self.structure = structure
        self.config = cfg = config or PlantConfig()
        self.robot = robot = cfg.robot
        self.rng = np.random.default_rng(seed)
        self.seed = seed
        self.native = plant_native.load() if cfg.native else None
        self.sensors = UltrasonicModel(robot, cfg.sensors, self.native)
        self.schedules = (self.sensors.schedule(RING_A), self.sensors.schedule(RING_B))
        use_ref = cfg.fk_solver == "reference"
        if cfg.fk_solver not in ("fast", "reference"):
            raise ValueError(f"fk_solver must be 'fast' or 'reference', got {cfg.fk_solver!r}")
        self._solvers = (PoseSolver(robot, use_reference=use_ref, native=self.native),
                         PoseSolver(swapped(robot), use_reference=use_ref, native=self.native))
        self._reanchor_m = cfg.reanchor_mm * 1e-3
        psi = 2.0 * np.pi * np.arange(cfg.gap_samples) / cfg.gap_samples
        self._circle = np.stack([np.cos(psi), np.sin(psi)])  # (2, n)
        pad = np.deg2rad(np.asarray(cfg.clamps.pad_angles_deg, dtype=np.float64))
        self._pad_dirs = np.stack([np.cos(pad), np.sin(pad), np.zeros_like(pad)], axis=1)
        self._inner_m = robot.ring_inner_radius_um * UM
        # the compiled per-tick kernels (hil.plant.native); None: the Python reference
        self._k = None if self.native is None else PlantKernels(
            self.native, self.sensors, self._circle, self._pad_dirs, self._inner_m)
        self._k_solvers = None if self._k is None or use_ref else tuple(
            self._k.add_solver(s.base, s.moving) for s in self._solvers)

        # initial pose: A on the centre line, B above it (StartPose), legs on the feedback grid
        start = cfg.start
        pA, RA = ring_frame_on(structure, start.s_m, start.yaw_deg)
        h = start.height_mm * 1e-3
        p_rel, R_rel = np.array([0.0, 0.0, h]), np.eye(3)
        if start.mode == "centred":
            zA = RA[:, 2]
            sB = float(structure.plane_crossing(pA + h * zA, zA, start.s_m + h))
            evB = structure.evaluate(np.array(sB))
            zB = evB.tangent
            xB = RA[:, 0] - float(RA[:, 0] @ zB) * zB
            xB /= np.linalg.norm(xB)
            RB = np.stack([xB, np.cross(zB, xB), zB], axis=-1)
            p_rel, R_rel = RA.T @ (evB.centre - pA), RA.T @ RB
        quantum = cfg.legs.quantum_um * UM
        legs0 = np.rint(ik(robot, p_rel, R_rel) / quantum) * quantum
        lo, hi = robot.leg_min_um * UM, robot.leg_max_um * UM
        if np.any(legs0 < lo) or np.any(legs0 > hi):
            raise ValueError(
                f"start height {start.height_mm:g} mm ({start.mode}) puts the legs at "
                f"{legs0.min() * 1e3:.2f}–{legs0.max() * 1e3:.2f} mm, outside the stroke "
                f"{lo * 1e3:g}–{hi * 1e3:g} mm")
        sol = self._solvers[RING_A].solve(legs0, p_rel, R_rel)
        if not sol.ok:
            raise ValueError(f"no start pose for legs {legs0}: {sol.reason}")
        self.legs = LegActuators(robot, cfg.legs, legs0, fault_hook)
        self.clamps = (Clamp(cfg.clamps, closed=True), Clamp(cfg.clamps, closed=True))
        self._contact_cache: list[tuple[int, tuple[float, ...], tuple[bool, ...]] | None] = [
            None, None]
        self._pads_blocked = [False, False]  # fault injection (block_pads)
        self._block_armed = [False, False]
        self._rings = [self._new_geometry(pA, RA), self._new_geometry(pA + RA @ sol.p, RA @ sol.R)]

        self.t_us = 0
        self.tick = 0
        self.fallen = False
        self.monitor = InvariantMonitor(robot, cfg.legs.deadband_um * UM)
        self._invariants_due = False
        self._kin_error = ""
        self._legs_enabled = True
        self._last_rel: tuple[int, int, FloatArray | None, FloatArray | None] | None = None
        self._moved_by_hand = False
        self.fk_iterations = 0
        n = self.sensors.n_sensors
        self._us_m = [[0.0] * n, [0.0] * n]
        self._us_echo = [[False] * n, [False] * n]
        self._us_t = [[-1] * n, [-1] * n]
        self._us_um: tuple[tuple[int, ...], ...] = ((0,) * n, (0,) * n)
        self._us_echo_t: tuple[tuple[bool, ...], ...] = ((False,) * n, (False,) * n)
        self._us_t_t: tuple[tuple[int, ...], ...] = ((-1,) * n, (-1,) * n)
        for r in range(2):
            if not self._holding(r):
                gaps = self._pad_gaps(r)
                raise ValueError(
                    f"ring {'AB'[r]}'s pads do not reach the structure at the start (pad gaps "
                    f"{np.round(np.array(gaps) * 1e3, 1)} mm, reach "
                    f"{cfg.clamps.pad_reach_mm:g} mm)")
            if not self._gap(r) > 0.0:
                raise ValueError(f"ring {'AB'[r]} touches the structure at the start")
        self._last_events: tuple[SensorEvent, ...] | None = self._fire(-1, 0)
        #: the whole step in one compiled call (hil/plant/native/plantstep.c), when the plant
        #: runs on the compiled kernels anyway and no leg fault hook is set; the Python below
        #: stays the definition (tests/test_plant_native.py compares the two bit for bit)
        self._fast: StepState | None = None
        self._fast_stale = False
        self._last_n_ev = 0
        if cfg.native_step and self._k is not None and self._k_solvers is not None \
                and fault_hook is None and all(
                self._k.tube_addr(g.tube) is not None for g in self._rings) \
                and self.sensors.n_sensors == 3 and len(self._pad_dirs) == 3:
            self._fast = self._fast_state()

    # ---- the compiled step ------------------------------------------------------------------
    def _fast_state(self) -> StepState:
        assert self._k is not None and self._k_solvers is not None
        k = self._k
        st = StepState(k)
        D, N, d, i = st.D, st.I, st.d, st.i
        legs, c, sens = self.legs, self.clamps[0], self.sensors
        bark = self.structure.roughness_amplitude > 0.0
        for name, v in (("SPEED", legs.speed_m_s), ("STOP_LO", legs.stop_min_m),
                        ("STOP_HI", legs.stop_max_m), ("LEG_Q", legs.quantum_m),
                        ("REACH", c.reach_m), ("CTRAVEL", c.contact_travel_m),
                        ("INNER", self._inner_m), ("REANCHOR", self._reanchor_m),
                        ("ROUGH", self.structure.roughness_amplitude), ("MOUNT", k.mount_m),
                        ("COS_HALF", k.cos_half), ("RMIN", sens.range_min_m),
                        ("RMAX", sens.range_max_m), ("US_Q", sens.quantum_m),
                        ("NOISE", sens.noise_m)):
            D[d[name]] = v
        for b, solver in enumerate(self._solvers):
            D[d["RHO"] + b] = solver.rho
            D[d["TOL"] + b] = solver.tol_m
            D[d["MAX_STEP"] + b] = solver.max_step_m
            D[d["MAX_COS"] + b] = solver.max_step_cos
            D[d["DET"] + b] = solver._last_det_sign
            N[i["MAX_ITER"] + b] = solver.max_iter
            _, _, a_addr, b_addr = k._solvers[self._k_solvers[b]]
            N[i["P_SOLVER_A"] + b] = a_addr
            N[i["P_SOLVER_B"] + b] = b_addr
        D[d["PAD_DIRS"]:d["PAD_DIRS"] + 9] = self._pad_dirs.reshape(9)
        D[d["SENSOR_DIRS"]:d["SENSOR_DIRS"] + 9] = sens.directions.reshape(9)
        for name, v in (("FULL_US", c.full_us), ("N_CIRCLE", k._n_circle), ("NI", k._ni),
                        ("NBR", k._nbr), ("NB", k._nb),
                        ("BEAM_AXIS", int(sens.config.model == "beam_axis")),
                        ("STEPS", 1 if bark else 2),
                        ("ROUGH", int(bark or sens.config.interior_always)),
                        ("PERIOD", self.schedules[0].period_us), ("P_INTERIOR", k._int),
                        ("P_BROUGH", k._brough), ("P_BOUNDARY", k._bnd),
                        ("P_CIRCLE", k._circle), ("T_US", self.t_us), ("TICK", self.tick),
                        ("FALLEN", int(self.fallen)), ("ENABLED", int(self._legs_enabled)),
                        ("MOVED_BY_HAND", int(self._moved_by_hand)),
                        ("FK_TOTAL", self.fk_iterations)):
            N[i[name]] = v
        N[i["STOP_MASK"]] = legs.end_stop_mask
        N[i["HAVE_LAST"]] = 0  # no move yet
        for r in range(2):
            N[i["PHASE"] + r] = self.schedules[r].phase_us
            N[i["TRAVEL"] + r] = self.clamps[r].travel_us
            N[i["RELEASE"] + r] = int(self.clamps[r].release)
            N[i["BLOCKED"] + r] = int(self._pads_blocked[r])
            N[i["ARMED"] + r] = int(self._block_armed[r])
            for kk in range(3):
                D[d["US_M"] + 3 * r + kk] = self._us_m[r][kk]
                N[i["US_ECHO"] + 3 * r + kk] = int(self._us_echo[r][kk])
                N[i["US_T"] + 3 * r + kk] = self._us_t[r][kk]
                N[i["US_UM"] + 3 * r + kk] = self._us_um[r][kk]
            self._fast_push_ring(st, r)
        D[d["LEG_POS"]:d["LEG_POS"] + 6] = legs.position_m
        legs.position_m = D[d["LEG_POS"]:d["LEG_POS"] + 6]  # a view: the C state is the truth
        st.set_noise(self._draw_noise(4096))
        st.lib.pg_plant_refresh(st.D_addr, st.I_addr)
        # the offsets the per-step code reads (one lookup here instead of one a step)
        st.period_us = self.schedules[0].period_us
        st.noisy = sens.noise_m > 0.0
        st.o_noise_n, st.o_noise_i = i["NOISE_N"], i["NOISE_I"]
        st.o_step = (i["T_US"], i["TICK"], i["FALLEN"], i["TRAVEL"], i["FK_TOTAL"],
                     i["KIN_STATUS"], i["FELL_NOW"], i["N_EV"])
        st.o_out = (i["US_UM"], i["US_ECHO"], i["US_T"], i["FULL_US"], i["TRAVEL"], i["LEG10"],
                    i["STOP_MASK"], i["CONTACT"], i["UPDATED"])
        st.sp_view = D[d["LEG_SP"]:d["LEG_SP"] + 6]  # the setpoints of step_frames' steps
        lo, hi = InvariantMonitor.stroke_bounds(self.robot)
        st.inv_lo, st.inv_hi = lo, hi
        self._last_n_ev = 0
        return st

    def _draw_noise(self, n: int) -> FloatArray:
        """The next ``n`` noise draws of the sensors (the same stream as one ``measure`` call
        per reading: numpy's generator gives the same values one by one or in a block)."""
        sigma = self.sensors.noise_m
        return self.rng.normal(0.0, sigma, size=n) if sigma > 0.0 else np.zeros(0)

    def _fast_push_ring(self, st: StepState, r: int) -> None:
        """Ring ``r``'s geometry (pose, local tube, section) into the compiled state; its
        cached gaps and ranges are dropped."""
        assert self._k is not None
        g = self._rings[r]
        D, N, d, i = st.D, st.I, st.d, st.i
        D[d["POSE"] + 12 * r:d["POSE"] + 12 * r + 3] = g.p
        D[d["POSE"] + 12 * r + 3:d["POSE"] + 12 * r + 12] = g.R.reshape(9)
        D[d["U"] + r] = g.u
        D[d["SEC"] + 2 * r:d["SEC"] + 2 * r + 2] = g.section
        addr = self._k.tube_addr(g.tube)
        if addr is None:
            raise RuntimeError(f"ring {'AB'[r]}: a local tube the compiled step cannot use")
        N[i["P_TUBE"] + r] = addr
        N[i["GAP_OK"] + r] = 0
        N[i["PADG_OK"] + r] = 0
        N[i["RANGE_OK"] + 3 * r:i["RANGE_OK"] + 3 * r + 3] = 0

    def _fast_pull(self) -> None:
        """The Python view of the rings and readings from the compiled state (before anything
        reads or changes them: truth, poses, set_ring_pose)."""
        st = self._fast
        if st is None or not self._fast_stale:
            return
        self._fast_stale = False
        D, N, d, i = st.D, st.I, st.d, st.i
        for r, g in enumerate(self._rings):
            base = d["POSE"] + 12 * r
            g.p = D[base:base + 3].copy()
            g.R = D[base + 3:base + 12].reshape(3, 3).copy()
            if g.pose is not None:
                g.pose.set(g.p, g.R)
            g.u = float(D[d["U"] + r])
            g.section = D[d["SEC"] + 2 * r:d["SEC"] + 2 * r + 2].copy()
            g.gap = float(D[d["GAP"] + r]) if N[i["GAP_OK"] + r] else None
            g.pad_gaps = tuple(D[d["PADG"] + 3 * r:d["PADG"] + 3 * r + 3].tolist()) \
                if N[i["PADG_OK"] + r] else None
            g.ranges = [float(D[d["RANGE"] + 3 * r + kk]) if N[i["RANGE_OK"] + 3 * r + kk]
                        else None for kk in range(3)]
            self._us_m[r] = D[d["US_M"] + 3 * r:d["US_M"] + 3 * r + 3].tolist()
            self._us_echo[r] = [bool(v) for v in N[i["US_ECHO"] + 3 * r:i["US_ECHO"] + 3 * r + 3]]
            self._us_t[r] = N[i["US_T"] + 3 * r:i["US_T"] + 3 * r + 3].tolist()
        um = N[i["US_UM"]:i["US_UM"] + 6].tolist()
        self._us_um = (tuple(um[:3]), tuple(um[3:]))
        self._us_echo_t = (tuple(self._us_echo[0]), tuple(self._us_echo[1]))
        self._us_t_t = (tuple(self._us_t[0]), tuple(self._us_t[1]))
        mask = int(N[i["STOP_MASK"]])
        self.legs.at_stop = np.array([bool(mask >> b & 1) for b in range(6)])
        self._solvers[0]._last_det_sign = float(D[d["DET"]])
        self._solvers[1]._last_det_sign = float(D[d["DET"] + 1])

    def _fast_anchor(self, st: StepState) -> None:
        """Re-anchor the rings the compiled step asked for (Plant._update_section from its
        second attempt on)."""
        assert self._k is not None
        D, N, d, i = st.D, st.I, st.d, st.i
        for r in range(2):
            if not N[i["NEED_ANCHOR"] + r]:
                continue
            g = self._rings[r]
            pose = _Addr(st.pose_addr(r))
            u = float(D[d["U"] + r])
            x = y = 0.0
            for attempt in range(1, 8):
                g.tube = self.structure.local_tube(g.tube.s0 + u)
                res = self._k.section(g.tube, pose, 0.0)  # type: ignore[arg-type]
                if res is None:
                    raise RuntimeError(f"ring {'AB'[r]}: a local tube the compiled step "
                                       "cannot use")
                u, x, y = res
                if abs(u) <= self._reanchor_m or attempt == 7:
                    break
            addr = self._k.tube_addr(g.tube)
            assert addr is not None
            N[i["P_TUBE"] + r] = addr
            D[d["U"] + r] = u
            D[d["SEC"] + 2 * r] = x
            D[d["SEC"] + 2 * r + 1] = y

    def _step_fast(self, st: StepState, dt_us: int, sp: FloatArray | None,
                   clamp_release: Sequence[bool], legs_enabled: bool,
                   defer_invariants: bool) -> PlantOutputs:
        N, i = st.I, st.i
        lib = st.lib
        # readings due in this step: at most dt·n/period + 2 per ring
        due = 2 * (dt_us * 3 // st.period_us + 2)
        if due > st.events.shape[0]:
            st.events = np.zeros((due, EV_WIDTH))
            N[i["P_EV"]] = st.events.ctypes.data
            N[i["EV_CAP"]] = due
        if st.noisy:
            left = int(N[st.o_noise_n] - N[st.o_noise_i])
            if left < due:
                st.set_noise(np.concatenate([st.noise[st.noise.shape[0] - left:],
                                             self._draw_noise(max(4096, due))]))
        if sp is not None:
            st.setpoints[:] = sp
        self.legs.setpoint_m = sp
        self._fast_stale = True
        rel_a, rel_b = bool(clamp_release[0]), bool(clamp_release[1])
        rc = lib.pg_plant_step(st.D_addr, st.I_addr, dt_us, None if sp is None else st.sp_addr,
                               rel_a, rel_b, bool(legs_enabled))
        iv = self._fast_after(st, rc, rel_a, rel_b, bool(legs_enabled))
        events = self._fast_events(st, self._last_n_ev)
        self._last_events = events
        new: tuple[Violation, ...] = ()
        if self.config.check_invariants and not defer_invariants:
            new = self.check_invariants_now()
        return self._fast_outputs(st, events, new, iv)

    def _fast_after(self, st: StepState, rc: int, release_a: bool, release_b: bool,
                    legs_enabled: bool) -> list[int]:
        """After a compiled step: the re-anchoring it asked for (rc 1) and the rest of the step,
        then the Python side of the state (time, clamps, FK, notes; the events and outputs only
        when asked for). Returns the int state as a list."""
        if rc == 1:
            self._fast_anchor(st)
            st.lib.pg_plant_finish(st.D_addr, st.I_addr)
        iv = st.I.tolist()
        (o_t, o_tick, o_fallen, o_travel, o_fk, o_kin, o_fell, o_nev) = st.o_step
        t1 = iv[o_t]
        self.t_us, self.tick = t1, iv[o_tick]
        self.fallen = iv[o_fallen] != 0
        self._legs_enabled = legs_enabled
        ca, cb = self.clamps
        ca.travel_us, cb.travel_us = iv[o_travel], iv[o_travel + 1]
        ca.release, cb.release = release_a, release_b
        self.fk_iterations = iv[o_fk]
        self._kin_error = ""
        if iv[o_kin] or iv[o_fell]:
            self._fast_notes(st, iv[o_kin], iv[o_fell] != 0, t1)
        self._last_events = None  # built from st.events when asked (outputs())
        self._last_n_ev = iv[o_nev]
        if self.config.check_invariants:
            self._invariants_due = True
        return iv

    @staticmethod
    def _fast_events(st: StepState, n_ev: int) -> tuple[SensorEvent, ...]:
        return tuple([SensorEvent(int(e[0]), int(e[1]), int(e[2]), int(e[3]), bool(e[4]), e[5])
                      for e in st.events[:n_ev].tolist()]) if n_ev else ()

    def step_frames(self, dt_us: int, setpoints_10um: Sequence[int] | None,
                    release_a: bool, release_b: bool, legs_enabled: bool) -> bytes | None:
        """One period of a plant in fast mode, as the lock-step runner drives it: the leg
        setpoints as the SimLegSet frames carry them (10 µm; the same float64 conversion as
        :class:`hil.sim.plant_bus.PlantBus`), the invariant check deferred (:meth:`step_us`), and
        the sim I/O frames of the new state returned packed (:func:`pg_plant_frames`: 36
        bytes), or None when a value does not fit its frame (then encode :meth:`outputs`,
        whose packer says which). The outputs and events are built only when asked for."""
        st = self._fast
        if st is None:
            raise RuntimeError("step_frames needs the compiled step (a native plant)")
        if dt_us <= 0:
            raise ValueError(f"dt must be positive, got {dt_us} µs")
        self.check_invariants_now()
        N = st.I
        lib = st.lib
        due = 2 * (dt_us * 3 // st.period_us + 2)
        if due > st.events.shape[0] or (st.noisy and int(N[st.o_noise_n] - N[st.o_noise_i])
                                        < due):
            sp = None if setpoints_10um is None else \
                np.array(setpoints_10um, dtype=np.float64) * 1e-5
            self._step_fast(st, dt_us, sp, (release_a, release_b), legs_enabled, True)
        else:
            self._fast_stale = True
            if setpoints_10um is None:
                self.legs.setpoint_m = None
                rc = lib.pg_plant_step_10um(st.D_addr, st.I_addr, dt_us, 0, 0, 0, 0, 0, 0, 0,
                                            release_a, release_b, legs_enabled)
            else:
                self.legs.setpoint_m = st.sp_view
                s1, s2, s3, s4, s5, s6 = setpoints_10um
                rc = lib.pg_plant_step_10um(st.D_addr, st.I_addr, dt_us, 1, s1, s2, s3, s4, s5,
                                            s6, release_a, release_b, legs_enabled)
            self._fast_after(st, rc, release_a, release_b, legs_enabled)
        n = lib.pg_plant_frames(st.I_addr, st.frames_addr, 64)
        return st.frames[:n].tobytes() if n > 0 else None

    def _fast_notes(self, st: StepState, status: int, fell: bool, t1: int) -> None:
        if status:
            reason = plant_native.FK_REASONS[status]
            if status == 2:
                reason = f"no convergence (residual {float(st.D[st.d['FK_RES']]):.3g} m)"
            self._kin_error = reason
            log.debug("t = %.3f s: forward kinematics failed (%s): leg step undone",
                      t1 * 1e-6, reason)
        if fell:
            log.error("t = %.3f s: no ring holds: the robot falls", t1 * 1e-6)

    def _fast_outputs(self, st: StepState, events: tuple[SensorEvent, ...],
                      new_violations: tuple[Violation, ...],
                      iv: list[int] | None = None) -> PlantOutputs:
        if iv is None:
            iv = st.I.tolist()
        o_um, o_echo, o_t, o_full, o_travel, o_leg, o_stop, o_contact, o_upd = st.o_out
        um, tt = iv[o_um:o_um + 6], iv[o_t:o_t + 6]
        e = [v != 0 for v in iv[o_echo:o_echo + 6]]
        full = iv[o_full]
        ta, tb = iv[o_travel], iv[o_travel + 1]
        return PlantOutputs(
            tick=self.tick, t_us=self.t_us, leg_pos_10um=tuple(iv[o_leg:o_leg + 6]),
            leg_end_stop=iv[o_stop], leg_drive_fault=0,
            pad_contact=(iv[o_contact], iv[o_contact + 1]),
            closed_switch=(ta == full, tb == full), open_switch=(ta == 0, tb == 0),
            us_um=(tuple(um[:3]), tuple(um[3:])), us_echo=(tuple(e[:3]), tuple(e[3:])),
            us_time_us=(tuple(tt[:3]), tuple(tt[3:])),
            us_updated=(iv[o_upd] != 0, iv[o_upd + 1] != 0),
            events=events, new_violations=new_violations, fallen=self.fallen,
        )

    # ---- geometry ---------------------------------------------------------------------------
    def _new_geometry(self, p: FloatArray, R: FloatArray) -> _RingGeometry:
        _, s = self.structure.cross_section(p, R)
        g = _RingGeometry(p=p, R=R, tube=self.structure.local_tube(float(s)))
        if self._k is not None:
            g.pose = PoseBuffer()
            g.pose.set(p, R)
        self._update_section(g)
        return g

    def _update_section(self, g: _RingGeometry) -> None:
        """Solve ``(C(u) − p)·z = 0`` on the local model; re-anchor when ``|u|`` is large."""
        if self._k is not None and g.pose is not None:
            for attempt in range(8):
                res = self._k.section(g.tube, g.pose, g.u)
                if res is None:
                    break  # a structure the kernels do not know: the Python below
                g.u, x, y = res
                if abs(g.u) <= self._reanchor_m or attempt == 7:
                    g.section = np.array([x, y])
                    return
                g.tube = self.structure.local_tube(g.tube.s0 + g.u)
                g.u = 0.0
        for attempt in range(8):
            tube = g.tube
            z = g.R[:, 2]
            a0 = float((tube.c0 - g.p) @ z)
            a1 = float(tube.t0 @ z)
            a2 = float(tube.k0 @ z)
            u = g.u
            for _ in range(8):
                f = a0 + u * (a1 + 0.5 * a2 * u)
                fp = a1 + a2 * u
                du = -f / fp if abs(fp) > 1e-3 else 0.0
                u += du
                if abs(du) < 1e-13:
                    break
            g.u = u
            if abs(u) <= self._reanchor_m or attempt == 7:
                break
            g.tube = self.structure.local_tube(tube.s0 + u)
            g.u = 0.0
        tube = g.tube
        c = tube.c0 + u_vec(tube, g.u)
        local = g.R.T @ (c - g.p)
        g.section = local[:2]

    def _set_pose(self, r: int, p: FloatArray, R: FloatArray, polar: bool = True) -> None:
        g = self._rings[r]
        # One Newton-Schulz polar step keeps R orthonormal to rounding: without it the error of
        # the held ring's R (R Rᵀ ≠ I) enters the free ring's pose at every tick and compounds
        # at every change of roles. (polar=False: the caller's kernel did it.)
        if polar:
            R = 0.5 * R @ (3.0 * np.eye(3) - R.T @ R)
        g.p, g.R = p, R
        if g.pose is not None:
            g.pose.set(p, R)
        g.gap = None
        g.pad_gaps = None
        g.ranges = [None] * self.sensors.n_sensors
        self._update_section(g)

    def _gap(self, r: int) -> float:
        g = self._rings[r]
        if g.gap is None and self._k is not None and g.pose is not None:
            v = self._k.ring_gap(g.tube, g.pose)
            if v is not None:
                g.gap = v - self.structure.roughness_amplitude
        if g.gap is None:
            pts = g.p[:, None] + self._inner_m * (g.R[:, :2] @ self._circle)  # (3, n)
            d = g.tube.signed_distance(pts.T, bark=False)
            j = int(np.argmin(d))
            n = d.shape[0]
            fm, f0, fp = float(d[j - 1]), float(d[j]), float(d[(j + 1) % n])
            den = fm - 2.0 * f0 + fp  # parabola through the minimum and its neighbours
            gap = f0 - (fp - fm) ** 2 / (8.0 * den) if den > 0.0 else f0
            # bark: its bound, not sampled (72 points do not resolve 8–60 mm ridges anyway)
            g.gap = gap - self.structure.roughness_amplitude
        return g.gap

    def _pad_gaps(self, r: int) -> tuple[float, ...]:
        """Distance from each pad's rest position (ring inner edge) to the surface along the
        pad (m; NaN: the pad misses the structure)."""
        g = self._rings[r]
        if g.pad_gaps is None and self._k is not None and g.pose is not None:
            g.pad_gaps = self._k.pad_gaps(g.tube, g.pose)
        if g.pad_gaps is None:
            e = self._pad_dirs @ g.R.T  # (3 pads, 3)
            q = g.p + self._inner_m * e
            g.pad_gaps = tuple(g.tube.ray_hit(q, -e).tolist())
        return g.pad_gaps

    def block_pads(self, r: int, blocked: bool) -> None:
        """Fault injection: ring ``r``'s pads stop reaching the surface — from the next time its
        clamp is not holding (a clamp that holds keeps holding until it opens)."""
        self._pads_blocked[r] = blocked
        if self._fast is not None:
            st = self._fast
            st.I[st.i["BLOCKED"] + r] = int(blocked)
            st.lib.pg_plant_refresh(st.D_addr, st.I_addr)

    def _contacts(self, r: int) -> tuple[bool, ...]:
        c = self.clamps[r]
        if c.travel_us == 0:
            return (False,) * len(self._pad_dirs)
        if self._pads_blocked[r] and self._block_armed[r]:
            return (False,) * len(self._pad_dirs)
        gaps = self._pad_gaps(r)
        # asked several times a tick: cached while the clamp and the pad gaps stay the same
        hit = self._contact_cache[r]
        if hit is not None and hit[0] == c.travel_us and hit[1] is gaps:
            return hit[2]
        out = c.contacts(gaps)
        self._contact_cache[r] = (c.travel_us, gaps, out)
        return out

    def _holding(self, r: int) -> bool:
        return all(self._contacts(r))

    def _range(self, r: int, k: int) -> float:
        g = self._rings[r]
        v = g.ranges[k]
        if v is None and self._k is not None and g.pose is not None:
            cfg = self.sensors.config
            bark = self.structure.roughness_amplitude > 0.0
            v = self._k.sensor_range(g.tube, g.pose, k, cfg.model == "beam_axis",
                                     1 if bark else 2, bark or cfg.interior_always)
        if v is None:
            v = self.sensors.true_range(g.tube, g.p, g.R, k)
        g.ranges[k] = v
        return v

    # ---- stepping ---------------------------------------------------------------------------
    def step(self, dt_s: float, leg_setpoints_m: ArrayLike | None = None,
             clamp_release: Sequence[bool] = (False, False),
             legs_enabled: bool = True) -> PlantOutputs:
        """Advance ``dt_s`` seconds (rounded to whole µs) with these commands (SI units)."""
        return self.step_us(int(round(dt_s * 1e6)), leg_setpoints_m, clamp_release, legs_enabled)

    def step_inputs(self, inputs: PlantInputs, dt_us: int | None = None) -> PlantOutputs:
        dt = dt_us if dt_us is not None else 20_000
        return self.step_us(dt, inputs.leg_setpoints_m, inputs.clamp_release,
                            inputs.legs_enabled)

    def step_us(self, dt_us: int, leg_setpoints_m: ArrayLike | None = None,
                clamp_release: Sequence[bool] = (False, False),
                legs_enabled: bool = True, defer_invariants: bool = False) -> PlantOutputs:
        """One period. ``defer_invariants``: this tick's invariant check is left to
        :meth:`check_invariants_now` (the lock-step runner calls it while the nodes compute);
        it runs at the latest when the next step starts, so every tick is checked on its own
        state, and the outputs then carry no ``new_violations``."""
        if dt_us <= 0:
            raise ValueError(f"dt must be positive, got {dt_us} µs")
        self.check_invariants_now()
        sp = None if leg_setpoints_m is None else np.asarray(leg_setpoints_m,
                                                             dtype=np.float64).reshape(6)
        if self._fast is not None:
            return self._step_fast(self._fast, dt_us, sp, clamp_release, legs_enabled,
                                   defer_invariants)
        t0, t1 = self.t_us, self.t_us + dt_us
        self._kin_error = ""
        self._legs_enabled = bool(legs_enabled)
        if not self.fallen:
            for r in range(2):
                if self._pads_blocked[r] and not self._block_armed[r] and (
                        bool(clamp_release[r]) or not self._holding(r)):
                    self._block_armed[r] = True
                elif not self._pads_blocked[r]:
                    self._block_armed[r] = False
                self.clamps[r].step(dt_us, bool(clamp_release[r]))
            hold = (self._holding(RING_A), self._holding(RING_B))
            if not (hold[0] or hold[1]):
                self.fallen = True
                self.legs.setpoint_m = sp
                log.error("t = %.3f s: no ring holds: the robot falls", t1 * 1e-6)
            else:
                before = self.legs.position_m.copy()
                moved = self.legs.step(t1, dt_us, sp, legs_enabled, blocked=hold[0] and hold[1])
                if moved:
                    self._place_free(RING_A if hold[0] else RING_B, before)
        else:
            self.legs.setpoint_m = sp
        self.t_us, self.tick = t1, self.tick + 1
        events = self._fire(t0, t1)
        self._last_events = events
        new: tuple[Violation, ...] = ()
        if self.config.check_invariants:
            self._invariants_due = True
            if not defer_invariants:
                new = self.check_invariants_now()
        return self.outputs(events, new)

    def check_invariants_now(self) -> tuple[Violation, ...]:
        """Run the invariant check of the current tick if it is still due (see
        :meth:`step_us`); returns the episodes that start at this tick."""
        if not self._invariants_due:
            return ()
        self._invariants_due = False
        st = self._fast
        if st is not None:
            # the common tick: the quick test of InvariantMonitor.update in C, the rest of
            # that method here (the extremes, the end of every open episode)
            mon = self.monitor
            if st.lib.pg_plant_all_hold(st.D_addr, st.I_addr, st.inv_lo, st.inv_hi,
                                        mon.deadband_m):
                mon.ticks += 1
                o = st.d["GAP"]
                gaps = st.D[o:o + 2].tolist()
                ce = self.centring_errors()
                for r in (0, 1):
                    if math.isfinite(ce[r]):
                        mon.max_centring_error_m[r] = max(mon.max_centring_error_m[r], ce[r])
                    mon.min_gap_m[r] = min(mon.min_gap_m[r], gaps[r])
                mon.close_all()
                return ()
        return tuple(self.monitor.update(self.tick_state()))

    def _place_free(self, base: int, lengths_before: FloatArray) -> None:
        free = 1 - base
        gb, gf = self._rings[base], self._rings[free]
        if self._k is not None and self._k_solvers is not None and gb.pose is not None \
                and gf.pose is not None:
            self._place_free_native(base, lengths_before)
            return
        p_rel = gb.R.T @ (gf.p - gb.p)
        R_rel = gb.R.T @ gf.R
        # Seed with a constant-velocity prediction from the previous tick's move (when the same
        # ring was free and moved then): Newton then usually converges in one step.
        p_seed, R_seed = p_rel, R_rel
        prev = self._last_rel
        solver = self._solvers[base]
        if prev is not None and prev[0] == base and prev[1] == self.tick - 1 \
                and prev[2] is not None and prev[3] is not None:
            p_seed = 2.0 * p_rel - prev[2]
            R_seed = (R_rel @ prev[3].T) @ R_rel
        if prev is None or prev[0] != base or self._moved_by_hand:
            solver.reset()
            self._moved_by_hand = False
        sol = solver.solve(self.legs.position_m, p_seed, R_seed)
        self.fk_iterations += sol.iterations
        self._last_rel = (base, self.tick, p_rel, R_rel)
        if not sol.ok:
            self._kin_error = sol.reason
            log.debug("t = %.3f s: forward kinematics failed (%s): leg step undone",
                      self.t_us * 1e-6, sol.reason)
            self.legs.restore(lengths_before)
            return
        self._set_pose(free, gb.p + gb.R @ sol.p, gb.R @ sol.R)

    def _place_free_native(self, base: int, lengths_before: FloatArray) -> None:
        """:meth:`_place_free` in the compiled kernel (same seed, solver and polar step)."""
        assert self._k is not None and self._k_solvers is not None
        free = 1 - base
        gb, gf = self._rings[base], self._rings[free]
        assert gb.pose is not None and gf.pose is not None
        prev = self._last_rel
        solver = self._solvers[base]
        use_prev = prev is not None and prev[0] == base and prev[1] == self.tick - 1
        if prev is None or prev[0] != base or self._moved_by_hand:
            solver.reset()
            self._moved_by_hand = False
        status, it, res, det = self._k.place_free(
            self._k_solvers[base], gb.pose, gf.pose, use_prev, self.legs.position_m,
            solver.rho, solver.tol_m, solver.max_iter, solver.max_step_m, solver.max_step_cos,
            solver._last_det_sign)
        solver._last_det_sign = det
        self.fk_iterations += it
        self._last_rel = (base, self.tick, None, None)  # the relative pose: in the kernels
        if status != 0:
            reason = plant_native.FK_REASONS[status]
            if status == 2:
                reason = f"no convergence (residual {res:.3g} m)"
            self._kin_error = reason
            log.debug("t = %.3f s: forward kinematics failed (%s): leg step undone",
                      self.t_us * 1e-6, reason)
            self.legs.restore(lengths_before)
            return
        p, R = self._k.free_pose
        self._set_pose(free, p, R, polar=False)

    def _fire(self, t0: int, t1: int) -> tuple[SensorEvent, ...]:
        out = []
        for r in range(2):
            for k, tf in self.schedules[r].fired(t0, t1):
                true = self._range(r, k)
                v, echo = self.sensors.measure(true, self.rng)
                vu = int(round(v * 1e6)) if echo else 0
                self._us_m[r][k] = v
                self._us_echo[r][k] = echo
                self._us_t[r][k] = tf
                out.append(SensorEvent(r, k, tf, vu, echo, true))
        if out:
            # the latest readings as tuples (rebuilt for the rings that fired only)
            um, echo_t, t_t = list(self._us_um), list(self._us_echo_t), list(self._us_t_t)
            for r in {e.ring for e in out}:
                um[r] = tuple([int(round(v * 1e6)) if e else 0
                               for v, e in zip(self._us_m[r], self._us_echo[r], strict=True)])
                echo_t[r] = tuple(self._us_echo[r])
                t_t[r] = tuple(self._us_t[r])
            self._us_um = (um[0], um[1])
            self._us_echo_t = (echo_t[0], echo_t[1])
            self._us_t_t = (t_t[0], t_t[1])
        return tuple(out)

    # ---- outputs and truth ------------------------------------------------------------------
    def holding(self) -> tuple[bool, bool]:
        st = self._fast
        if st is not None:
            c = st.i["CONTACT"]
            return bool(st.I[c] == 7), bool(st.I[c + 1] == 7)
        return self._holding(RING_A), self._holding(RING_B)

    def outputs(self, events: tuple[SensorEvent, ...] | None = None,
                new_violations: tuple[Violation, ...] = ()) -> PlantOutputs:
        if self._fast is not None:
            if events is None:
                if self._last_events is None:
                    self._last_events = self._fast_events(self._fast, self._last_n_ev)
                events = self._last_events
            return self._fast_outputs(self._fast, events, new_violations)
        ev = self._last_events if events is None else events
        pads = (Clamp.contact_mask(self._contacts(0)), Clamp.contact_mask(self._contacts(1)))
        us_um = self._us_um
        rings = {e.ring for e in ev}
        return PlantOutputs(
            tick=self.tick, t_us=self.t_us, leg_pos_10um=self.legs.reported_10um,
            leg_end_stop=self.legs.end_stop_mask, leg_drive_fault=self.legs.drive_fault_mask,
            pad_contact=(pads[0], pads[1]),
            closed_switch=(self.clamps[0].closed_switch, self.clamps[1].closed_switch),
            open_switch=(self.clamps[0].open_switch, self.clamps[1].open_switch),
            us_um=(us_um[0], us_um[1]),
            us_echo=self._us_echo_t, us_time_us=self._us_t_t,
            us_updated=(0 in rings, 1 in rings),
            events=ev, new_violations=new_violations, fallen=self.fallen,
        )

    def tick_state(self) -> TickState:
        hold = self.holding()
        return TickState(
            t_us=self.t_us, holding=hold, leg_lengths_m=self.legs.position_m,
            leg_setpoints_m=self.legs.setpoint_m, legs_enabled=self._legs_enabled,
            ring_gap_m=self._gaps(),
            centring_error_m=self.centring_errors(), fallen=self.fallen,
            kinematics_error=self._kin_error,
        )

    def _gaps(self) -> tuple[float, float]:
        st = self._fast
        if st is not None:
            g = st.d["GAP"]
            return float(st.D[g]), float(st.D[g + 1])
        return self._gap(0), self._gap(1)

    def centring_errors(self) -> tuple[float, float]:
        """True centring error of each ring (m), from the local models."""
        st = self._fast
        if st is not None:
            sec = st.D[st.d["SEC"]:st.d["SEC"] + 4].tolist()
            return math.hypot(sec[0], sec[1]), math.hypot(sec[2], sec[3])
        a, b = self._rings
        return (math.hypot(float(a.section[0]), float(a.section[1])),
                math.hypot(float(b.section[0]), float(b.section[1])))

    def truth(self) -> PlantTruth:
        self._fast_pull()
        a, b = self._rings
        return PlantTruth(
            tick=self.tick, t_us=self.t_us, p=np.stack([a.p, b.p]), R=np.stack([a.R, b.R]),
            holding=self.holding(),
            clamp_fraction=(self.clamps[0].fraction, self.clamps[1].fraction),
            leg_lengths_m=self.legs.position_m.copy(),
            s_m=(a.tube.s0 + a.u, b.tube.s0 + b.u),
            section_m=np.stack([a.section, b.section]), centring_error_m=self.centring_errors(),
            gap_m=self._gaps(), fallen=self.fallen,
        )

    def record(self) -> tuple[list[float], list[float], list[float], tuple[float, float],
                              tuple[float, float]]:
        """What a run's plots record every few ticks, as Python floats (m): the leg lengths,
        both ring centres, the clamps' closed fractions and the true centring errors (the
        values of :meth:`truth`, without building all of it)."""
        st = self._fast
        if st is not None:
            o = st.d["POSE"]
            pose = st.D[o:o + 24].tolist()
            p_a, p_b = pose[0:3], pose[12:15]
        else:
            p_a, p_b = self._rings[0].p.tolist(), self._rings[1].p.tolist()
        return (self.legs.position_m.tolist(), p_a, p_b,
                (self.clamps[0].fraction, self.clamps[1].fraction), self.centring_errors())

    def ring_s(self, r: int) -> float:
        """Centre-line parameter of ring ``r``'s section (``truth().s_m[r]``, without the rest
        of the truth)."""
        g = self._rings[r]
        st = self._fast
        if st is not None:
            return g.tube.s0 + float(st.D[st.d["U"] + r])
        return g.tube.s0 + g.u

    def exact_section(self, r: int) -> tuple[FloatArray, float]:
        """The structure's centre in ring ``r``'s plane from the exact centre line (not the
        local model): ring coordinates ``(x, y)`` (m) and the centre-line parameter."""
        self._fast_pull()
        g = self._rings[r]
        local, s = self.structure.cross_section(g.p, g.R, g.tube.s0 + g.u)
        return local[:2], float(s)

    def pose(self, r: int) -> tuple[FloatArray, FloatArray]:
        """World pose ``(p, R)`` of ring ``r`` (copies)."""
        self._fast_pull()
        g = self._rings[r]
        return g.p.copy(), g.R.copy()

    def relative_pose(self) -> tuple[FloatArray, FloatArray]:
        """The firmware's pose convention: B in A while A holds, else A in B."""
        t = self.truth()
        return t.b_in_a if t.holding[0] or not t.holding[1] else t.a_in_b

    def set_ring_pose(self, r: int, p: ArrayLike, R: ArrayLike) -> None:
        """Put ring ``r`` somewhere else (tests and fault injection; the legs are not changed,
        so the poses need not agree with them)."""
        self._fast_pull()
        g = self._rings[r]
        p_arr, R_arr = np.array(p, dtype=np.float64), np.array(R, dtype=np.float64)
        _, s = self.structure.cross_section(p_arr, R_arr, g.tube.s0 + g.u)
        g.tube, g.u = self.structure.local_tube(float(s)), 0.0  # exact anchor after a jump
        self._set_pose(r, p_arr, R_arr)
        self._moved_by_hand = True
        self._last_rel = None
        st = self._fast
        if st is not None:
            self._fast_push_ring(st, r)
            st.I[st.i["MOVED_BY_HAND"]] = 1
            st.I[st.i["HAVE_LAST"]] = 0
            st.lib.pg_plant_refresh(st.D_addr, st.I_addr)


class _Addr:
    """An address where a kernel expects a :class:`PoseBuffer` (a pose inside the compiled
    step's state)."""

    def __init__(self, addr: int) -> None:
        self.addr = addr


def u_vec(tube: LocalTube, u: float) -> FloatArray:
    """``C(u) − c0`` of a local model."""
    return tube.t0 * u + tube.k0 * (0.5 * u * u)
