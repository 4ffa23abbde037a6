"""HIL scenarios: TOML files in ``hil/scenarios/`` loaded into frozen dataclasses, clear errors.

A scenario file has these tables (only ``[structure]`` and at least one ``[[commands]]`` are
required; every other table and key has a default):

* ``[scenario]`` — ``name`` (default: the file's stem), ``description``, ``seed`` (sensor noise),
  ``timeout_s`` (simulated-time limit of the run).
* ``[structure]`` — ``kind`` (``straight_tube``, ``tilted_tube``, ``bend``, ``s_bend``, ``helix``,
  ``palm_trunk``) and that kind's parameters (:mod:`hil.plant.structures`).
* ``[robot]`` — overrides of :class:`hil.robot.Robot` fields (integer µm, degrees).
* ``[sensors]`` — :class:`hil.plant.sensors.SensorConfig` (``model = "cone" | "beam_axis"``,
  ``noise_mm``, ``quantum_mm``, ...).
* ``[legs]``, ``[clamps]`` — plant actuator parameters (:mod:`hil.plant.actuators`).
* ``[start]`` — where the robot is put on the structure (:class:`hil.plant.plant.StartPose`).
* ``[control]`` — firmware settings: ``period_ms``, ``step_mm``, ``step_min_mm``,
  ``step_max_mm``, ``adaptive``, ``centring = "beam" | "paper"``, ``steering = "axis" | "paper"``,
  and ``[control.firmware]``:
  raw firmware parameters by name (``host.params.PARAM_IDS``), integers in their units.
* ``[[commands]]`` — ``command`` (``climb``, ``descend``, ``home``, ``stop``, ``estop``,
  ``resume``), ``mm`` (distance, climb/descend only), ``at_s``, ``after`` (``"start"``: ``at_s``
  from the start of the run; ``"previous_done"``: ``at_s`` after the previous command completed),
  ``via = "can" | "console"``, ``node`` (0 = the command's usual target).
* ``[[faults]]`` — faults to inject (:class:`hil.sim.faults.Fault`: ``kind``, ``at_s``,
  ``duration_s`` and the keys of that kind, :data:`hil.sim.faults.FAULT_KINDS`: ``ring``,
  ``sensor``, ``leg``, ``node``, ``rate``, ``magnitude_mm``, ``delay_ms``, a bump's
  ``at_height_mm``, ``length_mm``, ``azimuth_deg``); see ``docs/faults.md``.
* ``[expect]`` — what the run must achieve (:class:`Expectations`).

Validation: unknown tables and keys (named, with the allowed ones listed), wrong types and values
out of range (named, with the allowed range), and a structure the robot cannot clamp or pass:

* its surface radius (± bark) must lie between what the pads reach with a margin and what the
  ring clears: ``r_inner − pad_reach + contact_travel + PAD_MARGIN_M ≤ r ≤ r_inner −
  RING_CLEARANCE_M`` (126–210 mm for the default robot);
* its centre line's radius of curvature must be at least ``MIN_CURVATURE_RADIUS_M`` = 1.5 m: with
  both rings centred on a curve and aligned with it, the default robot's contour check (stroke,
  joint angles, singularity) leaves a range of ring spacings of 63–86 mm at 1.5 m (depending on
  the bend's direction relative to the joints), 104–120 mm at 2 m, but only 0–12 mm at 1 m: below
  ~1.5 m a cycle gains less than two default 30 mm intervals (``tests/test_scenario.py`` re-measures
  these figures);
* it must be long enough for the robot at the highest point the commands take it.
"""

from __future__ import annotations

import dataclasses
import logging
import math
import tomllib
import types
import typing
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ringclimb.hil.plant.actuators import ClampConfig, LegConfig
from ringclimb.hil.plant.params import describe_range, param
from ringclimb.hil.plant.plant import Plant, PlantConfig, StartPose
from ringclimb.hil.plant.sensors import SensorConfig
from ringclimb.hil.plant.structures import STRUCTURE_KINDS, Structure, structure_fields
from ringclimb.hil.reference.ik import neutral_height_range
from ringclimb.hil.robot import UM, Robot
from ringclimb.hil.sim.faults import FAULT_KINDS, Fault

log = logging.getLogger(__name__)

SCENARIO_DIR = Path(__file__).resolve().parents[1] / "scenarios"
DEFAULT_SCENARIO = "palm_trunk"

MIN_CURVATURE_RADIUS_M = 1.5
RING_CLEARANCE_M = 0.030  # ring inner edge to the surface, centred
PAD_MARGIN_M = 0.005  # pad stroke kept in reserve (off-centre ring, bark)
LENGTH_MARGIN_M = 0.10  # structure beyond the robot's top ring and below its bottom ring
ROBOT_TOP_M = 0.60  # ring B above ring A at most (the legs' 580 mm plus tilt)

COMMANDS = ("climb", "descend", "home", "stop", "estop", "resume")


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message says where and why."""


@dataclass(frozen=True)
class ScenarioInfo:
    name: str = param("", doc="scenario name (default: the file's stem)")
    description: str = param("", doc="one line on what the scenario shows")
    seed: int = param(0, lo=0, hi=2**63 - 1, doc="seed of the sensor noise")
    timeout_s: float = param(3600.0, lo=1.0, hi=1e6, unit="s",
                             doc="simulated time after which the run is stopped and fails")


@dataclass(frozen=True)
class ControlConfig:
    """Firmware settings the runner writes to the nodes before the run."""

    period_ms: int = param(20, lo=1, hi=1000, unit="ms", doc="control period (lock-step tick)")
    step_mm: float = param(30.0, lo=5.0, hi=60.0, unit="mm", doc="interval Δ")
    step_min_mm: float = param(5.0, lo=5.0, hi=60.0, unit="mm", doc="smallest adaptive Δ")
    step_max_mm: float = param(60.0, lo=5.0, hi=60.0, unit="mm", doc="largest adaptive Δ")
    adaptive: bool = param(True, doc="adapt Δ to the measured curvature")
    centring: str = param("beam", choices=("beam", "paper"),
                          doc="beam-aware centring or the paper's circle through three points")
    steering: str = param("axis", choices=("axis", "paper"),
                          doc="the step's direction: along the centre line through both rings' "
                              "centres, or the paper's update (towards the corrected centre)")
    firmware: dict[str, int] = field(default_factory=dict, metadata={
        "doc": "raw firmware parameters by name (host.params.PARAM_IDS), integer values"})


@dataclass(frozen=True)
class Command:
    """One command the host sends during the run."""

    command: str = param(dataclasses.MISSING, choices=COMMANDS, doc="what to do")
    mm: float = param(0.0, lo=0.0, hi=100_000.0, unit="mm",
                      doc="distance of climb/descend (> 0); 0 for the others")
    at_s: float = param(0.0, lo=0.0, hi=1e6, unit="s", doc="when to send it (see after)")
    after: str = param("start", choices=("start", "previous_done"),
                       doc="at_s counts from the start, or from the previous command's end")
    via: str = param("can", choices=("can", "console"), doc="CAN or a node's serial console")
    node: int = param(0, lo=0, hi=15, doc="target node: 0 = usual target, 1, 2, 15 = all (CAN)")


@dataclass(frozen=True)
class Expectations:
    """What a run must achieve; ``None`` (key absent) = not checked."""

    reach_mm: float | None = param(None, lo=0.0, hi=100_000.0, unit="mm",
                                   doc="height ring A must reach above its start")
    reach_tolerance_mm: float = param(30.0, lo=0.0, hi=1000.0, unit="mm",
                                      doc="how far below reach_mm still counts")
    home_error_max_mm: float | None = param(None, lo=0.0, hi=1000.0, unit="mm",
                                            doc="ring A's distance from its start after home")
    max_centring_error_mm: float | None = param(None, lo=0.0, hi=1000.0, unit="mm",
                                                doc="largest true centring error of a ring")
    invariant_violations: int = param(0, lo=0, hi=10**9, doc="invariant violation episodes")
    falls: int = param(0, lo=0, hi=10**9, doc="falls")
    collisions: int = param(0, lo=0, hi=10**9, doc="ring-structure contacts")
    ik_max_err_um: float = param(1.0, lo=0.0, hi=1e6, unit="um",
                                 doc="firmware IK against float64")
    fit_max_err_um: float = param(1.0, lo=0.0, hi=1e6, unit="um",
                                  doc="firmware centring against float64")
    min_ascent_share: float | None = param(None, lo=0.0, hi=1.0,
                                           doc="ascent per cycle / geometric bound, at least")
    max_sim_time_s: float | None = param(None, lo=0.0, hi=1e6, unit="s",
                                         doc="simulated time of the whole run, at most")


# Ranges of the Robot fields (hil.robot has no validation metadata of its own).
_ROBOT_RANGES: dict[str, dict[str, Any]] = {
    "ring_radius_um": {"lo": 50_000, "hi": 2_000_000, "unit": "um"},
    "alpha_deg": {"lo": -360.0, "hi": 360.0, "unit": "deg", "length": 6},
    "beta_deg": {"lo": -360.0, "hi": 360.0, "unit": "deg", "length": 6},
    "leg_min_um": {"lo": 10_000, "hi": 5_000_000, "unit": "um"},
    "leg_max_um": {"lo": 10_000, "hi": 5_000_000, "unit": "um"},
    "leg_speed_um_s": {"lo": 1, "hi": 1_000_000, "unit": "um/s"},
    "max_joint_angle_deg": {"lo": 1.0, "hi": 89.0, "unit": "deg"},
    "ring_inner_radius_um": {"lo": 10_000, "hi": 2_000_000, "unit": "um"},
    "sensor_radius_um": {"lo": 10_000, "hi": 2_000_000, "unit": "um"},
    "sensor_angles_deg": {"lo": -360.0, "hi": 360.0, "unit": "deg", "length": 3},
    "sensor_min_um": {"lo": 0, "hi": 10_000_000, "unit": "um"},
    "sensor_max_um": {"lo": 1, "hi": 10_000_000, "unit": "um"},
    "cond_max": {"lo": 1.0, "hi": 1e6, "lo_open": True},
}


@dataclass(frozen=True)
class Scenario:
    """A loaded, validated scenario."""

    name: str
    description: str
    seed: int
    timeout_s: float
    path: Path | None
    structure: Structure
    robot: Robot
    sensors: SensorConfig
    legs: LegConfig
    clamps: ClampConfig
    start: StartPose
    control: ControlConfig
    commands: tuple[Command, ...]
    expect: Expectations
    faults: tuple[Fault, ...] = ()

    @property
    def target_height_mm(self) -> float:
        """Highest point the commands ask for above the start (climbs minus descents)."""
        h = top = 0.0
        for c in self.commands:
            if c.command == "climb":
                h += c.mm
            elif c.command == "descend":
                h -= c.mm
            top = max(top, h)
        return top

    def plant_config(self) -> PlantConfig:
        return PlantConfig(robot=self.robot, sensors=self.sensors, legs=self.legs,
                           clamps=self.clamps, start=self.start)

    def build_plant(self, seed: int | None = None) -> Plant:
        """The plant of this scenario, seeded with ``seed`` (default: the scenario's)."""
        return Plant(self.structure, self.plant_config(), self.seed if seed is None else seed)

    def with_seed(self, seed: int) -> Scenario:
        return dataclasses.replace(self, seed=seed)

    def shortened(self, max_climb_mm: float) -> Scenario:
        """The same scenario with every climb/descend capped at ``max_climb_mm`` and the reach
        expectation capped alike (for quick test runs)."""
        cmds = tuple(dataclasses.replace(c, mm=min(c.mm, max_climb_mm))
                     if c.command in ("climb", "descend") else c for c in self.commands)
        exp = self.expect
        if exp.reach_mm is not None:
            exp = dataclasses.replace(exp, reach_mm=min(exp.reach_mm, max_climb_mm))
        return dataclasses.replace(self, commands=cmds, expect=exp)


# --------------------------------------------------------------------------------------------
# Loading
# --------------------------------------------------------------------------------------------


def list_scenarios(directory: Path | None = None) -> list[str]:
    """Names of the scenarios shipped in ``hil/scenarios/`` (sorted)."""
    d = directory or SCENARIO_DIR
    return sorted(p.stem for p in d.glob("*.toml"))


def scenario_path(path_or_name: str | Path) -> Path:
    """The file of a scenario given by path or by name (a file in ``hil/scenarios/``)."""
    p = Path(path_or_name)
    if p.suffix == ".toml" or p.exists() or len(p.parts) > 1:
        if not p.exists():
            raise ScenarioError(f"{p}: no such scenario file")
        return p
    q = SCENARIO_DIR / f"{p.name}.toml"
    if not q.exists():
        raise ScenarioError(f"unknown scenario {str(path_or_name)!r}; available: "
                            + ", ".join(list_scenarios()))
    return q


def load_scenario(path_or_name: str | Path | None = None) -> Scenario:
    """Load and validate a scenario by path or name (default: the palm trunk)."""
    path = scenario_path(path_or_name if path_or_name is not None else DEFAULT_SCENARIO)
    try:
        with path.open("rb") as f:
            data = tomllib.load(f)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{path}: not valid TOML: {exc}") from None
    return scenario_from_dict(data, path)


_TABLES = ("scenario", "structure", "robot", "sensors", "legs", "clamps", "start", "control",
           "commands", "faults", "expect")


def scenario_from_dict(data: dict[str, Any], path: Path | None = None) -> Scenario:
    """Validate a parsed TOML document (see the module docstring)."""
    where = str(path) if path is not None else "<scenario>"

    def err(msg: str) -> ScenarioError:
        return ScenarioError(f"{where}: {msg}")

    for key, value in data.items():
        if key not in _TABLES:
            raise err(f"unknown table [{key}]; allowed tables: " + ", ".join(_TABLES))
        if key in ("commands", "faults"):
            if not isinstance(value, list):
                raise err(f"{key} must be an array of tables: write [[{key}]]")
        elif not isinstance(value, dict):
            raise err(f"[{key}] must be a table, got {_tname(value)}")

    info = _build(ScenarioInfo, data.get("scenario", {}), "[scenario]", where)
    robot = _build_robot(data.get("robot", {}), where)
    sensors = _build(SensorConfig, data.get("sensors", {}), "[sensors]", where)
    legs = _build(LegConfig, data.get("legs", {}), "[legs]", where)
    clamps = _build(ClampConfig, data.get("clamps", {}), "[clamps]", where)
    start = _build(StartPose, data.get("start", {}), "[start]", where)
    control = _build_control(data.get("control", {}), where)
    expect = _build(Expectations, data.get("expect", {}), "[expect]", where)

    if "structure" not in data:
        raise err("missing table [structure] (with kind = one of "
                  + ", ".join(repr(k) for k in STRUCTURE_KINDS) + ")")
    structure = _build_structure(data["structure"], where)

    raw_cmds = data.get("commands", [])
    if not raw_cmds:
        raise err("no [[commands]]: a scenario sends at least one command")
    commands = []
    for i, c in enumerate(raw_cmds, start=1):
        if not isinstance(c, dict):
            raise err(f"[[commands]] #{i} must be a table")
        cmd = _build(Command, c, f"[[commands]] #{i}", where)
        if cmd.command in ("climb", "descend") and not cmd.mm > 0.0:
            raise err(f"[[commands]] #{i}: {cmd.command} needs mm > 0 (the distance)")
        if cmd.command not in ("climb", "descend") and cmd.mm != 0.0:
            raise err(f"[[commands]] #{i}: mm applies to climb and descend only, not "
                      f"{cmd.command!r}")
        if cmd.via == "console" and cmd.node == 15:
            raise err(f"[[commands]] #{i}: a console command goes to one node: node = 0, 1 or "
                      "2")
        if cmd.node not in (0, 1, 2, 15):
            raise err(f"[[commands]] #{i}: node must be 0 (usual target), 1, 2 or 15 (all), "
                      f"got {cmd.node}")
        if commands and cmd.after == "start" and commands[-1].after == "start" \
                and cmd.at_s < commands[-1].at_s:
            raise err(f"[[commands]] #{i}: at_s = {cmd.at_s:g} s is before the previous "
                      f"command's {commands[-1].at_s:g} s: list commands in time order")
        commands.append(cmd)

    faults = [_build_fault(f, i, where) for i, f in enumerate(data.get("faults", []), start=1)]

    if control.step_min_mm > control.step_max_mm:
        raise err(f"[control] step_min_mm ({control.step_min_mm:g}) exceeds step_max_mm "
                  f"({control.step_max_mm:g})")
    if not control.step_min_mm <= control.step_mm <= control.step_max_mm:
        raise err(f"[control] step_mm ({control.step_mm:g}) must lie between step_min_mm "
                  f"({control.step_min_mm:g}) and step_max_mm ({control.step_max_mm:g})")

    name = info.name or (path.stem if path is not None else "scenario")
    scenario = Scenario(
        name=name, description=info.description, seed=info.seed, timeout_s=info.timeout_s,
        path=path, structure=structure, robot=robot, sensors=sensors, legs=legs, clamps=clamps,
        start=start, control=control, commands=tuple(commands), expect=expect,
        faults=tuple(faults),
    )
    problems = check_feasible(scenario)
    if problems:
        raise err("structure the robot cannot clamp or pass: " + "; ".join(problems))
    return scenario


def check_feasible(sc: Scenario) -> list[str]:
    """What keeps the robot from clamping or passing the structure (empty when fine)."""
    out: list[str] = []
    st, robot, clamps = sc.structure, sc.robot, sc.clamps
    inner = robot.ring_inner_radius_um * UM
    rough = st.roughness_amplitude
    r_lo, r_hi = st.radius_range()
    need_lo = inner - clamps.pad_reach_mm * 1e-3 + clamps.contact_travel_mm * 1e-3 + PAD_MARGIN_M
    need_hi = inner - RING_CLEARANCE_M
    bark = f" with ±{rough * 1e3:g} mm bark" if rough > 0 else ""
    if r_lo - rough < need_lo - 1e-12:
        out.append(
            f"its radius goes down to {r_lo * 1e3:.1f} mm{bark}, but the pads reach only "
            f"{need_lo * 1e3:.1f} mm from the ring centre (inner radius {inner * 1e3:g} mm − "
            f"pad reach {clamps.pad_reach_mm:g} mm + contact travel "
            f"{clamps.contact_travel_mm:g} mm + margin {PAD_MARGIN_M * 1e3:g} mm)")
    if r_hi + rough > need_hi + 1e-12:
        out.append(
            f"its radius goes up to {r_hi * 1e3:.1f} mm{bark}, but the ring (inner radius "
            f"{inner * 1e3:g} mm) must clear it by {RING_CLEARANCE_M * 1e3:g} mm: at most "
            f"{need_hi * 1e3:.1f} mm")
    s_min = robot.sensor_radius_um * UM - robot.sensor_min_um * UM
    if r_hi + rough > s_min:
        out.append(f"its radius {(r_hi + rough) * 1e3:.1f} mm is inside the sensors' "
                   f"{robot.sensor_min_um * 1e-3:g} mm minimum range")
    rc = st.min_curvature_radius()
    if rc < MIN_CURVATURE_RADIUS_M:
        out.append(f"its centre line bends with a radius of curvature of {rc:.2f} m, tighter "
                   f"than {MIN_CURVATURE_RADIUS_M:g} m: the robot cannot follow it (too little "
                   "stroke left between the contour limits)")
    lo, hi = neutral_height_range(robot)
    h = sc.start.height_mm * 1e-3
    if not lo <= h <= hi:
        out.append(f"[start] height_mm = {sc.start.height_mm:g} puts the legs outside their "
                   f"stroke: the neutral pose needs {lo * 1e3:.1f}–{hi * 1e3:.1f} mm")
    h = low = top = 0.0
    for c in sc.commands:
        h += c.mm * 1e-3 if c.command == "climb" else -c.mm * 1e-3 if c.command == "descend" \
            else 0.0
        top, low = max(top, h), min(low, h)
    need = sc.start.s_m + top + ROBOT_TOP_M + LENGTH_MARGIN_M
    if need > st.length + 1e-9:
        out.append(f"it is {st.length:.2f} m long, but the commands take the robot to "
                   f"{need:.2f} m (start {sc.start.s_m:g} m + climb {top:.2f} m + robot "
                   f"{ROBOT_TOP_M:g} m + margin {LENGTH_MARGIN_M:g} m)")
    if sc.start.s_m + low < LENGTH_MARGIN_M:
        out.append(f"the commands take ring A to {sc.start.s_m + low:.2f} m, below its base")
    return out


# --------------------------------------------------------------------------------------------
# Typed field validation
# --------------------------------------------------------------------------------------------


def _tname(v: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(v), type(v).__name__)


def _unwrap_optional(tp: Any) -> tuple[Any, bool]:
    origin = typing.get_origin(tp)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if len(args) == 1:
            return args[0], True
    return tp, False


def _check_number(v: Any, meta: dict[str, Any], label: str) -> None:
    lo, hi = meta.get("lo"), meta.get("hi")
    bad = (lo is not None and (v <= lo if meta.get("lo_open") else v < lo)) or \
          (hi is not None and (v >= hi if meta.get("hi_open") else v > hi))
    if bad or (isinstance(v, float) and not math.isfinite(v)):
        raise ValueError(f"{label} = {v!r} is out of range: allowed {describe_range(meta)}")


def _convert(tp: Any, v: Any, meta: dict[str, Any], label: str) -> Any:
    tp, _ = _unwrap_optional(tp)
    origin = typing.get_origin(tp)
    if tp is bool:
        if not isinstance(v, bool):
            raise ValueError(f"{label} must be true or false, got {_tname(v)} {v!r}")
        return v
    if tp is int:
        if isinstance(v, bool) or not isinstance(v, int):
            raise ValueError(f"{label} must be an integer, got {_tname(v)} {v!r}")
        _check_number(v, meta, label)
        return v
    if tp is float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise ValueError(f"{label} must be a number, got {_tname(v)} {v!r}")
        _check_number(float(v), meta, label)
        return float(v)
    if tp is str:
        if not isinstance(v, str):
            raise ValueError(f"{label} must be a string, got {_tname(v)} {v!r}")
        if meta.get("choices") and v not in meta["choices"]:
            raise ValueError(f"{label} = {v!r} is not allowed: {describe_range(meta)}")
        return v
    if origin is tuple:
        elem = typing.get_args(tp)[0]
        if not isinstance(v, list):
            raise ValueError(f"{label} must be an array, got {_tname(v)} {v!r}")
        n = meta.get("length")
        if n is not None and len(v) != n:
            raise ValueError(f"{label} must have {n} elements, got {len(v)}")
        return tuple(_convert(elem, x, meta, f"{label}[{i}]") for i, x in enumerate(v))
    if origin is dict:
        if not isinstance(v, dict):
            raise ValueError(f"{label} must be a table, got {_tname(v)}")
        return dict(v)
    raise TypeError(f"unsupported field type {tp!r} for {label}")


def _build(cls: type[Any], table: dict[str, Any], where_table: str, where: str,
           extra: dict[str, Any] | None = None, ranges: dict[str, dict[str, Any]] | None = None,
           skip: tuple[str, ...] = ()) -> Any:
    """Instantiate dataclass ``cls`` from a TOML table, validating keys, types and ranges."""
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init and f.name not in skip}
    hints = typing.get_type_hints(cls)
    for key in table:
        if key not in fields and key not in skip:
            raise ScenarioError(f"{where}: {where_table} unknown key {key!r}; allowed keys: "
                                + ", ".join(sorted(fields)))
    kwargs: dict[str, Any] = dict(extra or {})
    for name, f in fields.items():
        if name not in table:
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
                raise ScenarioError(f"{where}: {where_table} missing required key {name!r}")
            continue
        meta = dict(f.metadata)
        if ranges and name in ranges:
            meta.update(ranges[name])
        try:
            kwargs[name] = _convert(hints[name], table[name], meta, f"{where_table} {name}")
        except ValueError as exc:
            raise ScenarioError(f"{where}: {exc}") from None
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as exc:
        raise ScenarioError(f"{where}: {where_table}: {exc}") from None


def _build_structure(table: dict[str, Any], where: str) -> Structure:
    kind = table.get("kind")
    if kind is None:
        raise ScenarioError(f"{where}: [structure] missing required key 'kind'; one of "
                            + ", ".join(repr(k) for k in STRUCTURE_KINDS))
    if not isinstance(kind, str) or kind not in STRUCTURE_KINDS:
        raise ScenarioError(f"{where}: [structure] kind = {kind!r} is not a structure kind; "
                            "allowed: " + ", ".join(repr(k) for k in STRUCTURE_KINDS))
    cls = STRUCTURE_KINDS[kind]
    rest = {k: v for k, v in table.items() if k != "kind"}
    allowed = [f.name for f in structure_fields(cls)]
    for key in rest:
        if key not in allowed:
            raise ScenarioError(f"{where}: [structure] unknown key {key!r} for kind {kind!r}; "
                                "allowed keys: kind, " + ", ".join(sorted(allowed)))
    return typing.cast(Structure, _build(cls, rest, f"[structure] ({kind})", where))


def _build_fault(table: Any, i: int, where: str) -> Fault:
    """A ``[[faults]]`` table: its kind's keys only (:attr:`hil.sim.faults.FaultKind.keys`)."""
    label = f"[[faults]] #{i}"
    if not isinstance(table, dict):
        raise ScenarioError(f"{where}: {label} must be a table")
    kind = table.get("kind")
    if isinstance(kind, str) and kind in FAULT_KINDS:
        allowed = FAULT_KINDS[kind].allowed_keys
        fields = {f.name for f in dataclasses.fields(Fault)}
        for key in table:
            if key not in allowed and key in fields:
                raise ScenarioError(f"{where}: {label} {key!r} does not apply to kind {kind!r}; "
                                    "its keys: " + ", ".join(allowed))
    return typing.cast(Fault, _build(Fault, table, label, where))


def _build_robot(table: dict[str, Any], where: str) -> Robot:
    robot = typing.cast(Robot, _build(Robot, table, "[robot]", where, ranges=_ROBOT_RANGES))
    problems = []
    if robot.leg_min_um >= robot.leg_max_um:
        problems.append(f"leg_min_um ({robot.leg_min_um}) must be below leg_max_um "
                        f"({robot.leg_max_um})")
    if robot.sensor_min_um >= robot.sensor_max_um:
        problems.append(f"sensor_min_um ({robot.sensor_min_um}) must be below sensor_max_um "
                        f"({robot.sensor_max_um})")
    if robot.ring_inner_radius_um >= robot.ring_radius_um:
        problems.append(f"ring_inner_radius_um ({robot.ring_inner_radius_um}) must be below "
                        f"ring_radius_um ({robot.ring_radius_um}), where the joints are")
    if problems:
        raise ScenarioError(f"{where}: [robot] " + "; ".join(problems))
    return robot


def _build_control(table: dict[str, Any], where: str) -> ControlConfig:
    cfg = typing.cast(ControlConfig, _build(ControlConfig, table, "[control]", where))
    if cfg.firmware:
        try:
            from ringclimb.host.params import PARAM_IDS
        except ImportError:  # pragma: no cover - host tools not installed
            PARAM_IDS = None  # noqa: N806
        for k, v in cfg.firmware.items():
            if PARAM_IDS is not None and k not in PARAM_IDS:
                raise ScenarioError(f"{where}: [control.firmware] unknown parameter {k!r}; "
                                    "allowed: " + ", ".join(sorted(PARAM_IDS)))
            if isinstance(v, bool) or not isinstance(v, int):
                raise ScenarioError(f"{where}: [control.firmware] {k} must be an integer (in "
                                    f"the unit its name carries), got {_tname(v)} {v!r}")
            if not -(2**31) <= v < 2**31:
                raise ScenarioError(f"{where}: [control.firmware] {k} = {v} does not fit int32")
    return cfg
