"""Invariants: each one detected on a constructed state and in the plant; episodes; the true
centring error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ringclimb.hil.plant import InvariantMonitor, Plant, PlantConfig, TickState, check_tick
from ringclimb.hil.plant.actuators import LegConfig
from ringclimb.hil.plant.structures import Bend, StraightTube
from ringclimb.hil.robot import DEFAULT_ROBOT

ROBOT = DEFAULT_ROBOT
L_OK = np.full(6, 0.45)


def _state(**kw: object) -> TickState:
    base: dict[str, object] = dict(
        t_us=1_000_000, holding=(True, False), leg_lengths_m=L_OK, leg_setpoints_m=L_OK,
        legs_enabled=True, ring_gap_m=(0.09, 0.09), centring_error_m=(0.0, 0.001))
    base.update(kw)
    return TickState(**base)  # type: ignore[arg-type]


def _kinds(state: TickState) -> set[str]:
    return {f.kind for f in check_tick(state, ROBOT)}


def test_a_good_state_has_no_findings() -> None:
    assert check_tick(_state(), ROBOT) == []
    assert check_tick(_state(holding=(True, True)), ROBOT) == []  # both clamped, legs still


def test_each_invariant_is_detected() -> None:
    assert _kinds(_state(holding=(False, False))) == {"no_ring_holding", "fall"}
    moving = L_OK + np.array([0, 0, 2e-5, 0, 0, 0])
    assert _kinds(_state(holding=(True, True), leg_setpoints_m=moving)) == {
        "legs_driven_while_both_clamped"}
    # within the dead band (one feedback quantum) it is not a command to move
    assert _kinds(_state(holding=(True, True), leg_setpoints_m=L_OK + 5e-6)) == set()
    assert _kinds(_state(holding=(True, True), leg_setpoints_m=moving, legs_enabled=False)) \
        == set()
    long_leg = L_OK.copy()
    long_leg[3] = 0.5801
    f = check_tick(_state(leg_lengths_m=long_leg, leg_setpoints_m=long_leg), ROBOT)
    assert {(x.kind, x.where) for x in f} == {("leg_out_of_stroke", "leg 4"),
                                             ("leg_setpoint_out_of_stroke", "leg 4")}
    assert f[0].value == pytest.approx(1e-4)
    sp = L_OK.copy()
    sp[0] = 0.379
    assert _kinds(_state(leg_setpoints_m=sp)) == {"leg_setpoint_out_of_stroke"}
    f = check_tick(_state(ring_gap_m=(0.09, -0.002)), ROBOT)
    assert [(x.kind, x.where, x.value) for x in f] == [("ring_contact", "B", -0.002)]
    assert _kinds(_state(ring_gap_m=(0.0, 0.09))) == {"ring_contact"}
    assert _kinds(_state(fallen=True)) == {"fall"}
    assert _kinds(_state(kinematics_error="no convergence")) == {"kinematics"}


def test_monitor_merges_episodes_and_keeps_the_worst() -> None:
    mon = InvariantMonitor(ROBOT)
    for t, gap in [(0, 0.01), (1, -0.001), (2, -0.003), (3, -0.002), (4, 0.01), (5, -0.001)]:
        mon.update(_state(t_us=t * 20_000, ring_gap_m=(gap, 0.09),
                          centring_error_m=(0.001 * t, 0.0)))
    eps = mon.of_kind("ring_contact")
    assert len(eps) == 2
    assert eps[0].ticks == 3 and eps[0].worst == -0.003
    assert eps[0].t_start_s == pytest.approx(0.02) and eps[0].t_end_s == pytest.approx(0.06)
    assert mon.min_gap_m[0] == -0.003
    assert mon.max_centring_error_m == [pytest.approx(0.005), 0.0]
    d = mon.as_list()[0]
    assert d["kind"] == "ring_contact" and d["t_s"] == pytest.approx(0.02) and "touches" in str(
        d["what"])


def test_plant_fall_when_both_clamps_open() -> None:
    plant = Plant(StraightTube())
    L = plant.legs.position_m.copy()
    for _ in range(40):
        out = plant.step(0.02, L, (True, True))
    assert out.fallen and plant.fallen
    kinds = {v.kind for v in plant.monitor.violations}
    assert kinds == {"no_ring_holding", "fall"}
    assert all(v.ticks >= 1 for v in plant.monitor.violations)
    p0 = plant.pose(1)[0].copy()
    for _ in range(10):  # motion is no longer simulated
        plant.step(0.02, L + 0.01, (False, False))
    assert np.array_equal(plant.pose(1)[0], p0)
    assert np.array_equal(plant.legs.position_m, L)


def test_plant_legs_stall_when_both_rings_are_clamped() -> None:
    plant = Plant(StraightTube())
    L = plant.legs.position_m.copy()
    out = plant.step(0.02, L + 0.005, (False, False))
    assert np.array_equal(plant.legs.position_m, L)
    assert out.new_violations[0].kind == "legs_driven_while_both_clamped"
    for _ in range(5):
        plant.step(0.02, L + 0.005, (False, False))
    v = plant.monitor.of_kind("legs_driven_while_both_clamped")
    assert len(v) == 1 and v[0].ticks == 6 and v[0].worst == pytest.approx(0.005)


def test_plant_leg_stroke_invariants() -> None:
    plant = Plant(StraightTube())
    L = plant.legs.position_m.copy()
    for _ in range(31):
        plant.step(0.02, L, (False, True))
    sp = L.copy()
    sp[2] = 0.60
    for _ in range(20):
        plant.step(0.02, sp, (False, True))
    kinds = {v.kind for v in plant.monitor.violations}
    assert kinds == {"leg_setpoint_out_of_stroke"}
    # with end stops 10 mm beyond the stroke the leg itself leaves it
    plant = Plant(StraightTube(), PlantConfig(legs=LegConfig(overtravel_mm=10.0)))
    L = plant.legs.position_m.copy()
    for _ in range(31):
        plant.step(0.02, L, (False, True))
    sp = L.copy()
    sp[2] = 0.375
    for _ in range(300):
        plant.step(0.02, sp, (False, True))
    out = {(v.kind, v.where) for v in plant.monitor.violations}
    assert ("leg_out_of_stroke", "leg 3") in out


def test_plant_ring_contact_and_true_centring_error() -> None:
    plant = Plant(StraightTube())
    p, R = np.array([0.0, 0.0, 0.85]), np.eye(3)
    plant.set_ring_pose(1, p + R @ np.array([0.03, 0.04, 0.0]), R)
    t = plant.truth()
    assert t.centring_error_m[1] == pytest.approx(0.05, abs=1e-12)
    assert t.section_m[1] == pytest.approx([-0.03, -0.04], abs=1e-12)
    assert t.gap_m[1] == pytest.approx(0.09 - 0.05, abs=1e-6)
    xy, _ = plant.exact_section(1)
    assert xy == pytest.approx([-0.03, -0.04], abs=1e-12)
    plant.set_ring_pose(1, p + R @ np.array([0.095, 0.0, 0.0]), R)
    plant.step(0.02, plant.legs.position_m.copy(), (False, False))
    v = plant.monitor.of_kind("ring_contact")
    assert len(v) == 1 and v[0].where == "B" and v[0].worst == pytest.approx(-0.005, abs=1e-5)


def test_true_centring_error_on_a_bend_tilted_ring() -> None:
    """A ring in the arc, tilted and shifted: the local model's section agrees with the exact
    centre line's crossing of the ring plane."""
    from ringclimb.hil.plant.structures import ring_frame_on
    from ringclimb.hil.reference.rotation import euler_zyx_deg

    b = Bend()
    plant = Plant(b)
    p, R = ring_frame_on(b, 2.0)
    R = R @ euler_zyx_deg(3.0, -2.0, 10.0)
    plant.set_ring_pose(1, p + R @ np.array([0.01, -0.02, 0.0]), R)
    t = plant.truth()
    xy, s = plant.exact_section(1)
    assert t.section_m[1] == pytest.approx(xy, abs=2e-9)
    assert t.centring_error_m[1] == pytest.approx(math.hypot(*xy), abs=2e-9)
    assert t.s_m[1] == pytest.approx(s, abs=1e-7)


def test_the_monitors_quick_test_passes_exactly_the_ticks_without_findings() -> None:
    """InvariantMonitor skips check_tick when its quick test says every invariant holds: over
    random states near every limit (stroke ± its tolerance, the dead band, zero gaps, NaN) the
    quick test passes a state only when check_tick finds nothing, and passes every state
    without findings that has no NaN."""
    from ringclimb.hil.plant.invariants import _all_hold

    rng = np.random.default_rng(11)
    lo, hi = ROBOT.leg_min_um * 1e-6, ROBOT.leg_max_um * 1e-6
    edges = [lo, hi, lo - 1e-9, hi + 1e-9, lo - 2e-9, hi + 2e-9, 0.45, math.nan]
    both = passed = 0
    for _ in range(4000):
        lengths = np.where(rng.random(6) < 0.15, rng.choice(edges, 6), rng.uniform(lo, hi, 6))
        sp = None
        if rng.random() < 0.9:
            near = lengths + rng.choice([0.0, 5e-6, 10e-6, 10e-6 + 1e-12, 2e-5], 6)
            sp = np.where(rng.random(6) < 0.1, rng.choice(edges, 6), near)
        holding = (bool(rng.random() < 0.9), bool(rng.random() < 0.5))
        gaps = tuple(float(g) for g in rng.choice([0.05, 0.0, -1e-4, 1e-12, math.nan], 2,
                                                  p=[0.8, 0.05, 0.05, 0.05, 0.05]))
        st = _state(holding=holding, leg_lengths_m=lengths, leg_setpoints_m=sp,
                    legs_enabled=bool(rng.random() < 0.9), ring_gap_m=gaps,
                    fallen=bool(rng.random() < 0.02),
                    kinematics_error="singular" if rng.random() < 0.02 else "")
        quick, found = _all_hold(st, ROBOT, 10e-6), check_tick(st, ROBOT, 10e-6)
        if quick:
            passed += 1
            assert found == [], (st, found)
        has_nan = bool(np.isnan(lengths).any() or (sp is not None and np.isnan(sp).any())
                       or any(math.isnan(g) for g in gaps))
        if not found and not has_nan:
            assert quick, st
        both += holding[0] and holding[1]
    assert passed > 300 and both > 1000  # the states reach both sides of every test
