"""Beam-aware centring (rc_centring.h) in fixed point against the float64 reference (≤ 1 µm), its
error codes, and the bias it removes from the plain fit on wide-beam (nearest-echo) readings."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from ringclimb.hil.bindings.core import RC_ERR_ARG, RC_ERR_DEGENERATE, RC_ERR_RANGE, RC_OK, Core
from ringclimb.hil.bindings.core_beam import RC_ERR_BEAM, fit_beam, fit_beam_batch, fit_beam_null
from ringclimb.hil.reference.beam import (
    BeamConfig,
    BeamFit,
    beam_fit,
    beam_fit_um,
    centre_in_cones,
    distance_readings_m,
    nearest_echo_readings_m,
    nearest_echo_readings_um,
)
from ringclimb.hil.reference.circle import sensor_directions
from ringclimb.hil.robot import UM, Robot

TOL_UM = 1.0
TOL_Q8_UM = 0.01
HALF_MDEG = 12_000
CODES = (RC_OK, RC_ERR_RANGE, RC_ERR_DEGENERATE, RC_ERR_BEAM)
FIT_MAX_UM = 1_000_000  # rc_robot_default


def structures(
    n: int, rng: np.random.Generator, max_off_m: float = 0.1
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """n structures: radius 50–230 mm, centre up to max_off_m off and inside the structure."""
    radius = rng.uniform(0.05, 0.23, size=n)
    off = rng.uniform(0, 1, size=n) * np.minimum(max_off_m, 0.9 * radius)
    phi = rng.uniform(0, 2 * np.pi, size=n)
    return np.stack([off * np.cos(phi), off * np.sin(phi)], axis=1), radius


def in_range(robot: Robot, d_um: NDArray[np.float64]) -> NDArray[np.bool_]:
    return np.all(
        np.isfinite(d_um) & (d_um >= robot.sensor_min_um) & (d_um <= robot.sensor_max_um), axis=1
    )


def random_cases(robot: Robot, n: int, seed: int, half_angle_deg: float) -> NDArray[np.int64]:
    """n reading triples (µm, quantised): 2/5 nearest-echo readings of structures (the sensors'
    model), 7/20 the distances |s_i − c| − r of structures whatever the cone (out-of-cone centres
    the estimate must recover and reject), 1/4 arbitrary readings across the valid range."""
    rng = np.random.default_rng(seed)
    m = 3 * n
    c, r = structures(m, rng)
    echo = nearest_echo_readings_um(robot, c, r, half_angle_deg)
    echo = np.rint(echo[in_range(robot, echo)][: 2 * n // 5]).astype(np.int64)
    c, r = structures(m, rng)
    dist = distance_readings_m(robot, c, r) / UM
    dist = np.rint(dist[in_range(robot, dist)][: 7 * n // 20]).astype(np.int64)
    arb = rng.integers(
        robot.sensor_min_um, robot.sensor_max_um + 1, size=(n - len(echo) - len(dist), 3)
    )
    return np.concatenate([echo, dist, arb])


def near_a_threshold(ref: BeamFit, fit_max_m: float = FIT_MAX_UM * UM) -> NDArray[np.bool_]:
    """Cases within rounding of a decision threshold, where the fixed-point and float verdicts may
    legitimately differ: a cone edge, k = 0, r = 0, or a radius/centre at fit_max."""
    with np.errstate(invalid="ignore"):
        return (
            np.any(np.abs(ref.cone_margin) < 1e-7, axis=-1)
            | (np.abs(ref.k_rel) < 1e-6)
            | (np.abs(ref.r) < 1e-8)
            | (np.abs(ref.r - fit_max_m) < 1e-8)
            | (np.abs(np.abs(ref.dx) - fit_max_m) < 2e-6)
            | (np.abs(np.abs(ref.dy) - fit_max_m) < 2e-6)
        )


def check_against_reference(
    core: Core, robot: Robot, d_um: NDArray[np.int64], half_mdeg: int
) -> tuple[float, float, NDArray[np.int32]]:
    """Codes equal away from thresholds; values within 1 µm (q8 within 0.01 µm) where accepted.
    Returns (max error µm, max q8 error µm, codes)."""
    out, code = fit_beam_batch(core, d_um, half_mdeg)
    ref = beam_fit_um(robot, d_um, BeamConfig(half_angle_deg=half_mdeg / 1000))
    assert np.isin(code, CODES).all()
    clear = ~near_a_threshold(ref)
    bad = np.flatnonzero(clear & (code != ref.code))
    assert bad.size == 0, (d_um[bad[:5]], code[bad[:5]], ref.code[bad[:5]])
    ok = code == RC_OK
    want = np.stack([ref.dx, ref.dy, ref.r], axis=1)[ok] / UM
    assert np.all(np.isfinite(want))
    err = float(np.max(np.abs(out[ok, :3] - want), initial=0.0))
    err_q8 = float(np.max(np.abs(out[ok, 3:] / 256.0 - want), initial=0.0))
    return err, err_q8, code


def test_beam_100k_random_cases_within_1um(core: Core, robot: Robot) -> None:
    d_um = random_cases(robot, 100_000, seed=20, half_angle_deg=HALF_MDEG / 1000)
    assert len(d_um) == 100_000
    err, err_q8, code = check_against_reference(core, robot, d_um, HALF_MDEG)
    assert err <= TOL_UM, err
    assert err_q8 <= TOL_Q8_UM, err_q8
    # the sample exercises acceptance and both rejections
    assert np.mean(code == RC_OK) > 0.3
    assert np.mean(code == RC_ERR_BEAM) > 0.1
    assert np.sum(code == RC_ERR_DEGENERATE) > 20  # arbitrary triples spread like a wall or more


def test_beam_other_half_angles_within_1um(core: Core, robot: Robot) -> None:
    for half_mdeg in (1, 5_000, 20_000, 25_000):
        d_um = random_cases(robot, 20_000, seed=half_mdeg, half_angle_deg=half_mdeg / 1000)
        err, err_q8, code = check_against_reference(core, robot, d_um, half_mdeg)
        assert err <= TOL_UM and err_q8 <= TOL_Q8_UM, (half_mdeg, err, err_q8)
        if half_mdeg >= 5_000:
            assert np.any(code == RC_OK), half_mdeg


def test_beam_other_mountings_within_1um(robot: Robot) -> None:
    """Sensor radii across the supported range [2^14, 2^19) µm."""
    for radius_um in (1 << 14, 100_000, 400_000, (1 << 19) - 1):
        core = Core()
        core.robot.sensor_radius_um = radius_um
        core.robot.sensor_min_um = 1
        core.robot.sensor_max_um = (1 << 19) - 1
        rob = dataclasses.replace(
            robot, sensor_radius_um=radius_um, sensor_min_um=1, sensor_max_um=(1 << 19) - 1
        )
        rng = np.random.default_rng(radius_um)
        scale = radius_um / robot.sensor_radius_um
        c, r = structures(60_000, rng)
        d = distance_readings_m(rob, c * scale, r * scale) / UM
        d_um = np.rint(d[in_range(rob, d)][:20_000]).astype(np.int64)
        err, err_q8, code = check_against_reference(core, rob, d_um, HALF_MDEG)
        assert err <= TOL_UM and err_q8 <= TOL_Q8_UM, (radius_um, err, err_q8)
        assert np.any(code == RC_OK), radius_um


def jacobian_um(robot: Robot, d_m: NDArray[np.float64]) -> NDArray[np.float64]:
    """∂(dx, dy, r)/∂d of the float reference (dimensionless), (n, 3, 3), by central differences."""
    h = 1e-8
    cols = []
    for j in range(3):
        step = np.zeros(3)
        step[j] = h
        hi = beam_fit(robot, d_m + step)
        lo = beam_fit(robot, d_m - step)
        cols.append(
            (np.stack([hi.dx, hi.dy, hi.r], 1) - np.stack([lo.dx, lo.dy, lo.r], 1)) / (2 * h)
        )
    return np.stack(cols, axis=-1)


def test_beam_recovers_the_true_centre_where_the_plain_fit_is_biased(
    core: Core, robot: Robot
) -> None:
    """Noise-free wide-beam readings of structures 50 mm off centre (centre inside every cone):
    the estimate is exact up to the readings' 1 µm quantisation; the paper's plain fit on the same
    readings is off by millimetres."""
    phi = np.deg2rad(np.arange(0.0, 360.0, 2.5))
    c = 0.05 * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    keep = centre_in_cones(robot, c, HALF_MDEG / 1000)
    assert keep.sum() >= 100  # 50 mm is inside the cones' common region in most directions
    c = np.repeat(c[keep], 3, axis=0)
    radius = np.tile([0.07, 0.12, 0.165], int(keep.sum()))
    d_m = nearest_echo_readings_m(robot, c, radius, HALF_MDEG / 1000)
    truth = np.stack([c[:, 0], c[:, 1], radius], axis=1) / UM

    # the float model is exact on exact readings
    exact = beam_fit(robot, d_m)
    assert np.all(exact.code == RC_OK)
    assert np.max(np.abs(np.stack([exact.dx, exact.dy, exact.r], 1) / UM - truth)) < 1e-6

    d_um = np.rint(d_m / UM).astype(np.int64)
    out, code = fit_beam_batch(core, d_um, HALF_MDEG)
    assert np.all(code == RC_OK)
    err = np.abs(out[:, :3] - truth)
    # quantisation: each reading moved by q_j = d_um - d/UM, |q_j| <= 0.5 µm; to first order the
    # result moves by J q, and the output rounds to the µm
    J = jacobian_um(robot, d_m)
    q = d_um - d_m / UM
    assert np.max(np.abs(out[:, :3] - (truth + np.einsum("nij,nj->ni", J, q)))) <= 0.5 + 1e-3
    assert np.all(err <= 0.5 + 0.5 * np.abs(J).sum(axis=2) + 1e-3)
    assert err.max() < 2.0

    plain_out, plain_code = core.fit_batch(d_um)
    assert np.all(plain_code == RC_OK)
    plain_err_um = np.hypot(plain_out[:, 0] - truth[:, 0], plain_out[:, 1] - truth[:, 1])
    beam_err_um = np.hypot(err[:, 0], err[:, 1])
    # measured: 1.13 mm at least, 2.9 mm median, 9.9 mm at most (beam: <= 1.07 µm)
    assert np.all(plain_err_um > 1_000), plain_err_um.min()  # > 1 mm in every case
    assert np.median(plain_err_um) > 2_000, np.median(plain_err_um)
    assert np.all(plain_err_um > 100 * beam_err_um)
    assert np.median(np.abs(plain_out[:, 2] - truth[:, 2])) > 1_000  # its radius too


def test_beam_centred_tube_is_exact(core: Core) -> None:
    r = fit_beam(core, (140_000, 140_000, 140_000))
    assert (r.code, r.dx_um, r.dy_um, r.r_um) == (RC_OK, 0, 0, 100_000)
    assert (r.dx_q8, r.dy_q8, r.r_q8) == (0, 0, 100_000 * 256)


def test_beam_readings_out_of_range(core: Core, robot: Robot) -> None:
    lo, hi = robot.sensor_min_um, robot.sensor_max_um
    for bad in (lo - 1, hi + 1, 0, -1, -(2**31), 2**31 - 1):
        for k in range(3):
            d = [150_000, 150_000, 150_000]
            d[k] = bad
            assert fit_beam(core, d).code == RC_ERR_RANGE, (k, bad)
    assert fit_beam(core, (lo, lo, lo)).code == RC_OK  # a 220 mm structure, centred
    assert fit_beam(core, (hi, hi, hi)).code == RC_ERR_BEAM  # r = 240 - 400 mm < 0


def test_beam_mounting_and_limits_out_of_domain() -> None:
    for field, value in (
        ("sensor_radius_um", (1 << 14) - 1),
        ("sensor_radius_um", 1 << 19),
        ("sensor_radius_um", 0),
        ("sensor_radius_um", -240_000),
        ("fit_max_radius_um", 0),
        ("fit_max_radius_um", (1 << 21) + 1),
    ):
        core = Core()
        setattr(core.robot, field, value)
        assert fit_beam(core, (140_000, 140_000, 140_000)).code == RC_ERR_RANGE, (field, value)
    core = Core()
    core.robot.sensor_max_um = 2**31 - 1  # readings beyond the format's 2^19 µm
    assert fit_beam(core, (140_000, 140_000, 1 << 19)).code == RC_ERR_RANGE
    assert fit_beam(core, (140_000, 140_000, (1 << 19) - 1)).code != RC_ERR_RANGE


def test_beam_argument_errors(core: Core) -> None:
    for half in (0, -1, 25_001, 90_000, -(2**31), 2**31 - 1):
        assert fit_beam(core, (140_000, 140_000, 140_000), half).code == RC_ERR_ARG, half
    for half in (1, 25_000):
        assert fit_beam(core, (140_000, 140_000, 140_000), half).code == RC_OK, half
    for which in ("robot", "d", "out"):
        assert fit_beam_null(core, which) == RC_ERR_ARG, which


def test_beam_degenerate(core: Core, robot: Robot) -> None:
    s = robot.sensor_radius_um
    # perpendicular distances to a straight wall y = h from all three sensors: k = 0 exactly
    h = s + 20_000
    wall = (h - s, h + s // 2, h + s // 2)
    assert wall == (20_000, 380_000, 380_000)
    for k in range(3):
        d = np.roll(wall, k).tolist()
        assert fit_beam(core, d).code == RC_ERR_DEGENERATE, d
        ref = beam_fit_um(robot, np.array(d))
        assert abs(ref.k_rel) < 1e-12 and ref.code == RC_ERR_DEGENERATE
    # spread wider than a wall's: k < 0
    for d in ((20_000, 400_000, 400_000), (400_000, 20_000, 20_000), (20_000, 400_000, 390_000)):
        assert fit_beam(core, d).code == RC_ERR_DEGENERATE, d
        assert beam_fit_um(robot, np.array(d)).k_rel < 0
    # radius beyond fit_max_radius_um
    capped = Core()
    capped.robot.fit_max_radius_um = 99_999
    assert fit_beam(capped, (140_000, 140_000, 140_000)).code == RC_ERR_DEGENERATE
    capped.robot.fit_max_radius_um = 100_000
    assert fit_beam(capped, (140_000, 140_000, 140_000)).code == RC_OK
    # a centre component beyond it (radius within): 50 mm structure centred at (0, 55 mm)
    c = np.array([[0.0, 0.055]])
    assert centre_in_cones(robot, c, HALF_MDEG / 1000)[0]
    d = np.rint(nearest_echo_readings_um(robot, c, np.array([0.05])))[0].astype(int).tolist()
    capped.robot.fit_max_radius_um = 54_000
    assert fit_beam(capped, d).code == RC_ERR_DEGENERATE
    capped.robot.fit_max_radius_um = 56_000
    res = fit_beam(capped, d)
    assert (res.code, res.dx_um) == (RC_OK, 0) and abs(res.dy_um - 55_000) <= 1


def test_beam_centre_outside_a_cone(core: Core, robot: Robot) -> None:
    """100 mm off centre is outside the 12° cones in every direction: wide-beam readings are then
    rejected, and so are the model distances |s_i − c| − r, from which the estimate recovers the
    (out-of-cone) centre exactly."""
    phi = np.deg2rad(np.arange(0.0, 360.0, 5.0))
    c = 0.1 * np.stack([np.cos(phi), np.sin(phi)], axis=1)
    radius = np.full(len(c), 0.11)
    assert not centre_in_cones(robot, c, HALF_MDEG / 1000).any()
    echo = nearest_echo_readings_um(robot, c, radius)
    assert in_range(robot, echo).all()
    _, code = fit_beam_batch(core, np.rint(echo).astype(np.int64), HALF_MDEG)
    assert np.all(code == RC_ERR_BEAM)
    dist = np.rint(distance_readings_m(robot, c, radius) / UM).astype(np.int64)
    _, code = fit_beam_batch(core, dist, HALF_MDEG)
    assert np.all(code == RC_ERR_BEAM)
    ref = beam_fit_um(robot, dist)
    assert np.all(ref.code == RC_ERR_BEAM)
    assert np.max(np.abs(np.stack([ref.dx, ref.dy], 1) - c)) < 2e-6  # to quantisation
    assert np.all(ref.cone_margin.min(axis=1) < 0)
    # at a 25° half-angle the same distances are accepted
    out, code = fit_beam_batch(core, dist, 25_000)
    assert np.all(code == RC_OK)
    assert np.max(np.abs(out[:, :2] - c / UM)) <= 2.0
    # a reading longer than the distance to the centre: r <= 0
    for d in ((300_000, 300_000, 300_000), (240_000, 240_000, 240_000)):
        assert fit_beam(core, d).code == RC_ERR_BEAM, d


def test_beam_sweep_across_the_cone_edge(core: Core, robot: Robot) -> None:
    """Move a 100 mm structure off centre along a few directions: the verdict flips once, from
    accepted to BEAM, where the centre leaves a cone (to the µm of the readings)."""
    offs = np.arange(0, 90_001, 100) * UM
    for deg in (0.0, 17.0, 45.0, 90.0, 200.0, 270.0):
        u = np.array([np.cos(np.deg2rad(deg)), np.sin(np.deg2rad(deg))])
        c = offs[:, None] * u
        d = nearest_echo_readings_um(robot, c, np.full(len(offs), 0.1))
        d_um = np.rint(d).astype(np.int64)
        _, code = fit_beam_batch(core, d_um, HALF_MDEG)
        ok = code == RC_OK
        first_out = int(np.argmin(ok))
        assert first_out > 0 and ok[:first_out].all() and (code[first_out:] == RC_ERR_BEAM).all()
        inside = centre_in_cones(robot, c, HALF_MDEG / 1000)
        edge = int(np.argmin(inside))
        assert abs(first_out - edge) <= 1, (deg, first_out, edge)


def test_nearest_echo_generator_against_brute_force(robot: Robot) -> None:
    """The generator's reading is the distance to the nearest point of the disc among all rays of
    the cone (sampled finely), inside or outside the cone's reach of the centre."""
    rng = np.random.default_rng(4)
    c, radius = structures(300, rng)
    half = HALF_MDEG / 1000
    got = nearest_echo_readings_m(robot, c, radius, half)
    n = sensor_directions(robot)
    s = robot.sensor_radius_um * UM * n
    angles = np.deg2rad(np.linspace(-half, half, 4001))
    for i in range(3):
        base = np.arctan2(-n[i, 1], -n[i, 0])
        u = np.stack([np.cos(base + angles), np.sin(base + angles)], axis=1)  # (a, 2)
        v = c - s[i]  # (m, 2)
        b = v @ u.T  # (m, a)
        disc = b * b - (np.sum(v * v, axis=1) - radius * radius)[:, None]
        t = np.where((disc >= 0) & (b > 0), b - np.sqrt(np.abs(disc)), np.inf)
        brute = t.min(axis=1)
        outside = np.hypot(*v.T) > radius  # the sensor is outside the disc
        seen = outside & np.isfinite(brute)
        assert np.array_equal(np.isfinite(got[:, i]), seen)
        # sampling at 0.003° steps: the sampled minimum is above the true one by < 2e-7 m
        assert np.all(got[seen, i] <= brute[seen] + 1e-12)
        assert np.all(brute[seen] - got[seen, i] < 2e-7)
    # inside the cones it is |s - c| - r
    inside = centre_in_cones(robot, c, half) & np.all(np.isfinite(got), axis=1)
    assert inside.any() and (~inside).any()
    dist = distance_readings_m(robot, c, radius)
    assert np.allclose(got[inside], dist[inside], rtol=0, atol=1e-12)
    # elsewhere the nearest echo in the cone is never nearer than the nearest point overall
    with np.errstate(invalid="ignore"):
        assert not np.any(got < dist - 1e-12)


@pytest.mark.slow
@settings(max_examples=2000, deadline=None)
@given(
    st.lists(
        st.one_of(
            st.integers(min_value=-(2**31), max_value=2**31 - 1),
            st.integers(min_value=15_000, max_value=405_000),
            st.integers(min_value=100_000, max_value=180_000),
        ),
        min_size=3,
        max_size=3,
    ),
    st.one_of(
        st.integers(min_value=-(2**31), max_value=2**31 - 1),
        st.integers(min_value=-10, max_value=30_000),
        st.just(HALF_MDEG),
    ),
)
def test_beam_any_int32_input_is_an_error_or_within_1um(d: list[int], half: int) -> None:
    core = Core()
    robot = Robot()
    res = fit_beam(core, d, half)
    assert res.code in (*CODES, RC_ERR_ARG)
    if not 1 <= half <= 25_000:
        assert res.code == RC_ERR_ARG
        return
    if res.code == RC_OK:
        ref = beam_fit_um(robot, np.array(d), BeamConfig(half_angle_deg=half / 1000))
        want = np.array([ref.dx, ref.dy, ref.r]) / UM
        assert np.all(np.isfinite(want))
        got = np.array([res.dx_um, res.dy_um, res.r_um], float)
        assert np.max(np.abs(got - want)) <= TOL_UM
        got_q8 = np.array([res.dx_q8, res.dy_q8, res.r_q8], float) / 256
        assert np.max(np.abs(got_q8 - want)) <= TOL_Q8_UM
