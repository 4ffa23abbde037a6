# Matrix names (R, J, L, ...) follow the maths and the firmware, hence:
# ruff: noqa: N803, N806
"""Circle fits for centring (paper §4.3, eq. 5), float64 reference, vectorised over batches.

Sensor geometry (brief §2): sensor ``i`` sits on the ring at angle ``θ_i =
robot.sensor_angles_deg[i]`` (90°, 210°, 330°) and radius ``s = robot.sensor_radius_um`` (240 mm),
its beam in the ring plane toward the ring centre. A reading ``d_i`` therefore puts a point of the
structure's surface at ``(s − d_i)·(cos θ_i, sin θ_i)`` in the ring frame (a reading longer than
``s`` lands beyond the centre, on the opposite side, which the same formula covers).

* :func:`circumcircle` — the circle through three points (eq. 5 solved exactly): the centre is the
  solution of the 2×2 linear system ``2 (P_k − P_0)·c = |P_k|² − |P_0|²`` (k = 1, 2), by Cramer's
  rule with the points taken relative to their centroid. Degenerate when the points are (nearly)
  collinear: ``|(P_1 − P_0) × (P_2 − P_0)| ≤ collinear_rtol · (longest side)²`` (twice the
  triangle's area against the square of its longest side; 0 for collinear points, √3/2 for an
  equilateral triangle); degenerate results are NaN.
* :func:`fit_circle_lsq` — more than three points: algebraic (Kåsa) fit, i.e. linear least squares
  of ``x² + y² + D x + E y + F = 0``, refined by Gauss–Newton on the geometric residuals
  ``|P_j − c| − r``. Kåsa alone is biased toward small radii for noisy short arcs; the geometric
  refinement removes that (what remains is the O(σ²/r) bias of the maximum-likelihood fit).

All results are metres; ``(dx, dy)`` is the structure's centre in the ring frame and ``r`` its
radius.
"""

from __future__ import annotations

import logging
from collections.abc import Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ringclimb.hil.robot import UM, Robot

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

log = logging.getLogger(__name__)

DEFAULT_COLLINEAR_RTOL = 1e-6


@dataclass(frozen=True)
class Circle:
    """Fitted circles (leading shape ``S``): centre ``(dx, dy)`` and radius ``r`` in metres.

    ``degenerate`` marks inputs that define no circle (NaN in the other fields). Iterating yields
    ``dx, dy, r`` so that ``dx, dy, r = fit`` works.
    """

    dx: FloatArray
    dy: FloatArray
    r: FloatArray
    degenerate: BoolArray

    def __iter__(self) -> Iterator[FloatArray]:
        return iter((self.dx, self.dy, self.r))


@dataclass(frozen=True)
class LsqConfig:
    """Settings of :func:`fit_circle_lsq`."""

    max_iter: int = 20
    tol_m: float = 1e-13  # stop when the Gauss–Newton step is below this (m)
    collinear_rtol: float = DEFAULT_COLLINEAR_RTOL


def sensor_directions(robot: Robot) -> FloatArray:
    """Unit vectors from the ring centre to each sensor in the ring plane, shape ``(3, 2)``."""
    th = np.deg2rad(np.asarray(robot.sensor_angles_deg, dtype=np.float64))
    return np.stack([np.cos(th), np.sin(th)], axis=-1)


def sensor_points(robot: Robot, readings_m: ArrayLike) -> FloatArray:
    """Surface points ``(s − d_i)(cos θ_i, sin θ_i)`` (m): ``(..., 3)`` → ``(..., 3, 2)``."""
    d = np.asarray(readings_m, dtype=np.float64)
    s = robot.sensor_radius_um * UM
    return (s - d)[..., None] * sensor_directions(robot)


def circumcircle(
    points: ArrayLike, collinear_rtol: float = DEFAULT_COLLINEAR_RTOL
) -> Circle:
    """The circle through three points ``(..., 3, 2)`` (m); see the module docstring."""
    P = np.asarray(points, dtype=np.float64)
    if P.shape[-2:] != (3, 2):
        raise ValueError(f"points must have shape (..., 3, 2), got {P.shape}")
    o = P.mean(axis=-2)
    Q = P - o[..., None, :]  # centroid-relative: better conditioned far from the origin
    u = Q[..., 1, :] - Q[..., 0, :]
    v = Q[..., 2, :] - Q[..., 0, :]
    cross = u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    w = Q[..., 2, :] - Q[..., 1, :]
    side2 = np.maximum(np.maximum(np.sum(u * u, -1), np.sum(v * v, -1)), np.sum(w * w, -1))
    degenerate = ~(np.abs(cross) > collinear_rtol * side2)
    n0 = np.sum(Q[..., 0, :] ** 2, -1)
    bu = np.sum(Q[..., 1, :] ** 2, -1) - n0  # 2 u·c = bu
    bv = np.sum(Q[..., 2, :] ** 2, -1) - n0  # 2 v·c = bv
    den = np.where(degenerate, 1.0, 2.0 * cross)
    cx = (bu * v[..., 1] - bv * u[..., 1]) / den
    cy = (u[..., 0] * bv - v[..., 0] * bu) / den
    c = np.stack([cx, cy], -1)
    r = np.mean(np.linalg.norm(Q - c[..., None, :], axis=-1), axis=-1)
    c = c + o
    nan = np.where(degenerate, np.nan, 1.0)
    return Circle(dx=c[..., 0] * nan, dy=c[..., 1] * nan, r=r * nan, degenerate=degenerate)


def circle_from_readings(
    robot: Robot, readings_m: ArrayLike, collinear_rtol: float = DEFAULT_COLLINEAR_RTOL
) -> Circle:
    """Structure centre and radius from the three sensor readings ``(..., 3)`` m (paper eq. 5)."""
    return circumcircle(sensor_points(robot, readings_m), collinear_rtol)


def _kasa(P: FloatArray, w: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
    """Weighted algebraic fit on centroid-relative points: centre ``(..., 2)``, radius, and the
    degenerate flag (normal matrix singular or no real circle)."""
    x, y = P[..., 0], P[..., 1]
    z = x * x + y * y
    M = np.stack([x, y, np.ones_like(x)], axis=-1)  # (..., m, 3)
    Mw = M * w[..., None]
    N = np.einsum("...mi,...mj->...ij", Mw, M)
    rhs = -np.einsum("...mi,...m->...i", Mw, z)
    s = np.linalg.svd(N, compute_uv=False)
    bad = ~(s[..., -1] > 1e-12 * s[..., 0])
    Nsafe = np.where(bad[..., None, None], np.eye(3), N)
    sol = np.linalg.solve(Nsafe, rhs[..., None])[..., 0]
    c = -0.5 * sol[..., :2]
    r2 = np.sum(c * c, -1) - sol[..., 2]
    bad |= ~(r2 > 0)
    return c, np.sqrt(np.where(bad, 1.0, r2)), sol, bad


def _prepare(
    points: ArrayLike, mask: ArrayLike | None, collinear_rtol: float
) -> tuple[FloatArray, FloatArray, FloatArray, BoolArray]:
    """Centroid-relative points, weights, centroid and the degenerate flag (fewer than three valid
    points, or the smallest principal spread below ``collinear_rtol`` of the largest)."""
    P = np.asarray(points, dtype=np.float64)
    if P.ndim < 2 or P.shape[-1] != 2:
        raise ValueError(f"points must have shape (..., m, 2), got {P.shape}")
    w = np.ones(P.shape[:-1]) if mask is None else np.asarray(mask, dtype=np.float64)
    w = np.broadcast_to(w, P.shape[:-1])
    count = w.sum(-1)
    o = np.einsum("...m,...mi->...i", w, P) / np.maximum(count, 1.0)[..., None]
    Q = (P - o[..., None, :]) * (w[..., None] > 0)
    S = np.einsum("...m,...mi,...mj->...ij", w, Q, Q)
    ev = np.linalg.eigvalsh(S)
    degenerate = (count < 3) | ~(ev[..., 0] > (collinear_rtol**2) * ev[..., 1])
    return Q, w, o, degenerate


def _circle(c: FloatArray, r: FloatArray, o: FloatArray, degenerate: BoolArray) -> Circle:
    degenerate = degenerate | ~np.isfinite(r) | ~(r > 0)
    nan = np.where(degenerate, np.nan, 1.0)
    c = c + o
    return Circle(dx=c[..., 0] * nan, dy=c[..., 1] * nan, r=r * nan, degenerate=degenerate)


def kasa_fit(
    points: ArrayLike, mask: ArrayLike | None = None,
    collinear_rtol: float = DEFAULT_COLLINEAR_RTOL,
) -> Circle:
    """The algebraic (Kåsa) fit alone, ``(..., m, 2)`` → circles (the start of
    :func:`fit_circle_lsq`; biased toward small radii on noisy short arcs)."""
    Q, w, o, degenerate = _prepare(points, mask, collinear_rtol)
    c, r, _, bad = _kasa(Q, w)
    return _circle(c, r, o, degenerate | bad)


def fit_circle_lsq(
    points: ArrayLike,
    mask: ArrayLike | None = None,
    config: LsqConfig | None = None,
) -> Circle:
    """Least-squares circle through ``m ≥ 3`` points ``(..., m, 2)`` (m).

    ``mask`` (``(..., m)`` bool) excludes points (e.g. missing readings), so batches with a varying
    number of valid points stay vectorised. Kåsa fit, then Gauss–Newton on the geometric residuals
    (see the module docstring). Degenerate: fewer than three valid points, (nearly) collinear
    points (the smallest singular value of the centred point scatter below ``collinear_rtol`` of
    the largest, squared), or a diverging refinement.
    """
    cfg = config or LsqConfig()
    Q, w, o, degenerate = _prepare(points, mask, cfg.collinear_rtol)
    c, r, _, bad = _kasa(Q, w)
    degenerate |= bad
    for _ in range(cfg.max_iter):
        dv = Q - c[..., None, :]
        dist = np.linalg.norm(dv, axis=-1)
        dist_safe = np.where(dist > 0, dist, 1.0)
        res = (dist - r[..., None]) * w
        # ∂res/∂(cx, cy, r) = (−(P − c)/|P − c|, −1)
        Jm = np.concatenate([-dv / dist_safe[..., None], -np.ones_like(dist)[..., None]], -1)
        Jm = Jm * w[..., None]
        JtJ = np.einsum("...mi,...mj->...ij", Jm, Jm)
        Jtr = np.einsum("...mi,...m->...i", Jm, res)
        JtJ = np.where(degenerate[..., None, None], np.eye(3), JtJ)
        step = -np.linalg.solve(JtJ, Jtr[..., None])[..., 0]
        step = np.where(degenerate[..., None], 0.0, step)
        c = c + step[..., :2]
        r = r + step[..., 2]
        if np.all(np.abs(step) < cfg.tol_m):
            break
    return _circle(c, r, o, degenerate)
