"""``ringclimb sim``: a whole climb in the loop.

A hub, the two firmware nodes (``ringfw --clock sim``), the plant and the oracles run in lock-step;
the host sends the commands over CAN; a progress bar while it runs; at the end a summary table,
and in the output folder ``report.json``, ``report.md``, ``trace.log`` (candump format,
simulated time) and plots.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from hil.hub import Hub, HubConfig
from hil.oracles import Oracles
from hil.plant.sensors import SensorConfig
from hil.plant.structures import Bend, Helix, PalmTrunk, SBend, StraightTube, Structure, TiltedTube
from hil.robot import DEFAULT_ROBOT, Robot
from hil.runner import LockStep, SocketcandClient
from hil.sim_plant import SimPlant
from host.telemetry import FaultReport, Heartbeat, TelemetryDecoder
from protocol.db import database
from protocol.e2e import E2ESender
from protocol.enums import NodeState

log = logging.getLogger(__name__)
ROOT = Path(__file__).resolve().parent.parent
COMMANDS = {"climb": 1, "descend": 2, "stop": 3, "home": 4, "estop": 5, "resume": 6}


@dataclass(frozen=True)
class Command:
    at_s: float
    command: str
    mm: int = 0
    via: str = "can"


@dataclass(frozen=True)
class Expect:
    reach_mm: float | None = None
    home_error_max_mm: float | None = None
    max_centring_error_mm: float | None = None
    invariant_violations: int = 0


@dataclass(frozen=True)
class SimScenario:
    name: str
    structure: Structure
    robot: Robot = DEFAULT_ROBOT
    sensors: SensorConfig = field(default_factory=SensorConfig)
    seed: int = 1
    period_ms: int = 20
    commands: tuple[Command, ...] = ()
    expect: Expect = field(default_factory=Expect)
    params: dict[str, int] = field(default_factory=dict)
    max_time_s: float = 3600.0


STRUCTURES: dict[str, Callable[[], Structure]] = {
    "straight_tube": lambda: StraightTube(radius_m=0.15, length_m=6.0),
    "tilted_tube": lambda: TiltedTube(),
    "bend_30deg": lambda: Bend(),
    "s_bend": lambda: SBend(),
    "helix": lambda: Helix(),
    "palm_trunk": lambda: PalmTrunk(),
}


def default_scenario(height_mm: int = 300, structure: str = "straight_tube") -> SimScenario:
    """A built-in scenario: climb ``height_mm`` on ``structure``, then return home."""
    return SimScenario(
        name=f"{structure}_{height_mm}mm",
        structure=STRUCTURES[structure](),
        commands=(Command(0.1, "climb", height_mm), Command(0.0, "home")),  # in order
        expect=Expect(reach_mm=height_mm * 0.95, home_error_max_mm=2.0, max_centring_error_mm=5.0),
    )


def firmware_path() -> Path:
    env = os.environ.get("RINGCLIMB_FW")
    return Path(env) if env else ROOT / "build" / "host" / "ringfw"


@dataclass
class Record:
    t_s: float
    legs_mm: list[float]
    ring_a: list[float]
    ring_b: list[float]
    clamp_open: list[float]
    err_mm: list[float]
    state: str


@dataclass
class SimResult:
    report: dict[str, Any]
    records: list[Record]
    intervals: list[dict[str, Any]]


class Simulation:
    def __init__(
        self, scenario: SimScenario, out: Path | None, realtime: bool = False, progress: bool = True
    ) -> None:
        self.sc = scenario
        self.out = out
        self.realtime = realtime
        self.progress = progress

    def run(self) -> SimResult:
        fw = firmware_path()
        if not fw.exists():
            raise FileNotFoundError(f"{fw} not found: run `make firmware` first")
        t_wall0 = time.perf_counter()
        hub = Hub(HubConfig(host="127.0.0.1", port=0)).start()
        spec = f"socketcand:127.0.0.1:{hub.port}:vcan0"
        procs = []
        consoles: dict[int, str] = {}
        for n in (1, 2):
            p = subprocess.Popen(
                [str(fw), "--node", str(n), "--can", spec, "--console", "pty", "--clock", "sim"],
                stdout=subprocess.PIPE,
                text=True,
            )
            assert p.stdout is not None
            consoles[n] = p.stdout.readline().strip().split(": ", 1)[-1]
            procs.append(p)
        if self.realtime:
            for n, path in consoles.items():
                print(f"node {n} console: {path}", flush=True)
        try:
            return self._run(hub, consoles, t_wall0)
        finally:
            for p in procs:
                p.terminate()
            for p in procs:
                try:
                    p.wait(5)
                except subprocess.TimeoutExpired:
                    p.kill()
            hub.stop()

    def _run(self, hub: Hub, consoles: dict[int, str], t_wall0: float) -> SimResult:
        sc = self.sc
        db = database()
        deadline = time.monotonic() + 10.0
        client = None
        while client is None:
            try:
                client = SocketcandClient("127.0.0.1", hub.port, "vcan0")
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.05)
        time.sleep(0.3)  # both nodes connected
        plant = SimPlant(sc.robot, sc.structure, sc.sensors, seed=sc.seed)
        oracles = Oracles(sc.robot)
        decoder = TelemetryDecoder(db)
        state: dict[str, Any] = {"node1": NodeState.BOOT, "faults": [], "intervals": []}
        records: list[Record] = []
        trace = self.out / "trace.log" if self.out else None

        def on_frame(fid: int, data: bytes, t: float) -> None:
            for obj in decoder.decode(fid, data, t):
                oracles.feed(obj, t)
                if isinstance(obj, Heartbeat) and obj.node == 1:
                    state["node1"] = obj.state
                elif isinstance(obj, FaultReport):
                    state["faults"].append({"t_s": t, "node": obj.node, "code": str(obj.code)})
                elif type(obj).__name__ == "IkLegs":
                    state["intervals"].append({"t_s": t, "interval": obj.interval})

        ls = LockStep(client, plant, sc.period_ms, trace, on_frame)
        sender = E2ESender(db)
        queue = list(sc.commands)  # in order; each no earlier than its at_s
        active: Command | None = None
        seq = 0
        reached_mm = 0.0
        bar = None
        if self.progress and sys.stderr.isatty():
            from tqdm import tqdm

            bar = tqdm(total=len(queue), desc=sc.name, unit="cmd", file=sys.stderr)
        idle_since: float | None = None
        halted_since: float | None = None
        start_poses = [plant.pose[0], plant.pose[1]]
        while ls.time_s < sc.max_time_s:
            t = ls.time_s
            settled_states = (NodeState.IDLE, NodeState.BOOT, NodeState.STOPPED, NodeState.ESTOP,
                              NodeState.FAULT)
            busy = state["node1"] not in (NodeState.IDLE, NodeState.BOOT)
            settled = state["node1"] in settled_states
            if active is not None and settled and t - active.at_s > 0.5:
                active = None
            urgent = bool(queue) and queue[0].command in ("stop", "estop")
            if queue and t >= queue[0].at_s and (urgent or (active is None and not busy)):
                cmd = queue.pop(0)
                if cmd.command == "climb":
                    reached_mm = 0.0
                seq = (seq + 1) & 0xFF
                data = sender.protect(
                    "HostCommand",
                    {"Target": 1, "Command": COMMANDS[cmd.command], "Seq": seq, "Arg": cmd.mm},
                )
                ls.queue_host_frame(0x010, data)
                active = Command(t, cmd.command, cmd.mm, cmd.via)
                log.info("t=%.2f s: %s %s", t, cmd.command, cmd.mm or "")
                if bar is not None:
                    bar.update(1)
            ls.step()
            if self.realtime:
                time.sleep(sc.period_ms / 1000.0)
            if ls.tick % 10 == 0:
                records.append(
                    Record(
                        t,
                        [float(x) * 1e3 for x in plant.legs],
                        [float(v) for v in plant.pose[0][0]],
                        [float(v) for v in plant.pose[1][0]],
                        [c.opening for c in plant.clamps],
                        [plant.centring_error_m(0) * 1e3, plant.centring_error_m(1) * 1e3],
                        state["node1"].name,
                    )
                )
            reached_mm = max(reached_mm, min(plant.height_m(0), plant.height_m(1)) * 1e3)
            halted = state["node1"] in (NodeState.FAULT, NodeState.ESTOP)
            if plant.fallen:
                break
            if halted and (not queue or queue[0].command != "resume"):
                # watch a little longer: the free ring must clamp, nothing may move or fall
                halted_since = t if halted_since is None else halted_since
                if t - halted_since > 1.0:
                    break
            else:
                halted_since = None
            if not queue and active is None and settled:
                idle_since = idle_since if idle_since is not None else t
                if t - idle_since > 0.5:
                    break
            else:
                idle_since = None
        if bar is not None:
            bar.close()
        ls.close()
        client.close()
        wall = time.perf_counter() - t_wall0
        home_err = (
            float(max(np.linalg.norm(plant.pose[i][0] - start_poses[i][0]) for i in (0, 1))) * 1e3
        )
        max_err = max((max(r.err_mm) for r in records), default=0.0)
        ex = sc.expect
        viol = [{"t_s": v.t_s, "what": v.what} for v in plant.violations]
        checks = {
            "invariants": len(viol) <= ex.invariant_violations,
            "no_fall": not plant.fallen,
            "oracles": not oracles.stats.failures,
            "no_fault": state["node1"] != NodeState.FAULT,
        }
        if ex.reach_mm is not None:
            checks["reach"] = reached_mm >= ex.reach_mm
        if ex.home_error_max_mm is not None:
            checks["home"] = home_err <= ex.home_error_max_mm
        if ex.max_centring_error_mm is not None:
            checks["centring"] = max_err <= ex.max_centring_error_mm
        climb_mm = max((c.mm for c in sc.commands if c.command == "climb"), default=0)
        report = {
            "scenario": sc.name,
            "seed": sc.seed,
            "result": "pass" if all(checks.values()) else "fail",
            "checks": checks,
            "target_height_mm": climb_mm,
            "reached_height_mm": round(reached_mm, 3),
            "returned_home_error_mm": round(home_err, 3),
            "sim_time_s": round(ls.time_s, 3),
            "wall_time_s": round(wall, 3),
            "realtime_factor": round(ls.time_s / wall, 2) if wall > 0 else math.inf,
            "intervals": oracles.stats.ik_checked,
            "cycles": None,
            "max_centring_error_mm": round(max_err, 3),
            "ik_max_err_um": oracles.stats.ik_max_err_um,
            "fit_max_err_um": oracles.stats.fit_max_err_um,
            "ik_checked": oracles.stats.ik_checked,
            "fit_checked": oracles.stats.fit_checked,
            "oracle_failures": oracles.stats.failures[:20],
            "invariant_violations": viol[:50],
            "falls": int(plant.fallen),
            "collisions": sum(1 for v in viol if "touches" in v["what"]),
            "min_gap_mm": round(plant.min_gap_m * 1e3, 3),
            "faults": state["faults"],
            "rejected_plant_inputs": ls.rejected_inputs,
            "final_state": state["node1"].name,
            "final_clamps_open": [c.opening for c in plant.clamps],
        }
        return SimResult(report, records, state["intervals"])


def write_outputs(result: SimResult, out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.json").write_text(json.dumps(result.report, indent=2) + "\n")
    r = result.report
    lines = [f"# {r['scenario']}: {r['result'].upper()}", "", "| figure | value |", "| --- | --- |"]
    for k, v in r.items():
        if isinstance(v, (int, float, str)) or v is None:
            lines.append(f"| {k} | {v} |")
    lines += ["", "## Checks", ""] + [
        f"- {k}: {'ok' if v else 'FAILED'}" for k, v in r["checks"].items()
    ]
    (out / "report.md").write_text("\n".join(lines) + "\n")
    plot(result, out)


def plot(result: SimResult, out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rec = result.records
    if not rec:
        return
    t = np.array([x.t_s for x in rec])
    legs = np.array([x.legs_mm for x in rec])
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(t, legs)
    ax.axhline(380, color="k", ls="--", lw=0.8)
    ax.axhline(580, color="k", ls="--", lw=0.8)
    ax.set(xlabel="simulated time (s)", ylabel="leg length (mm)", title="Leg lengths and limits")
    fig.savefig(out / "legs.png", dpi=100)
    plt.close(fig)
    a = np.array([x.ring_a for x in rec])
    b = np.array([x.ring_b for x in rec])
    fig = plt.figure(figsize=(6, 7))
    ax3 = fig.add_subplot(projection="3d")
    ax3.plot(a[:, 0], a[:, 1], a[:, 2], label="ring A")
    ax3.plot(b[:, 0], b[:, 1], b[:, 2], label="ring B")
    ax3.set(xlabel="x (m)", ylabel="y (m)", zlabel="z (m)", title="Ring centres")
    ax3.legend()
    fig.savefig(out / "path3d.png", dpi=100)
    plt.close(fig)
    err = np.array([x.err_mm for x in rec])
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(a[:, 2], err[:, 0], ".", ms=2, label="ring A")
    ax.plot(b[:, 2], err[:, 1], ".", ms=2, label="ring B")
    ax.set(xlabel="height (m)", ylabel="true centring error (mm)", title="Centring error")
    ax.legend()
    fig.savefig(out / "centring.png", dpi=100)
    plt.close(fig)
    clamp = np.array([x.clamp_open for x in rec])
    fig, ax = plt.subplots(figsize=(9, 2.5))
    ax.plot(t, clamp[:, 0], label="ring A open")
    ax.plot(t, clamp[:, 1] + 1.2, label="ring B open")
    ax.set(xlabel="simulated time (s)", yticks=[], title="Clamp timeline (0 closed, 1 open)")
    ax.legend(loc="upper right")
    fig.savefig(out / "clamps.png", dpi=100)
    plt.close(fig)


def summary(report: dict[str, Any]) -> str:
    keys = [
        "scenario",
        "result",
        "target_height_mm",
        "reached_height_mm",
        "returned_home_error_mm",
        "sim_time_s",
        "wall_time_s",
        "realtime_factor",
        "intervals",
        "max_centring_error_mm",
        "ik_max_err_um",
        "fit_max_err_um",
        "falls",
        "collisions",
    ]
    w = max(len(k) for k in keys)
    rows = [f"{k:<{w}}  {report[k]}" for k in keys]
    rows.append(f"{'invariant_violations':<{w}}  {len(report['invariant_violations'])}")
    return "\n".join(rows)


def run(args: argparse.Namespace) -> int:
    sc = default_scenario(args.height, args.structure)
    if args.seed is not None:
        sc = SimScenario(**{**sc.__dict__, "seed": args.seed})
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        result = Simulation(sc, out, realtime=args.realtime).run()
    except (OSError, TimeoutError, ConnectionError) as exc:
        print(f"ringclimb sim: {exc}", file=sys.stderr)
        return 3
    write_outputs(result, out)
    print(summary(result.report))
    print(f"report: {out / 'report.md'}")
    return 0 if result.report["result"] == "pass" else 1


def register(sub: Any) -> None:
    p = sub.add_parser(
        "sim",
        help="run a climb in the loop (plant + firmware nodes)",
        description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument(
        "--structure",
        choices=sorted(STRUCTURES),
        default="straight_tube",
        help="built-in structure to climb (default straight_tube)",
    )
    p.add_argument("--out", default="build/sim", help="output folder (default build/sim)")
    p.add_argument("--seed", type=int, default=None)
    p.add_argument("--height", type=int, default=300, help="climb height in mm")
    p.add_argument(
        "--realtime",
        action="store_true",
        help="run at wall-clock speed and print the consoles' pty paths",
    )
    p.set_defaults(func=run)
