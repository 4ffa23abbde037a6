"""A climb in the loop: hub + both firmware nodes + plant + oracles, lock-step over the bus."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from hil.core import ROOT
from hil.sim import Simulation, default_scenario, write_outputs


def test_straight_tube_climb_and_home(tmp_path: Path, ringfw: Path, monkeypatch) -> None:
    monkeypatch.setenv("RINGCLIMB_FW", str(ringfw))
    result = Simulation(default_scenario(200), tmp_path, progress=False).run()
    r = result.report
    assert r["invariant_violations"] == [], r["invariant_violations"]
    assert r["falls"] == 0 and r["collisions"] == 0
    assert r["ik_checked"] >= 10 and r["fit_checked"] >= 50
    assert r["ik_max_err_um"] <= 1.0 and r["fit_max_err_um"] <= 1.0
    assert r["oracle_failures"] == []
    assert r["reached_height_mm"] >= 195.0
    assert r["returned_home_error_mm"] <= 1.0
    assert r["final_state"] == "IDLE" and r["faults"] == []
    assert r["rejected_plant_inputs"] == 0
    assert r["result"] == "pass", r["checks"]
    write_outputs(result, tmp_path)
    for name in ("report.json", "report.md", "trace.log", "legs.png", "path3d.png",
                 "centring.png", "clamps.png"):
        assert (tmp_path / name).stat().st_size > 0, name
    # the trace is candump format and decodes with the DBC
    dec = subprocess.run(
        [sys.executable, "-m", "cantools", "decode", "--single-line",
         str(ROOT / "protocol" / "ringclimb.dbc")],
        input="\n".join(
            [ln for ln in (tmp_path / "trace.log").read_text().splitlines()
             if " 7E0#" in ln or " 121#" in ln][:400]),
        capture_output=True, text=True, timeout=60,
    )
    assert dec.returncode == 0 and "SimTick(" in dec.stdout and "IkLegs_N1(" in dec.stdout
    assert json.loads((tmp_path / "report.json").read_text())["result"] == "pass"
