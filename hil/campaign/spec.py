"""Sweep specifications: which scenarios, seeds and parameter values a ``ringclimb sweep`` runs.

A spec is a TOML file::

    [sweep]
    description = "Δ against sensor noise on two structures"
    scenarios = ["straight_tube", "bend_30deg"]   # shipped names, or files (relative to the spec)
    seeds = [1, 2, 3]              # or {first = 1, count = 20}; left out: each scenario's own
    height_mm = 300.0              # every climb/descend capped (as `ringclimb sim --height`)
    sample = 50                    # left out: the whole cross product; N: N of its points, drawn
    sample_seed = 1                #   with this seed (in run order)
    budget_s = 300.0               # wall time a run may take before it counts as hung
    auto_resume = false            # the host's recovery policy (resume after a fault), as the soak

    [sensors]                      # sensor model (hil.plant.sensors.SensorConfig)
    noise_mm = [0.5, 1.0, 2.0]
    [structure]                    # the structure's parameters (every scenario's kind has them)
    radius_m = [0.13, 0.15]
    [control]                      # the scenario's [control]: step_mm, centring, ...
    step_mm = [20.0, 30.0, 45.0]
    [firmware]                     # node parameters by name (protocol/params.toml), in their units
    centring_deadband_um = [0, 500]

(also ``[robot]`` limits, ``[legs]``, ``[clamps]`` and ``[start]``, each key a list of values.)
The runs are the cross product scenarios × seeds × every listed value, the last key varying
fastest; run ``k`` is the ``k``-th point (of the sample, when drawn).  A run's scenario is its
scenario file with the point's values written into its tables, validated by the scenario loader
like any file.

Refused, with the table, the key and the reason: unknown tables and keys, values of the wrong
type, empty lists, repeated values, unknown scenarios and parameters, a value the scenario loader
refuses for one of the scenarios, a sample larger than the product.
"""

from __future__ import annotations

import copy
import dataclasses
import hashlib
import math
import random
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ringclimb.hil.plant.actuators import ClampConfig, LegConfig
from ringclimb.hil.plant.plant import StartPose
from ringclimb.hil.plant.sensors import SensorConfig
from ringclimb.hil.plant.structures import STRUCTURE_KINDS, structure_fields
from ringclimb.hil.robot import Robot
from ringclimb.hil.sim.scenario import (
    ControlConfig,
    Scenario,
    ScenarioError,
    scenario_from_dict,
    scenario_path,
)
from ringclimb.protocol.params import param_table

DEFAULT_BUDGET_S = 300.0

SETTINGS = ("description", "scenarios", "seeds", "height_mm", "sample", "sample_seed",
            "budget_s", "auto_resume")
#: the tables whose keys are swept, and the dataclass of the scenario table each one sets
AXIS_TABLES: dict[str, type[Any] | None] = {
    "sensors": SensorConfig,
    "structure": None,  # the fields of each scenario's structure kind
    "control": ControlConfig,
    "firmware": None,  # protocol/params.toml
    "robot": Robot,
    "legs": LegConfig,
    "clamps": ClampConfig,
    "start": StartPose,
}
TABLES = ("sweep", *AXIS_TABLES)


class SpecError(ValueError):
    """A sweep spec that cannot be run; the message names the file, table, key and reason."""


@dataclass(frozen=True)
class Axis:
    """One swept key and its values."""

    table: str
    key: str
    values: tuple[Any, ...]

    @property
    def column(self) -> str:
        """The key's column in the records (``sensors.noise_mm``)."""
        return f"{self.table}.{self.key}"


@dataclass(frozen=True)
class SweepSpec:
    path: Path
    description: str
    scenarios: tuple[Path, ...]
    seeds: tuple[int | None, ...]
    height_mm: float | None
    sample: int | None
    sample_seed: int
    budget_s: float
    auto_resume: bool
    axes: tuple[Axis, ...]
    #: each scenario file's tables (parsed once)
    bases: tuple[dict[str, Any], ...] = field(repr=False, compare=False, default=())

    @property
    def dims(self) -> tuple[int, ...]:
        return (len(self.scenarios), len(self.seeds), *(len(a.values) for a in self.axes))

    @property
    def product(self) -> int:
        return math.prod(self.dims)

    @property
    def total(self) -> int:
        """How many runs the sweep has."""
        return self.sample if self.sample is not None else self.product

    def indices(self) -> range | list[int]:
        """The product's points the runs take, in run order."""
        if self.sample is None:
            return range(self.product)
        return sorted(random.Random(self.sample_seed).sample(range(self.product), self.sample))

    def coordinates(self, index: int) -> tuple[int, ...]:
        """A point of the product by its index: one position per dimension, the last fastest."""
        out = []
        for n in reversed(self.dims):
            index, r = divmod(index, n)
            out.append(r)
        return tuple(reversed(out))

    def scenario_name(self, i: int) -> str:
        base = self.bases[i].get("scenario", {})
        return str(base.get("name") or self.scenarios[i].stem)

    def inputs(self, index: int) -> dict[str, Any]:
        """The run's inputs as record columns: ``scenario``, ``seed``, one per axis."""
        c = self.coordinates(index)
        seed = self.seeds[c[1]]
        if seed is None:
            seed = int(self.bases[c[0]].get("scenario", {}).get("seed", 0))
        out: dict[str, Any] = {"scenario": self.scenario_name(c[0]), "seed": seed}
        for axis, k in zip(self.axes, c[2:], strict=True):
            out[axis.column] = axis.values[k]
        return out

    def build(self, index: int, run: int) -> Scenario:
        """The scenario of the product's point ``index`` (run number ``run``); ScenarioError
        when the loader refuses the combination."""
        c = self.coordinates(index)
        data = copy.deepcopy(self.bases[c[0]])
        for axis, k in zip(self.axes, c[2:], strict=True):
            _set(data, axis.table, axis.key, axis.values[k])
        info = data.setdefault("scenario", {})
        info["name"] = f"{self.scenario_name(c[0])}-run{run:05d}"
        if self.seeds[c[1]] is not None:
            info["seed"] = self.seeds[c[1]]
        sc = scenario_from_dict(data, self.scenarios[c[0]])
        if self.height_mm is not None:
            sc = sc.shortened(self.height_mm)
            sc = dataclasses.replace(sc, expect=dataclasses.replace(sc.expect,
                                                                    min_ascent_share=None))
        return sc

    def definition(self) -> dict[str, Any]:
        """What identifies the sweep's runs (compared by ``--resume``): every setting but the
        budget, every axis, and the content of each scenario file."""
        return {
            "scenarios": [p.name for p in self.scenarios],
            "scenario_sha256": [hashlib.sha256(p.read_bytes()).hexdigest()
                                for p in self.scenarios],
            "seeds": list(self.seeds),
            "height_mm": self.height_mm,
            "sample": self.sample,
            "sample_seed": self.sample_seed,
            "auto_resume": self.auto_resume,
            "axes": [[a.table, a.key, list(a.values)] for a in self.axes],
        }


def _set(data: dict[str, Any], table: str, key: str, value: Any) -> None:
    if table == "firmware":
        data.setdefault("control", {}).setdefault("firmware", {})[key] = value
    else:
        data.setdefault(table, {})[key] = value


def _tname(v: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(v), type(v).__name__)


def _is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def _is_number(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool)


def load_spec(path: str | Path) -> SweepSpec:
    """Read and validate a sweep spec (module docstring)."""
    path = Path(path)
    if not path.exists():
        raise SpecError(f"{path}: no such sweep spec")
    try:
        data = tomllib.loads(path.read_text())
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise SpecError(f"{path}: not valid TOML: {exc}") from None
    return spec_from_dict(data, path)


def spec_from_dict(data: dict[str, Any], path: Path) -> SweepSpec:
    def err(msg: str) -> SpecError:
        return SpecError(f"{path}: {msg}")

    for key, value in data.items():
        if key not in TABLES:
            raise err(f"unknown table [{key}]; allowed tables: " + ", ".join(TABLES))
        if not isinstance(value, dict):
            raise err(f"[{key}] must be a table, got {_tname(value)}")
    if "sweep" not in data:
        raise err("missing table [sweep] (with scenarios = [...])")
    s = data["sweep"]
    for key in s:
        if key not in SETTINGS:
            raise err(f"[sweep] unknown key {key!r}; allowed keys: " + ", ".join(SETTINGS))

    description = s.get("description", "")
    if not isinstance(description, str):
        raise err(f"[sweep] description must be a string, got {_tname(description)}")

    names = s.get("scenarios")
    if names is None:
        raise err("[sweep] missing required key 'scenarios' (scenario names or files)")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise err("[sweep] scenarios must be an array of scenario names or files")
    if not names:
        raise err("[sweep] scenarios is empty: name at least one scenario")
    _unique(names, "[sweep] scenarios", err)
    files = []
    for n in names:
        local = path.parent / n
        try:
            files.append(scenario_path(local if local.suffix == ".toml" and local.exists()
                                       else n).resolve())
        except ScenarioError as exc:
            raise err(f"[sweep] scenarios: {exc}") from None
    bases = []
    for f in files:
        try:
            base = tomllib.loads(f.read_text())
            scenario_from_dict(base, f)
        except (tomllib.TOMLDecodeError, ScenarioError) as exc:
            raise err(f"[sweep] scenarios: {f}: {exc}") from None
        bases.append(base)

    seeds = _seeds(s.get("seeds"), err)
    height = s.get("height_mm")
    if height is not None and (not _is_number(height) or not height > 0):
        raise err(f"[sweep] height_mm must be a number > 0 (mm), got {height!r}")
    sample = s.get("sample")
    if sample is not None and (not _is_int(sample) or sample < 1):
        raise err(f"[sweep] sample must be an integer ≥ 1 (runs drawn from the product), got "
                  f"{sample!r}")
    sample_seed = s.get("sample_seed", 0)
    if not _is_int(sample_seed) or sample_seed < 0:
        raise err(f"[sweep] sample_seed must be an integer ≥ 0, got {sample_seed!r}")
    budget = s.get("budget_s", DEFAULT_BUDGET_S)
    if not _is_number(budget) or not budget > 0:
        raise err(f"[sweep] budget_s must be a number > 0 (seconds per run), got {budget!r}")
    auto_resume = s.get("auto_resume", False)
    if not isinstance(auto_resume, bool):
        raise err(f"[sweep] auto_resume must be true or false, got {_tname(auto_resume)}")

    axes = []
    for table, cls in AXIS_TABLES.items():
        for key, values in data.get(table, {}).items():
            label = f"[{table}] {key}"
            _check_key(table, cls, key, files, bases, label, err)
            if not isinstance(values, list):
                raise err(f"{label} must be an array of the values to sweep, got "
                          f"{_tname(values)} {values!r}")
            if not values:
                raise err(f"{label} is empty: list at least one value")
            _unique(values, label, err)
            if table == "firmware":
                _check_param(key, values, label, err)
            axes.append(Axis(table, key, tuple(values)))

    spec = SweepSpec(path=path, description=description, scenarios=tuple(files),
                     seeds=seeds, height_mm=None if height is None else float(height),
                     sample=sample, sample_seed=sample_seed, budget_s=float(budget),
                     auto_resume=auto_resume, axes=tuple(axes), bases=tuple(bases))
    if sample is not None and sample > spec.product:
        raise err(f"[sweep] sample = {sample} exceeds the {spec.product} runs of the product")
    # every value on its own, with every scenario: what the scenario loader refuses, refused now
    for i, (f, base) in enumerate(zip(files, bases, strict=True)):
        for axis in axes:
            for v in axis.values:
                trial = copy.deepcopy(base)
                _set(trial, axis.table, axis.key, v)
                try:
                    scenario_from_dict(trial, f)
                except ScenarioError as exc:
                    reason = str(exc).removeprefix(f"{f}: ")
                    raise err(f"[{axis.table}] {axis.key} = {v!r} with scenario "
                              f"{spec.scenario_name(i)}: {reason}") from None
    return spec


def _unique(values: list[Any], label: str, err: Any) -> None:
    seen: list[Any] = []
    for v in values:
        if any(type(v) is type(w) and v == w for w in seen):
            raise err(f"{label} lists {v!r} more than once")
        seen.append(v)


def _seeds(raw: Any, err: Any) -> tuple[int | None, ...]:
    if raw is None:
        return (None,)
    if isinstance(raw, dict):
        for key in raw:
            if key not in ("first", "count"):
                raise err(f"[sweep] seeds: unknown key {key!r}; allowed keys: first, count")
        first, count = raw.get("first", 0), raw.get("count")
        if not _is_int(first) or first < 0:
            raise err(f"[sweep] seeds.first must be an integer ≥ 0, got {first!r}")
        if not _is_int(count) or count < 1:
            raise err(f"[sweep] seeds.count must be an integer ≥ 1, got {count!r}")
        return tuple(range(first, first + count))
    if not isinstance(raw, list):
        raise err(f"[sweep] seeds must be an array of integers or {{first, count}}, got "
                  f"{_tname(raw)}")
    if not raw:
        raise err("[sweep] seeds is empty: list at least one seed (or leave the key out)")
    for v in raw:
        if not _is_int(v) or v < 0:
            raise err(f"[sweep] seeds must be integers ≥ 0, got {_tname(v)} {v!r}")
    _unique(raw, "[sweep] seeds", err)
    return tuple(raw)


def _check_key(table: str, cls: type[Any] | None, key: str, files: list[Path],
               bases: list[dict[str, Any]], label: str, err: Any) -> None:
    if table == "firmware":
        names = [p.name for p in param_table()]
        if key not in names:
            raise err(f"{label}: unknown node parameter; allowed: " + ", ".join(names))
        return
    if table == "structure":
        for f, base in zip(files, bases, strict=True):
            kind = base.get("structure", {}).get("kind")
            allowed = sorted(fl.name for fl in structure_fields(STRUCTURE_KINDS[kind]))
            if key not in allowed:
                raise err(f"{label}: not a parameter of {f.name}'s structure (kind {kind!r}); "
                          "allowed: " + ", ".join(allowed))
        return
    assert cls is not None
    allowed = sorted(f.name for f in dataclasses.fields(cls)
                     if f.init and not (table == "control" and f.name == "firmware"))
    if key not in allowed:
        hint = " (node parameters go in [firmware])" if key == "firmware" else ""
        raise err(f"{label}: unknown key{hint}; allowed keys: " + ", ".join(allowed))


def _check_param(key: str, values: list[Any], label: str, err: Any) -> None:
    p = next(p for p in param_table() if p.name == key)
    unit = f" {p.unit}" if p.unit else ""
    for v in values:
        if not _is_int(v):
            raise err(f"{label} values must be integers (in{unit or ' its unit'}), got "
                      f"{_tname(v)} {v!r}")
        if not p.min <= v <= p.max:
            raise err(f"{label} = {v} is out of range: allowed {p.min}..{p.max}{unit}")
