"""The plant driven by a scripted float64 gait (brief §3, no firmware): every shipped structure is
climbable without an invariant violation, and runs reproduce exactly."""

# ruff: noqa: N806

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from ringclimb.hil.plant import Plant, PlantOutputs
from ringclimb.hil.plant.sensors import SensorConfig
from ringclimb.hil.reference.circle import circle_from_readings
from ringclimb.hil.reference.ik import contour_check, ik
from ringclimb.hil.reference.pose import pose_step
from ringclimb.hil.sim.scenario import list_scenarios, load_scenario


def _inverse(p: np.ndarray, R: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return -R.T @ p, R.T


def scripted_climb(plant: Plant, target_m: float, step_m: float = 0.03,
                   max_ticks: int = 40_000) -> int:
    """Inchworm up ``target_m`` with the paper's method on the plant's readings: release the
    free ring, step (centring, pose update, IK) until the contour check fails, clamp, swap.
    Returns the number of ticks."""
    robot = plant.robot
    q = plant.config.legs.quantum_um * 1e-6
    release = [False, False]
    sp = plant.legs.position_m.copy()
    ticks = 0
    out: PlantOutputs = plant.step(0.02, sp, tuple(release))

    def tick() -> None:
        nonlocal out, ticks
        out = plant.step(0.02, sp, tuple(release))
        ticks += 1
        assert ticks < max_ticks, "the scripted gait got stuck"

    s0 = plant.truth().s_m[0]
    free = 1
    while plant.truth().s_m[0] - s0 < target_m:
        release[free] = True
        while not out.open_switch[free]:
            tick()
        moved = 0
        while True:
            for _ in range(3):  # a fresh reading from each sensor
                tick()
            c = circle_from_readings(robot, np.array(out.us_um[free]) * 1e-6)
            t = plant.truth()
            p, R = t.b_in_a if free == 1 else t.a_in_b
            p2, R2 = pose_step(p, R, float(c.dx), float(c.dy), step_m)
            pc, Rc = (p2, R2) if free == 1 else _inverse(p2, R2)
            if not contour_check(robot, pc, Rc).ok:
                break
            sp = np.rint(ik(robot, pc, Rc) / q) * q
            while np.any(np.abs(out.leg_pos_m - sp) > 1e-9):
                tick()
            moved += 1
        assert moved > 0, "no interval fitted in the contour"
        release[free] = False
        while not (out.closed_switch[free] and out.pad_contact[free] == 0b111):
            tick()
        free = 1 - free
    return ticks


@pytest.mark.parametrize("name", [n for n in list_scenarios() if n != "console_commands"])
def test_every_scenario_structure_is_climbable(name: str) -> None:
    sc = load_scenario(name)
    quiet = dataclasses.replace(sc.sensors, model="beam_axis", noise_mm=0.0)
    plant = dataclasses.replace(sc, sensors=quiet).build_plant()
    scripted_climb(plant, 0.25)
    assert plant.monitor.violations == []
    assert not plant.fallen
    assert min(plant.monitor.min_gap_m) > 0.03
    if plant.structure.roughness_amplitude == 0.0:
        assert max(plant.monitor.max_centring_error_m) < 5e-3


def test_runs_reproduce_bit_for_bit_and_the_seed_matters() -> None:
    sc = load_scenario("palm_trunk")

    def run(seed: int) -> list[PlantOutputs]:
        plant = sc.build_plant(seed)
        L = plant.legs.position_m.copy()
        outs = [plant.step(0.02, L, (False, True)) for _ in range(31)]
        p, R = plant.truth().b_in_a
        L2 = ik(plant.robot, p + np.array([0.002, 0.0, 0.05]), R)
        outs += [plant.step(0.02, L2, (False, True)) for _ in range(150)]
        return outs

    a, b, c = run(5), run(5), run(6)
    assert a == b
    assert [o.us_um for o in a] != [o.us_um for o in c]
    assert [o.leg_pos_10um for o in a] == [o.leg_pos_10um for o in c]


def test_cone_model_with_noise_runs_on_the_palm() -> None:
    sc = load_scenario("palm_trunk")
    plant = dataclasses.replace(sc, sensors=SensorConfig(noise_mm=1.0)).build_plant(3)
    scripted_climb(plant, 0.12)
    assert plant.monitor.violations == []


@pytest.mark.parametrize("name, start_m, climb_m", [("bend_30deg", 1.2, 1.0),
                                                    ("s_bend", 1.3, 1.0), ("helix", 0.5, 1.2)])
def test_climbing_through_the_bends(name: str, start_m: float, climb_m: float) -> None:
    """Start just below the first arc (the helix: on its lead-in), so a short climb takes both
    rings into it."""
    sc = load_scenario(name)
    quiet = dataclasses.replace(sc.sensors, model="beam_axis", noise_mm=0.0)
    start = dataclasses.replace(sc.start, s_m=start_m, mode="centred")  # B may start in the arc
    sc = dataclasses.replace(sc, sensors=quiet, start=start)
    plant = sc.build_plant()
    scripted_climb(plant, climb_m)
    t = plant.truth()
    assert min(t.s_m) > sc.structure.straight_before_m  # both rings are in the arc
    assert plant.monitor.violations == []
    # the plain paper method lags where the curvature changes (a controller matter, not the
    # plant's): a loose bound here
    assert max(plant.monitor.max_centring_error_m) < 10e-3
