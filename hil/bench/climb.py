"""Climb figures: per scenario, the paper's centring and the beam-aware one, with fixed and with
adaptive Δ (all with the default axis steering), and the paper's whole method (its centring and
its pose update), each a full HIL run (both firmware nodes, plant, oracles).

``python -m ringclimb.hil.bench.climb [--out DIR] [--height MM] [--scenarios NAME ...]`` writes and
prints ``climb.json``: per scenario and variant ``ascent_mm_per_s``, ``intervals_per_m``,
``ascent_share_of_bound`` (full cycles only), ``max_centring_error_mm``, ``result`` (against the
scenario's expectations), and the real-time factor of each run.  Every shipped structure runs at
its full height unless ``--height`` caps the climbs.

``default_scenario_realtime_factor`` is the median of ``--rtf-runs`` (3) runs of the default
scenario exactly as ``ringclimb sim`` runs it (trace and plots' records included), each value in
``default_scenario_realtime_factor_runs``: this machine is a shared VM whose speed drifts by
±15 % between minutes, so one run says little.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import statistics
import tempfile
from pathlib import Path

from ringclimb.hil.sim.scenario import load_scenario
from ringclimb.hil.sim.simulation import DEFAULT_SCENARIO, Simulation

log = logging.getLogger(__name__)

VARIANTS = {
    "paper_fixed": {"centring": "paper", "adaptive": False},
    "paper_adaptive": {"centring": "paper", "adaptive": True},
    "beam_fixed": {"centring": "beam", "adaptive": False},
    "beam_adaptive": {"centring": "beam", "adaptive": True},  # the default settings
    "paper_method": {"centring": "paper", "adaptive": True, "steering": "paper"},
}
SCENARIOS = ("straight_tube", "tilted_tube", "bend_30deg", "s_bend", "helix", DEFAULT_SCENARIO)


def climb_figures(scenarios: list[str], height_mm: float | None) -> dict[str, object]:
    out: dict[str, object] = {"height_cap_mm": height_mm, "scenarios": {}}
    for name in scenarios:
        base = load_scenario(name)
        if height_mm is not None:
            base = base.shortened(height_mm)
            base = dataclasses.replace(base, expect=dataclasses.replace(base.expect,
                                                                        min_ascent_share=None))
        per: dict[str, object] = {}
        for variant, ctl in VARIANTS.items():
            sc = dataclasses.replace(base, control=dataclasses.replace(base.control, **ctl))
            r = Simulation(sc, None, progress=False).run().report
            reached_m = r["reached_height_mm"] / 1000.0
            per[variant] = {
                "result": r["result"],
                "reached_height_mm": r["reached_height_mm"],
                "ascent_mm_per_s": round(r["reached_height_mm"] / r["sim_time_s"], 3),
                "intervals_per_m": round(r["intervals"] / reached_m, 2) if reached_m else None,
                "ascent_share_of_bound": r["ascent_share_of_bound"],
                "max_centring_error_mm": r["max_centring_error_mm"],
                "realtime_factor": r["realtime_factor"],
            }
            log.info("%s %s: %s", name, variant, per[variant])
        out["scenarios"][name] = per  # type: ignore[index]
    return out


def default_realtime_factors(runs: int) -> list[float]:
    """The real-time factor of ``runs`` runs of the default scenario as ``ringclimb sim`` does
    them (trace written to a scratch folder)."""
    sc = load_scenario(DEFAULT_SCENARIO)
    out = []
    for k in range(runs):
        with tempfile.TemporaryDirectory() as tmp:
            r = Simulation(sc, Path(tmp), progress=False).run().report
        if r["result"] != "pass":
            raise RuntimeError(f"the default scenario failed in run {k + 1}: {r['result']}")
        out.append(float(r["realtime_factor"]))
        log.info("default scenario, run %d: real-time factor %.1f", k + 1, out[-1])
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    ap.add_argument("--height", type=float, default=None,
                    help="cap every climb at this many mm (default: full heights)")
    ap.add_argument("--scenarios", nargs="*", default=list(SCENARIOS))
    ap.add_argument("--rtf-runs", type=int, default=3,
                    help="runs of the default scenario for its real-time factor (0: none)")
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    fig = climb_figures(args.scenarios, args.height)
    if args.rtf_runs > 0:
        rtf = default_realtime_factors(args.rtf_runs)
        fig["default_scenario_realtime_factor"] = round(statistics.median(rtf), 1)
        fig["default_scenario_realtime_factor_runs"] = rtf
    args.out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(fig, indent=2)
    (args.out / "climb.json").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
