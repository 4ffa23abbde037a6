# Matrix names (R, J, L, ...) follow the maths and the firmware, hence:
# ruff: noqa: N803, N806
"""Forward kinematics of the 6-6 platform by Newton–Raphson in the compact 6-DOF form.

Unknowns: the pose ``(p, R)`` of ring B in ring A. Residual ``f_i(p, R) = |p + R b_i − a_i| − L_i``.
With the multiplicative update ``p ← p + δp``, ``R ← exp([δθ]×) R`` (``δθ`` in A's frame) the
exact first-order change of leg ``i`` is ``δl_i = u_i·δp + ((R b_i) × u_i)·δθ``, i.e. the rows of
the homogenised Jacobian of :func:`hil.reference.ik.jacobian` with the angular columns scaled by
the joint radius ``ρ``. Each Newton step solves ``J · [δp; ρ δθ] = −f``.

Iterations are counted as the number of updates applied (a seed that already meets the tolerance
takes 0). Convergence: ``max_i |f_i| < tol`` (default 1e-9 m) within ``max_iter`` (default 20)
updates.

Same-assembly test (:func:`same_assembly`): a solution is accepted as the configuration the robot
reaches continuously from the seed only if (1) it is within ``max_distance_m`` (10 cm) and
``max_angle_deg`` (20°) of the seed and (2) ``sign(det J)`` is the same at the seed and at the
solution (a change of sign means the solution lies beyond a singularity surface, where the platform
cannot go without passing through a singular configuration). Both are necessary conditions, not a
proof: two assembly modes closer than the bounds with the same determinant sign would pass.
Away from singularities the other assembly modes are far from the workspace (the mirror image
through ring A's plane, same legs and opposite determinant, is ≥ 2 × 0.32 m away), and the plant
seeds with the previous pose, a control step away (legs move ≤ 25 mm/s), far inside the bounds.
Near a singularity two modes approach each other and merge on it, so no distance bound separates
them: there the determinant sign does. The tests construct such a case at the torsional
singularity (yaw ≈ 90°): Newton converges to the partner solution 2.4 cm and 3° from the seed,
on the other side of det J = 0, and the result is flagged.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.reference.ik import jacobian, leg_units
from ringclimb.hil.reference.rotation import (
    random_small_rotations,
    random_unit_vectors,
    rotation_angle_deg,
    rotvec_to_matrix,
)
from ringclimb.hil.robot import Robot

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

log = logging.getLogger(__name__)

# A Newton iterate further than this from ring A's centre has diverged (m).
_DIVERGED_M = 10.0


@dataclass(frozen=True)
class FKConfig:
    """Solver settings."""

    max_iter: int = 20
    tol_m: float = 1e-9  # on max_i |l_i(p, R) − L_i|
    max_distance_m: float = 0.10  # same-assembly bound on |p − p_seed|
    max_angle_deg: float = 20.0  # same-assembly bound on the angle of R R_seedᵀ


DEFAULT_FK_CONFIG = FKConfig()


@dataclass(frozen=True)
class FKResult:
    """Result of one or a batch of solves (leading shape ``S``; ``()`` for :func:`fk`)."""

    p: FloatArray  # S + (3,)
    R: FloatArray  # S + (3, 3)
    iterations: NDArray[np.int64]  # S, updates applied
    converged: BoolArray  # S, max |residual| < tol within max_iter
    residual: FloatArray  # S, max_i |l_i − L_i| (m) at the returned pose
    same_assembly: BoolArray  # S, see same_assembly()

    @property
    def ok(self) -> BoolArray:
        """Converged and in the seed's assembly."""
        return self.converged & self.same_assembly


def det_sign(robot: Robot, p: ArrayLike, R: ArrayLike) -> FloatArray:
    """``sign(det J)`` of the homogenised Jacobian (−1, 0 or +1), shape ``(...)``."""
    return np.sign(np.linalg.det(jacobian(robot, p, R)))


def same_assembly(
    robot: Robot,
    p_seed: ArrayLike,
    R_seed: ArrayLike,
    p: ArrayLike,
    R: ArrayLike,
    config: FKConfig = DEFAULT_FK_CONFIG,
) -> BoolArray:
    """Whether ``(p, R)`` is plausibly reached continuously from the seed (module docstring)."""
    p_seed = np.asarray(p_seed, dtype=np.float64)
    R_seed = np.asarray(R_seed, dtype=np.float64)
    p = np.asarray(p, dtype=np.float64)
    R = np.asarray(R, dtype=np.float64)
    near = np.linalg.norm(p - p_seed, axis=-1) <= config.max_distance_m
    rel = R @ np.swapaxes(R_seed, -1, -2)
    near &= rotation_angle_deg(rel) <= config.max_angle_deg
    s0 = det_sign(robot, p_seed, R_seed)
    s1 = det_sign(robot, p, R)
    return near & (s0 == s1) & (s0 != 0)


def _newton_step(J: FloatArray, f: FloatArray) -> FloatArray:
    """Solve ``J x = −f`` for a stack; a (numerically) singular ``J`` gets its minimum-norm
    least-squares step through the SVD instead of failing the whole batch."""
    try:
        return np.linalg.solve(J, -f[..., None])[..., 0]
    except np.linalg.LinAlgError:
        U, s, Vt = np.linalg.svd(J)
        keep = s > 1e-12 * s[..., :1]
        inv = np.where(keep, 1.0 / np.where(keep, s, 1.0), 0.0)
        return -np.einsum("...ji,...j,...kj,...k->...i", Vt, inv, U, f)


def fk_batch(
    robot: Robot,
    lengths: ArrayLike,
    p_seed: ArrayLike,
    R_seed: ArrayLike,
    config: FKConfig = DEFAULT_FK_CONFIG,
) -> FKResult:
    """Vectorised FK of ``N`` cases: lengths ``(N, 6)`` m, seeds ``(N, 3)`` and ``(N, 3, 3)``.

    Every case runs its own Newton iteration; finished cases are frozen (their pose is not updated
    any more), so results do not depend on the batch they are solved in.
    """
    L = np.atleast_2d(np.asarray(lengths, dtype=np.float64))
    p = np.array(np.broadcast_to(p_seed, L.shape[:-1] + (3,)), dtype=np.float64)
    R = np.array(np.broadcast_to(R_seed, L.shape[:-1] + (3, 3)), dtype=np.float64)
    p0, R0 = p.copy(), R.copy()
    n = L.shape[0]
    rho = robot.joint_radius_m
    iterations = np.zeros(n, dtype=np.int64)
    converged = np.zeros(n, dtype=bool)
    failed = np.zeros(n, dtype=bool)
    residual = np.full(n, np.inf)
    active = np.arange(n)
    for it in range(config.max_iter + 1):
        lens, _ = leg_units(robot, p[active], R[active])
        f = lens - L[active]
        res = np.max(np.abs(f), axis=-1)
        residual[active] = res
        done = res < config.tol_m
        bad = ~np.isfinite(res) | (np.linalg.norm(p[active], axis=-1) > _DIVERGED_M)
        converged[active[done]] = True
        failed[active[bad & ~done]] = True
        keep = ~done & ~bad
        active, f = active[keep], f[keep]
        if active.size == 0 or it == config.max_iter:
            break
        J = jacobian(robot, p[active], R[active])
        x = _newton_step(J, f)
        p[active] += x[:, :3]
        R[active] = rotvec_to_matrix(x[:, 3:] / rho) @ R[active]
        iterations[active] += 1
    if failed.any():
        log.debug("fk_batch: %d of %d cases diverged", int(failed.sum()), n)
    same = same_assembly(robot, p0, R0, p, R, config) & converged
    return FKResult(
        p=p, R=R, iterations=iterations, converged=converged, residual=residual,
        same_assembly=same,
    )


def fk(
    robot: Robot,
    lengths: ArrayLike,
    p_seed: ArrayLike,
    R_seed: ArrayLike,
    config: FKConfig = DEFAULT_FK_CONFIG,
) -> FKResult:
    """FK of one case: lengths ``(6,)`` m, seed ``p (3,)``, ``R (3, 3)``; fields are scalars."""
    L = np.asarray(lengths, dtype=np.float64)
    if L.shape != (6,):
        raise ValueError(f"lengths must have shape (6,), got {L.shape}")
    r = fk_batch(robot, L[None], np.asarray(p_seed)[None], np.asarray(R_seed)[None], config)
    return FKResult(
        p=r.p[0], R=r.R[0], iterations=r.iterations[0], converged=r.converged[0],
        residual=r.residual[0], same_assembly=r.same_assembly[0],
    )


def perturb_poses(
    rng: np.random.Generator, p: ArrayLike, R: ArrayLike, distance_m: float, angle_deg: float
) -> tuple[FloatArray, FloatArray]:
    """Each pose moved by exactly ``distance_m`` in a random direction and rotated by exactly
    ``angle_deg`` about a random axis (left-multiplied): FK seeds at a known distance."""
    p = np.asarray(p, dtype=np.float64)
    R = np.asarray(R, dtype=np.float64)
    n = p.shape[0]
    return (
        p + distance_m * random_unit_vectors(rng, n),
        random_small_rotations(rng, n, angle_deg) @ R,
    )


def joint_positions_b(robot: Robot, p: ArrayLike, R: ArrayLike) -> FloatArray:
    """Ring-B joint centres in A's frame, ``p + R b_i``, shape ``(..., 6, 3)`` (m)."""
    p = np.asarray(p, dtype=np.float64)
    R = np.asarray(R, dtype=np.float64)
    return p[..., None, :] + np.einsum("...jk,ik->...ij", R, robot.b_m)
