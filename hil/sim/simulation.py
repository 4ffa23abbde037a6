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
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ringclimb.hil.plant import Plant
from ringclimb.hil.reference.ik import neutral_height_range
from ringclimb.hil.robot import DEFAULT_ROBOT
from ringclimb.hil.sim.faults import FaultInjector, faulted_structure
from ringclimb.hil.sim.oracle_worker import OracleWorker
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
from ringclimb.host import artifacts, cliargs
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


def firmware_path(explicit: Path | None = None) -> Path:
    """``explicit`` (``--fw``), ``$RINGCLIMB_FW``, the installed package's, or the checkout's."""
    return artifacts.locate(artifacts.FIRMWARE, explicit)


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


SETTLED_STATES = frozenset((NodeState.IDLE, NodeState.BOOT, NodeState.STOPPED, NodeState.ESTOP,
                            NodeState.FAULT))
HALTED_STATES = frozenset((NodeState.FAULT, NodeState.ESTOP))

# the messages whose frames the host decodes (the oracles' sets, the run's state); the others
# are length-checked as the decoder would
_DECODED = ("Heartbeat_N1", "FaultReport", "ParamReply", "Centring", "IkPose", "IkLegs",
            "CommandAck")
_ORACLE_SETS = ("Centring", "IkPose", "IkLegs")


@dataclass(slots=True)
class HostView:
    """What the host learns from the nodes' frames (the lock-step runner's ``on_frames``, once
    per tick), and the oracles' frames, handed to the oracle process in batches."""

    decoder: FastTelemetryDecoder
    #: per frame id: (what to do, name, DBC length, E2E parameters): 0 a length check, 1 a
    #: length check and the oracles, 2 decoded (after the E2E check when protected)
    kinds: dict[int, tuple[int, str, int, Any]]
    oracle_add: Callable[[int, bytes, float], None]
    node1: NodeState = NodeState.BOOT
    faults: list[dict[str, Any]] = field(default_factory=list)
    param_errors: list[str] = field(default_factory=list)
    rejected_frames: int = 0
    #: CAN commands not yet acknowledged: Seq -> (signals, time sent, tries)
    unacked: dict[int, tuple[dict[str, int], float, int]] = field(default_factory=dict)

    @classmethod
    def of(cls, db: Any, oracle_add: Callable[[int, bytes, float], None]) -> HostView:
        wanted = {m.frame_id for m in db.messages
                  if m.name in _DECODED or split_name(m.name)[0] in _DECODED}
        oracle_ids = {m.frame_id for m in db.messages
                      if split_name(m.name)[0] in _ORACLE_SETS}
        e2e = e2e_table(db)
        kinds = {m.frame_id: (0 if m.frame_id not in wanted else 1 if m.frame_id in oracle_ids
                              else 2, m.name, m.length, e2e.get(m.frame_id))
                 for m in db.messages}
        return cls(FastTelemetryDecoder(db), kinds, oracle_add)

    def on_frames(self, frames: list[tuple[int, bytes]], t: float) -> None:
        kinds = self.kinds
        oracle_add = self.oracle_add
        for fid, data in frames:
            kind, name, length, info = kinds[fid]
            if kind != 2:
                if len(data) != length:
                    raise ValueError(f"{name}: {len(data)} bytes, DBC says {length}")
                if kind:
                    oracle_add(fid, data, t)
                continue
            self._decoded(fid, data, t, info)

    def _decoded(self, fid: int, data: bytes, t: float, info: Any) -> None:
        if info is not None and e2e_check_bytes(info, data) is not Verdict.OK:
            self.rejected_frames += 1  # a corrupted safety frame: the CRC catches it
            return
        try:
            objs = self.decoder.decode(fid, data, t)
        except ValueError:  # a value outside the DBC's choices: rejected, counted
            self.rejected_frames += 1
            return
        for obj in objs:
            if isinstance(obj, Heartbeat) and obj.node == 1:
                self.node1 = obj.state
            elif isinstance(obj, FaultReport):
                self.faults.append({"t_s": t, "node": obj.node, "code": str(obj.code)})
            elif isinstance(obj, CommandAck):
                self.unacked.pop(obj.seq, None)
            elif isinstance(obj, ParamReply) and obj.status != 0:
                self.param_errors.append(f"node {obj.node} param {obj.param_id}: "
                                         f"{obj.status!s}")


@dataclass(slots=True)
class _Run:
    """What the phases of one run share (:meth:`Simulation._run`)."""

    ls: LockStep
    plant: Plant
    bus: PlantBus
    simbus: SimBus
    view: HostView
    injector: FaultInjector | None
    consoles: dict[int, str]
    params: dict[str, int]
    sender: E2ESender
    #: the commands still to send (the scenario's, and the recovery policy's)
    queue: list[Command]
    s_a0: float  # ring A's start along the structure (m)
    cycle_s: list[float]  # ring A along the structure at the start and at each clamp (m)
    bar: Any = None
    serial_link: SerialLink | None = None
    seq: int = 0
    active: bool = False  # a command is under way
    climbed: bool = False
    last_sent_t: float = 0.0
    last_done_t: float = 0.0
    #: this tick, before the step: node 1 has settled; the recovery policy is in force (after
    #: a climb, with faults injected, resumes left)
    settled: bool = False
    recovering: bool = False
    idle_since: float | None = None
    halted_since: float | None = None
    a_was_open: bool = False
    cycles: int = 0
    records: list[Record] = field(default_factory=list)


class Simulation:
    """One scenario in the loop: the runner's bus, both firmware nodes, the plant, the
    oracles."""

    def __init__(self, scenario: Scenario, out: Path | None, realtime: bool = False,
                 progress: bool = True, auto_resume: bool = False, colocate: bool = True,
                 firmware: Path | None = None) -> None:
        self.sc = scenario
        self.firmware = firmware  #: the ringfw to run (None: firmware_path()'s search)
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
        fw = firmware_path(self.firmware)
        if not fw.exists():
            raise FileNotFoundError(f"{fw} not found: {artifacts.missing_hint(artifacts.FIRMWARE)}")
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
        """The run in its phases: set-up, one :meth:`_tick` per period until the run is over,
        the end (the rest of the trace, the last checks, the report)."""
        run = self._set_up(simbus, consoles, params)
        try:
            while self._tick(run):
                pass
        finally:
            self._close(run)
        return self._end(run, t_wall0)

    # ---- set-up -----------------------------------------------------------------------------
    def _set_up(self, simbus: SimBus, consoles: dict[int, str], params: dict[str, int]
                ) -> _Run:
        """The plant (with the faults of its surface), the injector, the lock-step runner, the
        host's view of the frames; the scenario's parameters queued for both nodes."""
        sc = self.sc
        db = database()
        surface = faulted_structure(sc.structure, sc.faults, sc.start.s_m)
        if surface is not None:  # a bumped surface: the Python plant (the compiled geometry
            # knows no bumps)
            plant = Plant(surface, dataclasses.replace(sc.plant_config(), native=False), sc.seed)
        else:
            plant = sc.build_plant()
        injector = FaultInjector(sc.faults, sc.seed, protected_ids=e2e_protected_ids(db)) \
            if sc.faults else None
        self.injector = injector
        bus = PlantBus(plant, injector)
        simbus.faults = injector
        view = HostView.of(db, self._oracle_worker.add)
        # bus.idle: the plant's invariants of the last tick, while the nodes compute
        ls = LockStep(simbus, bus, sc.control.period_ms,
                      self.out / "trace.log" if self.out else None, view.on_frames, bus.idle)
        self.lockstep = ls
        # the scenario's firmware parameters, to both nodes, before anything moves
        req = db.get_message_by_name("ParamRequest")
        for k, (name, value) in enumerate(params.items()):
            for node in (1, 2):
                ls.queue_host_frame(req.frame_id, req.encode({
                    "Target": node, "Op": 1, "Seq": (2 * k + node) & 0xFF,
                    "ParamId": PARAM_IDS[name], "Value": value}, scaling=False))
        bar = None
        if self.progress and sys.stderr.isatty():
            from tqdm import tqdm

            bar = tqdm(total=int(sc.timeout_s), desc=sc.name, unit="sim s", file=sys.stderr)
        s_a0 = bus.start.s_m[0]
        return _Run(ls=ls, plant=plant, bus=bus, simbus=simbus, view=view, injector=injector,
                    consoles=consoles, params=params, sender=E2ESender(db),
                    queue=list(sc.commands), s_a0=s_a0, cycle_s=[s_a0], bar=bar)

    # ---- one period -------------------------------------------------------------------------
    def _tick(self, run: _Run) -> bool:
        """One period: the host's commands, the faults of the node processes, the commands
        sent again, the step (the plant, both nodes, the host's view and the oracles' feed),
        the progress, the host's recovery policy.  False when the run is over."""
        t = run.ls.time_s
        if not t < self.sc.timeout_s:
            return False
        self._commands(run, t)
        if run.injector is not None:
            self._node_faults(run, t)
        if run.view.unacked:
            self._resend(run, t)
        run.ls.step()
        self._progress(run, t)
        if run.plant.fallen:
            return False
        state = run.view.node1
        halted = state in HALTED_STATES
        short = self.sc.target_height_mm - self.reached_mm > 30.0
        if self.auto_resume:
            self._recover(run, t, halted, short)
        return not self._over(run, t, halted, short)

    def _commands(self, run: _Run, t: float) -> None:
        """The host's side before the step: whether the last command is done, and the next
        command of the plan when it is due."""
        state = run.view.node1
        run.settled = settled = state in SETTLED_STATES
        if run.active and settled and t - run.last_sent_t > 0.5:
            run.active = False
            run.last_done_t = t
        # the recovery policy keeps the rest of the plan (home) while a fault is being
        # recovered from, or while the robot is short of its target after a climb
        run.recovering = recovering = (self.auto_resume and run.injector is not None
                                       and run.climbed and self.resumes < MAX_RESUMES)
        queue = run.queue
        if not queue:
            return
        if recovering and queue[0].command not in ("resume", "climb"):
            short = self.sc.target_height_mm - self.reached_mm > 30.0
            if state == NodeState.FAULT or (short and settled and not run.active):
                return  # held
        cmd = queue[0]
        base = run.last_done_t if cmd.after == "previous_done" else 0.0
        urgent = cmd.command in ("stop", "estop")
        ready = t >= base + cmd.at_s and t > 0.2 and (urgent or not run.active)
        if ready and (urgent or cmd.after != "previous_done" or not run.active):
            queue.pop(0)
            self._send(run, cmd, t)
            run.climbed = run.climbed or cmd.command == "climb"
            run.active = True
            run.last_sent_t = t

    def _send(self, run: _Run, cmd: Command, t: float) -> None:
        """One command of the plan: over the console, or over CAN (kept until acknowledged)."""
        target = cmd.node if cmd.node else (
            1 if cmd.command in ("climb", "descend", "home") else 15)
        if cmd.via == "console":
            if run.serial_link is None:
                run.serial_link = SerialLink({1: run.consoles[1]})
            run.serial_link.command(1, cmd.command.upper(), int(cmd.mm), check=False)
        elif run.injector is not None and run.injector.host_silent(t):
            log.info("t=%.2f s: the host is silent: %s not sent", t, cmd.command)
        else:
            run.seq = seq = (run.seq + 1) & 0xFF
            signals = {"Target": target, "Command": COMMANDS[cmd.command], "Seq": seq,
                       "Arg": int(cmd.mm)}
            run.ls.queue_host_frame(0x010, run.sender.protect("HostCommand", signals))
            run.view.unacked[seq] = (signals, t, 1)
        log.info("t=%.2f s: %s %s via %s", t, cmd.command, cmd.mm or "", cmd.via)

    def _node_faults(self, run: _Run, t: float) -> None:
        """Fault injection on the node processes: stopped and started again; a node that
        (re)connected taken onto the bus."""
        assert run.injector is not None
        for what, n in run.injector.node_events(t):
            self._node_event(what, n, run)
        if len(run.simbus.peers) < 2:
            run.simbus.accept_pending()

    def _resend(self, run: _Run, t: float) -> None:
        """CAN commands not acknowledged within COMMAND_RETRY_S sent again with the same Seq
        (a node re-acks a retried Seq without acting twice), up to COMMAND_TRIES times."""
        unacked = run.view.unacked
        for s_, (signals, t_sent, tries) in list(unacked.items()):
            if t - t_sent >= COMMAND_RETRY_S:
                if tries >= COMMAND_TRIES or (run.injector is not None
                                              and run.injector.host_silent(t)):
                    unacked.pop(s_)
                    log.warning("t=%.2f s: command Seq %d not acknowledged after %d tries", t,
                                s_, tries)
                else:
                    run.ls.queue_host_frame(0x010, run.sender.protect("HostCommand", signals))
                    unacked[s_] = (signals, t, tries + 1)
                    self.command_retries += 1

    def _progress(self, run: _Run, t: float) -> None:
        """After the step: the progress bar (and the wall-clock pace), the height reached,
        the climbing cycles, a record every ten ticks."""
        ls, plant = run.ls, run.plant
        if run.bar is not None and ls.tick % 50 == 0:
            run.bar.update(1)
        if self.realtime:
            time.sleep(self.sc.control.period_ms / 1000.0)  # pacing, not a wait
        s_a = plant.ring_s(0)  # the full truth() only for the records
        reached = (s_a - run.s_a0) * 1e3
        if reached > self.reached_mm:
            self.reached_mm = reached
        a_open = plant.clamps[0].fraction < 1.0
        if run.a_was_open and not a_open:
            run.cycles += 1
            run.cycle_s.append(s_a)
        run.a_was_open = a_open
        if ls.tick % 10 == 0:
            legs, p_a, p_b, clamp, err = plant.record()
            run.records.append(Record(
                t, [x * 1e3 for x in legs], p_a, p_b, [1.0 - f for f in clamp],
                [e * 1e3 for e in err], run.view.node1.name))

    def _recover(self, run: _Run, t: float, halted: bool, short: bool) -> None:
        """The host's recovery policy (``auto_resume``): once no injected fault is active, a
        job that ended short of its target climbs the rest, and a fault is resumed (then the
        rest climbed), at most MAX_RESUMES times."""
        injector = run.injector
        target_mm = self.sc.target_height_mm
        if (run.recovering and run.settled and not halted and not run.active and short
                and injector is not None and not injector.any_active(t)
                and not any(c.command == "climb" for c in run.queue)):
            # the job ended short of its target without a fault (a node restarted and forgot
            # it): climb the rest
            self.resumes += 1
            left = target_mm - self.reached_mm
            run.queue = [Command(command="climb", mm=round(left, 1), at_s=0.5,
                                 after="previous_done"), *run.queue]
            run.last_done_t = t
            log.info("t=%.2f s: short of the target: climb the %.0f mm left", t, left)
        if (halted and self.resumes < MAX_RESUMES
                and not (injector is not None and injector.any_active(t))
                and not any(c.command == "resume" for c in run.queue)):
            self.resumes += 1
            left = target_mm - self.reached_mm
            again = [Command(command="resume", at_s=0.5, after="previous_done")]
            if left > 30.0:
                again.append(Command(command="climb", mm=round(left, 1), at_s=1.0,
                                     after="previous_done"))
            run.queue = [*again, *(c for c in run.queue if c.command != "climb")]
            run.active = False
            run.last_done_t = t
            log.info("t=%.2f s: fault: resume and climb the %.0f mm left", t, left)

    def _over(self, run: _Run, t: float, halted: bool, short: bool) -> bool:
        """The run is over: halted (a fault or an estop) for 1 s with nothing to come, or idle
        for 0.5 s with the plan done."""
        injector = run.injector
        waiting = (run.recovering and (halted or short) and injector is not None
                   and injector.will_clear(t))
        if halted and not waiting and not any(c.command == "resume" for c in run.queue):
            run.halted_since = t if run.halted_since is None else run.halted_since
            if t - run.halted_since > 1.0:
                return True
        else:
            run.halted_since = None
        if not run.queue and not run.active and run.settled and not waiting:
            run.idle_since = t if run.idle_since is None else run.idle_since
            if t - run.idle_since > 0.5:
                return True
        else:
            run.idle_since = None
        return False

    # ---- the end ----------------------------------------------------------------------------
    def _close(self, run: _Run) -> None:
        """The progress bar, the console and the trace (the rest of it written), also after an
        error."""
        if run.bar is not None:
            run.bar.close()
        if run.serial_link is not None:
            run.serial_link.close()
        run.ls.close()

    def _end(self, run: _Run, t_wall0: float) -> SimResult:
        """The last tick's invariant check, the oracle process's last batch and figures, the
        climbing cycles, the report."""
        run.bus.idle()
        self._oracle_worker.finish()
        # climbing cycles only (homing and descents move down), and only full ones: not the
        # first (it starts from the placement height) nor the last (it stops at the target)
        climbing = [float(a) for a in np.diff(run.cycle_s) * 1e3 if a > 0]
        self.full_cycle_ascents_mm = climbing[1:-1]
        return self._report(run, t_wall0)

    def _node_event(self, what: str, n: int, run: _Run) -> None:
        """Fault injection: stop node n's process (its clamp springs shut, its drives stop:
        the plant sees it unpowered), or start it again and give it the scenario's parameters
        as a host does when a node boots."""
        ls, simbus, bus = run.ls, run.simbus, run.bus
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
        for k, (name, value) in enumerate(run.params.items()):
            ls.queue_host_frame(req.frame_id, req.encode({
                "Target": n, "Op": 1, "Seq": (100 + k) & 0xFF,
                "ParamId": PARAM_IDS[name], "Value": value}, scaling=False))
        log.info("t=%.2f s: node %d started again", ls.time_s, n)

    def _report(self, run: _Run, t_wall0: float) -> SimResult:
        sc = self.sc
        ls, plant, view, start = run.ls, run.plant, run.view, run.bus.start
        oracles = self._oracle_worker.oracles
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
            "no_fault": view.node1 != NodeState.FAULT,
            "params_accepted": not view.param_errors,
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
            "cycles": run.cycles,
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
            "faults": view.faults,
            "param_errors": view.param_errors,
            "rejected_plant_inputs": ls.rejected_inputs,
            "final_state": view.node1.name,
            "final_clamps_open": [round(1.0 - f, 3) for f in truth.clamp_fraction],
            "faults_injected": [] if self.injector is None else [
                {"t_s": round(i.t_s, 3), "kind": i.kind, "detail": i.detail}
                for i in self.injector.log],
            "command_retries": self.command_retries,
            "rejected_node_frames": view.rejected_frames,
            "resumes": self.resumes,
        }
        return SimResult(report, run.records)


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
    failed = [name for name, ok in report.get("checks", {}).items() if not ok]
    if failed:  # why the run failed: the expectations it did not meet
        rows.insert(2, f"{'failed_checks':<{w}}  {', '.join(failed)}")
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
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"ringclimb sim: cannot create {out}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    try:
        result = Simulation(sc, out, realtime=args.realtime, colocate=not args.no_pin,
                            firmware=args.fw, auto_resume=args.auto_resume).run()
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
    p.add_argument("--out", type=cliargs.writable_dir, default=Path("build/sim"),
                   help="output folder (created if needed)")
    p.add_argument("--seed", type=cliargs.non_negative_int("seed"), default=None,
                   help="override the scenario's seed")
    p.add_argument("--height", type=cliargs.positive_float("height cap"), default=None,
                   help="cap every climb/descend at this many mm, > 0 (quick runs)")
    p.add_argument("--fw", type=cliargs.existing_path, default=None, metavar="PATH",
                   help="the firmware executable to run (default: $RINGCLIMB_FW, else the "
                   "installed package's ringclimb/bin/ringfw, else build/host/ringfw)")
    p.add_argument("--realtime", action="store_true",
                   help="run at wall-clock speed and print the consoles' pty paths")
    p.add_argument("--auto-resume", action="store_true",
                   help="the host's recovery policy: after a fault, once the injected faults "
                   "are over, resume and climb what is left (as the soak's runs)")
    p.add_argument("--no-pin", action="store_true",
                   help="leave the runner, the nodes and the oracle process to the scheduler "
                   "(default: the runner and the nodes share one CPU, the oracles the others)")
    p.set_defaults(func=run)
