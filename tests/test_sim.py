"""A climb in the loop, run as a user runs it (`ringclimb sim`): both firmware nodes +
plant + oracles, lock-step over the bus; then the report, the trace and the plots.

It runs in a child process: the plots' image libraries do not belong in the sanitizer-preloaded
test process (the firmware nodes it starts are the sanitizer build all the same)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from ringclimb.hil.bindings.core import ROOT
from ringclimb.hil.sim.scenario import list_scenarios


def sim_cli(ringfw: Path, out: Path, scenario: str, height_mm: int, *extra: str) -> dict:
    """Run `ringclimb sim SCENARIO --height H --out OUT [EXTRA..]`; return its report (exit code
    checked against the report's verdict)."""
    env = dict(os.environ, RINGCLIMB_FW=str(ringfw))
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "ringclimb",
            "sim",
            scenario,
            "--height",
            str(height_mm),
            "--out",
            str(out),
            *extra,
        ],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
        env=env,
    )
    report = json.loads((out / "report.json").read_text())
    assert proc.returncode == (0 if report["result"] == "pass" else 1), proc.stderr
    return report


@pytest.mark.climb
def test_straight_tube_climb_and_home(tmp_path: Path, ringfw: Path) -> None:
    out = tmp_path / "sim"
    r = sim_cli(ringfw, out, "straight_tube", 200)
    assert r["result"] == "pass", r["checks"]
    assert r["invariant_violations"] == [], r["invariant_violations"]
    assert r["falls"] == 0 and r["collisions"] == 0
    assert r["ik_checked"] >= 10 and r["fit_checked"] >= 50
    assert r["ik_max_err_um"] <= 1.0 and r["fit_max_err_um"] <= 1.0
    assert r["oracle_failures"] == []
    assert r["reached_height_mm"] >= 195.0
    assert r["returned_home_error_mm"] <= 1.0
    assert r["final_state"] == "IDLE" and r["faults"] == []
    assert r["rejected_plant_inputs"] == 0
    for name in ("report.md", "trace.log", "legs.png", "path3d.png", "centring.png", "clamps.png"):
        assert (out / name).stat().st_size > 0, name
    # the trace is candump format and decodes with the DBC
    lines = [
        ln for ln in (out / "trace.log").read_text().splitlines() if " 7E0#" in ln or " 121#" in ln
    ][:400]
    dec = subprocess.run(
        [
            sys.executable,
            "-m",
            "cantools",
            "decode",
            "--single-line",
            str(ROOT / "protocol" / "ringclimb.dbc"),
        ],
        input="\n".join(lines),
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert dec.returncode == 0 and "SimTick(" in dec.stdout and "IkLegs_N1(" in dec.stdout


def _run(ringfw: Path, monkeypatch: pytest.MonkeyPatch, *commands: tuple) -> dict:
    import dataclasses

    from ringclimb.hil.sim.scenario import Command, load_scenario
    from ringclimb.hil.sim.simulation import Simulation

    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    sc = load_scenario("straight_tube")
    sc = dataclasses.replace(
        sc, commands=tuple(Command(command=c, mm=mm, at_s=at) for at, c, mm in commands)
    )
    return Simulation(sc, None, progress=False).run().report


def test_placement_uses_only_the_allowed_cpus(monkeypatch: pytest.MonkeyPatch) -> None:
    from ringclimb.hil.sim import simulation as sim
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {3, 5, 6}, raising=False)
    assert sim.placement() == ({3}, {5, 6})
    monkeypatch.setattr(os, "sched_getaffinity", lambda pid: {4}, raising=False)
    assert sim.placement() is None


@pytest.mark.climb
@pytest.mark.skipif(not hasattr(os, "sched_getaffinity"), reason="no CPU affinity here")
def test_a_pinned_run_leaves_the_callers_affinity_as_it_was(
    ringfw: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    before = os.sched_getaffinity(0)
    seen: list[set[int]] = []
    import ringclimb.hil.sim.simulation

    run = ringclimb.hil.sim.simulation.Simulation._run

    def spy(self: ringclimb.hil.sim.simulation.Simulation, *args: object) -> object:
        seen.append(os.sched_getaffinity(0))
        seen.extend(os.sched_getaffinity(p.pid) for p in self._procs.values())
        return run(self, *args)

    monkeypatch.setattr(ringclimb.hil.sim.simulation.Simulation, "_run", spy)
    r = _run(ringfw, monkeypatch, (0.5, "climb", 10.0))
    assert r["reached_height_mm"] >= 5.0
    assert os.sched_getaffinity(0) == before
    place = ringclimb.hil.sim.simulation.placement()
    if place is None:
        assert seen == [before] * 3
    else:
        assert seen == [place[0]] * 3  # the runner and both nodes, on one of the allowed CPUs


@pytest.mark.climb
def test_stop_mid_phase_finishes_the_interval_and_clamps(
    ringfw: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    r = _run(ringfw, monkeypatch, (0.5, "climb", 500.0), (6.0, "stop", 0.0))
    assert r["final_state"] == "STOPPED", r
    assert r["invariant_violations"] == [] and r["falls"] == 0
    assert r["final_clamps_open"] == [0.0, 0.0]  # both rings clamped
    assert r["intervals"] >= 2 and r["sim_time_s"] < 30


@pytest.mark.climb
def test_estop_mid_motion_freezes_legs_and_clamps(
    ringfw: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    r = _run(ringfw, monkeypatch, (0.5, "climb", 500.0), (6.5, "estop", 0.0))
    assert r["final_state"] == "ESTOP", r
    assert r["invariant_violations"] == [] and r["falls"] == 0
    assert r["final_clamps_open"] == [0.0, 0.0]  # the free ring clamped
    assert r["sim_time_s"] < 10


@pytest.mark.climb
@pytest.mark.parametrize("scenario", list_scenarios())
def test_every_shipped_scenario_passes_its_expectations_on_a_short_climb(
    tmp_path: Path, ringfw: Path, scenario: str
) -> None:
    """Each scenario, climbs capped at 150 mm (the full heights run in `make demo`/bench)."""
    r = sim_cli(ringfw, tmp_path, scenario, 150)
    assert r["result"] == "pass", r["checks"]
    assert r["invariant_violations"] == [] and r["falls"] == 0 and r["collisions"] == 0
    assert r["ik_max_err_um"] <= 1.0 and r["fit_max_err_um"] <= 1.0
    # the oracle process checked every interval of the trace, as a check in this process does
    stats = recheck_oracles(tmp_path / "trace.log", scenario)
    assert stats.ik_checked == r["ik_checked"] == r["intervals"] and stats.ik_checked > 0
    assert stats.fit_checked == r["fit_checked"] and stats.fit_checked > 0
    assert (stats.ik_max_err_um, stats.fit_max_err_um) == (r["ik_max_err_um"],
                                                           r["fit_max_err_um"])
    assert stats.failures[:20] == r["oracle_failures"]


def recheck_oracles(trace: Path, scenario: str):
    """The oracles over a trace's Centring/IkPose/IkLegs frames, in this process."""
    from ringclimb.hil.sim.oracle_worker import OracleWorker
    from ringclimb.hil.sim.scenario import load_scenario
    from ringclimb.host.telemetry import split_name
    from ringclimb.protocol.db import database

    db = database()
    ids = {m.frame_id for m in db.messages
           if split_name(m.name)[0] in ("Centring", "IkPose", "IkLegs")}
    worker = OracleWorker(load_scenario(scenario).robot, db, process=False)
    assert worker.in_process
    for line in trace.read_text().splitlines():
        stamp, _, frame = line.split(" ")
        fid_hex, data_hex = frame.split("#")
        fid = int(fid_hex, 16)
        if fid in ids:
            secs, usecs = stamp.strip("()").split(".")
            worker.add(fid, bytes.fromhex(data_hex), (int(secs) * 1_000_000 + int(usecs)) / 1e6)
    return worker.finish()


@pytest.mark.climb
def test_same_scenario_and_seed_give_a_byte_identical_trace(tmp_path: Path, ringfw: Path) -> None:
    """Also whether the processes are pinned to CPUs or left to the scheduler."""
    traces = []
    for k, extra in enumerate(((), ("--no-pin",))):
        sim_cli(ringfw, tmp_path / f"run{k}", "straight_tube", 60, *extra)
        traces.append((tmp_path / f"run{k}" / "trace.log").read_bytes())
    assert len(traces[0]) > 10_000
    assert traces[0] == traces[1]


@pytest.mark.climb
def test_resume_after_an_estop_mid_motion_finishes_the_interval_then_climbs_on(
    ringfw: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The emergency stop froze the legs mid-interval (pose unknown: motion refused); `resume`
    reopens the free ring with the other confirmed closed, finishes the interval, clamps — and
    a new climb then works."""
    r = _run(ringfw, monkeypatch, (0.5, "climb", 500.0), (6.5, "estop", 0.0),
             (8.0, "climb", 100.0), (9.0, "resume", 0.0), (16.0, "climb", 200.0))
    assert r["invariant_violations"] == [] and r["falls"] == 0 and r["collisions"] == 0
    assert r["final_state"] == "IDLE", r
    assert r["final_clamps_open"] == [0.0, 0.0]
    assert r["reached_height_mm"] >= 195.0, r["reached_height_mm"]
