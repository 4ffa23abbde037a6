"""One run of a campaign: what a run host executes, and a run's scenario as a file of its own.

A campaign hands each run to a host (:mod:`hil.campaign.host`) as :data:`SIMULATE` and a
:class:`RunPayload`: the validated scenario (already capped, seeded, with its faults), whether
the host's recovery policy is on, and whether the run may pin its processes
(:func:`hil.sim.simulation.placement`).  The answer is the run's ``report.json`` as a dict.

:func:`scenario_to_dict` writes a scenario back as the tables of a scenario file, so that any
run of a campaign can be re-run alone: ``ringclimb sim DIR/runs/run-00042.toml`` (with
``--auto-resume`` for a soak's runs) runs the very scenario the campaign ran.
"""

from __future__ import annotations

import dataclasses
import logging
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ringclimb.hil.sim.faults import FAULT_KINDS
from ringclimb.hil.sim.scenario import Scenario
from ringclimb.hil.sim.simulation import Simulation

log = logging.getLogger(__name__)

SIMULATE = "ringclimb.hil.campaign.runs:simulate"


@dataclass(frozen=True)
class RunPayload:
    scenario: Scenario
    #: the host's recovery policy (``Simulation(auto_resume=...)``): on for the soak
    auto_resume: bool = False
    #: the run's own placement (runner and nodes on one CPU, the oracles on the others); off
    #: where several runs share the machine and the host does not keep each on a CPU of its own
    colocate: bool = True


def simulate(payload: RunPayload) -> dict[str, Any]:
    """The task a run host executes: the whole run in the loop, its report."""
    sim = Simulation(payload.scenario, None, progress=False, auto_resume=payload.auto_resume,
                     colocate=payload.colocate)
    return sim.run().report


def capped(sc: Scenario, height_mm: float | None) -> Scenario:
    """Every climb/descend capped at ``height_mm`` and the per-cycle ascent not judged, as
    ``ringclimb sim --height`` does (None: the scenario as it is)."""
    if height_mm is None:
        return sc
    sc = sc.shortened(height_mm)
    return dataclasses.replace(sc, expect=dataclasses.replace(sc.expect, min_ascent_share=None))


def _plain(v: Any) -> Any:
    if isinstance(v, tuple | list):
        return [_plain(x) for x in v]
    if isinstance(v, dict):
        return {k: _plain(x) for k, x in v.items()}
    if isinstance(v, Path):
        return str(v)
    return v


def _fault_table(f: Any) -> dict[str, Any]:
    """A ``[[faults]]`` table: the keys its kind takes (a drawn fault carries every key)."""
    allowed = FAULT_KINDS[f.kind].allowed_keys
    return {k: v for k, v in _table(f, keep=("kind",)).items() if k in allowed}


def _table(obj: Any, keep: tuple[str, ...] = ()) -> dict[str, Any]:
    """A dataclass's init fields that differ from their defaults (and those in ``keep``), as a
    TOML table; None (a check or setting left out) is left out."""
    out: dict[str, Any] = {}
    for f in dataclasses.fields(obj):
        if not f.init:
            continue
        v = getattr(obj, f.name)
        if v is None:
            continue
        if f.name not in keep:
            if f.default is not dataclasses.MISSING:
                default = f.default
            elif f.default_factory is not dataclasses.MISSING:
                default = f.default_factory()
            else:
                default = dataclasses.MISSING
            if default is not dataclasses.MISSING and v == default:
                continue
        out[f.name] = _plain(v)
    return out


def scenario_to_dict(sc: Scenario) -> dict[str, Any]:
    """The tables of a scenario file that loads as ``sc`` (``scenario_from_dict`` of the result
    equals ``sc`` but for its ``path``)."""
    info: dict[str, Any] = {"name": sc.name, "seed": sc.seed, "timeout_s": sc.timeout_s}
    if sc.description:
        info["description"] = sc.description
    structure = {"kind": type(sc.structure).kind}
    structure |= {f.name: _plain(getattr(sc.structure, f.name))
                  for f in dataclasses.fields(sc.structure) if f.init}
    out: dict[str, Any] = {"scenario": info, "structure": structure}
    for name in ("robot", "sensors", "legs", "clamps", "start"):
        table = _table(getattr(sc, name))
        if table:
            out[name] = table
    control = _table(sc.control)
    control.pop("firmware", None)
    if sc.control.firmware:
        control["firmware"] = dict(sc.control.firmware)
    if control:
        out["control"] = control
    out["commands"] = [_table(c, keep=("command",)) for c in sc.commands]
    if sc.faults:
        out["faults"] = [_fault_table(f) for f in sc.faults]
    expect = _table(sc.expect)
    if expect:
        out["expect"] = expect
    return out


def scenario_toml(sc: Scenario, header: str = "") -> str:
    """``sc`` as the text of a scenario file (tomli-w), ``header`` as its first comment lines."""
    import tomli_w

    head = "".join(f"# {line}\n" if line else "#\n" for line in header.splitlines())
    return head + tomli_w.dumps(scenario_to_dict(sc))
