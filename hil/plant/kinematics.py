"""Per-tick forward kinematics of the plant: the free ring goes where its legs put it.

The equations are those of :mod:`hil.reference.fk` (compact 6-DOF Newton–Raphson on
``|p + R b_i − a_i| − L_i``, homogenised Jacobian rows ``[u_i, (R b_i × u_i)/ρ]``, update
``p ← p + δp``, ``R ← exp([δθ]×) R``), specialised to ONE pose seeded with the previous tick's:
the reference's batch machinery and assembly test cost ~1.3 ms per call on this machine, far over
a 20 ms tick's share at a real-time factor of 100. :func:`hil.reference.fk.fk` stays available
(``PlantConfig.fk_solver = "reference"``) and the tests check both agree to 1e-12 m.

Assembly: the legs move at most 25 mm/s, so from one tick to the next the pose moves < 1 mm and
Newton converges in 1–2 steps to the configuration the robot reaches continuously; as in the
reference, a change of ``sign(det J)`` between seed and solution (crossing a singularity) and a
pose more than ``max_step_m``/``max_step_deg`` from the seed are reported as failures.
"""

# ruff: noqa: N803, N806

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ringclimb.hil.plant.native import FK_REASONS, FKKernel, Native
from ringclimb.hil.reference.fk import FKConfig, fk
from ringclimb.hil.robot import Robot

FloatArray = NDArray[np.float64]

# Levi-Civita symbol: einsum("ijk,nj,nk->ni", _EPS, a, b) = a × b row by row.
_EPS = np.zeros((3, 3, 3))
_EPS[0, 1, 2] = _EPS[1, 2, 0] = _EPS[2, 0, 1] = 1.0
_EPS[0, 2, 1] = _EPS[2, 1, 0] = _EPS[1, 0, 2] = -1.0


@dataclass(frozen=True)
class FKSolution:
    p: FloatArray  # (3,)
    R: FloatArray  # (3, 3)
    iterations: int
    residual_m: float
    ok: bool  # converged, same assembly, within the step bounds
    reason: str = ""


def swapped(robot: Robot) -> Robot:
    """The robot seen from ring B: joint sets swapped, so ``ik``/``fk`` of this robot take the
    pose of A in B (the IK is symmetric under the swap: leg ``i`` keeps its index)."""
    return dataclasses.replace(robot, alpha_deg=robot.beta_deg, beta_deg=robot.alpha_deg)


def _rodrigues(wx: float, wy: float, wz: float) -> FloatArray:
    a2 = wx * wx + wy * wy + wz * wz
    if a2 < 1e-8:
        c1 = 1.0 - a2 / 6.0 + a2 * a2 / 120.0
        c2 = 0.5 - a2 / 24.0 + a2 * a2 / 720.0
    else:
        a = math.sqrt(a2)
        c1 = math.sin(a) / a
        c2 = (1.0 - math.cos(a)) / a2
    return np.array([
        [1.0 - c2 * (wy * wy + wz * wz), -c1 * wz + c2 * wx * wy, c1 * wy + c2 * wx * wz],
        [c1 * wz + c2 * wx * wy, 1.0 - c2 * (wx * wx + wz * wz), -c1 * wx + c2 * wy * wz],
        [-c1 * wy + c2 * wx * wz, c1 * wx + c2 * wy * wz, 1.0 - c2 * (wx * wx + wy * wy)],
    ])


class PoseSolver:
    """FK of the moving ring relative to the fixed ring (``base`` joints in the fixed ring's
    frame, ``moving`` joints in the moving ring's frame, both ``(6, 3)`` metres)."""

    def __init__(self, robot: Robot, *, use_reference: bool = False, tol_m: float = 1e-9,
                 max_iter: int = 12, max_step_m: float = 0.02, max_step_deg: float = 5.0,
                 native: Native | None = None) -> None:
        self.robot = robot
        self.base = robot.a_m
        self.moving = robot.b_m
        self.rho = robot.joint_radius_m
        self._eps = _EPS / self.rho
        self.use_reference = use_reference
        self.tol_m = tol_m
        self.max_iter = max_iter
        self.max_step_m = max_step_m
        self.max_step_cos = math.cos(math.radians(max_step_deg))
        # sign of det J where the last solve ended; 0 = unknown (computed at the seed). The plant
        # calls reset() when the seed does not come from this solver's previous solution.
        self._last_det_sign = 0.0
        # the same Newton in C (hil.plant.native), unless the reference solver is asked for
        self._fk = None if native is None or use_reference else FKKernel(native, self.base,
                                                                         self.moving)

    def reset(self) -> None:
        """Forget the previous solution (a new seed: the determinant sign is taken there)."""
        self._last_det_sign = 0.0

    def lengths(self, p: FloatArray, R: FloatArray) -> FloatArray:
        v = self.moving @ R.T + (p - self.base)
        return np.sqrt(np.einsum("ij,ij->i", v, v))

    def solve(self, L: FloatArray, p0: FloatArray, R0: FloatArray) -> FKSolution:
        if self.use_reference:
            return self._solve_reference(L, p0, R0)
        if self._fk is not None:
            return self._solve_native(L, p0, R0)
        p, R = p0.copy(), R0.copy()
        J = np.empty((6, 6))
        det0 = self._last_det_sign  # sign of det J at the previous solution (the seed's side)
        it = 0
        res = math.inf
        while True:
            rb = self.moving @ R.T
            v = rb + (p - self.base)
            lens = np.sqrt(np.einsum("ij,ij->i", v, v))
            f = lens - L
            res = max(map(abs, f.tolist()))
            if res < self.tol_m or it == self.max_iter or not math.isfinite(res):
                break
            u = v / lens[:, None]
            J[:, :3] = u
            J[:, 3:] = np.einsum("ijk,nj,nk->ni", self._eps, rb, u)
            if it == 0 and det0 == 0.0:
                det0 = float(np.linalg.det(J))
            try:
                x = np.linalg.solve(J, -f)
            except np.linalg.LinAlgError:
                return FKSolution(p0, R0, it, res, False, "singular Jacobian")
            p = p + x[:3]
            R = _rodrigues(x[3] / self.rho, x[4] / self.rho, x[5] / self.rho) @ R
            it += 1
        if not res < self.tol_m:
            return FKSolution(p0, R0, it, res, False, f"no convergence (residual {res:.3g} m)")
        if it > 0:
            det1 = float(np.linalg.det(J))
            if det0 == 0.0 or math.copysign(1.0, det0) != math.copysign(1.0, det1):
                self._last_det_sign = 0.0
                return FKSolution(p0, R0, it, res, False, "crossed a singularity (sign of det J)")
            self._last_det_sign = math.copysign(1.0, det1)
        dp = p - p0
        if float(dp @ dp) > self.max_step_m * self.max_step_m:
            return FKSolution(p0, R0, it, res, False, "moved too far in one step")
        if 0.5 * (float(np.vdot(R, R0)) - 1.0) < self.max_step_cos:  # vdot = trace(R R0ᵀ)
            return FKSolution(p0, R0, it, res, False, "turned too far in one step")
        return FKSolution(p, R, it, res, True)

    def _solve_native(self, L: FloatArray, p0: FloatArray, R0: FloatArray) -> FKSolution:
        assert self._fk is not None
        status, p, R, it, res, det = self._fk.solve(L, p0, R0, self.rho, self.tol_m,
                                                    self.max_iter, self.max_step_m,
                                                    self.max_step_cos, self._last_det_sign)
        self._last_det_sign = det
        if status == 0:
            return FKSolution(p, R, it, res, True)
        reason = FK_REASONS[status]
        if status == 2:
            reason = f"no convergence (residual {res:.3g} m)"
        return FKSolution(p0, R0, it, res, False, reason)

    def _solve_reference(self, L: FloatArray, p0: FloatArray, R0: FloatArray) -> FKSolution:
        cfg = FKConfig(max_iter=self.max_iter, tol_m=self.tol_m, max_distance_m=self.max_step_m,
                       max_angle_deg=math.degrees(math.acos(self.max_step_cos)))
        r = fk(self.robot, L, p0, R0, cfg)
        if not bool(r.ok):
            why = "no convergence" if not bool(r.converged) else "not the seed's assembly"
            return FKSolution(p0, R0, int(r.iterations), float(r.residual), False, why)
        return FKSolution(np.asarray(r.p), np.asarray(r.R), int(r.iterations),
                          float(r.residual), True)
