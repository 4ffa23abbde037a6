# Matrix names (R, J, L, ...) follow the maths and the firmware, hence:
# ruff: noqa: N803, N806
"""The paper's multibody formulation (§3.2–3.3): 13 bodies, Euler parameters, 91 constraints.

Bodies (0-based index ``k``; the paper's body ``k + 1``), each with coordinates
``q_k = [r_k (3), e0, e1, e2, e3]`` (position of the body frame's origin in ring A's frame and the
Euler parameters of its orientation), so ``q`` has 13 × 7 = 91 entries:

* ``k = 0``: ring B (the paper's final effector). Frame = ring B's frame: ``r_0 = p``,
  ``A(e_0) = R``.
* ``k = 1 + 2i``: the cylinder of leg ``i``, attached to ring A by a universal joint. Body frame:
  origin at the universal joint's centre ``a_i``; ``z'`` along the leg (from A toward B);
  ``x'`` is the universal joint's cross-pin axis fixed in the cylinder; ``y' = z' × x'``.
* ``k = 2 + 2i``: the rod of leg ``i``, attached to ring B by a spherical joint. Body frame: origin
  at the spherical joint's centre (``p + R b_i``), axes parallel to the cylinder's.

Ring A is ground (its frame is the reference frame). The universal joint's ground axis ``h_i`` is
the tangent to ring A at ``a_i``, ``h_i = (−sin α_i, cos α_i, 0)``: the joint is singular only when
the leg lies along ``h_i``, i.e. horizontal, far outside the 40° joint-angle limit.

Constraints ``φ(q) = [φ^K (72); φ^D (6); φ^P (13)] = 0`` (91 equations), rows in this order:

* ``φ^K``, 12 rows per leg ``i`` (rows ``12 i … 12 i + 11``):

  - universal joint, ring A – cylinder (4): spherical part ``r_c − a_i = 0`` (3) and the cross
    condition ``h_iᵀ (A_c x') = 0`` (1) — the pin fixed in the cylinder stays perpendicular to the
    pin fixed in ring A, which leaves exactly the two rotations of a universal joint and removes the
    cylinder's spin about its own axis;
  - prismatic joint, cylinder – rod (5): axes parallel ``(A_c x')ᵀ(A_r z') = 0``,
    ``(A_c y')ᵀ(A_r z') = 0`` (2); no relative rotation about the axis ``(A_c x')ᵀ(A_r y') = 0``
    (1); the rod's origin on the cylinder's axis ``(A_c x')ᵀ d = 0``, ``(A_c y')ᵀ d = 0`` with
    ``d = r_r − r_c`` (2);
  - spherical joint, rod – ring B (3): ``r_r − r_0 − A_0 b_i = 0``.

* ``φ^D`` (row ``72 + i``): the distance between the joint centres along the leg equals the
  commanded length, ``(A_c z')ᵀ d − L_i = 0``.
* ``φ^P`` (row ``78 + k``): ``e_kᵀ e_k − 1 = 0``.

Counts: each leg is U-P-S with 2 + 1 + 3 = 6 joint freedoms; the 12 moving bodies of the legs and
ring B have 13 × 6 = 78 freedoms; the joints remove 6 × (4 + 5 + 3) = 72, leaving the platform's 6,
which the 6 drivers remove: 78 = 72 + 6, and with the 13 normalisations 91 equations in 91
unknowns. There is no idle freedom: a leg built from S-P-S joints (or one body between a universal
and a spherical joint with an extra revolute) would spin about its own axis, making φ_q rank
deficient everywhere; here the universal joint's cross condition stops the cylinder's spin and the
prismatic joint's third condition stops the rod's spin relative to the cylinder. φ_q is therefore
square and, away from singular configurations of the platform, of full rank.

``A(e) = (e0² − eᵀe) I + 2 e eᵀ + 2 e0 [e]×`` (:func:`hil.reference.rotation.quat_to_matrix`) is
differentiated exactly: ``∂(A(e) s')/∂e = 2 [(e0 I + [e]×) s', e s'ᵀ − (e0 I + [e]×)[s']×]``
(Haug's ``B`` matrix), so φ_q is analytic. Every function is vectorised over leading axes of ``q``.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.reference.ik import leg_units
from ringclimb.hil.reference.rotation import matrix_to_quat, quat_to_matrix, skew
from ringclimb.hil.robot import Robot

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

log = logging.getLogger(__name__)

N_BODIES = 13
N_COORDS = 7 * N_BODIES  # 91
N_KINEMATIC = 72
N_DRIVING = 6
N_NORMALISATION = N_BODIES
N_CONSTRAINTS = N_KINEMATIC + N_DRIVING + N_NORMALISATION  # 91

ROWS_PER_LEG = 12  # universal 4 + prismatic 5 + spherical 3

# Relative tolerance of the rank test: φ_q is rank deficient when σ_min ≤ RANK_RTOL · σ_max.
# Measured: the evenly spaced layout gives σ_min/σ_max ≤ 1.3e-16 (zero to rounding) at every pose
# sampled; the default robot 0.024–0.026 over the valid workspace, and near its torsional
# singularity (yaw 90°, z 430 mm) 4.7e-3 at 10°, 4.5e-5 at 0.1° and 4.5e-6 at 0.01° from it
# (σ_min/σ_max ≈ 0.078 / cond(J) there). 1e-10 leaves six orders of magnitude above the rounding
# level and flags only configurations singular to within ~1e-9 of the compact J's conditioning
# (cond(J) ≳ 1e9): the rank test is the paper's exact check; distance to singularity is the
# contour check's cond_max guard.
RANK_RTOL = 1e-10

_EX = np.array([1.0, 0.0, 0.0])
_EY = np.array([0.0, 1.0, 0.0])
_EZ = np.array([0.0, 0.0, 1.0])


def cylinder_body(leg: int) -> int:
    """Body index (0-based) of leg ``leg``'s cylinder."""
    return 1 + 2 * leg


def rod_body(leg: int) -> int:
    """Body index (0-based) of leg ``leg``'s rod."""
    return 2 + 2 * leg


def _rs(k: int) -> slice:
    return slice(7 * k, 7 * k + 3)


def _es(k: int) -> slice:
    return slice(7 * k + 3, 7 * k + 7)


def universal_ground_axes(robot: Robot) -> FloatArray:
    """The universal joints' axes fixed in ring A (tangent to the ring at ``a_i``), ``(6, 3)``."""
    a = robot.a_m
    t = np.stack([-a[:, 1], a[:, 0], np.zeros(len(a))], axis=1)
    return t / np.linalg.norm(t, axis=1, keepdims=True)


def euler_jacobian(e: FloatArray, s: FloatArray) -> FloatArray:
    """``∂(A(e) s)/∂e`` for body-fixed ``s`` (``(3,)`` or ``(..., 3)``), shape ``(..., 3, 4)``."""
    e0 = e[..., 0]
    v = e[..., 1:]
    s = np.broadcast_to(s, v.shape)
    col0 = 2.0 * (e0[..., None] * s + np.cross(v, s))
    es = np.einsum("...i,...i->...", v, s)
    blk = 2.0 * (
        es[..., None, None] * np.eye(3)
        + v[..., :, None] * s[..., None, :]
        - s[..., :, None] * v[..., None, :]
        - e0[..., None, None] * skew(s)
    )
    return np.concatenate([col0[..., :, None], blk], axis=-1)


@dataclass(frozen=True)
class _State:
    r: FloatArray  # (..., 13, 3)
    e: FloatArray  # (..., 13, 4)
    A: FloatArray  # (..., 13, 3, 3)


def _state(q: FloatArray) -> _State:
    qq = q.reshape(q.shape[:-1] + (N_BODIES, 7))
    e = qq[..., 3:]
    return _State(r=qq[..., :3], e=e, A=quat_to_matrix(e))


def constraints(robot: Robot, q: ArrayLike, lengths: ArrayLike) -> FloatArray:
    """``φ(q)`` (``(..., 91)``) for commanded leg lengths ``(..., 6)`` (m)."""
    q = np.asarray(q, dtype=np.float64)
    L = np.asarray(lengths, dtype=np.float64)
    st = _state(q)
    a = robot.a_m
    b = robot.b_m
    h = universal_ground_axes(robot)
    rows: list[FloatArray] = []
    drive: list[FloatArray] = []
    rB, AB = st.r[..., 0, :], st.A[..., 0, :, :]
    for i in range(6):
        c, r = cylinder_body(i), rod_body(i)
        rc, Ac = st.r[..., c, :], st.A[..., c, :, :]
        rr, Ar = st.r[..., r, :], st.A[..., r, :, :]
        xc, yc, zc = Ac[..., :, 0], Ac[..., :, 1], Ac[..., :, 2]
        yr, zr = Ar[..., :, 1], Ar[..., :, 2]
        d = rr - rc
        dot = np.einsum
        rows.append(rc - a[i])
        rows.append(dot("i,...i->...", h[i], xc)[..., None])
        rows.append(
            np.stack(
                [
                    dot("...i,...i->...", xc, zr),
                    dot("...i,...i->...", yc, zr),
                    dot("...i,...i->...", xc, yr),
                    dot("...i,...i->...", xc, d),
                    dot("...i,...i->...", yc, d),
                ],
                axis=-1,
            )
        )
        rows.append(rr - rB - AB @ b[i])
        drive.append(dot("...i,...i->...", zc, d) - L[..., i])
    norm = np.einsum("...ki,...ki->...k", st.e, st.e) - 1.0
    shape = q.shape[:-1]
    kin = np.concatenate([np.broadcast_to(x, shape + x.shape[len(shape):]) for x in rows], -1)
    return np.concatenate([kin, np.stack(np.broadcast_arrays(*drive), axis=-1), norm], axis=-1)


def constraint_jacobian(robot: Robot, q: ArrayLike) -> FloatArray:
    """Analytic ``φ_q = ∂φ/∂q`` (``(..., 91, 91)``); independent of the commanded lengths."""
    q = np.asarray(q, dtype=np.float64)
    st = _state(q)
    shape = q.shape[:-1]
    Jq = np.zeros(shape + (N_CONSTRAINTS, N_COORDS))
    b = robot.b_m
    h = universal_ground_axes(robot)
    eye = np.eye(3)
    e0s = st.e[..., 0, :]
    for i in range(6):
        c, r = cylinder_body(i), rod_body(i)
        ec, Ac = st.e[..., c, :], st.A[..., c, :, :]
        er, Ar = st.e[..., r, :], st.A[..., r, :, :]
        xc, yc, zc = Ac[..., :, 0], Ac[..., :, 1], Ac[..., :, 2]
        yr, zr = Ar[..., :, 1], Ar[..., :, 2]
        d = st.r[..., r, :] - st.r[..., c, :]
        Gcx, Gcy, Gcz = (euler_jacobian(ec, s) for s in (_EX, _EY, _EZ))
        Gry, Grz = euler_jacobian(er, _EY), euler_jacobian(er, _EZ)
        row = ROWS_PER_LEG * i
        # universal joint: r_c − a_i (s' = 0, so no Euler-parameter terms)
        Jq[..., row : row + 3, _rs(c)] = eye
        # universal joint: h_iᵀ x_c
        Jq[..., row + 3, _es(c)] = np.einsum("i,...ij->...j", h[i], Gcx)
        # prismatic joint: x_c·z_r, y_c·z_r, x_c·y_r (dot-1), x_c·d, y_c·d (dot-2)
        for k, (ac, Gc, br, Gr) in enumerate(((xc, Gcx, zr, Grz), (yc, Gcy, zr, Grz),
                                              (xc, Gcx, yr, Gry))):
            Jq[..., row + 4 + k, _es(c)] = np.einsum("...i,...ij->...j", br, Gc)
            Jq[..., row + 4 + k, _es(r)] = np.einsum("...i,...ij->...j", ac, Gr)
        for k, (ac, Gc) in enumerate(((xc, Gcx), (yc, Gcy))):
            Jq[..., row + 7 + k, _rs(r)] = ac
            Jq[..., row + 7 + k, _rs(c)] = -ac
            Jq[..., row + 7 + k, _es(c)] = np.einsum("...i,...ij->...j", d, Gc)
        # spherical joint: r_r − r_B − A_B b_i
        Jq[..., row + 9 : row + 12, _rs(r)] = eye
        Jq[..., row + 9 : row + 12, _rs(0)] = -eye
        Jq[..., row + 9 : row + 12, _es(0)] = -euler_jacobian(e0s, b[i])
        # driving: z_c·d − L_i
        drow = N_KINEMATIC + i
        Jq[..., drow, _rs(r)] = zc
        Jq[..., drow, _rs(c)] = -zc
        Jq[..., drow, _es(c)] = np.einsum("...i,...ij->...j", d, Gcz)
    for k in range(N_BODIES):
        Jq[..., N_KINEMATIC + N_DRIVING + k, _es(k)] = 2.0 * st.e[..., k, :]
    return Jq


def q_from_pose(robot: Robot, p: ArrayLike, R: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """The full configuration the IK yields for a pose: ``q`` ``(..., 91)`` and lengths
    ``(..., 6)``; ``φ(q, lengths) = 0`` to rounding.

    Cylinder frames: ``z' = u_i``, ``x' = normalise(h_i × u_i)`` (perpendicular to the ground pin
    and to the leg), ``y' = z' × x'``; rods share the cylinder's orientation.
    """
    p = np.asarray(p, dtype=np.float64)
    R = np.asarray(R, dtype=np.float64)
    lengths, u = leg_units(robot, p, R)
    h = universal_ground_axes(robot)
    x = np.cross(h, u)
    x /= np.linalg.norm(x, axis=-1, keepdims=True)
    y = np.cross(u, x)
    Ac = np.stack([x, y, u], axis=-1)  # (..., 6, 3, 3), columns x', y', z'
    ec = matrix_to_quat(Ac)
    shape = lengths.shape[:-1]
    qq = np.zeros(shape + (N_BODIES, 7))
    qq[..., 0, :3] = p
    qq[..., 0, 3:] = matrix_to_quat(R)
    rb = p[..., None, :] + np.einsum("...jk,ik->...ij", R, robot.b_m)
    for i in range(6):
        c, r = cylinder_body(i), rod_body(i)
        qq[..., c, :3] = robot.a_m[i]
        qq[..., c, 3:] = ec[..., i, :]
        qq[..., r, :3] = rb[..., i, :]
        qq[..., r, 3:] = ec[..., i, :]
    return qq.reshape(shape + (N_COORDS,)), lengths


def pose_from_q(q: ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Ring B's pose ``(p, R)`` from ``q`` (``R`` from the Euler parameters normalised)."""
    q = np.asarray(q, dtype=np.float64)
    e = q[..., 3:7]
    e = e / np.linalg.norm(e, axis=-1, keepdims=True)
    return q[..., 0:3].copy(), quat_to_matrix(e)


@dataclass(frozen=True)
class MultibodyConfig:
    """Newton–Raphson settings (eqs 3–4)."""

    max_iter: int = 20
    tol: float = 1e-12  # on max |φ| (m for positions, dimensionless for the rest)


DEFAULT_MULTIBODY_CONFIG = MultibodyConfig()


@dataclass(frozen=True)
class MultibodyResult:
    """Result of :func:`solve` (leading shape ``S``)."""

    q: FloatArray  # S + (91,)
    iterations: NDArray[np.int64]  # S
    converged: BoolArray  # S
    residual: FloatArray  # S, max |φ|

    @property
    def pose(self) -> tuple[FloatArray, FloatArray]:
        return pose_from_q(self.q)


def solve(
    robot: Robot,
    lengths: ArrayLike,
    q_seed: ArrayLike,
    config: MultibodyConfig = DEFAULT_MULTIBODY_CONFIG,
) -> MultibodyResult:
    """Newton–Raphson ``φ_q Δq = −φ``, ``q ← q + Δq`` from ``q_seed`` (``(N, 91)`` or ``(91,)``).

    Finished cases are frozen; a case whose φ_q is exactly singular stops unconverged.
    """
    q0 = np.asarray(q_seed, dtype=np.float64)
    single = q0.ndim == 1
    q = np.atleast_2d(q0).copy()
    L = np.broadcast_to(np.asarray(lengths, dtype=np.float64), q.shape[:-1] + (6,))
    n = q.shape[0]
    iterations = np.zeros(n, dtype=np.int64)
    converged = np.zeros(n, dtype=bool)
    residual = np.full(n, np.inf)
    active = np.arange(n)
    for it in range(config.max_iter + 1):
        phi = constraints(robot, q[active], L[active])
        res = np.max(np.abs(phi), axis=-1)
        residual[active] = res
        done = res < config.tol
        converged[active[done]] = True
        keep = ~done & np.isfinite(res)
        active, phi = active[keep], phi[keep]
        if active.size == 0 or it == config.max_iter:
            break
        Jq = constraint_jacobian(robot, q[active])
        ok = np.linalg.slogdet(Jq)[0] != 0.0
        if not ok.all():
            log.debug("multibody.solve: %d cases with singular φ_q", int((~ok).sum()))
            active, phi, Jq = active[ok], phi[ok], Jq[ok]
            if active.size == 0:
                break
        q[active] += np.linalg.solve(Jq, -phi[..., None])[..., 0]
        iterations[active] += 1
    if single:
        return MultibodyResult(q=q[0], iterations=iterations[0], converged=converged[0],
                               residual=residual[0])
    return MultibodyResult(q=q, iterations=iterations, converged=converged, residual=residual)


def fk_multibody(
    robot: Robot,
    lengths: ArrayLike,
    p_seed: ArrayLike,
    R_seed: ArrayLike,
    config: MultibodyConfig = DEFAULT_MULTIBODY_CONFIG,
) -> MultibodyResult:
    """Forward kinematics via the 91-coordinate model, seeded with the IK configuration of the
    seed pose (:func:`q_from_pose`)."""
    q0, _ = q_from_pose(robot, p_seed, R_seed)
    return solve(robot, lengths, q0, config)


def jacobian_singular_values(robot: Robot, p: ArrayLike, R: ArrayLike) -> FloatArray:
    """Singular values (descending) of φ_q at the IK configuration of each pose, ``(..., 91)``."""
    q, _ = q_from_pose(robot, p, R)
    return np.linalg.svd(constraint_jacobian(robot, q), compute_uv=False)


def rank_deficient(
    robot: Robot, p: ArrayLike, R: ArrayLike, rtol: float = RANK_RTOL
) -> BoolArray:
    """The paper's validity check: φ_q at the IK configuration is not of full rank.

    Rank deficient when ``σ_min ≤ rtol · σ_max`` (SVD), shape ``(...)``.
    """
    s = jacobian_singular_values(robot, p, R)
    return s[..., -1] <= rtol * s[..., 0]
