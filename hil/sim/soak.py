"""Safety soak: many randomised climbs in the loop, each with random faults at random times.

``ringclimb soak --runs N --seed S`` draws, per run: a shipped structure scenario, the sensor
noise, a climb height and one to three faults of random kinds, times and parameters
(:func:`random_fault`; each kind of :data:`hil.sim.faults.FAULT_KINDS` says how its duration
and size are drawn).  Each run climbs with the host's recovery policy on (after a fault, once
the injected faults are over: `resume` and climb what is left) and returns home.  A run counts
as

* *reached* when ring A got within 30 mm of its target height;
* *stopped safely* when it did not, but ended with a fault reported and both rings clamped;
* *unrecovered* otherwise (it neither reached its target nor stopped safely).

Falls, collisions and invariant violations are counted over all runs; any of them is a failure
of the safety case.  The figures (:func:`soak_totals`): ``runs``, ``faults_injected``,
``falls``, ``collisions``, ``invariant_violations``, ``unrecovered``, ``reached_target``,
``stopped_safely``, ``errors`` (runs that crashed, hung or lost their worker), ``ok_share``.

This module draws the runs (:func:`draw`), judges them and sums them up; the command, on local
workers or a Dask cluster, is :mod:`hil.campaign.soak`.
"""

from __future__ import annotations

import dataclasses
import logging
import random
import sys
import time
from collections.abc import Iterator
from typing import Any

from ringclimb.hil.sim.faults import FAULT_KINDS, Fault
from ringclimb.hil.sim.scenario import Scenario, load_scenario
from ringclimb.hil.sim.simulation import Simulation

log = logging.getLogger(__name__)

STRUCTURES = ("straight_tube", "tilted_tube", "bend_30deg", "s_bend", "helix", "palm_trunk")
REACH_TOLERANCE_MM = 30.0


def random_fault(rng: random.Random, t_max_s: float) -> Fault:
    """A fault of a random kind at a random time; its duration and size as its kind draws them
    (:attr:`hil.sim.faults.FaultKind.soak`), the other keys alike for every kind.  Every kind's
    duration is drawn, in the registry's order, whichever kind was chosen, and every key: the
    runs of a seed depend on nothing but the registry."""
    kind = rng.choice(sorted(FAULT_KINDS))
    at = round(rng.uniform(1.0, t_max_s), 2)
    dur = {name: k.soak.duration(rng) for name, k in FAULT_KINDS.items()}[kind]
    size = FAULT_KINDS[kind].soak.magnitude(rng)
    return Fault(kind=kind, at_s=at, duration_s=round(dur, 2), ring=rng.choice("AB"),
                 sensor=rng.randint(1, 3), leg=rng.randint(1, 6), node=rng.randint(1, 2),
                 rate=round(rng.uniform(0.05, 0.3), 3),
                 magnitude_mm=round(size, 1),
                 delay_ms=round(rng.uniform(10.0, 400.0), 0),
                 at_height_mm=round(rng.uniform(50.0, 300.0), 0),
                 length_mm=round(rng.uniform(20.0, 200.0), 0),
                 azimuth_deg=round(rng.uniform(0.0, 360.0), 0))


def random_scenario(rng: random.Random, k: int) -> Scenario:
    sc = load_scenario(rng.choice(STRUCTURES))
    height = round(rng.uniform(150.0, 400.0), 0)
    sc = sc.shortened(height)
    sensors = dataclasses.replace(sc.sensors, noise_mm=round(rng.uniform(0.0, 1.5), 2))
    t_max = 4.0 + height / 5.0  # faults within the climb (≈ 5 mm/s)
    faults = tuple(random_fault(rng, t_max) for _ in range(rng.randint(1, 3)))
    expect = dataclasses.replace(sc.expect, min_ascent_share=None)
    return dataclasses.replace(sc, name=f"{sc.name}-soak{k}", seed=rng.randrange(1 << 30),
                               sensors=sensors,
                               faults=faults, expect=expect)


def classify(report: dict[str, Any], target_mm: float) -> str:
    if report["reached_height_mm"] >= target_mm - REACH_TOLERANCE_MM:
        return "reached"
    reported = bool(report["faults"]) or report["final_state"] == "FAULT"  # FaultReport or the
    # heartbeat's state and fault bits (a FaultReport is sent once; a lossy bus can drop it)
    if reported and report["final_clamps_open"] == [0.0, 0.0]:
        return "stopped_safely"
    return "unrecovered"


def draw(runs: int, seed: int) -> Iterator[Scenario]:
    """The soak's runs in order, from one RNG: run ``k`` is the same whichever runs are run, and
    wherever (``ringclimb soak --workers/--dask``: :mod:`hil.campaign.soak`)."""
    rng = random.Random(seed)
    for k in range(runs):
        yield random_scenario(rng, k)


def soak_row(k: int, sc: Scenario, report: dict[str, Any]) -> dict[str, Any]:
    """One run's row (as :func:`soak` lists them)."""
    return {"run": k, "scenario": sc.name, "seed": sc.seed,
            "noise_mm": sc.sensors.noise_mm, "target_mm": sc.target_height_mm,
            "faults": [dataclasses.asdict(f) for f in sc.faults],
            "outcome": classify(report, sc.target_height_mm),
            "reached_mm": report["reached_height_mm"],
            "reported": report["faults"], "falls": report["falls"],
            "collisions": report["collisions"],
            "invariant_violations": report["invariant_violations"][:5],
            "final_state": report["final_state"]}


def soak_totals(runs: list[tuple[str, dict[str, Any]]], errors: int = 0) -> dict[str, Any]:
    """The soak's figures from each run's outcome (:func:`classify`) and report; ``errors``:
    runs that gave no report (they count as runs, not as ok)."""
    totals = {"runs": len(runs) + errors, "faults_injected": 0, "falls": 0, "collisions": 0,
              "invariant_violations": 0, "unrecovered": 0, "reached_target": 0,
              "stopped_safely": 0, "errors": errors}
    for outcome, r in runs:
        totals["faults_injected"] += len(r["faults_injected"])
        totals["falls"] += r["falls"]
        totals["collisions"] += r["collisions"]
        totals["invariant_violations"] += len(r["invariant_violations"])
        totals["reached_target" if outcome == "reached" else outcome] += 1
    n = max(totals["runs"], 1)
    totals["ok_share"] = round((totals["reached_target"] + totals["stopped_safely"]) / n, 4)
    return totals


def soak(runs: int, seed: int, progress: bool = True) -> tuple[dict[str, Any], list[dict]]:
    """The soak in this process, one run after the other."""
    rows = []
    judged = []
    t0 = time.perf_counter()
    for k, sc in enumerate(draw(runs, seed)):
        r = Simulation(sc, None, progress=False, auto_resume=True).run().report
        row = soak_row(k, sc, r)
        rows.append(row)
        judged.append((row["outcome"], r))
        if progress:
            print(f"soak {k + 1}/{runs}: {sc.name} {row['outcome']} "
                  f"({', '.join(f.kind for f in sc.faults)})", file=sys.stderr, flush=True)
    totals = soak_totals(judged)
    totals["wall_time_s"] = round(time.perf_counter() - t0, 1)
    return totals, rows
