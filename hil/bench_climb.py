"""Climb figures: per scenario, the paper's centring and the beam-aware one, with fixed and with
adaptive Δ (all with the default axis steering), and the paper's whole method (its centring and
its pose update), each a full HIL run (both firmware nodes, plant, oracles).

``python -m hil.bench_climb [--out DIR] [--height MM] [--scenarios NAME ...]`` writes and prints
``climb.json``: per scenario and variant ``ascent_mm_per_s``, ``intervals_per_m``,
``ascent_share_of_bound`` (full cycles only), ``max_centring_error_mm``, ``result`` (against the
scenario's expectations), and the real-time factor of each run.  Every shipped structure runs at
its full height unless ``--height`` caps the climbs; ``default_scenario_realtime_factor`` is the
default scenario's run with the default settings.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
from pathlib import Path

from hil.scenario import load_scenario
from hil.sim import DEFAULT_SCENARIO, Simulation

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
    default = out["scenarios"].get(DEFAULT_SCENARIO)  # type: ignore[union-attr]
    if default:
        out["default_scenario_realtime_factor"] = default["beam_adaptive"]["realtime_factor"]
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("build/bench"))
    ap.add_argument("--height", type=float, default=None,
                    help="cap every climb at this many mm (default: full heights)")
    ap.add_argument("--scenarios", nargs="*", default=list(SCENARIOS))
    args = ap.parse_args(argv)
    logging.basicConfig(level=logging.INFO, format="%(message)s")
    fig = climb_figures(args.scenarios, args.height)
    args.out.mkdir(parents=True, exist_ok=True)
    text = json.dumps(fig, indent=2)
    (args.out / "climb.json").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
