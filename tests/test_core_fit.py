"""Circle-fit centring in fixed point against the float64 three-point reference (≤ 1 µm)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ringclimb.hil.bindings.core import RC_ERR_DEGENERATE, RC_ERR_RANGE, RC_OK, Core
from ringclimb.hil.reference.circle import circle_from_readings
from ringclimb.hil.reference.readings import beam_axis_readings_um
from ringclimb.hil.robot import UM, Robot

TOL_UM = 1.0


def random_cases(robot: Robot, n: int, seed: int) -> np.ndarray:
    """n reading triples (µm): 3/4 from structures (radius 50–230 mm, centre up to 100 mm off and
    inside the structure) quantised to the µm, 1/4 arbitrary readings across the valid range."""
    rng = np.random.default_rng(seed)
    m = 2 * n
    radius = rng.uniform(0.05, 0.23, size=m)
    off = rng.uniform(0, 1, size=m) * np.minimum(0.1, 0.9 * radius)
    phi = rng.uniform(0, 2 * np.pi, size=m)
    centre = np.stack([off * np.cos(phi), off * np.sin(phi)], axis=1)
    d_um = np.rint(beam_axis_readings_um(robot, centre, radius)).astype(np.int64)
    keep = np.all((d_um >= robot.sensor_min_um) & (d_um <= robot.sensor_max_um), axis=1)
    geo = d_um[keep][: 3 * n // 4]
    arb = rng.integers(robot.sensor_min_um, robot.sensor_max_um + 1, size=(n - len(geo), 3))
    return np.concatenate([geo, arb])


def check_against_reference(core: Core, robot: Robot, d_um: np.ndarray) -> float:
    out, code = core.fit_batch(d_um)
    ref = circle_from_readings(robot, d_um * UM)
    ok = code == RC_OK
    # the firmware's degeneracy criterion is a radius cap; the reference's is a shape ratio
    assert not np.any(ok & ref.degenerate), "firmware accepted points the reference calls collinear"
    clear = ~ref.degenerate & (np.hypot(ref.dx, ref.dy) < 0.9) & (ref.r < 0.9)
    assert np.all(ok[clear]), "firmware refused a well-conditioned fit"
    err = np.max(
        np.abs(out[ok, :3] - np.stack([ref.dx, ref.dy, ref.r], axis=1)[ok] / UM), initial=0.0
    )
    # the 1/256 µm outputs agree to within a rounding step too
    err_q8 = np.max(
        np.abs(out[ok, 3:] / 256.0 - np.stack([ref.dx, ref.dy, ref.r], axis=1)[ok] / UM),
        initial=0.0,
    )
    assert err_q8 <= 0.01
    return float(err)


def test_fit_100k_random_cases_within_1um(core: Core, robot: Robot) -> None:
    d_um = random_cases(robot, 100_000, seed=10)
    assert len(d_um) == 100_000
    err = check_against_reference(core, robot, d_um)
    assert err <= TOL_UM, err


def test_fit_centred_tube_is_exact(core: Core) -> None:
    r = core.fit((140_000, 140_000, 140_000))
    assert (r.code, r.dx_um, r.dy_um, r.r_um) == (RC_OK, 0, 0, 100_000)


def test_fit_readings_out_of_range(core: Core, robot: Robot) -> None:
    lo, hi = robot.sensor_min_um, robot.sensor_max_um
    for bad in (lo - 1, hi + 1, 0, -1, -(2**31), 2**31 - 1):
        for k in range(3):
            d = [150_000, 150_000, 150_000]
            d[k] = bad
            assert core.fit(d).code == RC_ERR_RANGE, (k, bad)
    assert core.fit((lo, lo, lo)).code == RC_OK
    assert core.fit((hi, hi, hi)).code == RC_OK  # all points 160 mm beyond centre: a circle


def test_fit_collinear_and_nearly_collinear(core: Core, robot: Robot) -> None:
    s = robot.sensor_radius_um
    for c in (10_000, 50_000, 80_000):
        # points on the line y = c: rho1 = c, rho2 = rho3 = -2c
        d = (s - c, s + 2 * c, s + 2 * c)
        assert core.fit(d).code == RC_ERR_DEGENERATE
        for eps in (-3, -1, 1, 3):
            assert core.fit((d[0] + eps, d[1], d[2])).code == RC_ERR_DEGENERATE


def test_fit_sweep_near_the_degeneracy_boundary(core: Core, robot: Robot) -> None:
    """Walk from collinear to well-conditioned: the verdict flips once and results stay exact."""
    s = robot.sensor_radius_um
    c = 50_000
    steps = np.unique(np.round(np.geomspace(1, 200_000, 400)).astype(np.int64))
    d = np.stack([np.full_like(steps, s - c), s + 2 * c - steps, np.full_like(steps, s + 2 * c)], 1)
    d = d[(d >= robot.sensor_min_um).all(1) & (d <= robot.sensor_max_um).all(1)]
    out, code = core.fit_batch(d)
    ok = code == RC_OK
    first = int(np.argmax(ok))
    assert ok[first:].all() and not ok[:first].any()
    radius = np.abs(out[ok, 2])
    assert radius.max() <= core.robot.fit_max_radius_um
    check_against_reference(core, robot, d[ok])


@pytest.mark.slow
@settings(max_examples=2000, deadline=None)
@given(
    st.lists(
        st.one_of(
            st.integers(min_value=-(2**31), max_value=2**31 - 1),
            st.integers(min_value=15_000, max_value=405_000),
        ),
        min_size=3,
        max_size=3,
    )
)
def test_fit_any_int32_input_is_an_error_or_exact(d: list[int]) -> None:
    core = Core()
    robot = Robot()
    res = core.fit(d)
    assert res.code in (RC_OK, RC_ERR_RANGE, RC_ERR_DEGENERATE)
    if res.code == RC_OK:
        ref = circle_from_readings(robot, np.array(d, float) * UM)
        assert not ref.degenerate
        got = np.array([res.dx_um, res.dy_um, res.r_um], float)
        assert np.max(np.abs(got - np.array([ref.dx, ref.dy, ref.r]) / UM)) <= TOL_UM
