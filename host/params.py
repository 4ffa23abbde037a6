"""Parameter names and their CAN ids (ParamRequest.ParamId).

This mirrors the table in ``firmware/src/rc_params.c`` (name, id); ``tests/test_canlink.py``
checks the two agree whenever the C file is present.
"""

from __future__ import annotations

PARAM_IDS: dict[str, int] = {
    "leg_min_um": 1,
    "leg_max_um": 2,
    "joint_angle_max_mdeg": 3,
    "cond_max": 4,
    "step_um": 5,
    "step_min_um": 6,
    "step_max_um": 7,
    "step_adaptive": 8,
    "centring_beam": 9,
    "beam_half_angle_mdeg": 10,
    "control_period_ms": 11,
    "heartbeat_ms": 12,
    "peer_timeout_ms": 13,
    "clamp_timeout_ms": 14,
    "leg_speed_um_s": 15,
    "leg_tolerance_um": 16,
    "sensor_min_um": 17,
    "sensor_max_um": 18,
    "fit_max_radius_um": 19,
    "clearance_min_um": 20,
    "centring_deadband_um": 21,
    "steering": 22,
}


def param_id(param: int | str, table: dict[str, int] | None = None) -> int:
    """Resolve a parameter given by name or id (a number in decimal or 0x hex also works)."""
    if isinstance(param, int):
        pid = param
    else:
        text = param.strip()
        table = PARAM_IDS if table is None else table
        if text in table:
            return table[text]
        try:
            pid = int(text, 0)
        except ValueError:
            raise KeyError(f"unknown parameter {param!r}") from None
    if not 0 <= pid <= 0xFFFF:
        raise KeyError(f"parameter id {pid} outside 0..65535")
    return pid


def param_name(pid: int, table: dict[str, int] | None = None) -> str:
    """Name of a parameter id, or the id as text when unknown."""
    table = PARAM_IDS if table is None else table
    for name, value in table.items():
        if value == pid:
            return name
    return str(pid)
