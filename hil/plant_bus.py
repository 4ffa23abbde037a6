"""The plant on the bus: :class:`hil.plant.Plant` behind the lock-step runner's ``PlantIO``.

``inputs()`` encodes the plant's latest outputs as the sim I/O frames the nodes read (measured
legs, clamp inputs, ultrasonic readings); ``apply()`` takes the nodes' decoded outputs (leg
setpoints and enable, clamp drives); ``advance(dt)`` steps the plant with them.
"""

from __future__ import annotations

import numpy as np

from hil.faults import FaultInjector
from hil.plant import Plant
from hil.simcodec import Codec
from protocol.db import database


class PlantBus:
    def __init__(self, plant: Plant, faults: FaultInjector | None = None) -> None:
        self.plant = plant
        self.faults = faults
        #: nodes without power (fault injection): their clamp springs shut, their drives stop
        self.unpowered: set[int] = set()
        self.db = database()
        self._msgs = {m.name: m for m in self.db.messages}
        codec = Codec.of(self.db)
        self._enc = {name: (m.frame_id, codec.by_name[name].encode) for name, m in
                     self._msgs.items() if name.startswith("Sim")}
        # what apply() does with a node output: 0/1 the legs 1-3/4-6, 2/3 the clamp of ring A/B
        self._apply = {name: (0 if "123" in name else 1) for name in self._msgs
                       if name.startswith("SimLegSet")}
        self._apply |= {name: (2 if name.endswith("N1") else 3) for name in self._msgs
                        if name.startswith("SimClampOut")}
        self.setpoints_10um: list[int | None] = [None] * 6
        self.legs_enabled = False
        self.release = [False, False]
        self.out = plant.outputs()
        self.start = plant.truth()

    def inputs(self) -> list[tuple[int, bytes]]:
        o = self.out
        tick_low = o.tick & 0xFF
        enc = self._enc
        pos = o.leg_pos_10um
        stop, fault = o.leg_end_stop, o.leg_drive_fault
        fid, encode = enc["SimLegPos123_N1"]
        frames = [(fid, encode({
            "Leg1Pos_10um": int(pos[0]), "Leg2Pos_10um": int(pos[1]),
            "Leg3Pos_10um": int(pos[2]), "TickLow": tick_low, "EndStop": stop & 7,
            "DriveFault": fault & 7}))]
        fid, encode = enc["SimLegPos456_N1"]
        frames.append((fid, encode({
            "Leg4Pos_10um": int(pos[3]), "Leg5Pos_10um": int(pos[4]),
            "Leg6Pos_10um": int(pos[5]), "TickLow": tick_low, "EndStop": (stop >> 3) & 7,
            "DriveFault": (fault >> 3) & 7})))
        for r, node in ((0, 1), (1, 2)):
            fid, encode = enc[f"SimClampIn_N{node}"]
            frames.append((fid, encode({
                "PadContact": o.pad_contact[r], "ClosedSw": int(o.closed_switch[r]),
                "OpenSw": int(o.open_switch[r]), "TickLow": tick_low})))
            fid, encode = enc[f"SimUltrasonic_N{node}"]
            us, echo = o.us_um[r], o.us_echo[r]
            if self.faults is not None:
                us, echo = self.faults.sensor(self.plant.t_us / 1e6, r, [int(u) for u in us],
                                              [bool(e) for e in echo])
            e0, e1, e2 = bool(echo[0]), bool(echo[1]), bool(echo[2])
            frames.append((fid, encode({
                "Us1_um": int(us[0]) if e0 else 0, "Us2_um": int(us[1]) if e1 else 0,
                "Us3_um": int(us[2]) if e2 else 0,
                "Echo1": int(e0), "Echo2": int(e1), "Echo3": int(e2)})))
        return frames

    def apply(self, name: str, signals: dict[str, int]) -> None:
        kind = self._apply.get(name)
        if kind is None:
            return
        if kind < 2:  # SimLegSet123 / SimLegSet456
            first = 3 * kind
            sp = self.setpoints_10um
            for i in range(first, first + 3):
                sp[i] = int(signals[f"Leg{i + 1}Set_10um"])
            self.legs_enabled = bool(signals["Enable"])
        else:  # SimClampOut_N1 / _N2
            self.release[kind - 2] = bool(signals["Release"])

    def advance(self, dt_s: float) -> None:
        sp = None
        if all(v is not None for v in self.setpoints_10um):
            sp = np.array(self.setpoints_10um, dtype=np.float64) * 1e-5
        release = [self.release[0] and 1 not in self.unpowered,
                   self.release[1] and 2 not in self.unpowered]
        enabled = self.legs_enabled and 1 not in self.unpowered
        f = self.faults
        if f is not None:
            t = self.plant.t_us / 1e6
            if sp is not None:
                stalled = f.stalled_legs(t)
                if stalled:
                    pos = self.plant.legs.position_m
                    sp = np.array([pos[i] if i in stalled else sp[i] for i in range(6)])
            for r in range(2):
                self.plant.block_pads(r, not f.clamp_reaches(t, r))
        self.out = self.plant.step_us(int(round(dt_s * 1e6)), sp, (release[0], release[1]),
                                      enabled, defer_invariants=True)

    def idle(self) -> None:
        """The last step's invariant check (the runner's idle hook: while the nodes compute
        the next tick, the plant still is at the state of the last one)."""
        self.plant.check_invariants_now()
