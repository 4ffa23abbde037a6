"""The node's parameter table (``params.toml``, next to this module).

``params.toml`` is the single definition of every parameter: name, CAN id (ParamRequest.ParamId
= position + 1), accepted range, default, unit and meaning. The firmware's table is generated
from it (:mod:`protocol.generate` → ``firmware/gen/rc_params_table.h``); the host reads it here.
"""

from __future__ import annotations

import functools
import re
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

PARAMS_PATH: Path = Path(__file__).resolve().parent / "params.toml"

INT32_MIN = -(2**31)
INT32_MAX = 2**31 - 1

#: Name suffix → unit (the firmware's convention: units in names).
UNIT_SUFFIXES: dict[str, str] = {"_um_s": "um/s", "_um": "um", "_mdeg": "mdeg", "_ms": "ms"}

_NAME = re.compile(r"[a-z][a-z0-9_]*")
_KEYS = frozenset({"id", "name", "min", "max", "default", "unit", "doc"})


class ParamTableError(ValueError):
    """``params.toml`` breaks a rule of the table."""


@dataclass(frozen=True)
class ParamDef:
    """One parameter. Values are int32 in ``unit`` (the unit the name carries)."""

    index: int
    id: int
    name: str
    min: int
    max: int
    default: int
    unit: str
    doc: str

    @property
    def c_index(self) -> str:
        """The firmware's index constant (``RC_P_STEP_UM``)."""
        return "RC_P_" + self.name.upper()


def _unit_of(name: str) -> str:
    for suffix, unit in UNIT_SUFFIXES.items():
        if name.endswith(suffix):
            return unit
    return ""


def _int(entry: dict[str, Any], key: str, where: str) -> int:
    value = entry.get(key)
    if isinstance(value, bool) or not isinstance(value, int):
        raise ParamTableError(f"{where}: {key} must be an integer, not {value!r}")
    if not INT32_MIN <= value <= INT32_MAX:
        raise ParamTableError(f"{where}: {key} = {value} does not fit int32")
    return value


def _str(entry: dict[str, Any], key: str, where: str) -> str:
    value = entry.get(key)
    if not isinstance(value, str):
        raise ParamTableError(f"{where}: {key} must be a string, not {value!r}")
    return value


def _entry(k: int, entry: Any) -> ParamDef:
    where = f"param #{k + 1}"
    if not isinstance(entry, dict):
        raise ParamTableError(f"{where}: not a table")
    unknown = set(entry) - _KEYS
    missing = _KEYS - set(entry)
    if unknown or missing:
        raise ParamTableError(f"{where}: unknown keys {sorted(unknown)}, missing {sorted(missing)}")
    name = _str(entry, "name", where)
    where = f"param {name!r}"
    if not _NAME.fullmatch(name):
        raise ParamTableError(f"{where}: a name is lower case letters, digits and '_'")
    pid = _int(entry, "id", where)
    if pid != k + 1:
        raise ParamTableError(f"{where}: id {pid} at position {k + 1}: ids are the position + 1 "
                              "(new parameters go at the end)")
    lo, hi, default = (_int(entry, key, where) for key in ("min", "max", "default"))
    if not lo <= default <= hi:
        raise ParamTableError(f"{where}: default {default} outside [{lo}, {hi}]")
    unit = _str(entry, "unit", where)
    if unit != _unit_of(name):
        raise ParamTableError(f"{where}: unit {unit!r}, but the name says {_unit_of(name)!r}")
    doc = _str(entry, "doc", where)
    if not doc or "\n" in doc or "*/" in doc or "\\" in doc:
        raise ParamTableError(f"{where}: doc must be one line of plain text")
    return ParamDef(k, pid, name, lo, hi, default, unit, doc)


def load_params(path: Path | None = None) -> tuple[ParamDef, ...]:
    """Read and check a parameter table (default: the project's). See :func:`param_table`."""
    path = path or PARAMS_PATH
    with path.open("rb") as f:
        data = tomllib.load(f)
    if set(data) != {"param"} or not isinstance(data["param"], list) or not data["param"]:
        raise ParamTableError(f"{path}: expected [[param]] tables only")
    table = tuple(_entry(k, e) for k, e in enumerate(data["param"]))
    names = [p.name for p in table]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ParamTableError(f"{path}: parameters defined twice: {dup}")
    return table


@functools.cache
def param_table() -> tuple[ParamDef, ...]:
    """The project's parameters in id order, read once per process."""
    return load_params()


def param_ids() -> dict[str, int]:
    """Name → CAN id of every parameter (a new dict)."""
    return {p.name: p.id for p in param_table()}
