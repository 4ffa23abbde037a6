"""The FK figures that `make bench` prints (small run: keys, types and sane values)."""

from __future__ import annotations

import json

from ringclimb.hil.reference.bench import fk_figures, workspace_figures
from ringclimb.hil.robot import DEFAULT_ROBOT


def test_fk_figures_small_run() -> None:
    fig = fk_figures(DEFAULT_ROBOT, 500, seed=3)
    assert set(fig) == {
        "fk_median_iterations",
        "fk_p99_iterations",
        "fk_success_rate",
        "multibody_vs_compact_max_err_m",
    }
    json.dumps(fig)  # plain floats
    assert fig["fk_median_iterations"] <= 4 and fig["fk_p99_iterations"] <= 6
    assert fig["fk_success_rate"] >= 0.999
    assert fig["multibody_vs_compact_max_err_m"] <= 1e-9
    assert fk_figures(DEFAULT_ROBOT, 500, seed=3) == fig  # reproducible from the seed


def test_workspace_figures() -> None:
    fig = workspace_figures(DEFAULT_ROBOT, 20_000, seed=4)
    json.dumps(fig)
    assert 0.25 <= fig["valid_fraction"] <= 0.35
    assert fig["fraction_singular"] == 0.0
    assert 2.0 <= fig["cond_min"] <= fig["cond_median"] <= fig["cond_p99"] <= fig["cond_max"] < 5.0
