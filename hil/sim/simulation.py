"""``ringclimb sim``: a whole climb in the loop.

The two firmware nodes (``ringfw --clock sim``, connected to the runner's own socketcand bus,
:class:`hil.sim.runner.SimBus`), the plant and the oracles run in lock-step;
the host sends the commands over CAN; a progress bar while it runs; at the end a summary table,
and in the output folder ``report.json``, ``report.md``, ``trace.log`` (candump format,
simulated time) and plots.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import logging
import math
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ringclimb.hil.plant import Plant
from ringclimb.hil.reference.ik import neutral_height_range
from ringclimb.hil.robot import DEFAULT_ROBOT
from ringclimb.hil.sim.faults import BumpedStructure, FaultInjector
from ringclimb.hil.sim.oracle_worker import OracleWorker
from ringclimb.hil.sim.oracles import Oracles
from ringclimb.hil.sim.plant_bus import PlantBus
from ringclimb.hil.sim.runner import LockStep, SimBus
from ringclimb.hil.sim.scenario import (
    Command,
    Scenario,
    ScenarioError,
    list_scenarios,
    load_scenario,
)
from ringclimb.hil.sim.simcodec import FastTelemetryDecoder
from ringclimb.host.params import PARAM_IDS
from ringclimb.host.seriallink import SerialLink
from ringclimb.host.telemetry import CommandAck, FaultReport, Heartbeat, ParamReply, split_name
from ringclimb.protocol.db import database, e2e_table
from ringclimb.protocol.e2e import E2ESender, Verdict
from ringclimb.protocol.e2e import check_bytes as e2e_check_bytes
from ringclimb.protocol.enums import NodeState

log = logging.getLogger(__name__)
ROOT = Path(__file__).resolve().parents[2]
COMMANDS = {"climb": 1, "descend": 2, "stop": 3, "home": 4, "estop": 5, "resume": 6}
COMMAND_RETRY_S = 0.3  # a CAN command not acknowledged within this is sent again
COMMAND_TRIES = 5
MAX_RESUMES = 3


def e2e_protected_ids(db: Any) -> frozenset[int]:
    """The frame ids that carry the end-to-end CRC and alive counter."""
    return frozenset(e2e_table(db))
DEFAULT_SCENARIO = "palm_trunk"


def firmware_path() -> Path:
    env = os.environ.get("RINGCLIMB_FW")
    return Path(env) if env else ROOT / "build" / "host" / "ringfw"


def firmware_params(sc: Scenario) -> dict[str, int]:
    """The node parameters a scenario sets (its [control], sensor half-angle, robot limits)."""
    c = sc.control
    out = {
        "control_period_ms": int(c.period_ms),
        "step_um": int(round(c.step_mm * 1000)),
        "step_min_um": int(round(c.step_min_mm * 1000)),
        "step_max_um": int(round(c.step_max_mm * 1000)),
        "step_adaptive": int(c.adaptive),
        "centring_beam": int(c.centring == "beam"),
        "steering": int(c.steering == "axis"),
        "beam_half_angle_mdeg": int(round(sc.sensors.half_angle_deg * 1000)),
        "leg_min_um": sc.robot.leg_min_um,
        "leg_max_um": sc.robot.leg_max_um,
        "joint_angle_max_mdeg": int(round(sc.robot.max_joint_angle_deg * 1000)),
        "cond_max": int(round(sc.robot.cond_max)),
        "sensor_min_um": sc.robot.sensor_min_um,
        "sensor_max_um": sc.robot.sensor_max_um,
        "leg_speed_um_s": int(sc.robot.leg_speed_um_s),
    }
    out |= {k: int(v) for k, v in c.firmware.items()}
    geometry = ("ring_radius_um", "alpha_deg", "beta_deg", "sensor_radius_um",
                "sensor_angles_deg", "ring_inner_radius_um")
    for name in geometry:
        if getattr(sc.robot, name) != getattr(DEFAULT_ROBOT, name):
            raise ScenarioError(f"[robot] {name}: the firmware's geometry is fixed "
                                "(only limits can be overridden)")
    return out


def placement() -> tuple[set[int], set[int]] | None:
    """Where a lock-step run's processes go: (the runner and both nodes, the oracle process).

    The loop hands control back and forth between the runner and the nodes every tick; a
    wake-up on another CPU costs far more than the work it hands over, so the three share one
    CPU (the lowest this process may use), and the oracle process, which the loop never waits
    for, takes the others (:meth:`hil.sim.oracle_worker.OracleWorker.pin`). None when this
    process may use only one CPU (or the platform cannot pin)."""
    if not hasattr(os, "sched_getaffinity"):
        return None
    allowed = os.sched_getaffinity(0)
    if len(allowed) < 2:
        return None
    loop = min(allowed)
    return {loop}, allowed - {loop}


def set_affinity(pid: int, cpus: set[int]) -> set[int] | None:
    """Pin ``pid`` (0: the calling thread) to ``cpus``; its affinity before, or None when refused
    (it stays as it was)."""
    try:
        before = os.sched_getaffinity(pid)
        os.sched_setaffinity(pid, cpus)
    except OSError as exc:
        log.debug("affinity %s for pid %d refused (%s)", sorted(cpus), pid, exc)
        return None
    return before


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


class Simulation:
    """One scenario in the loop: the runner's bus, both firmware nodes, the plant, the
    oracles."""

    def __init__(self, scenario: Scenario, out: Path | None, realtime: bool = False,
                 progress: bool = True, auto_resume: bool = False, colocate: bool = True) -> None:
        self.sc = scenario
        #: run the runner and both nodes on one CPU and the oracle process on the others
        #: (:func:`placement`); off: wherever the scheduler puts them
        self.colocate = colocate
        self.out = out
        self.realtime = realtime
        self.progress = progress
        self.reached_mm = 0.0
        self.full_cycle_ascents_mm: list[float] = []
        self.lockstep: LockStep | None = None  # the last run's (its timing: hil.bench.sim)
        self.injector: FaultInjector | None = None
        self.command_retries = 0
        #: the host's recovery policy: after a fault, once no injected fault is active any
        #: more, send `resume` and climb what is left (at most MAX_RESUMES times)
        self.auto_resume = auto_resume
        self.resumes = 0

    def run(self) -> SimResult:
        fw = firmware_path()
        if not fw.exists():
            raise FileNotFoundError(f"{fw} not found: run `make firmware` first")
        params = firmware_params(self.sc)
        t_wall0 = time.perf_counter()
        # the oracle sets are checked in batches by a second process (hil.sim.oracle_worker),
        # started before the bus and the nodes so that it holds none of their descriptors
        self._oracle_worker = OracleWorker(self.sc.robot, database())
        place = placement() if self.colocate else None
        saved = None
        if place is not None:
            loop_cpus, oracle_cpus = place
            saved = set_affinity(0, loop_cpus)  # the nodes started from here inherit it
            if saved is not None:
                self._oracle_worker.pin(oracle_cpus)
        try:
            return self._run_nodes(fw, params, t_wall0)
        finally:
            self._oracle_worker.close()  # after finish(): nothing left to stop
            if saved is not None:
                set_affinity(0, saved)

    def _run_nodes(self, fw: Path, params: dict[str, int], t_wall0: float) -> SimResult:
        bus = SimBus("127.0.0.1", 0, "vcan0")
        spec = f"socketcand:127.0.0.1:{bus.port}:vcan0"
        procs = self._procs = {}
        consoles: dict[int, str] = {}
        self._node_cmd = {n: [str(fw), "--node", str(n), "--can", spec, "--console", "pty",
                              "--clock", "sim"] for n in (1, 2)}
        try:
            for n in (1, 2):
                p = subprocess.Popen(self._node_cmd[n], stdout=subprocess.PIPE, text=True)
                procs[n] = p
                assert p.stdout is not None
                consoles[n] = p.stdout.readline().strip().split(": ", 1)[-1]
            if self.realtime:
                for n, path in consoles.items():
                    print(f"node {n} console: {path}", flush=True)
            bus.accept(2, timeout_s=10.0)
            return self._run(bus, consoles, params, t_wall0)
        finally:
            for p in procs.values():
                p.terminate()
            for p in procs.values():
                try:
                    p.wait(5)
                except subprocess.TimeoutExpired:
                    p.kill()
            bus.close()

    def _run(self, simbus: SimBus, consoles: dict[int, str], params: dict[str, int],
             t_wall0: float) -> SimResult:
        sc = self.sc
        db = database()
        bumps = tuple(f for f in sc.faults if f.kind == "bump")
        if bumps:  # a bumped surface: the Python plant (the compiled geometry knows no bumps)
            plant = Plant(BumpedStructure(base=sc.structure, bumps=bumps, s_start_m=sc.start.s_m),
                          dataclasses.replace(sc.plant_config(), native=False), sc.seed)
        else:
            plant = sc.build_plant()
        injector = FaultInjector(sc.faults, sc.seed, protected_ids=e2e_protected_ids(db)) \
            if sc.faults else None
        self.injector = injector
        bus = PlantBus(plant, injector)
        simbus.faults = injector
        oracle_worker = self._oracle_worker
        oracles = oracle_worker.oracles
        decoder = FastTelemetryDecoder(db)
        state: dict[str, Any] = {"node1": NodeState.BOOT, "faults": [], "param_errors": [],
                                 "rejected_frames": 0}
        protected = e2e_protected_ids(db)
        # only these produce objects the oracles or the run's state look at; the others are
        # length-checked as the decoder would
        used = {"Heartbeat_N1", "FaultReport", "ParamReply", "Centring", "IkPose", "IkLegs",
                "CommandAck"}
        wanted = {m.frame_id for m in db.messages
                  if m.name in used or split_name(m.name)[0] in used}
        lengths = {m.frame_id: (m.name, m.length) for m in db.messages}
        # The oracles' sets go to the oracle process in batches (their lengths checked here,
        # as the decoder would): the same checks with the same simulated times, in order.
        oracle_ids = {m.frame_id for m in db.messages
                      if split_name(m.name)[0] in ("Centring", "IkPose", "IkLegs")}
        # CAN commands not yet acknowledged: Seq -> (signals, time sent, tries); resent with the
        # same Seq (a node re-acks a retried Seq without acting twice) until acked
        unacked: dict[int, tuple[dict[str, int], float, int]] = {}

        def check_pending() -> None:
            bus.idle()  # the plant's invariants of the last tick, while the nodes compute

        # per frame id: (what to do, name, DBC length, E2E parameters): 0 a length check, 1 a
        # length check and the oracles, 2 decoded (after the E2E check when protected)
        e2e = e2e_table(db)
        kinds = {fid: (0 if fid not in wanted else 1 if fid in oracle_ids else 2,
                       name, length, e2e.get(fid) if fid in protected else None)
                 for fid, (name, length) in lengths.items()}
        oracle_add = oracle_worker.add

        def on_frames(frames: list[tuple[int, bytes]], t: float) -> None:
            for fid, data in frames:
                kind, name, length, info = kinds[fid]
                if kind != 2:
                    if len(data) != length:
                        raise ValueError(f"{name}: {len(data)} bytes, DBC says {length}")
                    if kind:
                        oracle_add(fid, data, t)
                    continue
                on_decoded(fid, data, t, info)

        def on_decoded(fid: int, data: bytes, t: float, info: Any) -> None:
            if info is not None and e2e_check_bytes(info, data) is not Verdict.OK:
                state["rejected_frames"] += 1  # a corrupted safety frame: the CRC catches it
                return
            try:
                objs = decoder.decode(fid, data, t)
            except ValueError:  # a value outside the DBC's choices: rejected, counted
                state["rejected_frames"] += 1
                return
            for obj in objs:
                if isinstance(obj, Heartbeat) and obj.node == 1:
                    state["node1"] = obj.state
                elif isinstance(obj, FaultReport):
                    state["faults"].append({"t_s": t, "node": obj.node, "code": str(obj.code)})
                elif isinstance(obj, CommandAck):
                    unacked.pop(obj.seq, None)
                elif isinstance(obj, ParamReply) and obj.status != 0:
                    state["param_errors"].append(f"node {obj.node} param {obj.param_id}: "
                                                 f"{obj.status!s}")

        ls = LockStep(simbus, bus, sc.control.period_ms,
                      self.out / "trace.log" if self.out else None, on_frames, check_pending)
        self.lockstep = ls
        # the scenario's firmware parameters, to both nodes, before anything moves
        req = db.get_message_by_name("ParamRequest")
        for k, (name, value) in enumerate(params.items()):
            for node in (1, 2):
                ls.queue_host_frame(req.frame_id, req.encode({
                    "Target": node, "Op": 1, "Seq": (2 * k + node) & 0xFF,
                    "ParamId": PARAM_IDS[name], "Value": value}))
        sender = E2ESender(db)
        serial_link: SerialLink | None = None
        queue = list(sc.commands)
        last_sent_t = 0.0
        last_done_t = 0.0
        active = False
        seq = 0
        records: list[Record] = []
        bar = None
        if self.progress and sys.stderr.isatty():
            from tqdm import tqdm

            bar = tqdm(total=int(sc.timeout_s), desc=sc.name, unit="sim s", file=sys.stderr)
        settled_states = (NodeState.IDLE, NodeState.BOOT, NodeState.STOPPED, NodeState.ESTOP,
                          NodeState.FAULT)
        idle_since: float | None = None
        halted_since: float | None = None
        climbed = False
        a_was_open = False
        cycles = 0
        start = bus.start
        cycle_s: list[float] = [start.s_m[0]]
        target_mm = sc.target_height_mm  # the scenario's: fixed for the run
        halted_states = (NodeState.FAULT, NodeState.ESTOP)
        timeout_s = sc.timeout_s
        s_a0 = start.s_m[0]
        try:
            while True:
                t = ls.time_s
                if not t < timeout_s:
                    break
                settled = state["node1"] in settled_states
                if active and settled and t - last_sent_t > 0.5:
                    active = False
                    last_done_t = t
                # the recovery policy keeps the rest of the plan (home) while a fault is being
                # recovered from, or while the robot is short of its target after a climb
                recovering = (self.auto_resume and injector is not None and climbed
                              and self.resumes < MAX_RESUMES)
                short = target_mm - self.reached_mm > 30.0
                hold_queue = recovering and bool(queue) and queue[0].command not in (
                    "resume", "climb") and (state["node1"] == NodeState.FAULT
                                            or (short and settled and not active))
                if queue and not hold_queue:
                    cmd = queue[0]
                    base = last_done_t if cmd.after == "previous_done" else 0.0
                    urgent = cmd.command in ("stop", "estop")
                    ready = t >= base + cmd.at_s and t > 0.2 and (urgent or not active)
                    if ready and (urgent or cmd.after != "previous_done" or not active):
                        queue.pop(0)
                        target = cmd.node if cmd.node else (
                            1 if cmd.command in ("climb", "descend", "home") else 15)
                        if cmd.via == "console":
                            if serial_link is None:
                                serial_link = SerialLink({1: consoles[1]})
                            serial_link.command(1, cmd.command.upper(), int(cmd.mm),
                                                check=False)
                        elif injector is not None and injector.host_silent(t):
                            log.info("t=%.2f s: the host is silent: %s not sent", t,
                                     cmd.command)
                        else:
                            seq = (seq + 1) & 0xFF
                            signals = {"Target": target, "Command": COMMANDS[cmd.command],
                                       "Seq": seq, "Arg": int(cmd.mm)}
                            ls.queue_host_frame(0x010, sender.protect("HostCommand", signals))
                            unacked[seq] = (signals, t, 1)
                        log.info("t=%.2f s: %s %s via %s", t, cmd.command, cmd.mm or "",
                                 cmd.via)
                        climbed = climbed or cmd.command == "climb"
                        active = True
                        last_sent_t = t
                if injector is not None:
                    for what, n, _power in injector.node_events(t):
                        self._node_event(what, n, simbus, bus, ls, params)
                    if len(simbus.peers) < 2:
                        simbus.accept_pending()
                for s_, (signals, t_sent, tries) in list(unacked.items()) if unacked else ():
                    if t - t_sent >= COMMAND_RETRY_S:
                        if tries >= COMMAND_TRIES or (injector is not None
                                                      and injector.host_silent(t)):
                            unacked.pop(s_)
                            log.warning("t=%.2f s: command Seq %d not acknowledged after %d "
                                        "tries", t, s_, tries)
                        else:
                            ls.queue_host_frame(0x010, sender.protect("HostCommand", signals))
                            unacked[s_] = (signals, t, tries + 1)
                            self.command_retries += 1
                ls.step()
                if bar is not None and ls.tick % 50 == 0:
                    bar.update(1)
                if self.realtime:
                    time.sleep(sc.control.period_ms / 1000.0)
                s_a = plant.ring_s(0)  # the full truth() only for the records
                reached = (s_a - s_a0) * 1e3
                if reached > self.reached_mm:
                    self.reached_mm = reached
                a_open = plant.clamps[0].fraction < 1.0
                if a_was_open and not a_open:
                    cycles += 1
                    cycle_s.append(s_a)
                a_was_open = a_open
                if ls.tick % 10 == 0:
                    legs, p_a, p_b, clamp, err = plant.record()
                    records.append(Record(
                        t, [x * 1e3 for x in legs], p_a, p_b, [1.0 - f for f in clamp],
                        [e * 1e3 for e in err], state["node1"].name))
                halted = state["node1"] in halted_states
                if plant.fallen:
                    break
                short = target_mm - self.reached_mm > 30.0
                if (recovering and settled and not halted and not active and short
                        and injector is not None and not injector.any_active(t)
                        and not any(c.command == "climb" for c in queue)):
                    # the job ended short of its target without a fault (a node restarted and
                    # forgot it): climb the rest
                    self.resumes += 1
                    left = target_mm - self.reached_mm
                    queue = [Command(command="climb", mm=round(left, 1), at_s=0.5,
                                     after="previous_done"), *queue]
                    last_done_t = t
                    log.info("t=%.2f s: short of the target: climb the %.0f mm left", t, left)
                if (halted and self.auto_resume and self.resumes < MAX_RESUMES
                        and not (injector is not None and injector.any_active(t))
                        and not any(c.command == "resume" for c in queue)):
                    self.resumes += 1
                    left = target_mm - self.reached_mm
                    again = [Command(command="resume", at_s=0.5, after="previous_done")]
                    if left > 30.0:
                        again.append(Command(command="climb", mm=round(left, 1), at_s=1.0,
                                             after="previous_done"))
                    queue = [*again, *(c for c in queue if c.command != "climb")]
                    active = False
                    last_done_t = t
                    log.info("t=%.2f s: fault: resume and climb the %.0f mm left", t, left)
                waiting = (recovering and (halted or short) and injector is not None
                           and injector.will_clear(t))
                if halted and not waiting and not any(c.command == "resume" for c in queue):
                    halted_since = t if halted_since is None else halted_since
                    if t - halted_since > 1.0:
                        break
                else:
                    halted_since = None
                if not queue and not active and settled and not waiting:
                    idle_since = t if idle_since is None else idle_since
                    if t - idle_since > 0.5:
                        break
                else:
                    idle_since = None
        finally:
            if bar is not None:
                bar.close()
            if serial_link is not None:
                serial_link.close()
            ls.close()
        check_pending()
        oracle_worker.finish()
        # climbing cycles only (homing and descents move down), and only full ones: not the
        # first (it starts from the placement height) nor the last (it stops at the target)
        climbing = [float(a) for a in np.diff(cycle_s) * 1e3 if a > 0]
        self.full_cycle_ascents_mm = climbing[1:-1]
        return self._report(ls, plant, oracles, state, records, cycles, start, t_wall0)

    def _node_event(self, what: str, n: int, simbus: SimBus, bus: PlantBus, ls: LockStep,
                    params: dict[str, int]) -> None:
        """Fault injection: stop node n's process (its clamp springs shut, its drives stop:
        the plant sees it unpowered), or start it again and give it the scenario's parameters
        as a host does when a node boots."""
        p = self._procs[n]
        if what == "stop":
            p.kill()
            p.wait(5)
            simbus.drop(n)
            bus.unpowered.add(n)
            log.info("t=%.2f s: node %d stopped", ls.time_s, n)
            return
        self._procs[n] = subprocess.Popen(self._node_cmd[n], stdout=subprocess.PIPE, text=True)
        assert self._procs[n].stdout is not None
        self._procs[n].stdout.readline()
        bus.unpowered.discard(n)
        deadline = time.monotonic() + 5.0
        while len(simbus.peers) < 2 and time.monotonic() < deadline:
            simbus.accept_pending()
        req = database().get_message_by_name("ParamRequest")
        for k, (name, value) in enumerate(params.items()):
            ls.queue_host_frame(req.frame_id, req.encode({
                "Target": n, "Op": 1, "Seq": (100 + k) & 0xFF,
                "ParamId": PARAM_IDS[name], "Value": value}))
        log.info("t=%.2f s: node %d started again", ls.time_s, n)

    def _report(self, ls: LockStep, plant: Any, oracles: Oracles,
                state: dict[str, Any], records: list[Record], cycles: int, start: Any,
                t_wall0: float) -> SimResult:
        sc = self.sc
        wall = time.perf_counter() - t_wall0
        truth = plant.truth()
        mon = plant.monitor
        reached_mm = self.reached_mm
        home_err = float(np.linalg.norm(truth.p[0] - start.p[0])) * 1e3
        max_err = max(mon.max_centring_error_m) * 1e3
        viol = mon.as_list()
        falls = len(mon.of_kind("fall"))
        collisions = len(mon.of_kind("ring_contact"))
        lo, hi = neutral_height_range(sc.robot)
        full = self.full_cycle_ascents_mm
        ascent_share = float(np.mean(full)) / ((hi - lo) * 1e3) if full else None
        ex = sc.expect
        checks: dict[str, bool] = {
            "invariants": len(viol) <= ex.invariant_violations,
            "falls": falls <= ex.falls,
            "collisions": collisions <= ex.collisions,
            "ik": oracles.stats.ik_max_err_um <= ex.ik_max_err_um and oracles.stats.ik_checked > 0,
            "centring_oracle": oracles.stats.fit_max_err_um <= ex.fit_max_err_um,
            "no_fault": state["node1"] != NodeState.FAULT,
            "params_accepted": not state["param_errors"],
        }
        if ex.reach_mm is not None:
            checks["reach"] = reached_mm >= ex.reach_mm - ex.reach_tolerance_mm
        if ex.home_error_max_mm is not None:
            checks["home"] = home_err <= ex.home_error_max_mm
        if ex.max_centring_error_mm is not None:
            checks["centring"] = max_err <= ex.max_centring_error_mm
        if ex.min_ascent_share is not None:
            share_ok = ascent_share is not None and ascent_share >= ex.min_ascent_share
            checks["ascent_share"] = share_ok
        if ex.max_sim_time_s is not None:
            checks["sim_time"] = ls.time_s <= ex.max_sim_time_s
        report = {
            "scenario": sc.name,
            "seed": sc.seed,
            "result": "pass" if all(checks.values()) else "fail",
            "checks": checks,
            "target_height_mm": sc.target_height_mm,
            "reached_height_mm": round(reached_mm, 3),
            "returned_home_error_mm": round(home_err, 3),
            "sim_time_s": round(ls.time_s, 3),
            "wall_time_s": round(wall, 3),
            "realtime_factor": round(ls.time_s / wall, 2) if wall > 0 else math.inf,
            "intervals": oracles.stats.ik_checked,
            "cycles": cycles,
            "ascent_share_of_bound": None if ascent_share is None else round(ascent_share, 4),
            "max_centring_error_mm": round(max_err, 3),
            "ik_max_err_um": oracles.stats.ik_max_err_um,
            "fit_max_err_um": oracles.stats.fit_max_err_um,
            "ik_checked": oracles.stats.ik_checked,
            "fit_checked": oracles.stats.fit_checked,
            "oracle_failures": oracles.stats.failures[:20],
            "invariant_violations": viol[:50],
            "falls": falls,
            "collisions": collisions,
            "min_gap_mm": round(min(mon.min_gap_m) * 1e3, 3),
            "faults": state["faults"],
            "param_errors": state["param_errors"],
            "rejected_plant_inputs": ls.rejected_inputs,
            "final_state": state["node1"].name,
            "final_clamps_open": [round(1.0 - f, 3) for f in truth.clamp_fraction],
            "faults_injected": [] if self.injector is None else [
                {"t_s": round(i.t_s, 3), "kind": i.kind, "detail": i.detail}
                for i in self.injector.log],
            "command_retries": self.command_retries,
            "rejected_node_frames": state["rejected_frames"],
            "resumes": self.resumes,
        }
        return SimResult(report, records)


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
    try:
        sc = load_scenario(args.scenario or DEFAULT_SCENARIO)
        if args.height is not None:
            # a quick run: the per-cycle ascent needs full cycles, so it is not judged
            sc = sc.shortened(args.height)
            sc = dataclasses.replace(sc, expect=dataclasses.replace(sc.expect,
                                                                    min_ascent_share=None))
        if args.seed is not None:
            sc = sc.with_seed(args.seed)
        firmware_params(sc)
    except ScenarioError as exc:
        print(f"ringclimb sim: {exc}", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        result = Simulation(sc, out, realtime=args.realtime, colocate=not args.no_pin,
                            auto_resume=args.auto_resume).run()
    except (OSError, TimeoutError, ConnectionError) as exc:
        print(f"ringclimb sim: {exc}", file=sys.stderr)
        return 3
    write_outputs(result, out)
    print(summary(result.report))
    print(f"report: {out / 'report.md'}")
    return 0 if result.report["result"] == "pass" else 1


def register(sub: Any) -> None:
    p = sub.add_parser("sim", help="run a scenario in the loop (plant + firmware nodes)",
                       description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("scenario", nargs="?", default=None,
                   help=f"scenario file or name (default {DEFAULT_SCENARIO}; "
                   f"shipped: {', '.join(list_scenarios())})")
    p.add_argument("--out", default="build/sim", help="output folder (default build/sim)")
    p.add_argument("--seed", type=int, default=None, help="override the scenario's seed")
    p.add_argument("--height", type=float, default=None,
                   help="cap every climb/descend at this many mm (quick runs)")
    p.add_argument("--realtime", action="store_true",
                   help="run at wall-clock speed and print the consoles' pty paths")
    p.add_argument("--auto-resume", action="store_true",
                   help="the host's recovery policy: after a fault, once the injected faults "
                   "are over, resume and climb what is left (as the soak's runs)")
    p.add_argument("--no-pin", action="store_true",
                   help="leave the runner, the nodes and the oracle process to the scheduler "
                   "(default: the runner and the nodes share one CPU, the oracles the others)")
    p.set_defaults(func=run)
