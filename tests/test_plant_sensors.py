"""Ultrasonic sensor model: beam axis against the reference readings, the cone's nearest echo,
noise, quantisation, no-echo, and the firing schedule."""

# ruff: noqa: N806

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from ringclimb.hil.plant.sensors import SensorConfig, SensorSchedule, UltrasonicModel
from ringclimb.hil.plant.structures import (
    Bend,
    Helix,
    PalmTrunk,
    StraightTube,
    TiltedTube,
    ring_frame_on,
)
from ringclimb.hil.reference.readings import beam_axis_readings_m
from ringclimb.hil.reference.rotation import euler_zyx_deg
from ringclimb.hil.robot import DEFAULT_ROBOT

ROBOT = DEFAULT_ROBOT
MODEL = UltrasonicModel(ROBOT)


def _ranges(model: UltrasonicModel, structure, p, R, which: str) -> np.ndarray:
    _, s = structure.cross_section(p, R)
    tube = structure.local_tube(float(s))
    return np.array([model.true_range(tube, p, R, k, which) for k in range(3)])


def _straight_ring(x: float, y: float, yaw_deg: float = 0.0):
    return np.array([x, y, 1.0]), euler_zyx_deg(0.0, 0.0, yaw_deg)


@settings(max_examples=80, deadline=None)
@given(x=st.floats(-0.06, 0.06), y=st.floats(-0.06, 0.06), r=st.floats(0.12, 0.2),
       yaw=st.floats(-180, 180))
def test_beam_axis_matches_the_reference_readings(x: float, y: float, r: float,
                                                  yaw: float) -> None:
    """Ring perpendicular to a straight tube: the paper's model is the reference, to 1e-9 m."""
    assume(math.hypot(x, y) + r < 0.235)  # the sensors outside the tube
    tube = StraightTube(radius_m=r)
    p, R = _straight_ring(x, y, yaw)
    got = _ranges(MODEL, tube, p, R, "beam_axis")
    centre_in_ring = R.T @ (np.array([0.0, 0.0, 1.0]) - p)
    ref = beam_axis_readings_m(ROBOT, centre_in_ring[:2], r)[0]
    assert np.allclose(got, ref, atol=1e-9, equal_nan=True)


@settings(max_examples=80, deadline=None)
@given(x=st.floats(-0.05, 0.05), y=st.floats(-0.05, 0.05), roll=st.floats(-6, 6),
       pitch=st.floats(-6, 6), kind=st.sampled_from(["straight", "tilted", "bend", "helix",
                                                      "palm"]))
def test_cone_reading_is_never_longer_than_the_beam_axis(x: float, y: float, roll: float,
                                                          pitch: float, kind: str) -> None:
    structure = {"straight": StraightTube(), "tilted": TiltedTube(), "bend": Bend(),
                 "helix": Helix(), "palm": PalmTrunk()}[kind]
    p, R = ring_frame_on(structure, 2.0)
    R = R @ euler_zyx_deg(roll, pitch, 0.0)
    p = p + R @ np.array([x, y, 0.0])
    cone = _ranges(MODEL, structure, p, R, "cone")
    axis = _ranges(MODEL, structure, p, R, "beam_axis")
    assert np.all(cone <= axis + 1e-12)


def test_cone_equals_beam_axis_where_the_surface_faces_the_beam() -> None:
    for structure in (StraightTube(), TiltedTube(), Bend(), Helix()):
        p, R = ring_frame_on(structure, 2.0, yaw_deg=17.0)
        cone = _ranges(MODEL, structure, p, R, "cone")
        axis = _ranges(MODEL, structure, p, R, "beam_axis")
        assert np.allclose(cone, axis, atol=1e-9)
        assert np.allclose(cone, 0.24 - 0.15, atol=1e-9)


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-0.03, 0.03), y=st.floats(-0.03, 0.03), yaw=st.floats(-180, 180))
def test_cone_reading_is_the_distance_to_the_structure_minus_its_radius(
        x: float, y: float, yaw: float) -> None:
    """Off-centre ring on a straight tube, foot of the perpendicular inside the cone: the nearest
    echo is |sensor − axis| − r (what the beam-aware centring uses)."""
    tube = StraightTube()
    p, R = _straight_ring(x, y, yaw)
    cone = _ranges(MODEL, tube, p, R, "cone")
    for k in range(3):
        q, b = MODEL.apex_and_axis(p, R, k)
        foot = -np.array([q[0], q[1], 0.0]) / math.hypot(q[0], q[1])
        if foot @ b >= math.cos(math.radians(12.0)):
            assert cone[k] == pytest.approx(math.hypot(q[0], q[1]) - 0.15, abs=1e-12)


def _brute_cone(q: np.ndarray, b: np.ndarray, z: np.ndarray, radius: float) -> float:
    """Dense rays on the cone boundary of a sensor looking at the straight tube x = y = 0."""
    e2 = np.cross(b, z)
    psi = np.linspace(0, 2 * math.pi, 200_000, endpoint=False)
    th = math.radians(12.0)
    D = math.cos(th) * b + math.sin(th) * (np.cos(psi)[:, None] * z + np.sin(psi)[:, None] * e2)
    a = D[:, 0] ** 2 + D[:, 1] ** 2
    bb = q[0] * D[:, 0] + q[1] * D[:, 1]
    c = q[0] ** 2 + q[1] ** 2 - radius**2
    disc = bb * bb - a * c
    t = np.where(disc >= 0, (-bb - np.sqrt(np.maximum(disc, 0))) / a, np.inf)
    return float(np.min(t))


def test_cone_boundary_minimum_against_dense_rays() -> None:
    """A tilted ring whose sensors see the tube obliquely: the nearest echo lies on the cone's
    boundary; 72 rays and the parabolic refinement find it to a micrometre."""
    tube = StraightTube()
    worst, cases = 0.0, 0
    rng = np.random.default_rng(5)
    for _ in range(6):
        p = np.array([*rng.uniform(-0.05, 0.05, 2), 1.0])
        R = euler_zyx_deg(*rng.uniform(-20, 20, 2), rng.uniform(-180, 180))
        cone = _ranges(MODEL, tube, p, R, "cone")
        for k in range(3):
            q, b = MODEL.apex_and_axis(p, R, k)
            ref = _brute_cone(q, b, R[:, 2], 0.15)
            axis_foot = -np.array([q[0], q[1], 0.0]) / math.hypot(q[0], q[1])
            if axis_foot @ b < math.cos(math.radians(12.0)) - 0.01:
                worst = max(worst, abs(cone[k] - ref))
                cases += 1
    assert cases >= 5
    assert worst < 1e-6


def test_noise_quantisation_and_determinism() -> None:
    model = UltrasonicModel(ROBOT, SensorConfig(noise_mm=1.0, quantum_mm=0.1))
    rng = np.random.default_rng(3)
    vals = np.array([model.measure(0.09, rng)[0] for _ in range(4000)])
    assert np.allclose(vals / 1e-4, np.rint(vals / 1e-4), atol=1e-9)  # on the 0.1 mm grid
    assert np.std(vals) == pytest.approx(1e-3, rel=0.06)
    assert np.mean(vals) == pytest.approx(0.09, abs=1e-4)
    again = np.array([model.measure(0.09, np.random.default_rng(3))[0] for _ in range(1)])
    assert again[0] == vals[0]
    quiet = UltrasonicModel(ROBOT, SensorConfig(noise_mm=0.0, quantum_mm=0.1))
    v, echo = quiet.measure(0.0912345, rng)
    assert echo and v == pytest.approx(0.0912, abs=1e-12)


def test_no_echo_beyond_range_below_range_and_on_a_miss() -> None:
    rng = np.random.default_rng(0)
    assert MODEL.measure(0.41, rng) == (0.0, False)
    assert MODEL.measure(0.019, rng) == (0.0, False)
    assert MODEL.measure(math.nan, rng) == (0.0, False)
    assert MODEL.measure(0.399, rng)[1]
    # a beam that misses the tube: ring shifted sideways so sensor 1 (90°) looks past it
    tube = StraightTube(radius_m=0.12)
    p, R = _straight_ring(0.14, 0.0)
    axis = _ranges(MODEL, tube, p, R, "beam_axis")
    assert math.isnan(axis[0]) and np.isfinite(axis[1:]).all()
    # a short-range robot sees nothing of a tube 90 mm away
    short = UltrasonicModel(dataclasses.replace(ROBOT, sensor_max_um=50_000))
    p, R = _straight_ring(0.0, 0.0)
    r = _ranges(short, StraightTube(), p, R, "cone")
    assert all(short.measure(v, rng) == (0.0, False) for v in r)


def test_schedule_fires_each_sensor_every_60_ms_in_turn() -> None:
    sch = SensorSchedule(60_000, 3, 0)
    fired = sch.fired(0, 180_000)
    assert fired == [(1, 20_000), (2, 40_000), (0, 60_000), (1, 80_000), (2, 100_000),
                     (0, 120_000), (1, 140_000), (2, 160_000), (0, 180_000)]
    assert sch.fired(-1, 0) == [(0, 0)]
    assert sch.sensor_at(100_000) == 2 and sch.sensor_at(100_001) is None
    # irregular steps see every firing exactly once
    t, seen = 0, []
    for dt in [7_000, 13_000, 1, 59_999, 20_000, 33_333] * 20:
        seen += sch.fired(t, t + dt)
        t += dt
    assert [f for f in seen] == sch.fired(0, t)
    times = [f[1] for f in seen]
    assert times == sorted(times) and len(set(times)) == len(times)
    ph = SensorSchedule(60_000, 3, 10_000)
    assert ph.fired(0, 60_000) == [(0, 10_000), (1, 30_000), (2, 50_000)]


def test_beam_axis_option_and_cone_differ_only_off_axis() -> None:
    cone = UltrasonicModel(ROBOT, SensorConfig(model="cone"))
    axis = UltrasonicModel(ROBOT, SensorConfig(model="beam_axis"))
    tube = StraightTube()
    p, R = _straight_ring(0.03, 0.0)
    t = tube.local_tube(1.0)
    c = [cone.true_range(t, p, R, k) for k in range(3)]
    a = [axis.true_range(t, p, R, k) for k in range(3)]
    ref = beam_axis_readings_m(ROBOT, np.array([-0.03, 0.0]), 0.15)[0]
    assert np.allclose(a, ref, atol=1e-12)
    assert c[0] < a[0] - 1e-4  # sensor at 90° sees the tube off its axis
