"""Jeon-2000 reference behaviour of the StickSlip-v0 baselines (docs/design.md#reference-numbers): the paper's
reference (eq. 36) at its 0.1 ms control period (`scenario="paper"`)."""

import numpy as np
import pytest

from envs.core.control.friction_compensation import AdaptiveGains, AdaptiveLaw

ENV_ID = "chassis/StickSlip-v0"
DWELLS = [f"dwell_{k}_error_um" for k in range(1, 5)]


@pytest.fixture(scope="module")
def paper(side_by_side):
    names = ("adaptive", "adaptive_no_pe", "pid")
    metrics = side_by_side(ENV_ID, names, [0], scenario="paper")
    results = {name: np.array([metrics[name][key][0] for key in DWELLS]) for name in names}
    results.update({name + "_metrics": metrics[name] for name in names})
    return results


def test_adaptive_dwell_error_falls_over_successive_dwells(paper):
    dwell = paper["adaptive"]
    assert np.all(np.diff(dwell) < 0)
    assert dwell[-1] < 3.0  # µm (paper reconstruction: 6.1 → 3.4 → 2.2 → 1.6 µm)


def test_adaptive_ends_at_least_five_times_below_pid(paper):
    assert paper["adaptive"][-1] * 5 <= paper["pid"][-1]
    assert 20.0 < paper["pid"][-1] < 200.0  # the paper's well-tuned PID holds ~60 µm


def test_the_nonlinear_term_lowers_the_dwell_error(paper):
    assert np.all(paper["adaptive"] < paper["adaptive_no_pe"])


def test_adaptive_reports_its_estimates_and_the_mass_estimate_moves_towards_the_plant(paper):
    metrics = paper["adaptive_metrics"]
    start = AdaptiveGains().mass0
    assert abs(metrics["estimate_mass"][0] - 1.0) < abs(start - 1.0)  # the plant has m = 1 kg
    assert 0 < metrics["estimate_kd"][0] <= AdaptiveGains().kd_max
    assert "estimate_kd" in paper["adaptive_no_pe_metrics"] and paper["adaptive_no_pe_metrics"]["estimate_kd"][0] == 0.0


def test_scoreboard_lists_controller_metrics_with_gaps_for_the_others():
    from agents.scoreboard import baseline_spec, markdown, run_scoreboard

    board = run_scoreboard(
        ENV_ID,
        [baseline_spec(ENV_ID, name) for name in ("adaptive", "pid")],
        2,
        0,
        {"scenario": "step", "moves": 1},
        record=False,
    )
    assert "estimate_mass" in board.metric_names
    pid = next(score for score in board.scores if score.controller == "pid")
    assert np.all(np.isnan(pid.result.metrics["estimate_mass"]))
    assert "—" in markdown(board)


def test_adaptive_law_validates_and_resets_rows():
    with pytest.raises(ValueError, match="exponent"):
        AdaptiveLaw(AdaptiveGains(exponent=1.5))
    law = AdaptiveLaw()
    law.reset(2)
    law.control(np.array([1e-3, 1e-3]), np.zeros(2), np.zeros(2), np.zeros(2), 1e-3)
    assert law.estimates["kd"][0] > 0
    law.clear(np.array([True, False]))
    assert law.estimates["kd"][0] == 0.0 and law.estimates["kd"][1] > 0
    assert law.estimates["mass"][0] == AdaptiveGains().mass0
