"""Traction baselines against the thesis (Fuse-thesis Fig. 18, Tab. 15) and the physical limit."""

import gymnasium as gym
import numpy as np
import pytest

from agents.evaluation import rollout
from baselines import BASELINES, make_baseline
from baselines.slip_control import FullThrottle, SlipRatioControl, SlipRatioControlOracle

ENV_ID = "chassis/Traction-v0"


@pytest.fixture(scope="module")
def default_scores():
    env = gym.make_vec(ENV_ID, num_envs=64, vectorization_mode="vector_entry_point")
    return {
        c.name: rollout(env, c, seed=1000).metrics
        for c in (FullThrottle(env), SlipRatioControl(env), SlipRatioControlOracle(env))
    }


def test_src_beats_full_throttle_on_the_default_scenario(default_scores):
    src, throttle = default_scores["src"]["mean_accel"], default_scores["full_throttle"]["mean_accel"]
    assert src.mean() > throttle.mean() * 1.03
    assert (
        default_scores["src"]["traction_efficiency"].mean()
        > default_scores["full_throttle"]["traction_efficiency"].mean()
    )


def test_src_oracle_reaches_the_limit(default_scores):
    assert default_scores["src_oracle"]["limit_ratio"].mean() >= 0.95


def test_src_holds_its_slip_target():
    # Snow: both axles road-limited (on wet asphalt the rear motor cannot reach λ = 0.1).
    env = gym.make_vec(
        ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", surface="snow", patch_probability=0.0
    )
    result = rollout(env, SlipRatioControl(env, slip_target=0.1), seed=0, record=True)
    settled = result.traces["slip"][500:]  # after 1 s
    np.testing.assert_allclose(settled, 0.1, atol=0.01)


#: Fuse-thesis Tab. 15, measured mean acceleration from 10 to 15 m/s of the E-Runner [m/s²].
TAB15_SRC = {0.02: 3.18, 0.04: 3.73, 0.06: 3.75, 0.10: 3.88}
TAB15_FULL_THROTTLE = 3.32


def test_tab15_calibration_within_5_percent():
    throttle_env = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point", scenario="tab15")
    throttle = rollout(throttle_env, FullThrottle(throttle_env), seed=0).metrics["mean_accel"][0]
    assert throttle == pytest.approx(TAB15_FULL_THROTTLE, rel=0.05)
    src_env = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", scenario="tab15")
    targets = np.array(list(TAB15_SRC))[:, None]
    accel = rollout(src_env, SlipRatioControl(src_env, slip_target=targets), seed=0).metrics["mean_accel"]
    np.testing.assert_allclose(accel, list(TAB15_SRC.values()), rtol=0.05)
    # The ordering of the measurement: λ* = 0.02 loses to full throttle, the rest beat it.
    assert accel[0] < throttle < accel[1]


def test_baselines_are_batched_and_registered():
    env = gym.make_vec(ENV_ID, num_envs=5, vectorization_mode="vector_entry_point")
    obs, info = env.reset(seed=0)
    for name in BASELINES[ENV_ID]:
        controller = make_baseline(ENV_ID, name, env)
        controller.reset(5, 0)
        action = controller.act(obs, info)
        assert action.shape == (5, 2) and np.all(np.abs(action) <= 1.0)
    with pytest.raises(ValueError, match="unknown controller"):
        make_baseline(ENV_ID, "pid", env)


def test_src_gains_follow_pole_placement():
    env = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point")
    src = SlipRatioControl(env, natural_frequency=15.0)
    v = env.car
    # Closed loop of the PI with the nominal wheel model (J_n / r) dV_w/dt = T / r, J_n the
    # adhesion inertia J_w + (M/4) r² (1 − λ*): J_n/r s² + K_p s + K_i = 0 → double pole −15.
    nominal = np.asarray(v.wheel_inertia) + v.mass / 4 * v.wheel_radius**2 * (1 - 0.16)
    for axle in range(2):
        poles = np.roots([nominal[axle] / v.wheel_radius, src.kp[axle], src.ki[axle]])
        np.testing.assert_allclose(poles, [-15.0, -15.0], rtol=1e-6)
    with pytest.raises(ValueError, match="slip_target"):
        SlipRatioControl(env, slip_target=1.5)


def test_controllers_side_by_side_see_the_episodes_they_see_alone(side_by_side):
    """Rows seeded one each (`rollout(seed=[...])`) and a per-row controller: each controller's block
    reproduces its own rollout on the same seeds, so a batch of controllers compares them fairly."""
    names = ("src", "full_throttle")
    together = side_by_side(ENV_ID, names, [7, 8])
    for name in names:
        env = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point")
        alone = rollout(env, make_baseline(ENV_ID, name, env), seed=7).metrics
        np.testing.assert_array_equal(together[name]["mean_accel"], alone["mean_accel"])
    assert together["src"]["mean_accel"][0] != together["full_throttle"]["mean_accel"][0]
