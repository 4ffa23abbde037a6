"""Faults injected into a climb in the loop (hil/sim/faults.py, docs/faults.md).

Each case climbs a straight tube 250 mm with one fault, the host's recovery policy on (after a
fault, once the injected fault is over: `resume`, then climb what is left).  For every fault:
no fall, no collision, no invariant violation; a fault that must be detected is reported with
its code within its bound; the robot then reaches the target, or — where no safe automatic
recovery exists — stays stopped with the fault reported and both rings clamped."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from ringclimb.hil.sim.faults import FAULT_KINDS, Fault
from ringclimb.hil.sim.scenario import load_scenario
from ringclimb.hil.sim.simulation import Simulation

CLIMB_MM = 250.0

# kind -> (fault fields, fault code that must be reported or None, within s, reaches target)
CASES: dict[str, tuple[dict, str | None, float, bool]] = {
    "sensor_no_echo": ({"at_s": 3.0, "duration_s": 0.1, "ring": "B"}, None, 0.0, True),
    "sensor_dead": ({"at_s": 3.0, "duration_s": 8.0, "ring": "B", "sensor": 2}, "2", 4.0, True),
    "sensor_stuck": ({"at_s": 3.0, "duration_s": 8.0, "ring": "B", "sensor": 3}, "2", 4.0,
                     True),
    "sensor_spike": ({"at_s": 2.0, "duration_s": 20.0, "ring": "B", "rate": 0.3,
                      "magnitude_mm": 40.0}, None, 0.0, True),
    "frame_loss": ({"at_s": 2.0, "duration_s": 20.0, "rate": 0.2}, None, 0.0, True),
    "frame_corrupt": ({"at_s": 2.0, "duration_s": 20.0, "rate": 0.2}, None, 0.0, True),
    "frame_delay": ({"at_s": 5.0, "duration_s": 3.0, "node": 2, "delay_ms": 400.0}, "1", 1.0,
                    True),
    "bus_restart": ({"at_s": 5.0, "duration_s": 1.0}, None, 0.0, True),
    "node_cut_off": ({"at_s": 5.0, "duration_s": 3.0, "node": 2}, "1", 1.5, True),
    "node_restart": ({"at_s": 5.0, "duration_s": 1.0, "node": 1}, "21", 2.0, False),
    "node_power_loss": ({"at_s": 5.0, "duration_s": 3.0, "node": 2}, None, 3.0, True),
    "host_silent": ({"at_s": 3.0}, None, 0.0, True),
    "leg_stall": ({"at_s": 4.0, "duration_s": 6.0, "leg": 2}, "6", 0.2, True),
    "clamp_no_reach": ({"at_s": 2.0, "duration_s": 12.0, "ring": "B"}, "4", 10.0, True),
    "bump": ({"at_height_mm": 120.0, "magnitude_mm": 20.0, "length_mm": 80.0}, None, 0.0, True),
}


def test_every_fault_kind_has_a_case() -> None:
    assert set(CASES) == set(FAULT_KINDS)


def run_with(fault: Fault, ringfw: Path, monkeypatch: pytest.MonkeyPatch) -> dict:
    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    sc = load_scenario("straight_tube").shortened(CLIMB_MM)
    sc = dataclasses.replace(sc, faults=(fault,))
    return Simulation(sc, None, progress=False, auto_resume=True).run().report


@pytest.mark.climb
@pytest.mark.parametrize("kind", list(CASES))
def test_fault_is_detected_handled_safely_and_recovered(
    kind: str, ringfw: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    fields, code, within_s, reaches = CASES[kind]
    fault = Fault(kind=kind, **fields)
    r = run_with(fault, ringfw, monkeypatch)
    assert r["falls"] == 0 and r["collisions"] == 0, r
    assert r["invariant_violations"] == [], r["invariant_violations"]
    assert r["faults_injected"] and r["faults_injected"][0]["kind"] == kind
    t0 = r["faults_injected"][0]["t_s"]
    if code is not None:
        hits = [f for f in r["faults"] if f["code"] == code]
        assert hits, r["faults"]
        assert t0 <= hits[0]["t_s"] <= t0 + within_s, (hits[0], t0)
    if kind == "node_power_loss":
        # node 2 gone: node 1 sees the lost centring or the stale clamp state, whichever its
        # state waits for first
        assert r["faults"] and t0 <= r["faults"][0]["t_s"] <= t0 + within_s, r["faults"]
    if reaches:
        assert r["reached_height_mm"] >= CLIMB_MM - 30.0, r["reached_height_mm"]
        assert r["final_state"] in ("IDLE", "STOPPED"), r["final_state"]
    else:
        assert r["final_state"] == "FAULT"
        assert r["final_clamps_open"] == [0.0, 0.0]  # stopped safely: both rings clamped
    if kind == "bump":
        # the rings pass it: 88 mm of least ring-surface gap on this tube without it, 68 with it
        assert r["min_gap_mm"] < 75.0, r["min_gap_mm"]
    if kind == "host_silent":
        assert r["returned_home_error_mm"] > 100.0  # the home command never went out


@pytest.mark.climb
def test_a_short_soak_is_safe(ringfw: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A handful of randomised runs (`ringclimb soak`; `make bench` runs 200): structures,
    noise, one to three random faults each."""
    from ringclimb.hil.sim.soak import soak

    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    totals, rows = soak(6, seed=11, progress=False)
    assert totals["runs"] == 6 and totals["faults_injected"] >= 6
    assert totals["falls"] == totals["collisions"] == totals["invariant_violations"] == 0, rows
    assert totals["unrecovered"] == 0, [r for r in rows if r["outcome"] == "unrecovered"]


@pytest.mark.climb
def test_a_leg_that_stalls_while_a_ring_moves_stops_the_legs_before_contact(
    ringfw: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Soak run 808 (seed 1): on the palm, leg 4 stalls while ring A moves (with sensor spikes
    and a bump). Caught only at the motion's deadline, the other five legs pulled ring A onto the
    trunk (−3.2 mm); the following-error check stops the legs within a few ticks."""
    import random

    from ringclimb.hil.sim.soak import random_scenario

    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    rng = random.Random(1)
    for k in range(809):
        sc = random_scenario(rng, k)
    assert sc.name == "palm_trunk-soak808"
    stall = next(f for f in sc.faults if f.kind == "leg_stall")
    r = Simulation(sc, None, progress=False, auto_resume=True).run().report
    assert r["collisions"] == 0 and r["falls"] == 0 and r["invariant_violations"] == []
    hits = [f for f in r["faults"] if f["code"] == "6"]
    assert hits and stall.at_s <= hits[0]["t_s"] <= stall.at_s + 2.0, r["faults"]
    assert r["reached_height_mm"] >= sc.target_height_mm - 30.0


@pytest.mark.climb
def test_a_corrupted_ack_is_rejected_by_the_host_not_a_crash(
    ringfw: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Soak run 320 (seed 1) once crashed the host: a corrupted CommandAck decoded to a command
    number the DBC does not have.  The host E2E-checks safety frames before decoding them."""
    import random

    from ringclimb.hil.sim.soak import classify, random_scenario

    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    rng = random.Random(1)
    for k in range(321):
        sc = random_scenario(rng, k)
    r = Simulation(sc, None, progress=False, auto_resume=True).run().report
    assert r["rejected_node_frames"] >= 1
    assert classify(r, sc.target_height_mm) != "unrecovered"
    assert r["falls"] == r["collisions"] == 0 and r["invariant_violations"] == []
