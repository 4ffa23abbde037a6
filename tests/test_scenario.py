"""Scenario files: every shipped one loads; each kind of bad input gets a clear message."""

from __future__ import annotations

import copy
import tomllib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from ringclimb.hil.plant.structures import PalmTrunk
from ringclimb.hil.reference.ik import contour_check
from ringclimb.hil.reference.rotation import rot_y, rot_z
from ringclimb.hil.robot import DEFAULT_ROBOT
from ringclimb.hil.sim.scenario import (
    MIN_CURVATURE_RADIUS_M,
    SCENARIO_DIR,
    Scenario,
    ScenarioError,
    list_scenarios,
    load_scenario,
    scenario_from_dict,
)

SHIPPED = ["bend_30deg", "console_commands", "helix", "palm_trunk", "s_bend", "straight_tube",
           "tilted_tube"]


def test_every_shipped_scenario_loads_and_builds_its_plant() -> None:
    assert list_scenarios() == SHIPPED
    for name in SHIPPED:
        sc = load_scenario(name)
        assert sc.name == name and sc.description
        assert sc.commands and sc.commands[0].command == "climb"
        assert sc.commands[-1].command == "home" and sc.commands[-1].after == "previous_done"
        assert sc.expect.reach_mm == sc.target_height_mm
        plant = sc.build_plant()
        assert plant.holding() == (True, True)
        # neutral start: legs equal; ring B off the centre line only where it curves (palm bow)
        assert np.ptp(plant.legs.position_m) == 0.0
        assert max(plant.truth().centring_error_m) < (2e-3 if name == "palm_trunk" else 1e-5)
    assert load_scenario(SCENARIO_DIR / "helix.toml").structure.kind == "helix"


def test_default_scenario_is_the_palm_trunk_climbing_3_m() -> None:
    sc = load_scenario()
    assert sc.name == "palm_trunk"
    assert isinstance(sc.structure, PalmTrunk)
    assert sc.target_height_mm == 3000.0
    assert sc.sensors.model == "cone" and sc.sensors.noise_mm == 1.0
    assert sc.control.period_ms == 20


def test_console_variant_sends_every_command_over_the_console() -> None:
    sc = load_scenario("console_commands")
    assert {c.via for c in sc.commands} == {"console"}
    assert all(c.via == "can" for c in load_scenario("straight_tube").commands)


def test_with_seed_and_shortened() -> None:
    sc = load_scenario("palm_trunk")
    short = sc.shortened(300.0).with_seed(99)
    assert short.seed == 99 and short.target_height_mm == 300.0 and short.expect.reach_mm == 300
    assert sc.target_height_mm == 3000.0  # frozen: the original is unchanged


def _base() -> dict[str, Any]:
    with (SCENARIO_DIR / "straight_tube.toml").open("rb") as f:
        return tomllib.load(f)


def _error(mutate: Any) -> str:
    d = copy.deepcopy(_base())
    mutate(d)
    with pytest.raises(ScenarioError) as exc:
        scenario_from_dict(d, Path("x.toml"))
    return str(exc.value)


def test_unknown_keys_and_tables_are_named_with_the_allowed_ones() -> None:
    msg = _error(lambda d: d["sensors"].update(nois_mm=1.0))
    assert "x.toml: [sensors] unknown key 'nois_mm'" in msg and "noise_mm" in msg and \
        "quantum_mm" in msg
    msg = _error(lambda d: d["structure"].update(radus_m=0.1))
    assert "[structure] unknown key 'radus_m' for kind 'straight_tube'" in msg
    assert "allowed keys: kind, length_m, radius_m" in msg
    msg = _error(lambda d: d.update(plant={"x": 1}))
    assert "unknown table [plant]" in msg and "sensors" in msg
    msg = _error(lambda d: d["robot"].update(leg_mx_um=1) if "robot" in d else
                 d.update(robot={"leg_mx_um": 1}))
    assert "[robot] unknown key 'leg_mx_um'" in msg and "leg_max_um" in msg
    msg = _error(lambda d: d["commands"][0].update(distance=3))
    assert "[[commands]] #1 unknown key 'distance'" in msg and "mm" in msg
    msg = _error(lambda d: d["structure"].update(kind="tree"))
    assert "kind = 'tree' is not a structure kind" in msg and "'palm_trunk'" in msg
    msg = _error(lambda d: d["control"].update(firmware={"step_mm": 3}))
    assert "[control.firmware] unknown parameter 'step_mm'" in msg and "step_um" in msg


def test_wrong_types_name_the_field() -> None:
    msg = _error(lambda d: d["sensors"].update(noise_mm="1"))
    assert "[sensors] noise_mm must be a number, got a string '1'" in msg
    msg = _error(lambda d: d["control"].update(adaptive=1))
    assert "[control] adaptive must be true or false" in msg
    msg = _error(lambda d: d["control"].update(period_ms=20.5))
    assert "[control] period_ms must be an integer, got a number 20.5" in msg
    msg = _error(lambda d: d["scenario"].update(seed=True))
    assert "[scenario] seed must be an integer, got a boolean" in msg
    msg = _error(lambda d: d.update(robot={"alpha_deg": [0, 10, 20]}))
    assert "[robot] alpha_deg must have 6 elements, got 3" in msg
    msg = _error(lambda d: d.update(sensors=3))
    assert "[sensors] must be a table" in msg
    msg = _error(lambda d: d.update(commands={"command": "climb"}))
    assert "write [[commands]]" in msg


def test_values_out_of_range_give_the_allowed_range() -> None:
    msg = _error(lambda d: d["sensors"].update(noise_mm=-1.0))
    assert "[sensors] noise_mm = -1.0 is out of range: allowed 0 ≤ value ≤ 50 mm" in msg
    msg = _error(lambda d: d["control"].update(step_mm=80.0))
    assert "[control] step_mm = 80.0 is out of range: allowed 5 ≤ value ≤ 60 mm" in msg
    msg = _error(lambda d: d["sensors"].update(model="laser"))
    assert "[sensors] model = 'laser' is not allowed: one of 'cone', 'beam_axis'" in msg
    msg = _error(lambda d: d["structure"].update(radius_m=0.0))
    assert "radius_m = 0.0 is out of range: allowed value > 0 m" in msg
    msg = _error(lambda d: d["commands"][0].update(command="jump"))
    assert "[[commands]] #1 command = 'jump' is not allowed" in msg and "'climb'" in msg
    msg = _error(lambda d: d["commands"][0].pop("mm"))
    assert "climb needs mm > 0" in msg
    msg = _error(lambda d: d["commands"][1].update(mm=5.0))
    assert "mm applies to climb and descend only" in msg
    msg = _error(lambda d: d["commands"][0].pop("command"))
    assert "[[commands]] #1 missing required key 'command'" in msg
    msg = _error(lambda d: d["control"].update(step_min_mm=40.0))
    assert "step_mm (30) must lie between step_min_mm (40)" in msg
    msg = _error(lambda d: d["robot"].update(leg_min_um=600_000) if "robot" in d else
                 d.update(robot={"leg_min_um": 600_000}))
    assert "leg_min_um (600000) must be below leg_max_um (580000)" in msg
    msg = _error(lambda d: d.update(commands=[{"command": "climb", "mm": 100.0, "at_s": 5.0},
                                              {"command": "stop", "at_s": 1.0}]))
    assert "before the previous command" in msg
    msg = _error(lambda d: d.pop("commands"))
    assert "no [[commands]]" in msg
    msg = _error(lambda d: d.pop("structure"))
    assert "missing table [structure]" in msg
    msg = _error(lambda d: d.update(structure={"kind": "palm_trunk",
                                               "roughness_wavelength_min_mm": 90.0}))
    assert "roughness_wavelength_min_mm (90) must not exceed" in msg


def test_structures_the_robot_cannot_clamp_or_pass() -> None:
    msg = _error(lambda d: d["structure"].update(radius_m=0.11))
    assert "cannot clamp or pass" in msg and "the pads reach only 126.0 mm" in msg
    msg = _error(lambda d: d["structure"].update(radius_m=0.22))
    assert "must clear it by 30 mm: at most 210.0 mm" in msg
    msg = _error(lambda d: d.update(structure={"kind": "palm_trunk", "radius_top_m": 0.125}))
    assert "with ±3 mm bark" in msg and "pads reach only" in msg
    msg = _error(lambda d: d.update(structure={"kind": "bend", "bend_radius_m": 1.0}))
    assert "radius of curvature of 1.00 m, tighter than 1.5 m" in msg
    msg = _error(lambda d: d.update(structure={"kind": "helix", "helix_radius_m": 1.0,
                                               "pitch_m": 2.0}))
    assert "tighter than 1.5 m" in msg
    msg = _error(lambda d: d["commands"][0].update(mm=5000.0))
    assert "3.00 m long, but the commands take the robot to" in msg
    msg = _error(lambda d: d.update(start={"height_mm": 700.0}))
    assert "height_mm = 700 puts the legs outside their stroke" in msg
    msg = _error(lambda d: d["commands"].insert(0, {"command": "descend", "mm": 450.0}))
    assert "below its base" in msg


def test_not_toml_and_unknown_names(tmp_path: Path) -> None:
    bad = tmp_path / "bad.toml"
    bad.write_text("[scenario\nname = 1\n")
    with pytest.raises(ScenarioError, match="not valid TOML"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match="unknown scenario 'everest'; available: bend_30deg"):
        load_scenario("everest")
    with pytest.raises(ScenarioError, match="no such scenario file"):
        load_scenario(tmp_path / "missing.toml")


def test_minimal_file_takes_every_default(tmp_path: Path) -> None:
    f = tmp_path / "mini.toml"
    f.write_text('[structure]\nkind = "straight_tube"\n\n[[commands]]\ncommand = "climb"\n'
                 "mm = 200\n")
    sc = load_scenario(f)
    assert isinstance(sc, Scenario) and sc.name == "mini" and sc.seed == 0
    assert sc.commands[0].mm == 200.0 and sc.commands[0].via == "can"
    assert sc.expect.invariant_violations == 0 and sc.expect.reach_mm is None
    assert sc.control.centring == "beam" and sc.sensors.model == "cone"


def _spacing_range_mm(rho: float) -> tuple[float, float]:
    """Over bend directions: the smallest and largest width of the ring spacings at which both
    rings centred on an arc of radius rho, aligned with it, pass the contour check."""
    h = np.linspace(0.25, 0.6, 701)
    widths = []
    for az in np.deg2rad(np.arange(0, 360, 15)):
        th = h / rho
        p = np.stack([rho * (1 - np.cos(th)), 0 * th, rho * np.sin(th)], -1)
        Z = rot_z(az)
        ok = contour_check(DEFAULT_ROBOT, p @ Z.T, Z @ rot_y(th) @ Z.T).ok
        widths.append(ok.sum() * (h[1] - h[0]) * 1e3)
    return min(widths), max(widths)


def test_the_curvature_limit_is_where_the_robot_runs_out_of_stroke() -> None:
    lo, hi = _spacing_range_mm(MIN_CURVATURE_RADIUS_M)
    assert lo >= 60.0  # two default 30 mm intervals in every bend direction
    assert _spacing_range_mm(2.0)[0] >= 100.0
    assert _spacing_range_mm(1.0)[1] <= 15.0  # at 1 m next to nothing is left
