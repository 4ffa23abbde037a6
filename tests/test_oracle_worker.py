"""The oracle process (hil.sim.oracle_worker): the same figures and failures as checking in the
runner's process, and what the decoder raises reaches the runner."""

from __future__ import annotations

import numpy as np
import pytest

from ringclimb.hil.robot import DEFAULT_ROBOT
from ringclimb.hil.sim.oracle_worker import OracleWorker
from ringclimb.protocol.db import database
from ringclimb.protocol.enums import FitMethod, FitStatus


def _centring_frames(n: int, rng: np.random.Generator) -> list[tuple[int, bytes, float]]:
    """``n`` Centring sets of node 1 (six frames each): readings around 100 mm, a fit that is
    right to a few µm or off by up to a millimetre (so some sets fail the 1 µm tolerance),
    either method."""
    from ringclimb.hil.reference.beam import beam_fit
    from ringclimb.hil.reference.circle import circle_from_readings

    msg = database().get_message_by_name("Centring_N1")
    out = []
    for k in range(n):
        readings = rng.integers(80_000, 120_000, 3)
        method = FitMethod(int(rng.integers(0, 2)))
        d_m = readings * 1e-6
        ref = (beam_fit if method == FitMethod.BEAM_AWARE else circle_from_readings)(
            DEFAULT_ROBOT, d_m)
        off_um = rng.choice([0.0, 0.01, 3.0, 900.0])
        fit = [int(round((float(v) * 1e6 + off_um) * 256)) for v in (ref.dx, ref.dy, ref.r)]
        vals = [*fit, *(int(x) for x in readings)]
        for index, v in enumerate(vals):
            sig = {0: "Dx_q8", 1: "Dy_q8", 2: "Radius_q8", 3: "Us1_um", 4: "Us2_um",
                   5: "Us3_um"}[index]
            data = msg.encode({"Interval": k & 0xFF, "Index": index, sig: v,
                               "FitStatus": int(FitStatus.OK), "Method": int(method),
                               "Valid": 7, "Used": 7}, scaling=False)
            out.append((msg.frame_id, bytes(data), 0.02 * (k + 1)))
    return out


def test_the_process_reports_what_an_in_process_check_reports() -> None:
    frames = _centring_frames(40, np.random.default_rng(5))
    results = []
    for process in (False, True):
        w = OracleWorker(DEFAULT_ROBOT, database(), batch=7, process=process)
        assert w.in_process is not process
        for f in frames:
            w.add(*f)
        results.append(w.finish())
        w.close()
    a, b = results
    assert a.fit_checked == 40
    assert 0 < len(a.failures) < 40 and a.fit_max_err_um > 100.0  # some sets are off
    assert a == b


def test_a_decoder_error_in_the_process_reaches_the_runner() -> None:
    db = database()
    w = OracleWorker(DEFAULT_ROBOT, db, process=True)
    w.add(db.get_message_by_name("IkPose_N1").frame_id, b"\x01", 0.02)  # one byte
    with pytest.raises(ValueError, match="bytes, DBC says"):
        w.finish()
    w.close()
