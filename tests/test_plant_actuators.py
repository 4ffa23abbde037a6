"""Leg drives (rate limit, end stops, quantised feedback, fault hook) and clamps (timing, the
pads-must-reach rule), alone and in the plant."""

from __future__ import annotations

import numpy as np
import pytest

from ringclimb.hil.plant import Plant, PlantConfig
from ringclimb.hil.plant.actuators import Clamp, ClampConfig, LegActuators, LegConfig
from ringclimb.hil.plant.structures import StraightTube
from ringclimb.hil.robot import DEFAULT_ROBOT

ROBOT = DEFAULT_ROBOT
MM = 1e-3


def _legs(start_mm: float = 400.0, **kw: float) -> LegActuators:
    return LegActuators(ROBOT, LegConfig(**kw), np.full(6, start_mm * MM))


@pytest.mark.parametrize("dt_us", [20_000, 7_000, 33_333])
def test_legs_follow_at_25_mm_s_and_never_overshoot(dt_us: int) -> None:
    legs = _legs()
    target = np.array([450.0, 350.0, 400.0, 430.004, 399.99, 580.0]) * MM
    t, hist = 0, [legs.position_m.copy()]
    while t < 10_000_000:
        legs.step(t, dt_us, target)
        t += dt_us
        hist.append(legs.position_m.copy())
    h = np.array(hist)
    steps = np.abs(np.diff(h, axis=0))
    assert np.max(steps) <= 25e-3 * dt_us * 1e-6 + 1e-15
    expect = np.clip(target, 0.38, 0.58)
    assert np.array_equal(h[-1], expect)  # arrives exactly
    # monotonic toward the target: never beyond it
    for i in range(6):
        lo, hi = sorted((0.4, expect[i]))
        assert np.all((h[:, i] >= lo - 1e-15) & (h[:, i] <= hi + 1e-15))
    # 50 mm at 25 mm/s: 2 s, to the tick
    arrive = int(np.argmax(h[:, 0] == expect[0]))
    assert arrive * dt_us == pytest.approx(2_000_000, abs=dt_us)


def test_end_stops_and_their_bits() -> None:
    legs = _legs(575.0)
    for t in range(0, 2_000_000, 20_000):
        legs.step(t, 20_000, np.array([600, 575, 575, 575, 575, 370]) * MM)
    assert legs.position_m[0] == pytest.approx(0.58)
    assert legs.end_stop_mask == 0b000001
    legs2 = _legs(385.0)
    for t in range(0, 2_000_000, 20_000):
        legs2.step(t, 20_000, np.array([385, 385, 385, 385, 385, 370]) * MM)
    assert legs2.position_m[5] == pytest.approx(0.38)
    assert legs2.end_stop_mask == 0b100000
    wide = _legs(575.0, overtravel_mm=10.0)
    for t in range(0, 2_000_000, 20_000):
        wide.step(t, 20_000, np.full(6, 0.6))
    assert np.allclose(wide.position_m, 0.59)


def test_feedback_is_quantised_to_10_um() -> None:
    legs = LegActuators(ROBOT, LegConfig(), np.array([400.004, 400.006, 400.0149, 400.0151,
                                                      399.995, 450.0]) * MM)
    assert legs.reported_10um == (40000, 40001, 40001, 40002, 40000, 45000)
    assert np.allclose(legs.reported_m, np.array(legs.reported_10um) * 1e-5, atol=1e-15)


def test_legs_hold_without_setpoints_disabled_blocked_or_stalled() -> None:
    legs = _legs()
    sp = np.full(6, 0.45)
    assert not legs.step(0, 20_000, None)
    assert not legs.step(0, 20_000, sp, enable=False)
    assert not legs.step(0, 20_000, sp, blocked=True)
    assert np.all(legs.position_m == 0.4)

    def hook(t_us: int, pos: np.ndarray, setp: np.ndarray | None):
        stall = np.array([False, True, False, False, False, False])
        return stall, stall

    faulty = LegActuators(ROBOT, LegConfig(), np.full(6, 0.4), fault_hook=hook)
    faulty.step(0, 20_000, sp)
    assert faulty.position_m[1] == 0.4 and faulty.position_m[0] > 0.4
    assert faulty.drive_fault_mask == 0b10


def test_start_outside_the_stops_is_refused() -> None:
    with pytest.raises(ValueError, match="outside the end stops"):
        _legs(600.0)


def test_clamp_opens_and_closes_in_0_6_s() -> None:
    c = Clamp(ClampConfig())
    assert c.closed_switch and not c.open_switch
    t, opened_at = 0, None
    while opened_at is None:
        c.step(20_000, release=True)
        t += 20_000
        assert not c.closed_switch
        if c.open_switch:
            opened_at = t
    assert opened_at == 600_000
    t, closed_at = 0, None
    while closed_at is None:
        c.step(20_000, release=False)
        t += 20_000
        if c.closed_switch:
            closed_at = t
    assert closed_at == 600_000
    # reversing half way goes back from where it is
    c.step(300_000, release=True)
    assert c.fraction == pytest.approx(0.5)
    c.step(100_000, release=False)
    assert c.fraction == pytest.approx(4 / 6)
    c.step(200_000, release=False)
    assert c.closed_switch


def test_pads_contact_only_when_they_reach_the_surface() -> None:
    cfg = ClampConfig()  # reach 120 mm, contact after 1 mm of spring travel
    c = Clamp(cfg, closed=False)
    gaps = (0.090, 0.090, 0.090)  # tube r = 150 mm, centred
    t, contact_at = 0, None
    while t < 600_000:
        c.step(10_000, release=False)
        t += 10_000
        if contact_at is None and c.holding(gaps):
            contact_at = t
    # the pads touch at 90 mm of their 120 mm reach, the switches 1 mm later: 0.455 s
    assert contact_at == pytest.approx(0.091 / 0.12 * 600_000, abs=10_000)
    assert c.closed_switch and c.holding(gaps)
    far = (0.090, 0.1195, 0.090)  # one pad cannot compress its spring by 1 mm
    assert c.contacts(far) == (True, False, True)
    assert not c.holding(far)
    assert Clamp.contact_mask(c.contacts(far)) == 0b101
    assert not c.holding((0.09, float("nan"), 0.09))  # a pad that misses the structure


def test_plant_refuses_a_structure_the_pads_cannot_reach() -> None:
    with pytest.raises(ValueError, match="pads do not reach"):
        Plant(StraightTube(radius_m=0.11))


def test_clamp_in_the_plant_closed_not_holding() -> None:
    """A ring that closes where a pad cannot reach: closed switch on, that pad's contact off,
    not holding (and shorter pads refuse the start altogether)."""
    plant = Plant(StraightTube())
    L = plant.legs.position_m.copy()
    for _ in range(31):
        plant.step(0.02, L, (False, True))  # open B
    p, R = plant.pose(1)
    # B 35 mm off the tube's axis, away from pad 3 (270°): its gap grows to 125 mm > 120 mm reach
    plant.set_ring_pose(1, p + R @ np.array([0.0, -0.035, 0.0]), R)
    for _ in range(31):
        out = plant.step(0.02, L, (False, False))
    assert out.closed_switch[1]
    assert out.pad_contact[1] == 0b011
    assert plant.holding() == (True, False)
    short = PlantConfig(clamps=ClampConfig(pad_reach_mm=90.5))  # gaps 90 mm + 1 mm travel
    with pytest.raises(ValueError, match="pads do not reach"):
        Plant(StraightTube(), short)


def test_plant_clamp_timeline_and_switches() -> None:
    plant = Plant(StraightTube())
    L = plant.legs.position_m.copy()
    outs = [plant.step(0.02, L, (False, True)) for _ in range(35)]
    contact_lost = next(i for i, o in enumerate(outs) if o.pad_contact[1] != 0b111)
    opened = next(i for i, o in enumerate(outs) if o.open_switch[1])
    assert (opened + 1) * 20 == 600  # open switch after 0.6 s
    assert contact_lost < opened
    assert all(o.pad_contact[0] == 0b111 and o.closed_switch[0] for o in outs)
    outs = [plant.step(0.02, L, (False, False)) for _ in range(35)]
    closed = next(i for i, o in enumerate(outs) if o.closed_switch[1])
    assert (closed + 1) * 20 == 600
    assert outs[-1].pad_contact == (0b111, 0b111)
    assert plant.monitor.count == 0
