"""Timing figures of the plant (``python -m ringclimb.hil.bench.plant`` prints JSON; not part of
``make bench``). Each figure is the best of several repeats (µs per call), so a busy machine
inflates it less."""

# ruff: noqa: N806

from __future__ import annotations

import functools
import json
import logging
import time
from collections.abc import Callable

import numpy as np

from ringclimb.hil.plant import native
from ringclimb.hil.plant.plant import Plant
from ringclimb.hil.plant.sensors import UltrasonicModel
from ringclimb.hil.plant.structures import STRUCTURE_KINDS, ring_frame_on
from ringclimb.hil.reference.ik import ik
from ringclimb.hil.reference.rotation import euler_zyx_deg
from ringclimb.hil.robot import DEFAULT_ROBOT
from ringclimb.hil.sim.scenario import load_scenario

log = logging.getLogger(__name__)


def _best_us(fn: Callable[[], object], n: int, repeats: int = 5) -> float:
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        best = min(best, (time.perf_counter() - t0) / n)
    return best * 1e6


def sensor_figures(n: int = 300) -> dict[str, float]:
    """µs per reading of one sensor, cone and beam-axis models, per structure kind (a ring 10 mm
    off-centre and tilted 2°: the nearest echo inside the cone, the common case)."""
    out: dict[str, float] = {}
    model = UltrasonicModel(DEFAULT_ROBOT)
    for kind, cls in STRUCTURE_KINDS.items():
        st = cls()
        p, R = ring_frame_on(st, 2.0)
        R = R @ euler_zyx_deg(2.0, -1.0, 0.0)
        p = p + R @ np.array([0.01, 0.0, 0.0])
        _, s = st.cross_section(p, R)
        tube = st.local_tube(float(s))
        out[f"sensor_cone_us_{kind}"] = _best_us(
            functools.partial(model.true_range, tube, p, R, 0), n)
        out[f"sensor_beam_axis_us_{kind}"] = _best_us(
            functools.partial(model.true_range, tube, p, R, 0, "beam_axis"), n)
    return out


def cone_native_figures(n_states: int = 40, repeats: int = 5) -> dict[str, float]:
    """µs per reading of the compiled cone model on the palm trunk scenario's bark (the rough
    branch: ~130 rays with one Newton step each), as ``pg_cone_range`` (the rays that cannot be
    the nearest echo skipped) and ``pg_cone_range_all`` (the bark on every ray, the definition),
    timed alternately over the same states: rings at random heights and yaws, 10 mm off-centre
    and tilted 2°, all three sensors. Direct calls on packed arguments (~0.2 µs of ctypes each,
    both alike). Empty when the library is not built."""
    nat = native.load()
    if nat is None:
        log.error("%s not built: no native cone figures", native.library_path())
        return {}
    st = load_scenario("palm_trunk").structure
    model = UltrasonicModel(DEFAULT_ROBOT, native=nat)
    cone = model._cone
    assert cone is not None
    rng = np.random.default_rng(4)
    keep, calls = [], []
    for _ in range(n_states):
        p, R = ring_frame_on(st, float(rng.uniform(0.3, st.length - 0.3)),
                             float(rng.uniform(-180.0, 180.0)))
        R = R @ euler_zyx_deg(*rng.uniform(-2.0, 2.0, 3))
        p = p + R @ np.array([0.01, 0.0, 0.0])
        _, s = st.cross_section(p, R)
        tube = nat.tube(st.local_tube(float(s)))
        assert tube is not None
        for k in range(model.n_sensors):
            q, b = model.apex_and_axis(p, R, k)
            arrs = [np.ascontiguousarray(a, dtype=np.float64) for a in (q, b, R[:, 2])]
            keep.append((tube, arrs))
            calls.append((tube[1], *(int(a.ctypes.data) for a in arrs)))
    (ia, ni), (ra, nr), (ba, nb) = cone._args
    fns = {"pruned": nat.lib.pg_cone_range, "unpruned": nat.lib.pg_cone_range_all}
    best = dict.fromkeys(fns, float("inf"))
    for _ in range(repeats):
        for name, fn in fns.items():
            t0 = time.perf_counter()
            for t, q, b, z in calls:
                fn(t, q, b, z, ia, ni, ra, nr, ba, nb, cone.cos_half, 1)
            best[name] = min(best[name], (time.perf_counter() - t0) / len(calls) * 1e6)
    return {"sensor_cone_native_us_palm_trunk": best["pruned"],
            "sensor_cone_native_unpruned_us_palm_trunk": best["unpruned"],
            "sensor_cone_native_speedup_palm_trunk": best["unpruned"] / best["pruned"]}


def step_figures(n: int = 200) -> dict[str, float]:
    """µs per ``Plant.step`` while ring B moves (legs at 25 mm/s, back and forth between two
    poses: FK, re-anchoring, the moving ring's sensor, gap and section) and while both rings are
    clamped and still."""
    out: dict[str, float] = {}
    for kind, cls in STRUCTURE_KINDS.items():
        plant = Plant(cls(), seed=1)
        L = plant.legs.position_m.copy()
        for _ in range(31):
            plant.step_us(20_000, L, (False, True))
        p, R = plant.truth().b_in_a
        targets = [ik(plant.robot, p + np.array([0.002, 0.0, 0.08]), R), L]

        def moving(plant: Plant = plant, targets: list[np.ndarray] = targets,
                   state: list[int] = [0]) -> None:  # noqa: B006 - the toggle's own state
            target = targets[state[0]]
            plant.step_us(20_000, target, (False, True))
            if np.array_equal(plant.legs.position_m, target):
                state[0] ^= 1

        out[f"step_moving_us_{kind}"] = _best_us(moving, n)
        still = Plant(cls(), seed=1)
        L0 = still.legs.position_m.copy()
        out[f"step_still_us_{kind}"] = _best_us(lambda s=still, L0=L0: s.step_us(
            20_000, L0, (False, False)), n)
    return out


def plant_figures() -> dict[str, float]:
    return sensor_figures() | cone_native_figures() | step_figures()


def main() -> None:
    logging.basicConfig(level=logging.ERROR)
    print(json.dumps({k: round(v, 1) for k, v in plant_figures().items()}, indent=2))


if __name__ == "__main__":
    main()
