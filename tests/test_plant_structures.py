"""Structures of the plant: centre-line geometry, closest points, surface distance, sections, bark,
and the local second-order model against the exact geometry."""

# ruff: noqa: N806

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ringclimb.hil.plant.structures import (
    STRUCTURE_KINDS,
    Bend,
    Helix,
    PalmTrunk,
    SBend,
    StraightTube,
    Structure,
    TiltedTube,
    ring_frame_on,
)
from ringclimb.hil.reference.rotation import euler_zyx_deg

ALL = [cls() for cls in STRUCTURE_KINDS.values()]
IDS = [s.kind for s in ALL]


def _normal_points(st_: Structure, s: np.ndarray, phi: np.ndarray, rho: np.ndarray) -> np.ndarray:
    ev = st_.evaluate(s)
    n1, n2 = st_.normal_frame_from_tangent(ev.tangent)
    return ev.centre + rho[:, None] * (np.cos(phi)[:, None] * n1 + np.sin(phi)[:, None] * n2)


@pytest.mark.parametrize("structure", ALL, ids=IDS)
def test_tangents_are_unit_and_the_derivatives_of_the_centre_line(structure: Structure) -> None:
    s = np.linspace(-0.3, structure.length + 0.3, 1501)
    ev = structure.evaluate(s)
    assert np.allclose(np.linalg.norm(ev.tangent, axis=1), 1.0, atol=1e-12)
    h = 1e-5
    dc = (structure.centre(s + h) - structure.centre(s - h)) / (2 * h)
    assert np.max(np.abs(dc - ev.tangent)) < 1e-8
    dt = (structure.tangent(s + h) - structure.tangent(s - h)) / (2 * h)
    # c'' jumps where an arc meets a straight (bends, the helix's lead-in)
    smooth = np.all(np.abs(np.linalg.norm(dt - ev.curvature, axis=1)) < 1e-5) or \
        isinstance(structure, Bend | SBend | Helix)
    assert smooth
    assert np.max(np.abs(np.einsum("ij,ij->i", ev.curvature, ev.tangent))) < 1e-9


@pytest.mark.parametrize("structure", ALL, ids=IDS)
def test_centre_line_is_continuous_and_parametrised_by_arc_length(structure: Structure) -> None:
    n = 200_001
    s = np.linspace(0.0, structure.length, n)
    c = structure.centre(s)
    chords = np.linalg.norm(np.diff(c, axis=0), axis=1)
    ds = structure.length / (n - 1)
    # each chord is the arc length minus a curvature term below 1e-12 m at this spacing
    assert np.max(np.abs(chords - ds)) < 1e-9
    assert abs(chords.sum() - structure.length) < 1e-6
    # no jump anywhere (segment junctions included)
    assert np.max(chords) < ds + 1e-12


@pytest.mark.parametrize("cls", [Bend, SBend])
def test_piecewise_junctions_join_with_continuous_tangents(cls: type[Structure]) -> None:
    st_ = cls()
    path = st_._path()  # noqa: SLF001 - the junctions are an implementation fact worth checking
    for s0 in path.starts[1:]:
        a, b = st_.evaluate(np.array([s0 - 1e-12, s0 + 1e-12])).centre
        ta, tb = st_.tangent(np.array([s0 - 1e-12, s0 + 1e-12]))
        assert np.linalg.norm(a - b) < 1e-11
        assert np.linalg.norm(ta - tb) < 1e-11


def test_bend_turns_30_degrees_on_a_2_m_arc() -> None:
    b = Bend()
    t_end = b.tangent(b.length)
    assert math.degrees(math.acos(t_end @ np.array([0.0, 0.0, 1.0]))) == pytest.approx(30.0,
                                                                                       abs=1e-9)
    # the arc's points are 2 m from its centre of curvature, at (2, 0, 1.5)
    s = np.linspace(b.straight_before_m, b.straight_before_m + b.arc_length_m, 50)
    d = np.linalg.norm(b.centre(s) - np.array([2.0, 0.0, 1.5]), axis=1)
    assert np.allclose(d, 2.0, atol=1e-12)
    assert b.min_curvature_radius() == pytest.approx(2.0)


def test_s_bend_ends_parallel_to_its_start_and_offset_sideways() -> None:
    sb = SBend(azimuth_deg=0.0)
    assert np.allclose(sb.tangent(sb.length), [0.0, 0.0, 1.0], atol=1e-12)
    end = sb.centre(sb.length)
    assert end[0] > 0.1 and abs(end[1]) < 1e-12


def test_tilted_tube_leans_by_its_tilt_toward_its_azimuth() -> None:
    tt = TiltedTube(tilt_deg=20.0, azimuth_deg=30.0)
    t = tt.tangent(1.0)
    assert math.degrees(math.acos(t[2])) == pytest.approx(20.0)
    assert math.degrees(math.atan2(t[1], t[0])) == pytest.approx(30.0)


def test_helix_curvature_and_pitch() -> None:
    h = Helix(helix_radius_m=0.3, pitch_m=6.0, straight_before_m=1.0)
    a, b = 0.3, 6.0 / (2 * math.pi)
    s = np.linspace(1.0, 6, 101)
    assert np.allclose(h.curvature(s), a / (a * a + b * b), rtol=1e-12)
    assert np.all(h.curvature(np.linspace(0, 0.999, 50)) == 0.0)  # the straight lead-in
    assert h.min_curvature_radius() == pytest.approx((a * a + b * b) / a)
    assert np.allclose(h.centre(0.0), 0.0, atol=1e-15)
    one_turn = 2 * math.pi * math.hypot(a, b)
    rise = h.centre(1.0 + one_turn) - h.centre(1.0)
    assert np.allclose(rise, [0.0, 0.0, 6.0], atol=1e-12)
    assert math.degrees(math.acos(h.tangent(0.5)[2])) == pytest.approx(math.degrees(
        math.atan(a / b)))


def test_palm_taper_lean_and_bow() -> None:
    p = PalmTrunk()
    assert p.radius(0.0) == pytest.approx(0.18)
    assert float(p.radius(p.evaluate(np.array(4.5)).s)) == pytest.approx(0.14)
    r_lo, r_hi = p.radius_range()
    assert (r_lo, r_hi) == (pytest.approx(0.14), pytest.approx(0.18))
    # radius of curvature of the bow: L²/(π² A) at the hump
    assert p.min_curvature_radius() == pytest.approx(4.0**2 / (math.pi**2 * 0.1), rel=1e-3)
    assert PalmTrunk(bow_m=0.0).min_curvature_radius() == math.inf


def test_palm_bark_is_deterministic_per_seed_and_bounded() -> None:
    rng = np.random.default_rng(0)
    s = rng.uniform(0, 4, 5000)
    phi = rng.uniform(-math.pi, math.pi, 5000)
    a = PalmTrunk(roughness_seed=11).roughness(s, phi)
    b = PalmTrunk(roughness_seed=11).roughness(s, phi)
    c = PalmTrunk(roughness_seed=12).roughness(s, phi)
    assert np.array_equal(a, b)
    assert not np.allclose(a, c)
    assert np.max(np.abs(a)) <= 3e-3
    assert np.max(np.abs(a)) > 1e-3  # it is really there
    assert np.std(a) > 3e-4
    assert not PalmTrunk(roughness_mm=0.0).roughness(s, phi).any()
    # periodic around the trunk
    assert np.allclose(PalmTrunk().roughness(s, phi + 2 * math.pi), PalmTrunk().roughness(s, phi),
                       atol=1e-15)


@pytest.mark.parametrize("structure", ALL, ids=IDS)
def test_closest_point_and_surface_distance_signs(structure: Structure) -> None:
    rng = np.random.default_rng(1)
    n = 400
    s = rng.uniform(0.2, structure.length - 0.2, n)
    phi = rng.uniform(-math.pi, math.pi, n)
    rho = rng.uniform(0.01, 0.3, n)
    P = _normal_points(structure, s, phi, rho)
    assert np.max(np.abs(structure.closest(P) - s)) < 1e-10
    assert np.max(np.abs(structure.closest(P, s_hint=s + 0.01) - s)) < 1e-10
    surface = structure.radius(s) + structure.roughness(s, phi)
    d = structure.surface_distance(P)
    assert np.max(np.abs(d - (rho - surface))) < 1e-10
    assert np.all((d > 0) == (rho > surface))
    on = _normal_points(structure, s, phi, surface)
    assert np.max(np.abs(structure.surface_distance(on))) < 1e-10
    assert np.allclose(structure.surface_point(s, phi), on, atol=1e-12)


@settings(max_examples=60, deadline=None)
@given(x=st.floats(-0.05, 0.05), y=st.floats(-0.05, 0.05), roll=st.floats(-10, 10),
       pitch=st.floats(-10, 10), s0=st.floats(0.5, 3.5), kind=st.sampled_from(IDS))
def test_cross_section_is_the_true_centre_in_the_ring_plane(
        x: float, y: float, roll: float, pitch: float, s0: float, kind: str) -> None:
    structure = STRUCTURE_KINDS[kind]()
    p, R = ring_frame_on(structure, s0)
    # shift the ring in its plane: the structure's centre is then at (−x, −y) in ring coordinates
    p_off = p + R @ np.array([x, y, 0.0])
    local, s = structure.cross_section(p_off, R)
    assert s == pytest.approx(s0, abs=1e-10)
    assert local == pytest.approx([-x, -y, 0.0], abs=1e-10)
    # tilted: the crossing lies in the plane and on the centre line
    Rt = R @ euler_zyx_deg(roll, pitch, 0.0)
    local, s = structure.cross_section(p_off, Rt)
    assert abs(local[2]) < 1e-10
    assert np.linalg.norm(p_off + Rt @ local - structure.centre(s)) < 1e-10


@pytest.mark.parametrize("structure", ALL, ids=IDS)
def test_ring_frame_on_the_centre_line(structure: Structure) -> None:
    p, R = ring_frame_on(structure, 1.0, yaw_deg=25.0)
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-14)
    assert np.linalg.det(R) == pytest.approx(1.0)
    assert np.allclose(R[:, 2], structure.tangent(1.0), atol=1e-14)
    assert np.allclose(p, structure.centre(1.0))


def _ring_points(structure: Structure, s0: float, rng: np.random.Generator) -> np.ndarray:
    """Points around a ring placed at s0: what the sensors, pads and gap checks query."""
    p, R = ring_frame_on(structure, s0)
    R = R @ euler_zyx_deg(*rng.uniform(-8, 8, 3))
    n = 500
    ang = rng.uniform(0, 2 * math.pi, n)
    rad = rng.uniform(0.1, 0.3, n)
    z = rng.uniform(-0.04, 0.04, n)
    return p + (rad * np.cos(ang))[:, None] * R[:, 0] + (rad * np.sin(ang))[:, None] * R[:, 1] \
        + z[:, None] * R[:, 2]


@pytest.mark.parametrize("structure", [StraightTube(), TiltedTube(), Helix(), PalmTrunk(),
                                       Bend(), SBend()], ids=lambda s: s.kind)
def test_local_model_matches_the_exact_surface_distance(structure: Structure) -> None:
    rng = np.random.default_rng(2)
    # away from curvature jumps (the bend's arc runs from 1.5 m): third order, micrometres
    s0 = 2.0 if isinstance(structure, Bend | SBend) else 1.7
    tube = structure.local_tube(s0)
    P = _ring_points(structure, s0, rng)
    exact = structure.surface_distance(P, s_hint=s0)
    err = np.max(np.abs(tube.signed_distance(P) - exact))
    assert err < (2e-5 if structure.roughness_amplitude else 1e-5), err


def test_local_model_error_at_a_curvature_jump_is_bounded() -> None:
    """Near a straight–arc junction the quadratic model misses the jump: Δκ u²/2 at most."""
    b = Bend()
    s0 = b.straight_before_m - 0.005  # just below the arc
    tube = b.local_tube(s0)
    rng = np.random.default_rng(3)
    P = _ring_points(b, s0, rng)
    u = b.closest(P, s_hint=s0) - s0
    err = np.abs(tube.signed_distance(P) - b.surface_distance(P, s_hint=s0))
    bound = 0.5 / b.bend_radius_m * np.maximum(u + 0.005, 0.0) ** 2 * 1.3 + 1e-6
    assert np.all(err <= bound)


def test_local_ray_hits_agree_with_the_exact_surface() -> None:
    rng = np.random.default_rng(4)
    for structure in (Bend(), Helix(), PalmTrunk(), TiltedTube()):
        s0 = 2.0
        p, R = ring_frame_on(structure, s0)
        tube = structure.local_tube(s0)
        ang = rng.uniform(0, 2 * math.pi, 64)
        e = np.stack([np.cos(ang), np.sin(ang), np.zeros(64)], 1) @ R.T
        q = p + 0.24 * e
        D = -e + 0.1 * rng.normal(size=(64, 3))
        D /= np.linalg.norm(D, axis=1, keepdims=True)
        t = tube.ray_hit(q, D, newton_steps=4)
        hit = q + t[:, None] * D
        assert np.max(np.abs(structure.surface_distance(hit, s_hint=s0))) < 2e-5
