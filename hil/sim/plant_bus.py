"""The plant on the bus: :class:`hil.plant.Plant` behind the lock-step runner's ``PlantIO``.

``inputs()`` encodes the plant's latest outputs as the sim I/O frames the nodes read (measured
legs, clamp inputs, ultrasonic readings); ``apply()`` takes the nodes' decoded outputs (leg
setpoints and enable, clamp drives); ``advance(dt)`` steps the plant with them.

A plant in fast mode (the whole step compiled, :meth:`hil.plant.Plant.step_frames`) without
fault injection is stepped and encoded in C: ``advance`` gets the packed frames of the new
state with the step, and ``inputs`` only cuts them up. With faults (which act on the readings
and setpoints between the plant and the frames) or a Python plant, the frames are packed here
from the plant's outputs. Both give the same bytes (``tests/test_plant_native.py``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from ringclimb.hil.plant import Plant
from ringclimb.hil.plant.native import InputLatch
from ringclimb.hil.plant.plant import PlantOutputs
from ringclimb.hil.sim.faults import FaultInjector
from ringclimb.hil.sim.simcodec import Codec
from ringclimb.protocol.db import database

_CACHE_MAX = 4096  # encoded payloads kept per frame (a bound; the cache starts over when full)
_LEG_SET = tuple(f"Leg{i + 1}Set_10um" for i in range(6))


class PlantBus:
    def __init__(self, plant: Plant, faults: FaultInjector | None = None) -> None:
        self.plant = plant
        self.faults = faults
        #: nodes without power (fault injection): their clamp springs shut, their drives stop
        self.unpowered: set[int] = set()
        self.db = database()
        self._msgs = {m.name: m for m in self.db.messages}
        codec = Codec.of(self.db)
        # what apply() does with a node output: 0/1 the legs 1-3/4-6, 2/3 the clamp of ring A/B
        self._apply = {name: (0 if "123" in name else 1) for name in self._msgs
                       if name.startswith("SimLegSet")}
        self._apply |= {name: (2 if name.endswith("N1") else 3) for name in self._msgs
                        if name.startswith("SimClampOut")}
        by_name = codec.by_name
        legs = ("Leg{}Pos_10um", "TickLow", "EndStop", "DriveFault")

        def packer(name: str, *signals: str) -> tuple[int, Callable[..., bytes]]:
            return self._msgs[name].frame_id, by_name[name].packer(*signals)

        self._legs = tuple(packer(f"SimLegPos{a}{a + 1}{a + 2}_N1",
                                  *(legs[0].format(a + i) for i in range(3)), *legs[1:])
                           for a in (1, 4))
        self._ring_io = tuple(
            ((*packer(f"SimClampIn_N{node}", "PadContact", "ClosedSw", "OpenSw", "TickLow"),
              {}),
             (*packer(f"SimUltrasonic_N{node}", "Us1_um", "Us2_um", "Us3_um", "Echo1", "Echo2",
                      "Echo3"), {}))
            for node in (1, 2))
        self._setpoints_10um: list[int | None] = [None] * 6
        self._legs_enabled = False
        self._release = [False, False]
        self.out: PlantOutputs | None = plant.outputs()
        self.start = plant.truth()
        #: the compiled path (module docstring): the packed frames of the last step, or None
        self._raw = plant._fast is not None and faults is None
        self._packed: bytes | None = None
        self.latch = InputLatch(plant.native, self.db) \
            if self._raw and plant.native is not None else None
        if self.latch is None:
            self._raw = False
        self._fids = tuple(self._msgs[n].frame_id for n in (
            "SimLegPos123_N1", "SimLegPos456_N1", "SimClampIn_N1", "SimUltrasonic_N1",
            "SimClampIn_N2", "SimUltrasonic_N2"))

    # ---- the latest accepted commands (the latch's, on the compiled path) ----------------------
    @property
    def setpoints_10um(self) -> list[int | None]:
        if self.latch is None:
            return self._setpoints_10um
        e, have = self.latch.E, int(self.latch.E[InputLatch.HAVE])
        return [int(e[i]) if have >> i & 1 else None for i in range(6)]

    @setpoints_10um.setter
    def setpoints_10um(self, values: list[int | None]) -> None:
        if self.latch is None:
            self._setpoints_10um = list(values)
            return
        e = self.latch.E
        e[InputLatch.HAVE] = sum(1 << i for i, v in enumerate(values) if v is not None)
        for i, v in enumerate(values):
            e[i] = 0 if v is None else int(v)

    @property
    def legs_enabled(self) -> bool:
        return self._legs_enabled if self.latch is None else \
            bool(self.latch.E[InputLatch.ENABLE])

    @legs_enabled.setter
    def legs_enabled(self, value: bool) -> None:
        if self.latch is None:
            self._legs_enabled = bool(value)
        else:
            self.latch.E[InputLatch.ENABLE] = int(bool(value))

    @property
    def release(self) -> list[bool]:
        if self.latch is None:
            return self._release
        e = self.latch.E
        return [bool(e[InputLatch.RELEASE]), bool(e[InputLatch.RELEASE + 1])]

    @release.setter
    def release(self, values: list[bool]) -> None:
        if self.latch is None:
            self._release = [bool(values[0]), bool(values[1])]
        else:
            self.latch.E[InputLatch.RELEASE:InputLatch.RELEASE + 2] = [int(bool(v))
                                                                      for v in values]

    def take_raw(self, fid: int, data: bytes) -> int:
        """A node output for the plant on the compiled path: 1 accepted, 0 rejected (E2E), -1
        not handled here (then the runner checks and decodes it and calls :meth:`apply`)."""
        return -1 if self.latch is None else self.latch.take(fid, data)

    def _frames_of(self, b: bytes) -> list[tuple[int, bytes]]:
        f = self._fids
        return [(f[0], b[0:8]), (f[1], b[8:16]), (f[2], b[16:18]), (f[3], b[18:26]),
                (f[4], b[26:28]), (f[5], b[28:36])]

    def inputs(self) -> list[tuple[int, bytes]]:
        if self._packed is not None:
            return self._frames_of(self._packed)
        o = self.out if self.out is not None else self.plant.outputs()
        tick_low = o.tick & 0xFF
        pos = o.leg_pos_10um
        stop, fault = o.leg_end_stop, o.leg_drive_fault
        (fid1, pack1), (fid2, pack2) = self._legs
        frames = [(fid1, pack1(int(pos[0]), int(pos[1]), int(pos[2]), tick_low, stop & 7,
                               fault & 7)),
                  (fid2, pack2(int(pos[3]), int(pos[4]), int(pos[5]), tick_low,
                               (stop >> 3) & 7, (fault >> 3) & 7))]
        faults = self.faults
        for r in (0, 1):
            # the clamp and ultrasonic payloads repeat (a reading only changes when it fires,
            # the switches rarely): packed once per distinct content
            (c_fid, c_pack, c_cache), (u_fid, u_pack, u_cache) = self._ring_io[r]
            key = (o.pad_contact[r], int(o.closed_switch[r]), int(o.open_switch[r]), tick_low)
            data = c_cache.get(key)
            if data is None:
                if len(c_cache) >= _CACHE_MAX:
                    c_cache.clear()
                data = c_cache[key] = c_pack(*key)
            frames.append((c_fid, data))
            us, echo = o.us_um[r], o.us_echo[r]
            if faults is not None:
                us, echo = faults.sensor(self.plant.t_us / 1e6, r, [int(u) for u in us],
                                         [bool(e) for e in echo])
            e0, e1, e2 = bool(echo[0]), bool(echo[1]), bool(echo[2])
            key = (int(us[0]) if e0 else 0, int(us[1]) if e1 else 0,
                   int(us[2]) if e2 else 0, int(e0), int(e1), int(e2))
            data = u_cache.get(key)
            if data is None:
                if len(u_cache) >= _CACHE_MAX:
                    u_cache.clear()
                data = u_cache[key] = u_pack(*key)
            frames.append((u_fid, data))
        return frames

    def apply(self, name: str, signals: dict[str, int]) -> None:
        kind = self._apply.get(name)
        if kind is None:
            return
        if kind < 2:  # SimLegSet123 / SimLegSet456
            first = 3 * kind
            sp = self.setpoints_10um
            for i, key in zip(range(first, first + 3), _LEG_SET[first:first + 3], strict=True):
                sp[i] = int(signals[key])
            self.setpoints_10um = sp
            self.legs_enabled = bool(signals["Enable"])
        else:  # SimClampOut_N1 / _N2
            release = self.release
            release[kind - 2] = bool(signals["Release"])
            self.release = release

    def advance(self, dt_s: float) -> None:
        if self._raw and not self.unpowered:
            e = self.latch.E.tolist()  # type: ignore[union-attr]
            self._packed = self.plant.step_frames(
                int(round(dt_s * 1e6)), e[0:6] if e[InputLatch.HAVE] == 0x3F else None,
                e[InputLatch.RELEASE] != 0, e[InputLatch.RELEASE + 1] != 0,
                e[InputLatch.ENABLE] != 0)
            self.out = None  # the outputs are built only when asked for (inputs() without
            return  # packed frames, plant.outputs())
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
