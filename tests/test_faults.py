"""Faults injected into a climb in the loop (hil/sim/faults.py, docs/faults.md).

Every registered kind (:data:`hil.sim.faults.FAULT_KINDS`) is checked the same way: the
scenario loader takes its keys and no other kind's, its fault acts at the hooks it declares and
nowhere else, the soak draws it within its ranges, docs/faults.md has its rows, and a climb with
it shows what its :class:`~hil.sim.faults.Expectation` says.  Each climb is a straight tube
250 mm with one fault, the host's recovery policy on (after a fault, once the injected fault is
over: `resume`, then climb what is left): no fall, no collision, no invariant violation; a fault
that must be detected is reported with its code within its bound; the robot then reaches the
target, or — where no safe automatic recovery exists — stays stopped with the fault reported
and both rings clamped."""

from __future__ import annotations

import copy
import dataclasses
import random
import tomllib
from pathlib import Path
from typing import Any

import pytest

from ringclimb.hil.plant.structures import StraightTube
from ringclimb.hil.sim.faults import (
    DOC,
    FAULT_KINDS,
    Fault,
    FaultInjector,
    doc_with_table,
    faulted_structure,
)
from ringclimb.hil.sim.scenario import (
    SCENARIO_DIR,
    ScenarioError,
    load_scenario,
    scenario_from_dict,
)
from ringclimb.hil.sim.simulation import Simulation
from ringclimb.hil.sim.soak import random_fault

CLIMB_MM = 250.0
KINDS = list(FAULT_KINDS)


def _with_faults(*tables: dict[str, Any]) -> dict[str, Any]:
    with (SCENARIO_DIR / "straight_tube.toml").open("rb") as f:
        d = tomllib.load(f)
    d["faults"] = [copy.deepcopy(t) for t in tables]
    return d


# ---- the registry, the loader, the injector, the soak and the docs: no firmware needed ---------


@pytest.mark.parametrize("kind", KINDS)
def test_the_loader_takes_the_keys_of_the_kind(kind: str) -> None:
    k = FAULT_KINDS[kind]
    assert set(k.keys) <= {f.name for f in dataclasses.fields(Fault)}
    assert set(k.expect.case) <= set(k.allowed_keys), k.expect.case
    sc = scenario_from_dict(_with_faults({"kind": kind, **k.expect.case}), Path("x.toml"))
    assert sc.faults == (Fault(kind=kind, **k.expect.case),)


def test_the_loader_refuses_a_key_of_another_kind_naming_the_kinds_keys() -> None:
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict(_with_faults({"kind": "frame_loss", "rate": 0.2, "sensor": 2}),
                           Path("x.toml"))
    assert str(exc.value) == ("x.toml: [[faults]] #1 'sensor' does not apply to kind "
                              "'frame_loss'; its keys: kind, at_s, duration_s, rate")
    with pytest.raises(ScenarioError) as exc:  # a bump is part of the surface all the run
        scenario_from_dict(_with_faults({"kind": "bump", "at_s": 3.0}), Path("x.toml"))
    assert "'at_s' does not apply to kind 'bump'" in str(exc.value)
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict(_with_faults({"kind": "sensor_dead", "sensr": 2}), Path("x.toml"))
    assert "[[faults]] #1 unknown key 'sensr'" in str(exc.value)
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict(_with_faults({"kind": "gremlin"}), Path("x.toml"))
    assert "kind = 'gremlin' is not allowed" in str(exc.value) and "'leg_stall'" in str(exc.value)
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict(_with_faults({"kind": "leg_stall", "leg": 7}), Path("x.toml"))
    assert "[[faults]] #1 leg = 7 is out of range: allowed 1 ≤ value ≤ 6" in str(exc.value)


def _effects(fault: Fault, t: float) -> tuple[set[str], FaultInjector]:
    """The hooks at which one fault changes anything at time t, and the injector probed."""
    protected = frozenset({0x100, 0x101})
    inj = FaultInjector((fault,), seed=3, protected_ids=protected)
    out: set[str] = set()
    for n in range(40):  # a spike fires with its rate; a stuck sensor shows once readings change
        us, echo = [150_000 + n, 151_000 + n, 152_000 + n], [True, True, True]
        if any(inj.sensor(t, ring, us, echo) != (us, echo) for ring in (0, 1)):
            out.add("sensor")
    frames = [(0x100 + n % 2, bytes([n, 1, 2, 3, 4, 5, 6, 7])) for n in range(40)]
    if any(inj.from_node(t, node, list(frames)) != frames for node in (0, 1, 2)):
        out.add("frame")
    if inj.cut_off(t, 1) or inj.cut_off(t, 2):
        out.add("cuts_off")
    if inj.stalled_legs(t):
        out.add("stalls_leg")
    if not (inj.clamp_reaches(t, 0) and inj.clamp_reaches(t, 1)):
        out.add("blocks_clamp")
    if inj.node_events(t):
        out.add("outage")
    if inj.host_silent(t):
        out.add("silences_host")
    if faulted_structure(StraightTube(), (fault,), 0.5) is not None:
        out.add("surface")
    return out, inj


@pytest.mark.parametrize("kind", KINDS)
def test_a_fault_acts_at_the_hooks_its_kind_declares_and_nowhere_else(kind: str) -> None:
    k = FAULT_KINDS[kind]
    fault = Fault(kind=kind, **k.expect.case)
    acts, inj = _effects(fault, fault.at_s + 0.01 if k.timed else 1.0)
    assert acts == k.hooks
    assert [i.kind for i in inj.log] == [kind]
    if k.timed:  # nothing before it begins, and nothing logged
        acts, inj = _effects(fault, fault.at_s - 0.5)
        assert acts == set() and inj.log == []


def test_the_injector_logs_a_fault_once_when_a_hook_first_finds_it_active() -> None:
    faults = (Fault(kind="leg_stall", at_s=2.0, duration_s=1.0, leg=4),
              Fault(kind="bump", magnitude_mm=5.0, length_mm=40.0, at_height_mm=80.0,
                    azimuth_deg=30.0),
              Fault(kind="frame_delay", at_s=1.0, node=1, delay_ms=250.0))
    inj = FaultInjector(faults)
    assert [(i.t_s, i.kind, i.detail) for i in inj.log] == [
        (0.0, "bump", "5 mm high, 40 mm long, 80 mm up, at 30 deg")]
    for t in (0.5, 1.5, 2.5, 2.6, 3.5):
        inj.stalled_legs(t)
        inj.from_node(t, 2, [])
    assert [(i.t_s, i.kind, i.detail) for i in inj.log[1:]] == [
        (1.5, "frame_delay", "node 1, 250 ms"), (2.5, "leg_stall", "leg 4")]
    assert inj.stalled_legs(2.5) == {3} and inj.stalled_legs(3.5) == set()


def test_a_delayed_frame_reaches_the_bus_late_and_in_order() -> None:
    inj = FaultInjector((Fault(kind="frame_delay", at_s=1.0, duration_s=1.0, node=2,
                               delay_ms=100.0),))
    a, b, c = (0x100, b"a"), (0x101, b"b"), (0x102, b"c")
    assert inj.from_node(1.00, 2, [a, b]) == []
    assert inj.from_node(1.00, 1, [c]) == [c]  # the other node's frames are not delayed
    assert inj.from_node(1.06, 2, []) == []
    assert inj.from_node(1.10, 2, [c]) == [a, b]
    assert inj.from_node(2.10, 2, [a]) == [c, a]  # the fault is over: the last one comes out


def test_the_soak_draws_every_kind_within_its_ranges_and_each_draw_loads() -> None:
    rng = random.Random(5)
    seen: dict[str, int] = dict.fromkeys(KINDS, 0)
    for _ in range(600):
        f = random_fault(rng, 60.0)
        k = FAULT_KINDS[f.kind]
        seen[f.kind] += 1
        assert 1.0 <= f.at_s <= 60.0
        if k.soak.duration_s is None:
            assert f.duration_s == 0.0
        else:
            lo, hi = k.soak.duration_s
            assert round(lo, 2) <= f.duration_s <= round(hi, 2), f
        lo, hi = k.soak.magnitude_mm
        assert lo - 0.05 <= abs(f.magnitude_mm) <= hi + 0.05, f
        assert k.soak.signed or f.magnitude_mm > 0.0
        table = {key: getattr(f, key) for key in k.allowed_keys}
        sc = scenario_from_dict(_with_faults(table), Path("x.toml"))
        assert all(getattr(sc.faults[0], key) == getattr(f, key) for key in k.allowed_keys)
    assert min(seen.values()) > 0, seen


def test_the_doc_lists_every_kind_from_the_registry() -> None:
    text = DOC.read_text(encoding="utf-8")
    assert doc_with_table(text) == text, "docs/faults.md is stale: run `make faults-doc`"
    for name, k in FAULT_KINDS.items():
        assert f"| `{name}`" in text and k.description in text, name
        code = k.expect.code
        if code is not None:  # the detection the test demands is the one the doc promises
            assert any(f"`{code.name}` ({int(code)})" in row.detection for row in k.doc), name


# ---- a climb per kind -------------------------------------------------------------------------


def run_with(fault: Fault, ringfw: Path, monkeypatch: pytest.MonkeyPatch) -> dict:
    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    sc = load_scenario("straight_tube").shortened(CLIMB_MM)
    sc = dataclasses.replace(sc, faults=(fault,))
    return Simulation(sc, None, progress=False, auto_resume=True).run().report


@pytest.mark.climb
@pytest.mark.parametrize("kind", KINDS)
def test_fault_is_detected_handled_safely_and_recovered(
    kind: str, ringfw: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    ex = FAULT_KINDS[kind].expect
    r = run_with(Fault(kind=kind, **ex.case), ringfw, monkeypatch)
    assert r["falls"] == 0 and r["collisions"] == 0, r
    assert r["invariant_violations"] == [], r["invariant_violations"]
    assert r["faults_injected"] and r["faults_injected"][0]["kind"] == kind
    t0 = r["faults_injected"][0]["t_s"]
    if ex.code is not None:
        hits = [f for f in r["faults"] if f["code"] == str(int(ex.code))]
        assert hits, (ex.code, r["faults"])
        assert t0 <= hits[0]["t_s"] <= t0 + ex.within_s, (hits[0], t0)
    if ex.reported_within_s is not None:
        assert r["faults"] and t0 <= r["faults"][0]["t_s"] <= t0 + ex.reported_within_s, \
            r["faults"]
    if ex.recovers:
        assert r["reached_height_mm"] >= CLIMB_MM - 30.0, r["reached_height_mm"]
        assert r["final_state"] in ("IDLE", "STOPPED"), r["final_state"]
    else:
        assert r["final_state"] == "FAULT"
        assert r["final_clamps_open"] == [0.0, 0.0]  # stopped safely: both rings clamped
    for bound in ex.bounds:
        assert bound.holds(r), (str(bound), bound.why, r[bound.key])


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
    from ringclimb.hil.sim.soak import classify, random_scenario

    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    rng = random.Random(1)
    for k in range(321):
        sc = random_scenario(rng, k)
    r = Simulation(sc, None, progress=False, auto_resume=True).run().report
    assert r["rejected_node_frames"] >= 1
    assert classify(r, sc.target_height_mm) != "unrecovered"
    assert r["falls"] == r["collisions"] == 0 and r["invariant_violations"] == []
