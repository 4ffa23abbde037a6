"""The plant's compiled hot paths (hil/plant/native) against their Python references.

Tolerances: the kernels are the same float64 formulas in another order of operations, so the
geometric queries agree to 1e-12 m (seen: < 1e-15 m) and a whole plant stepped both ways to
1e-9 m in the ring poses over a climbing sequence, with identical bus outputs (the quantised
leg feedback and ultrasonic readings)."""

# ruff: noqa: N806

from __future__ import annotations

import ctypes as ct
import dataclasses
import math
import struct

import numpy as np
import pytest

from ringclimb.hil.plant import Plant, native
from ringclimb.hil.plant.kinematics import PoseSolver, swapped
from ringclimb.hil.plant.sensors import SensorConfig, UltrasonicModel
from ringclimb.hil.plant.structures import STRUCTURE_KINDS, ring_frame_on
from ringclimb.hil.reference.bench import valid_workspace_poses
from ringclimb.hil.reference.ik import ik
from ringclimb.hil.reference.rotation import axis_angle_deg, euler_zyx_deg, random_small_rotations
from ringclimb.hil.robot import DEFAULT_ROBOT
from ringclimb.hil.sim.scenario import load_scenario

GEOM_TOL_M = 1e-12
POSE_TOL_M = 1e-9


@pytest.fixture(scope="module")
def nat() -> native.Native:
    lib = native.load()
    if lib is None:
        pytest.fail(f"{native.library_path()} not built: run `make firmware`")
    return lib


def _random_ring(st, rng):  # noqa: ANN001, ANN202 - test helper
    s = rng.uniform(0.3, st.length - 0.3)
    p, R = ring_frame_on(st, s, rng.uniform(-180.0, 180.0))
    R = R @ euler_zyx_deg(*rng.uniform(-4.0, 4.0, 3))
    p = p + R @ np.array([*rng.uniform(-0.03, 0.03, 2), 0.0])
    _, s2 = st.cross_section(p, R)
    return p, R, st.local_tube(float(s2) + rng.uniform(-0.01, 0.01))


def _same(a: np.ndarray, b: np.ndarray, tol: float) -> None:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    assert np.array_equal(np.isnan(a), np.isnan(b)), (a, b)
    ok = ~np.isnan(a)
    if ok.any():
        assert np.max(np.abs(a[ok] - b[ok])) <= tol, np.max(np.abs(a[ok] - b[ok]))


@pytest.mark.parametrize("kind", sorted(STRUCTURE_KINDS))
def test_tube_queries_and_sensors_match_the_python_model(kind: str, nat: native.Native) -> None:
    st = STRUCTURE_KINDS[kind]()
    rng = np.random.default_rng(11)
    models = {m: (UltrasonicModel(DEFAULT_ROBOT, SensorConfig(model=m)),
                  UltrasonicModel(DEFAULT_ROBOT, SensorConfig(model=m), nat))
              for m in ("cone", "beam_axis")}
    readings = 0
    for _ in range(60):
        p, R, tube = _random_ring(st, rng)
        for py, c in models.values():
            for k in range(3):
                a, b = py.true_range(tube, p, R, k), c.true_range(tube, p, R, k)
                _same(np.array([a]), np.array([b]), GEOM_TOL_M)
                readings += not math.isnan(a)
        x = p + rng.normal(0.0, 0.1, (40, 3))
        for bark in (True, False):
            _same(tube.signed_distance(x, bark), nat.signed_distance(tube, x, bark), GEOM_TOL_M)
        D = rng.normal(size=(20, 3))
        D /= np.linalg.norm(D, axis=1)[:, None]
        q = p + rng.normal(0.0, 0.05, (20, 3))
        _same(tube.ray_hit(q, D), nat.ray_hit(tube, q, D), GEOM_TOL_M)
        _same(tube.ray_hit(q[0], D, 1), nat.ray_hit(tube, q[0], D, 1), GEOM_TOL_M)
    assert readings > 250  # the states were mostly ones with an echo


def test_fast_solver_in_c_matches_the_python_newton(nat: native.Native) -> None:
    rng = np.random.default_rng(5)
    for robot in (DEFAULT_ROBOT, swapped(DEFAULT_ROBOT)):
        p, R = valid_workspace_poses(robot, rng, 200)
        L = ik(robot, p, R)
        seed_p = p + rng.normal(scale=5e-4, size=p.shape)
        seed_R = random_small_rotations(rng, 200, 0.1) @ R
        py, c = PoseSolver(robot), PoseSolver(robot, native=nat)
        for i in range(200):
            a, b = py.solve(L[i], seed_p[i], seed_R[i]), c.solve(L[i], seed_p[i], seed_R[i])
            assert (a.ok, a.iterations, a.reason) == (b.ok, b.iterations, b.reason)
            assert np.max(np.abs(a.p - b.p)) < GEOM_TOL_M
            assert np.max(np.abs(a.R - b.R)) < GEOM_TOL_M
        # failures are the same failures: a seed too far away, lengths no pose reaches
        for L_bad, p_seed in ((L[0], seed_p[0] + 0.05), (L[0] * 3.0, seed_p[0])):
            py.reset()
            c.reset()
            a, b = py.solve(L_bad, p_seed, seed_R[0]), c.solve(L_bad, p_seed, seed_R[0])
            assert not a.ok and not b.ok
            assert a.reason.split(" (")[0] == b.reason.split(" (")[0]
            assert np.array_equal(b.p, p_seed)  # a failed solve leaves the seed


def _climb(plant: Plant, rng: np.random.Generator, phases: int) -> list:
    """A scripted gait: each ring in turn released (after the other closed: 0.6 s), moved 40 mm
    up with some tilt and offset, clamped again."""
    out = []
    for phase in range(phases):
        free = 1 - phase % 2
        p, R = plant.truth().b_in_a
        dz = 0.04 if free == 1 else -0.04
        target = ik(plant.robot, p + np.array([*rng.uniform(-0.003, 0.003, 2), dz]),
                    R @ euler_zyx_deg(*rng.uniform(-1.0, 1.0, 3)))
        L = plant.legs.position_m.copy()
        for t in range(200):
            release = (free == 0, free == 1) if 40 <= t < 160 else (False, False)
            out.append(plant.step_us(20_000, target if t >= 75 else L, release))
    return out


@pytest.mark.parametrize("scenario", ["palm_trunk", "helix", "straight_tube"])
def test_a_native_plant_steps_as_the_python_plant(scenario: str, nat: native.Native) -> None:
    sc = load_scenario(scenario)
    plants = [Plant(sc.structure, dataclasses.replace(sc.plant_config(), native=flag), seed=3)
              for flag in (False, True)]
    assert plants[0].native is None and plants[1].native is nat
    outs = [_climb(pl, np.random.default_rng(2), 4) for pl in plants]
    for a, b in zip(outs[0], outs[1], strict=True):
        assert (a.leg_pos_10um, a.pad_contact, a.us_um, a.us_echo, a.fallen) == (
            b.leg_pos_10um, b.pad_contact, b.us_um, b.us_echo, b.fallen)
        assert [v.kind for v in a.new_violations] == [v.kind for v in b.new_violations]
    ta, tb = plants[0].truth(), plants[1].truth()
    assert np.max(np.abs(ta.p - tb.p)) < POSE_TOL_M
    assert np.max(np.abs(ta.R - tb.R)) < POSE_TOL_M
    for r in range(2):
        assert abs(ta.gap_m[r] - tb.gap_m[r]) < POSE_TOL_M
        assert abs(ta.s_m[r] - tb.s_m[r]) < POSE_TOL_M
        assert abs(ta.centring_error_m[r] - tb.centring_error_m[r]) < POSE_TOL_M
    start = Plant(sc.structure, sc.plant_config(), seed=3).truth()
    # it really climbed: each ring moved up twice by 40 mm
    assert np.linalg.norm(tb.p[0] - start.p[0]) > 0.07
    assert np.linalg.norm(tb.p[1] - start.p[1]) > 0.07
    assert plants[0].fk_iterations == plants[1].fk_iterations


def _outputs_key(o: object) -> tuple:
    return tuple(getattr(o, f) for f in (
        "tick", "t_us", "leg_pos_10um", "leg_end_stop", "leg_drive_fault", "pad_contact",
        "closed_switch", "open_switch", "us_um", "us_echo", "us_time_us", "us_updated",
        "events", "fallen"))


@pytest.mark.parametrize("scenario", ["palm_trunk", "helix", "bend_30deg", "tilted_tube"])
def test_the_compiled_step_is_the_kernel_by_kernel_step_bit_for_bit(
        scenario: str, nat: native.Native) -> None:
    """The whole step in one C call (plantstep.c) against the same plant stepped in Python on
    the same kernels: every output, event and truth value identical, through a climb with
    re-anchoring, a blocked pad (a fault) and a ring put elsewhere by hand."""
    sc = load_scenario(scenario)
    plants = [Plant(sc.structure, dataclasses.replace(sc.plant_config(), native_step=flag),
                    seed=5) for flag in (False, True)]
    assert plants[0]._fast is None and plants[1]._fast is not None
    outs = []
    for k, pl in enumerate(plants):
        rng = np.random.default_rng(4)
        o = _climb(pl, rng, 3)
        pl.block_pads(1, True)  # ring B's pads stop reaching from its next opening
        o += _climb(pl, rng, 1)
        pl.block_pads(1, False)
        p, R = pl.pose(0)
        pl.set_ring_pose(0, p + R @ np.array([0.002, -0.001, 0.0]), R)
        o += _climb(pl, rng, 2)
        L = pl.legs.position_m.copy()
        for _ in range(3):  # both clamped and driven; a setpoint beyond the stroke
            o.append(pl.step_us(20_000, L + 0.002, (False, False)))
        o.append(pl.step_us(20_000, np.array([*L[:5], 0.7]), (False, False)))
        o.append(pl.step_us(70_000, None, (False, False)))  # a long step: several readings
        outs.append(o)
        assert k == 0 or pl.fk_iterations == plants[0].fk_iterations
    for a, b in zip(outs[0], outs[1], strict=True):
        assert _outputs_key(a) == _outputs_key(b)
        assert [v.kind for v in a.new_violations] == [v.kind for v in b.new_violations]
    ta, tb = plants[0].truth(), plants[1].truth()
    for f in ("p", "R", "section_m", "leg_lengths_m"):
        assert np.array_equal(getattr(ta, f), getattr(tb, f)), f
    for f in ("holding", "clamp_fraction", "s_m", "centring_error_m", "gap_m", "fallen",
              "tick", "t_us"):
        assert getattr(ta, f) == getattr(tb, f), f
    for pl, t in ((plants[0], ta), (plants[1], tb)):
        legs, p_a, p_b, clamp, err = pl.record()
        assert (legs, p_a, p_b, clamp, err) == (
            t.leg_lengths_m.tolist(), t.p[0].tolist(), t.p[1].tolist(), t.clamp_fraction,
            t.centring_error_m)
    sa, sb = plants[0].tick_state(), plants[1].tick_state()
    for f in dataclasses.fields(sa):
        va, vb = getattr(sa, f.name), getattr(sb, f.name)
        assert np.array_equal(va, vb) if isinstance(va, np.ndarray) else va == vb, f.name
    assert sum(len(o.events) for o in outs[1]) > 100
    ma, mb = plants[0].monitor, plants[1].monitor  # the quick invariant test in C, and the rest
    assert (ma.ticks, ma.max_centring_error_m, ma.min_gap_m) == (
        mb.ticks, mb.max_centring_error_m, mb.min_gap_m)
    assert [v.as_dict() for v in ma.violations] == [v.as_dict() for v in mb.violations]
    assert {v.kind for v in mb.violations} >= {"legs_driven_while_both_clamped",
                                                "leg_setpoint_out_of_stroke"}
    # it climbed (several re-anchors of each ring's local model) and the blocked pads showed
    assert np.linalg.norm(tb.p[1] - plants[1].structure.evaluate(np.array(0.5)).centre) > 0.1
    assert any(o.pad_contact[1] == 0 and o.closed_switch[1] for o in outs[1])


@pytest.mark.parametrize("scenario", ["palm_trunk", "bend_30deg"])
def test_the_compiled_frames_are_the_python_packers_frames(scenario: str,
                                                           nat: native.Native) -> None:
    """PlantBus on the compiled path (step and frames in C) against the same plant stepped by
    step_us and packed from its outputs in Python: the same bytes on the bus at every tick."""
    from ringclimb.hil.sim.plant_bus import PlantBus

    sc = load_scenario(scenario)
    buses = [PlantBus(Plant(sc.structure, sc.plant_config(), seed=9)) for _ in range(2)]
    buses[1]._raw = False
    assert buses[0]._raw and buses[0].plant._fast is not None
    rng = np.random.default_rng(8)
    for phase in range(4):
        free = 1 - phase % 2
        p, R = buses[0].plant.truth().b_in_a
        dz = 0.04 if free == 1 else -0.04
        target = ik(buses[0].plant.robot, p + np.array([*rng.uniform(-0.003, 0.003, 2), dz]),
                    R @ euler_zyx_deg(*rng.uniform(-1.0, 1.0, 3)))
        here = buses[0].plant.legs.position_m.copy()
        for t in range(200):
            legs = target if t >= 75 else here
            for bus in buses:
                bus.setpoints_10um = [int(round(x * 1e5)) for x in legs] if t >= 5 or phase \
                    else [None] * 6
                bus.release = [free == 0 and 40 <= t < 160, free == 1 and 40 <= t < 160]
                bus.legs_enabled = t % 50 != 7
                bus.advance(0.02)
                bus.idle()
            a, b = buses[0].inputs(), buses[1].inputs()
            assert a == b, (phase, t)
            assert buses[0]._packed is not None
    mon = [bus.plant.monitor for bus in buses]
    assert mon[0].ticks == mon[1].ticks == 800
    assert [v.kind for v in mon[0].violations] == [v.kind for v in mon[1].violations]
    assert buses[0].plant.outputs() == buses[1].plant.outputs()
    end = buses[0].plant.truth()
    assert np.array_equal(end.p, buses[1].plant.truth().p)
    assert np.linalg.norm(end.p[1] - buses[0].start.p[1]) > 0.07  # it climbed


def test_the_compiled_input_latch_judges_and_decodes_as_the_runner(nat: native.Native) -> None:
    """The plant's inputs on the compiled path (E2E check and decoding in C) against the
    runner's Python path (FastE2EReceiver, the codec, PlantBus.apply): the same frames accepted
    and rejected, the same commands latched, over valid sequences, repeats, gaps, bit flips,
    wrong lengths and garbage."""
    from ringclimb.hil.sim.plant_bus import PlantBus
    from ringclimb.hil.sim.simcodec import Codec, FastE2EReceiver
    from ringclimb.protocol.db import database
    from ringclimb.protocol.e2e import E2ESender, Verdict

    db = database()
    sc = load_scenario("straight_tube")
    raw = PlantBus(Plant(sc.structure, sc.plant_config(), seed=1))
    ref = PlantBus(Plant(sc.structure, dataclasses.replace(sc.plant_config(), native=False),
                         seed=1))
    assert raw.latch is not None and ref.latch is None
    rx, codec, names = FastE2EReceiver(db), Codec.of(db), {m.frame_id: m.name for m in db.messages}
    tx = E2ESender(db)
    rng = np.random.default_rng(3)
    frames: list[tuple[int, bytes]] = []
    for k in range(400):
        name = ("SimLegSet123_N1", "SimLegSet456_N1", "SimClampOut_N1", "SimClampOut_N2")[k % 4]
        fid = db.get_message_by_name(name).frame_id
        if name.startswith("SimLegSet"):
            sig = {"Enable": int(rng.integers(2))} | {
                f"Leg{i}Set_10um": int(rng.integers(38000, 58001))
                for i in ((1, 2, 3) if "123" in name else (4, 5, 6))}
        else:
            sig = {"Release": int(rng.integers(2))}
        data = tx.protect(name, sig)
        roll = rng.random()
        if roll < 0.08:
            data = bytes([data[0] ^ (1 << int(rng.integers(8)))]) + data[1:]  # CRC byte
        elif roll < 0.16:
            i = int(rng.integers(len(data)))
            data = data[:i] + bytes([data[i] ^ (1 << int(rng.integers(8)))]) + data[i + 1:]
        elif roll < 0.2:
            data = data[:-1]
        elif roll < 0.24:
            data = bytes(rng.integers(0, 256, int(rng.integers(0, 9))).astype(np.uint8))
        frames.append((fid, data))
        if roll > 0.95:
            frames.append((fid, data))  # repeated
        if 0.9 < roll <= 0.95:
            for _ in range(3):  # a gap: the counter jumps
                tx.protect(name, sig)
    verdicts = []
    for fid, data in frames:
        got = raw.take_raw(fid, data)
        v = rx.receive((fid, data))
        ok = v in (Verdict.OK, Verdict.INITIAL)
        if ok:
            ref.apply(names[fid], codec.decode(fid, data))
        assert got == int(ok), (hex(fid), data.hex(), v)
        verdicts.append(v)
        assert (raw.setpoints_10um, raw.release, raw.legs_enabled) == (
            ref.setpoints_10um, ref.release, ref.legs_enabled)
    assert {Verdict.OK, Verdict.INITIAL, Verdict.BAD_CRC, Verdict.BAD_LENGTH, Verdict.REPEATED,
            Verdict.WRONG_SEQUENCE} <= set(verdicts)
    assert None not in raw.setpoints_10um
    assert raw.take_raw(0x123, b"\x00") == -1  # not a plant input


def test_what_python_packs_is_where_c_reads_it(nat: native.Native) -> None:
    """The arrays Python packs for the C code (a local tube, the input latch) put each value at
    the offset the C code reads it from (PG_*, E_*, as the library reports them); the step
    state's offsets are checked whenever one is set up (pg_step_layout)."""
    lib = nat.lib
    for fn in (lib.pg_tube_layout, lib.pg_bus_offsets):
        fn.argtypes, fn.restype = [ct.c_void_p, ct.c_int], ct.c_int
    out = np.zeros(16, dtype=np.int64)
    assert lib.pg_tube_layout(out.ctypes.data, len(out)) == 12
    c0, t0, k0, n1, n2, r0, dr0, s0, kk, smooth, n_modes, modes = out[:12].tolist()
    for kind in ("straight_tube", "palm_trunk"):
        tube = STRUCTURE_KINDS[kind]().local_tube(1.0)
        packed = nat.tube(tube)
        bark = native.bark_modes(tube.structure)
        assert packed is not None and bark is not None
        arr = packed[0]
        for off, vec in ((c0, tube.c0), (t0, tube.t0), (k0, tube.k0), (n1, tube.n1),
                         (n2, tube.n2)):
            assert np.array_equal(arr[off:off + 3], vec), (kind, off)
        assert [arr[r0], arr[dr0], arr[s0], arr[kk], arr[smooth], arr[n_modes]] == [
            tube.r0, tube.dr0, tube.s0, tube._kk, float(tube.smooth_cylinder), bark.shape[1]]
        assert np.array_equal(arr[modes:], bark.ravel()) and (kind == "straight_tube") == (
            bark.shape[1] == 0)
    latch = native.InputLatch
    assert lib.pg_bus_offsets(out.ctypes.data, len(out)) == 7
    assert out[:7].tolist() == [latch.SP, latch.HAVE, latch.ENABLE, latch.RELEASE, latch.MSG,
                                latch.MSG_WIDTH, latch.MSG + 4 * latch.MSG_WIDTH]


def test_the_python_reference_runs_when_asked(nat: native.Native) -> None:
    sc = load_scenario("straight_tube")
    plant = Plant(sc.structure, dataclasses.replace(sc.plant_config(), native=False))
    assert plant.native is None and plant.sensors.native is None
    assert nat.path == native.library_path()


def _cone_states(st, model, rng, n):  # noqa: ANN001, ANN202 - test helper
    """Sensor states near a rough structure: rings off-centre by up to 20 mm and tilted up to 5°
    (all three sensors); the apex moved along the beam axis from its mount to inside the bark
    (the nearest echo at every distance, and the apex inside: a zero range); the beam turned
    by up to 120°."""
    for _ in range(n):
        s = rng.uniform(0.3, st.length - 0.3)
        p, R = ring_frame_on(st, s, rng.uniform(-180.0, 180.0))
        R = R @ euler_zyx_deg(*rng.uniform(-5.0, 5.0, 3))
        p = p + R @ np.array([*rng.uniform(-0.02, 0.02, 2), 0.0])
        _, s2 = st.cross_section(p, R)
        tube = st.local_tube(float(s2) + rng.uniform(-0.01, 0.01))
        z = np.ascontiguousarray(R[:, 2])
        for k in range(3):
            q, b = model.apex_and_axis(p, R, k)
            yield tube, q, b, z
            yield tube, q + rng.uniform(0.0, 0.1) * b, b, z
            # the beam turned away from the surface normal (the foot out of the cone; at the
            # largest angles the whole cone misses the tube)
            axis = np.cross(b, rng.normal(size=3))
            b2 = axis_angle_deg(axis / np.linalg.norm(axis), rng.choice(
                [rng.uniform(0.0, 40.0), rng.uniform(60.0, 120.0)], p=[0.8, 0.2])) @ b
            z2 = z - (z @ b2) * b2
            yield tube, q, b2, z2 / np.linalg.norm(z2)


@pytest.mark.parametrize("case", ["palm_trunk", "rough_40_modes", "interior_always_smooth"])
def test_the_pruned_cone_is_bit_identical_to_every_ray(case: str, nat: native.Native) -> None:
    """pg_cone_range skips the bark of the rays that cannot be the nearest echo; its reading
    must be the very double of pg_cone_range_all, which evaluates every ray (NaN and the sign
    of a zero included)."""
    if case == "palm_trunk":
        st, cfg = load_scenario("palm_trunk").structure, SensorConfig()
    elif case == "rough_40_modes":  # deep bark, many modes: more rays near the minimum
        st = STRUCTURE_KINDS["palm_trunk"](roughness_mm=12.0, roughness_modes=40,
                                           roughness_seed=3)
        cfg = SensorConfig()
    else:  # the rough branch on a smooth tube: no bark to bound
        st, cfg = STRUCTURE_KINDS["helix"](), SensorConfig(interior_always=True)
    model = UltrasonicModel(DEFAULT_ROBOT, cfg, nat)
    cone = model._cone
    assert cone is not None
    rough = st.roughness_amplitude > 0.0 or cfg.interior_always
    assert rough
    rng = np.random.default_rng(23)
    seen = {"foot in": 0, "foot out": 0, "inside": 0, "no echo": 0, "echo": 0}
    for tube, q, b, z in _cone_states(st, model, rng, 150):
        a = cone.range(tube, q, b, z, rough)
        ref = cone.range(tube, q, b, z, rough, pruned=False)
        assert a is not None and ref is not None
        assert struct.pack("<d", a) == struct.pack("<d", ref), (a, ref, q, b)
        _, rv, rho = tube.radial(q)
        seen["foot in" if float(-rv @ b / rho) >= model.cos_half else "foot out"] += 1
        seen["inside"] += a == 0.0
        seen["no echo" if math.isnan(a) else "echo"] += 1
    # the states cover both sides of the cone's foot test, apexes in the bark, and echoes
    assert seen["foot in"] > 100 and seen["foot out"] > 100, seen
    assert seen["inside"] > 5 and seen["no echo"] > 5 and seen["echo"] > 1000, seen
