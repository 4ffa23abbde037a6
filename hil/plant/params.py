"""Declarative parameter fields: a dataclass field with its allowed range, unit and meaning.

The scenario loader (:mod:`hil.sim.scenario`) validates every table against these: the field's type
(from its annotation), ``lo``/``hi`` bounds (inclusive unless ``lo_open``/``hi_open``), ``choices``
for strings, and ``length`` for tuples. Keeping the ranges next to the fields means a new parameter
is validated and documented in one place.
"""

from __future__ import annotations

import dataclasses
from typing import Any


def param(
    default: Any,
    *,
    lo: float | None = None,
    hi: float | None = None,
    lo_open: bool = False,
    hi_open: bool = False,
    unit: str = "",
    doc: str = "",
    choices: tuple[str, ...] | None = None,
    length: int | None = None,
) -> Any:
    """A dataclass field with validation metadata (see the module docstring)."""
    meta = {
        "lo": lo,
        "hi": hi,
        "lo_open": lo_open,
        "hi_open": hi_open,
        "unit": unit,
        "doc": doc,
        "choices": choices,
        "length": length,
    }
    return dataclasses.field(default=default, metadata=meta)


def describe_range(meta: Any) -> str:
    """Human text of a field's allowed values, e.g. ``0.05 ≤ x ≤ 0.3 m``."""
    if meta.get("choices"):
        return "one of " + ", ".join(repr(c) for c in meta["choices"])
    lo, hi = meta.get("lo"), meta.get("hi")
    unit = f" {meta['unit']}" if meta.get("unit") else ""
    if lo is not None and hi is not None:
        a = "<" if meta.get("lo_open") else "≤"
        b = "<" if meta.get("hi_open") else "≤"
        return f"{lo:g} {a} value {b} {hi:g}{unit}"
    if lo is not None:
        return f"value {'>' if meta.get('lo_open') else '≥'} {lo:g}{unit}"
    if hi is not None:
        return f"value {'<' if meta.get('hi_open') else '≤'} {hi:g}{unit}"
    return "any value"
