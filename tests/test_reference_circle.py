"""Three-point circumcircle from the ultrasonic readings (paper eq. 5) and least-squares fits."""

from __future__ import annotations

import math

import numpy as np
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from ringclimb.hil.reference.circle import (
    circle_from_readings,
    circumcircle,
    fit_circle_lsq,
    kasa_fit,
    sensor_directions,
    sensor_points,
)
from ringclimb.hil.robot import DEFAULT_ROBOT, UM

EXACT_TOL_M = 1e-9


def _circles(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.random.Generator]:
    rng = np.random.default_rng(seed)
    centre = rng.uniform(-0.1, 0.1, size=(n, 2))
    radius = rng.uniform(0.05, 0.23, size=n)
    return centre, radius, rng


def _exact_readings(centre: np.ndarray, radius: np.ndarray) -> np.ndarray:
    """Readings (m) of beams from the sensors toward the ring centre that hit the circle first;
    NaN where a beam's line misses the circle."""
    e = sensor_directions(DEFAULT_ROBOT)
    s = DEFAULT_ROBOT.sensor_radius_um * UM
    ce = centre @ e.T
    disc = ce**2 - np.sum(centre**2, axis=1, keepdims=True) + radius[:, None] ** 2
    with np.errstate(invalid="ignore"):
        return s - (ce + np.sqrt(disc))


def test_sensor_geometry() -> None:
    pts = sensor_points(DEFAULT_ROBOT, np.array([0.04, 0.04, 0.04]))
    # 90°, 210°, 330° at 240 − 40 = 200 mm from the centre
    want = 0.2 * np.array([[0, 1], [-math.sqrt(3) / 2, -0.5], [math.sqrt(3) / 2, -0.5]])
    assert np.max(np.abs(pts - want)) <= 1e-16 * 4
    c = circle_from_readings(DEFAULT_ROBOT, [0.04, 0.04, 0.04])
    assert abs(c.dx) <= 1e-15 and abs(c.dy) <= 1e-15 and abs(c.r - 0.2) <= 1e-15
    dx, dy, r = c  # tuple-like unpacking
    assert not c.degenerate and r == c.r


def test_readings_of_exact_circles_recover_centre_and_radius() -> None:
    centre, radius, _ = _circles(20_000, 41)
    d = _exact_readings(centre, radius)
    hit = np.all(np.isfinite(d), axis=1)
    assert hit.mean() > 0.5
    fit = circle_from_readings(DEFAULT_ROBOT, d[hit])
    assert not fit.degenerate.any()
    assert np.max(np.abs(fit.dx - centre[hit, 0])) <= EXACT_TOL_M
    assert np.max(np.abs(fit.dy - centre[hit, 1])) <= EXACT_TOL_M
    assert np.max(np.abs(fit.r - radius[hit])) <= EXACT_TOL_M


def test_circumcircle_of_three_points_on_exact_circles() -> None:
    centre, radius, rng = _circles(20_000, 42)
    # three points at least 20° apart anywhere on the circle
    base = rng.uniform(0, 2 * np.pi, size=(20_000, 1))
    gaps = np.deg2rad(rng.uniform(20, 160, size=(20_000, 2)))
    ang = np.concatenate([base, base + gaps[:, :1], base + gaps[:, :1] + gaps[:, 1:]], axis=1)
    pts = centre[:, None, :] + radius[:, None, None] * np.stack([np.cos(ang), np.sin(ang)], -1)
    fit = circumcircle(pts)
    assert not fit.degenerate.any()
    err = np.max(np.abs(np.stack([fit.dx, fit.dy, fit.r], 1) - np.c_[centre, radius]))
    assert err <= EXACT_TOL_M
    # the LSQ fit of three points is the circumcircle
    lsq = fit_circle_lsq(pts)
    assert np.max(np.abs(lsq.r - fit.r)) <= EXACT_TOL_M


def test_collinear_points_are_flagged() -> None:
    s = DEFAULT_ROBOT.sensor_radius_um * UM
    for c in (0.01, 0.05, 0.08):
        # all three points on the line y = c: ρ1 = c, ρ2 = ρ3 = −2c
        d = np.array([s - c, s + 2 * c, s + 2 * c])
        fit = circle_from_readings(DEFAULT_ROBOT, d)
        assert fit.degenerate and np.isnan(fit.r) and np.isnan(fit.dx)
        # a 1 nm bulge on a ~0.17–1.4 m base is still collinear to 1e-6
        assert circle_from_readings(DEFAULT_ROBOT, d + [1e-9, 0, 0]).degenerate
        # a 1 mm bulge is a (huge) circle
        assert not circle_from_readings(DEFAULT_ROBOT, d + [1e-3, 0, 0]).degenerate
    line = np.stack([np.linspace(0, 1, 7), 0.5 * np.linspace(0, 1, 7)], 1)
    assert circumcircle(line[[0, 3, 6]]).degenerate
    assert circumcircle(line[[0, 0, 6]]).degenerate  # coincident points
    assert fit_circle_lsq(line).degenerate and kasa_fit(line).degenerate
    assert fit_circle_lsq(line[:2]).degenerate  # fewer than three points


def test_lsq_exact_recovery_with_masks() -> None:
    centre, radius, rng = _circles(2_000, 43)
    m = 16
    ang = rng.uniform(0, 2 * np.pi, size=(2_000, m))
    pts = centre[:, None, :] + radius[:, None, None] * np.stack([np.cos(ang), np.sin(ang)], -1)
    mask = rng.uniform(size=(2_000, m)) < 0.6
    mask[:, :3] = True
    pts_bad = np.where(mask[..., None], pts, 5.0)  # masked points are garbage
    fit = fit_circle_lsq(pts_bad, mask)
    assert not fit.degenerate.any()
    err = np.max(np.abs(np.stack([fit.dx, fit.dy, fit.r], 1) - np.c_[centre, radius]))
    assert err <= EXACT_TOL_M


def test_lsq_with_noise_is_unbiased() -> None:
    """σ = 1 mm on 24 points around the full circle, 20 000 fits: the centre is unbiased and the
    radius carries only the maximum-likelihood fit's σ²/(2r) ≤ 10 µm bias."""
    n, m, sigma = 20_000, 24, 1e-3
    centre, radius, rng = _circles(n, 44)
    ang = rng.uniform(0, 2 * np.pi, size=(n, m))
    pts = centre[:, None, :] + radius[:, None, None] * np.stack([np.cos(ang), np.sin(ang)], -1)
    pts += rng.normal(scale=sigma, size=pts.shape)
    fit = fit_circle_lsq(pts)
    assert not fit.degenerate.any()
    ex, ey, er = fit.dx - centre[:, 0], fit.dy - centre[:, 1], fit.r - radius
    se = sigma * math.sqrt(2 / m) / math.sqrt(n)  # standard error of a mean, ~2 µm
    assert abs(ex.mean()) <= 5 * se and abs(ey.mean()) <= 5 * se
    assert abs((er - sigma**2 / (2 * radius)).mean()) <= 5 * se
    assert np.std(ex) <= 1.5 * sigma * math.sqrt(2 / m)  # precision ≈ σ·sqrt(2/m)


def test_geometric_refinement_removes_kasa_bias_on_short_arcs() -> None:
    n, m, sigma, r0 = 5_000, 12, 1e-3, 0.1
    rng = np.random.default_rng(45)
    ang = rng.uniform(0, np.pi / 2, size=(n, m))  # a 90° arc
    pts = r0 * np.stack([np.cos(ang), np.sin(ang)], -1) + rng.normal(scale=sigma, size=(n, m, 2))
    kasa = np.median(kasa_fit(pts).r - r0)
    geo = np.median(fit_circle_lsq(pts).r - r0)
    assert kasa < -0.5e-3  # Kåsa shrinks the circle by ~1 mm here
    assert abs(geo) < 0.1e-3


coords = st.floats(-0.3, 0.3)


@settings(max_examples=300, deadline=None)
@given(
    st.lists(st.tuples(coords, coords), min_size=3, max_size=3),
    st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)),
    st.floats(0, 2 * math.pi),
)
def test_circumcircle_is_translation_and_rotation_equivariant(
    pts: list[tuple[float, float]], shift: tuple[float, float], turn: float
) -> None:
    P = np.array(pts)
    # well-shaped triangles of sensor scale (sides ≥ 1 mm, every angle ≥ 2°): rounding then stays
    # at the 1e-13 m level
    e = P[[1, 2, 0]] - P
    sides = np.linalg.norm(e, axis=1)
    assume(sides.min() >= 1e-3)
    cosines = [-(e[k] @ e[k - 1]) / (sides[k] * sides[k - 1]) for k in range(3)]
    assume(max(cosines) < math.cos(math.radians(2)))
    tol = 1e-12
    base = circumcircle(P)
    assert not base.degenerate
    c, s = math.cos(turn), math.sin(turn)
    Rot = np.array([[c, -s], [s, c]])
    moved = circumcircle(P @ Rot.T + shift)
    assert not moved.degenerate
    want = Rot @ [base.dx, base.dy] + shift
    assert abs(moved.dx - want[0]) <= tol and abs(moved.dy - want[1]) <= tol
    assert abs(moved.r - base.r) <= tol
    # and invariant to the order of the points
    perm = circumcircle(P[[2, 0, 1]])
    assert abs(perm.r - base.r) <= tol


@settings(max_examples=200, deadline=None)
@given(
    st.floats(-0.1, 0.1), st.floats(-0.1, 0.1), st.floats(0.05, 0.23),
    st.tuples(st.floats(-1.0, 1.0), st.floats(-1.0, 1.0)), st.integers(0, 2**32 - 1),
)
def test_lsq_is_translation_equivariant(cx: float, cy: float, r: float,
                                        shift: tuple[float, float], seed: int) -> None:
    rng = np.random.default_rng(seed)
    ang = rng.uniform(0, 2 * np.pi, size=10)
    P = np.c_[cx + r * np.cos(ang), cy + r * np.sin(ang)] + rng.normal(scale=1e-3, size=(10, 2))
    base = fit_circle_lsq(P)
    moved = fit_circle_lsq(P + shift)
    assume(not base.degenerate)
    assert abs(moved.dx - base.dx - shift[0]) <= 1e-12
    assert abs(moved.dy - base.dy - shift[1]) <= 1e-12
    assert abs(moved.r - base.r) <= 1e-12
