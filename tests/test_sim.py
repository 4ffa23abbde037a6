"""A climb in the loop, run as a user runs it (`ringclimb sim`): hub + both firmware nodes +
plant + oracles, lock-step over the bus; then the report, the trace and the plots.

It runs in a child process: the plots' image libraries do not belong in the sanitizer-preloaded
test process (the firmware nodes it starts are the sanitizer build all the same)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

from hil.core import ROOT


def test_straight_tube_climb_and_home(tmp_path: Path, ringfw: Path) -> None:
    out = tmp_path / "sim"
    env = dict(os.environ, RINGCLIMB_FW=str(ringfw))
    proc = subprocess.run(
        [sys.executable, "-m", "host.cli", "sim", "--height", "200", "--out", str(out)],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=ROOT,
        env=env,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "result                  pass" in proc.stdout
    r = json.loads((out / "report.json").read_text())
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


def _run(ringfw: Path, monkeypatch: object, *commands: object) -> dict:
    from hil.plant.structures import StraightTube
    from hil.sim import Command, Expect, SimScenario, Simulation

    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))  # type: ignore[attr-defined]
    sc = SimScenario(name="interrupted", structure=StraightTube(radius_m=0.15, length_m=6.0),
                     commands=tuple(Command(*c) for c in commands),  # type: ignore[misc]
                     expect=Expect())
    return Simulation(sc, None, progress=False).run().report


def test_stop_mid_phase_finishes_the_interval_and_clamps(ringfw: Path, monkeypatch) -> None:
    r = _run(ringfw, monkeypatch, (0.1, "climb", 500), (6.0, "stop"))
    assert r["final_state"] == "STOPPED", r
    assert r["invariant_violations"] == [] and r["falls"] == 0
    assert r["reached_height_mm"] > 50.0 or r["intervals"] >= 2


def test_estop_mid_motion_freezes_legs_and_clamps(ringfw: Path, monkeypatch) -> None:
    r = _run(ringfw, monkeypatch, (0.1, "climb", 500), (6.5, "estop"))
    assert r["final_state"] == "ESTOP", r
    assert r["invariant_violations"] == [] and r["falls"] == 0
    assert r["final_clamps_open"] == [0.0, 0.0]  # the free ring clamped
    assert r["sim_time_s"] < 10
