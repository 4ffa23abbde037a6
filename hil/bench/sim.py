"""Lock-step speed: the real-time factor of ``ringclimb sim`` and where each tick's wall time goes.

``python -m ringclimb.hil.bench.sim [--out DIR] [--height MM] [--scenarios NAME ...] [--no-pin]``
runs each scenario (climbs capped at ``--height``, default: the whole scenario) exactly as
``ringclimb sim`` does, trace and all (``--no-pin``: as ``ringclimb sim --no-pin``), and
writes/prints ``sim.json``::

    {"straight_tube": {"realtime_factor": ..., "us_per_tick": {"total": ..., "plant": ...}}}

``us_per_tick`` is the lock-step loop's own accounting (:attr:`hil.sim.runner.LockStep.timing`, wall
time per control period): ``send`` (the batch to both nodes), ``idle`` (the invariants of the
previous tick and, every :data:`hil.sim.runner.TRACE_TICKS` ticks, the trace of those ticks, done
while the nodes compute; the oracles run in their own process, :mod:`hil.sim.oracle_worker`),
``wait`` (until both nodes' step done
frames are in: the nodes' step and the bus round trip beyond ``idle``), ``frames`` (node outputs:
E2E check, decode, telemetry), ``plant`` (the physics step), ``inputs`` (encoding the plant's
frames), ``other`` (the scenario logic around the steps, start-up and shutdown) and ``total``
(wall time of the run divided by the ticks). The machine is shared: figures are the run's average,
so a busy machine inflates them.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import tempfile
from pathlib import Path
from typing import Any

from ringclimb.hil.sim.scenario import load_scenario
from ringclimb.hil.sim.simulation import DEFAULT_SCENARIO, Simulation


def sim_figures(name: str, height_mm: float | None, colocate: bool = True) -> dict[str, Any]:
    sc = load_scenario(name)
    if height_mm is not None:
        sc = sc.shortened(height_mm)
        sc = dataclasses.replace(sc, expect=dataclasses.replace(sc.expect,
                                                                min_ascent_share=None))
    with tempfile.TemporaryDirectory() as tmp:
        sim = Simulation(sc, Path(tmp), progress=False, colocate=colocate)
        result = sim.run()
    r = result.report
    ls = sim.lockstep
    assert ls is not None
    ticks = max(ls.tick, 1)
    per = {k: round(v / ticks * 1e6, 1) for k, v in ls.timing.items()}
    total = r["wall_time_s"] / ticks * 1e6
    per["other"] = round(total - sum(ls.timing.values()) / ticks * 1e6, 1)
    per["total"] = round(total, 1)
    return {"realtime_factor": r["realtime_factor"], "sim_time_s": r["sim_time_s"],
            "wall_time_s": r["wall_time_s"], "ticks": ls.tick, "result": r["result"],
            "pinned": colocate, "us_per_tick": per}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    ap.add_argument("--height", type=float, default=None, help="climb cap, mm")
    ap.add_argument("--scenarios", nargs="*", default=["straight_tube", DEFAULT_SCENARIO])
    ap.add_argument("--no-pin", action="store_true",
                    help="leave the processes to the scheduler (as `ringclimb sim --no-pin`)")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.WARNING, format="%(message)s")
    fig = {name: sim_figures(name, args.height, colocate=not args.no_pin)
           for name in args.scenarios}
    args.out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(fig, indent=2)
    (args.out / "sim.json").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
