"""A campaign's summary: over all runs and per value of each parameter — how many runs, the
share that passed, the worst centring error, the falls, collisions and invariant violations, the
errors — and the worst runs by their inputs, each with the command that runs it alone.

``summary.json`` holds it (:func:`summarize`), ``summary.md`` says it in tables
(:func:`markdown`).
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from ringclimb.hil.campaign.campaign import (
    WORST_RUNS,
    Campaign,
    badness,
    rerun_command,
    run_file,
    safety_count,
)
from ringclimb.hil.campaign.store import Record, finite, json_field


def group_stats(records: list[Record]) -> dict[str, Any]:
    n = len(records)
    errs = [finite(r.get("max_centring_error_mm")) for r in records]
    worst = max((e for e in errs if e is not None), default=None)
    return {
        "runs": n,
        "pass_share": round(sum(1 for r in records if r["ok"]) / n, 4) if n else None,
        "worst_centring_error_mm": worst,
        "falls": sum(int(r.get("falls") or 0) for r in records),
        "collisions": sum(int(r.get("collisions") or 0) for r in records),
        "invariant_violations": sum(int(r.get("n_invariant_violations") or 0) for r in records),
        "errors": sum(1 for r in records if r["status"] == "error"),
    }


def _sort_key(v: Any) -> tuple[int, Any]:
    if v is None:
        return (2, "")
    if isinstance(v, bool | int | float):
        return (0, float(v))
    return (1, str(v))


def why(record: Record) -> str:
    """What makes a run bad, in a few words."""
    if record["status"] == "error":
        return f"error: {record.get('error')}"
    parts = []
    for key, word in (("falls", "fall"), ("collisions", "collision"),
                      ("n_invariant_violations", "invariant violation")):
        n = int(record.get(key) or 0)
        if n:
            parts.append(f"{n} {word}{'s' if n > 1 else ''}")
    if record.get("outcome") is not None:
        parts.append(str(record["outcome"]))
    elif not record["ok"]:
        checks = json_field(record, "checks") or {}
        failed = [k for k, v in checks.items() if not v] if isinstance(checks, dict) else []
        parts.append("failed" + (f" ({', '.join(failed)})" if failed else ""))
    err = finite(record.get("max_centring_error_mm"))
    if err is not None:
        parts.append(f"centring error {err:g} mm")
    return ", ".join(parts)


def summarize(c: Campaign, records: list[Record], out: Path | None,
              inputs: Iterable[str]) -> dict[str, Any]:
    """The summary of ``records`` (module docstring); ``inputs``: the columns that name a run's
    inputs in the list of worst runs."""
    summary: dict[str, Any] = {"kind": c.kind, "runs_planned": c.total, **group_stats(records)}
    by: dict[str, list[dict[str, Any]]] = {}
    for axis in c.axes:
        groups: dict[Any, list[Record]] = {}
        for r in records:
            for v in c.axis_values(r, axis):
                groups.setdefault(v, []).append(r)
        by[axis] = [{"value": v, **group_stats(groups[v])}
                    for v in sorted(groups, key=_sort_key)]
    summary["by"] = by
    cols = list(inputs)
    worst = sorted(records, key=lambda r: (badness(r), -int(r["run"])), reverse=True)
    listed = []
    for r in worst[:WORST_RUNS]:
        if not (r["status"] == "error" or safety_count(r) or not r["ok"]
                or finite(r.get("max_centring_error_mm")) is not None):
            continue
        entry: dict[str, Any] = {"run": int(r["run"]), "why": why(r),
                                 "inputs": {k: r.get(k) for k in cols}}
        if out is not None and run_file(out, int(r["run"])).exists():
            entry["rerun"] = rerun_command(c, out, int(r["run"]))
        listed.append(entry)
    summary["worst_runs"] = listed
    return summary


def _fmt(v: Any) -> str:
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v)


def _row(label: Any, s: dict[str, Any]) -> str:
    share = "–" if s["pass_share"] is None else f"{100 * s['pass_share']:.1f} %"
    return (f"| {_fmt(label)} | {s['runs']} | {share} | {_fmt(s['worst_centring_error_mm'])} | "
            f"{s['falls']} | {s['collisions']} | {s['invariant_violations']} | {s['errors']} |")


_HEAD = ("| {0} | runs | pass | worst centring error (mm) | falls | collisions | "
         "invariant violations | errors |\n| --- | --- | --- | --- | --- | --- | --- | --- |")


def markdown(summary: dict[str, Any], title: str) -> str:
    lines = [f"# {title}", "", _HEAD.format(""), _row("all runs", summary)]
    for axis, rows in summary["by"].items():
        lines += ["", f"## By `{axis}`", "", _HEAD.format(axis)]
        lines += [_row(r["value"], r) for r in rows]
    if summary["worst_runs"]:
        lines += ["", "## Worst runs", "", "| run | inputs | why | run it alone |",
                  "| --- | --- | --- | --- |"]
        for w in summary["worst_runs"]:
            inputs = ", ".join(f"{k}={_fmt(v)}" for k, v in w["inputs"].items())
            cmd = f"`{w['rerun']}`" if w.get("rerun") else "–"
            lines.append(f"| {w['run']} | {inputs} | {w['why']} | {cmd} |")
    return "\n".join(lines) + "\n"


def write_summary(summary: dict[str, Any], out: Path, title: str) -> str:
    """Write ``summary.json`` and ``summary.md``; the markdown."""
    text = markdown(summary, title)
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")
    (out / "summary.md").write_text(text)
    return text
