"""tools/switch_window.py: the latched bang-bang rule on MinimumTime-v0's braking-limit feature."""

from __future__ import annotations

import numpy as np
import pytest

from tools.switch_window import ThresholdSwitch, main, switch_window


def test_the_rule_trades_time_for_margin_on_tab7():
    """Tab. 7 (12 m at μmax 0.27, 3 m/s in and out) at 500 Hz: never braking overspeeds at the line; switching on the
    curve or up to 0.2 m/s before it meets Vf, slower the earlier it brakes; 0.5 m/s early finishes too slow."""
    thresholds = [-100.0, 0.0, 0.1, 0.2, 0.5]
    rows = switch_window(thresholds, 500, 1, 1, 0, {"scenario": "tab7"})
    success = {threshold: s for threshold, s, _ in rows}
    ratio = [r for threshold, _, r in rows if 0.0 <= threshold <= 0.2]
    assert success == {-100.0: 0.0, 0.0: 1.0, 0.1: 1.0, 0.2: 1.0, 0.5: 0.0}
    assert ratio[0] > ratio[1] > ratio[2] > 0.97


def test_braking_latches_and_decisions_are_held():
    """A decision falls every `hold` steps; once braking, the rule never accelerates again (until the episode ends)."""
    from agents.scoreboard import make_eval_env

    venv = make_eval_env("chassis/MinimumTime-v0", 2, {"braking_limit_feature": True, "scenario": "tab7"})
    rule = ThresholdSwitch(venv, threshold=0.5, hold=2)
    layout = venv.observation_layout

    scale = {block.name: block.scale for block in layout.blocks}

    def obs(margin: float) -> np.ndarray:
        values = layout.zeros(2)
        values[:, layout.slice("speed")] = 5.0 / scale["speed"]
        values[:, layout.slice("prior_braking_limit")] = (5.0 + margin) / scale["prior_braking_limit"]
        return values

    assert (rule.act(obs(1.0), {}) == 1.0).all()  # step 0 decides: traction
    assert (rule.act(obs(0.0), {}) == 1.0).all()  # step 1 holds the decision
    assert (rule.act(obs(0.0), {}) == -1.0).all()  # step 2 decides: braking
    assert (rule.act(obs(1.0), {}) == -1.0).all()  # latched
    rule.episode_done(np.array([True, False]))
    np.testing.assert_array_equal(rule.act(obs(1.0), {})[:, 0], [1.0, -1.0])


@pytest.mark.parametrize("kwargs", ["action_mode:'torque'", "slip_target_max:0.2", "policy_frequency:250"])
def test_keywords_the_rule_sets_are_refused(kwargs, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--episodes", "1", "--env-kwargs", kwargs])
    assert exit_info.value.code == 2
    assert "set by the rule" in capsys.readouterr().err
