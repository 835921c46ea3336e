"""The longitudinal envs' action modes (envs/car.py): `action_mode="torque"` (the default) is the
motor torque per driven axle / T_max, unchanged; `"slip_target"` commands λ* = a·slip_target_max,
tracked by the env's inner SRC loop — the `src` baseline's law on the same measured signals, so a
constant a = 0.16/0.4 is the baseline's episode. Baselines act on torques and refuse the slip mode;
scoreboards run them on torque-mode envs and an agent on the mode it was trained in."""

import gymnasium as gym
import numpy as np
import pytest
from env_checks import random_action_trace

import envs
from agents.evaluation import rollout
from agents.scoreboard import ControllerSpec, baseline_spec, run_scoreboard
from baselines import BASELINES, make_baseline
from baselines.slip_control import SlipRatioControl
from envs.core.control.slip_control import pi_torque
from envs.core.tires.curves import wheel_speed_for_slip

TRACTION, MINIMUM_TIME = "chassis/Traction-v0", "chassis/MinimumTime-v0"
NOISE = {"speed_noise_std": 0.05, "accel_noise_std": 0.2}


def vector(env_id: str, n: int, **kwargs):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


class Constant:
    """The same action on every row and step."""

    name, privileged = "constant", False

    def __init__(self, action: float):
        self.action = action

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        pass

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        return np.full((obs.shape[0], self.width), self.action)

    def episode_done(self, done: np.ndarray) -> None:
        pass


def constant(env, action: float) -> Constant:
    controller = Constant(action)
    controller.width = env.single_action_space.shape[0]
    return controller


def trace(env_id: str, kwargs: dict, steps: int) -> list[np.ndarray]:
    return random_action_trace(vector(env_id, 2, **kwargs), steps, seed=3, amplitude=1.0)


@pytest.mark.parametrize(
    "env_id,kwargs,steps",
    [(TRACTION, dict(duration=0.1, **NOISE), 120), (MINIMUM_TIME, dict(scenario="tab7", **NOISE), 200)],
)
def test_torque_mode_is_the_default_and_unchanged(env_id, kwargs, steps):
    omitted = trace(env_id, kwargs, steps)
    explicit = trace(env_id, {**kwargs, "action_mode": "torque", "slip_target_max": 0.3}, steps)
    for a, b in zip(omitted, explicit):
        np.testing.assert_array_equal(a, b)
    assert vector(env_id, 1, **kwargs).unwrapped.config["action_mode"] == "torque"


class InlineSRC(SlipRatioControl):
    """The `src` law written out as before the shared `src_torque` (reference V_w*, then the PI)."""

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        measured = self.observation.decode(obs)
        speed, wheel = measured["speed"][:, None], measured["wheel_speed"]
        error = wheel_speed_for_slip(speed, self.slip_reference(info)) - wheel
        torque, self.integral = pi_torque(error, self.integral, self.kp, self.ki, self.dt, self.torque_max)
        return torque / self.torque_max


def test_the_src_baseline_on_the_shared_loop_is_bit_identical():
    vec = vector(TRACTION, 6, **NOISE)
    shared = rollout(vec, SlipRatioControl(vec), seed=1000, record=True)
    inline = rollout(vec, InlineSRC(vec), seed=1000, record=True)
    np.testing.assert_array_equal(shared.traces["action"], inline.traces["action"])
    for name, value in shared.metrics.items():
        np.testing.assert_array_equal(value, inline.metrics[name])


@pytest.mark.parametrize("kwargs", [{}, NOISE, {"scenario": "tab15"}, {"scenario": "test", **NOISE}])
def test_a_constant_slip_command_is_the_src_baseline(kwargs):
    """Same loop, same measured signals (noise, float32 observation), same episodes."""
    torque = vector(TRACTION, 6, **kwargs)
    src = rollout(torque, SlipRatioControl(torque), seed=1000).metrics
    slip = vector(TRACTION, 6, action_mode="slip_target", **kwargs)
    lambda_p0 = slip.car.lambda_p0
    commanded = rollout(slip, constant(slip, lambda_p0 / 0.4), seed=1000).metrics
    assert src.keys() == commanded.keys()
    for name, value in src.items():
        np.testing.assert_allclose(commanded[name], value, rtol=0.0, atol=1e-9, err_msg=name)


def test_the_slip_tracks_the_commanded_target():
    # Snow: both axles road-limited (as tests/test_baselines.py::test_src_holds_its_slip_target).
    vec = vector(TRACTION, 4, surface="snow", patch_probability=0.0, action_mode="slip_target")
    result = rollout(vec, constant(vec, 0.1 / 0.4), seed=0, record=True)
    np.testing.assert_allclose(result.traces["slip"][500:], 0.1, atol=0.01)  # after 1 s


def test_slip_target_max_scales_the_command():
    vec = vector(TRACTION, 4, surface="snow", patch_probability=0.0, action_mode="slip_target", slip_target_max=0.2)
    result = rollout(vec, constant(vec, 0.5), seed=0, record=True)
    np.testing.assert_allclose(result.traces["slip"][500:], 0.1, atol=0.01)


def test_minimum_time_brakes_on_a_negative_slip_command():
    env = gym.make(MINIMUM_TIME, scenario="tab7", action_mode="slip_target").unwrapped
    obs, _ = env.reset(seed=0)
    layout = env.observation_layout
    speeds, slips = [layout.decode(obs[None])["speed"][0]], []
    for _ in range(400):
        obs, _, terminated, truncated, _ = env.step(np.full(env.action_space.shape, -0.16 / 0.4))
        measured = layout.decode(obs[None])
        speeds.append(measured["speed"][0])
        slips.append(measured["slip"][0])
        if terminated or truncated:
            break
    speeds = np.asarray(speeds)
    assert speeds[-1] < 0.5 * speeds[0]
    assert np.all(np.diff(speeds[5:]) < 0)  # falls every step once the motors' lag is through
    np.testing.assert_allclose(np.asarray(slips)[200:], -0.16, atol=0.005)  # the braking slip, after 0.4 s
    np.testing.assert_allclose(layout.decode(obs[None])["previous_action"][0], -0.16 / 0.4, rtol=1e-6)  # float32


def test_minimum_time_accelerates_on_a_positive_slip_command():
    vec = vector(MINIMUM_TIME, 2, scenario="tab7", action_mode="slip_target")
    obs, _ = vec.reset(seed=0)
    start = vec.observation_layout.decode(obs)["speed"]
    for _ in range(200):
        obs, *_ = vec.step(np.full(vec.action_space.shape, 0.16 / 0.4))
    assert np.all(vec.observation_layout.decode(obs)["speed"] > start + 0.5)


@pytest.mark.parametrize("env_id", [TRACTION, MINIMUM_TIME])
@pytest.mark.parametrize(
    "key,value",
    [
        ("action_mode", "slip"),
        ("action_mode", "Torque"),
        ("action_mode", None),
        ("action_mode", 1),
        ("slip_target_max", 0.0),
        ("slip_target_max", 0.9),
        ("slip_target_max", -0.2),
        ("slip_target_max", 1.5),
        ("slip_target_max", float("nan")),
        ("slip_target_max", True),
        ("slip_target_max", "0.4"),
        ("slip_control_natural_frequency", 0.0),
        ("slip_control_natural_frequency", 1e3),
    ],
)
def test_invalid_action_keywords_are_refused_naming_them(env_id, key, value):
    with pytest.raises(ValueError, match=f"{key}=.* is invalid: expected"):
        gym.make(env_id, **{key: value})


def test_the_refusals_say_what_is_allowed():
    with pytest.raises(ValueError, match=r"one of \['torque', 'slip_target'\]"):
        gym.make(TRACTION, action_mode="slip")
    with pytest.raises(ValueError, match=r"a slip ratio in \(0, 0.9\)"):
        gym.make(TRACTION, slip_target_max=0.9)
    assert gym.make(TRACTION, slip_target_max=0.89).unwrapped.config["slip_target_max"] == 0.89


@pytest.mark.parametrize("env_id", [TRACTION, MINIMUM_TIME])
def test_the_action_keywords_are_carried_from_training_to_scoring(env_id):
    keys = envs.observation_keywords(env_id)
    assert {"action_mode", "slip_target_max", "slip_control_natural_frequency"} <= set(keys)
    trained = envs.observation_overrides(env_id, {"action_mode": "slip_target", "slip_target_max": 0.3})
    scoring = envs.observation_overrides(env_id, {})
    assert (trained["action_mode"], trained["slip_target_max"]) == ("slip_target", 0.3)
    assert (scoring["action_mode"], scoring["slip_target_max"]) == ("torque", 0.4)


@pytest.mark.parametrize("noise", [{}, NOISE])
def test_a_faster_slip_loop_is_the_fast_env_with_each_action_held(noise):
    """slip_control_frequency=500 under 100 Hz decisions runs the SRC on sensors read every 2 ms: the physical
    trajectory of the 500 Hz env with each action held for five steps, bit for bit, until an episode ends (the reads'
    noise drawn as that env's observations draw it; the 100 Hz env's accelerometer averages over its 10 ms)."""
    kwargs = dict(scenario="tab7", action_mode="slip_target", **noise)
    slow = vector(MINIMUM_TIME, 3, policy_frequency=100, slip_control_frequency=500, **kwargs)
    fast = vector(MINIMUM_TIME, 3, policy_frequency=500, **kwargs)
    slow.reset(seed=3)
    fast.reset(seed=3)
    actions = np.random.default_rng(0).uniform(-0.5, 0.8, size=(40, 3, 2))
    for action in actions:
        for _ in range(5):
            fast.step(action)
        slow.step(action)
    slow_state, fast_state = slow.unwrapped.task.state, fast.unwrapped.task.state
    assert np.array_equal(slow_state.speed, fast_state.speed)
    assert np.array_equal(slow_state.wheel_speed, fast_state.wheel_speed)
    assert np.array_equal(slow_state.position, fast_state.position)


def test_the_slip_loop_at_the_control_rate_differs_from_the_faster_one():
    """Without the keyword the 100 Hz env's SRC updates once per decision (what the faster loop changes)."""
    speeds = []
    for rate in (None, 500):
        kwargs = dict(action_mode="slip_target", policy_frequency=100, slip_control_frequency=rate)
        vec = vector(MINIMUM_TIME, 2, scenario="tab7", **kwargs)
        vec.reset(seed=3)
        for _ in range(30):
            vec.step(np.full((2, 2), 0.4))
        speeds.append(vec.unwrapped.task.state.wheel_speed.copy())
    assert not np.allclose(speeds[0], speeds[1], rtol=1e-6, atol=0.0)


@pytest.mark.parametrize(
    "kwargs,message",
    [
        (dict(slip_control_frequency=500), "sets the rate of the slip_target mode's loop"),
        (dict(action_mode="slip_target", policy_frequency=100, slip_control_frequency=250), "a multiple of"),
        (dict(action_mode="slip_target", policy_frequency=100, slip_control_frequency=50), "a multiple of"),
        (dict(action_mode="slip_target", slip_control_frequency=1000), "dividing|divides"),
        (dict(action_mode="slip_target", slip_control_frequency=500.5), "expected"),
        (dict(action_mode="slip_target", slip_control_frequency="500"), "expected"),
    ],
)
def test_invalid_slip_loop_rates_are_refused_naming_them(kwargs, message):
    with pytest.raises(ValueError, match=f"slip_control_frequency=.* is invalid: .*({message})"):
        gym.make(MINIMUM_TIME, **kwargs)


def test_the_slip_loop_rate_is_carried_from_training_to_scoring():
    trained = {"action_mode": "slip_target", "policy_frequency": 100, "slip_control_frequency": 500}
    assert envs.observation_overrides(MINIMUM_TIME, trained)["slip_control_frequency"] == 500
    assert envs.observation_overrides(MINIMUM_TIME, {"scenario": "test"})["slip_control_frequency"] is None
    assert "slip_control_frequency" not in envs.observation_keywords(TRACTION)
    with pytest.raises(ValueError, match="slip_control_frequency"):
        gym.make(TRACTION, slip_control_frequency=500)


def test_a_minimum_time_agent_is_scored_at_the_control_rate_it_was_trained_at():
    """MinimumTime-v0's policy_frequency sets how long an action is held: an agent trained at 100 Hz is scored at
    100 Hz (Traction-v0's scenarios set their own rates, e.g. tab15's 1 kHz, so there the test set's rate holds)."""
    assert envs.observation_overrides(MINIMUM_TIME, {"policy_frequency": 100})["policy_frequency"] == 100
    assert envs.observation_overrides(MINIMUM_TIME, {"scenario": "test"})["policy_frequency"] == 500
    assert "policy_frequency" not in envs.observation_keywords(TRACTION)


@pytest.mark.parametrize("env_id", [TRACTION, MINIMUM_TIME])
def test_every_baseline_refuses_a_slip_target_env(env_id):
    vec = vector(env_id, 1, action_mode="slip_target", **({"scenario": "tab7"} if env_id == MINIMUM_TIME else {}))
    for name in BASELINES[env_id]:
        with pytest.raises(ValueError, match=f"baseline '{name}' acts on motor torques: build the env with "):
            make_baseline(env_id, name, vec)
    with pytest.raises(ValueError, match="action_mode='torque'"):
        make_baseline(env_id, next(iter(BASELINES[env_id])), vec.unwrapped)


def test_a_scoreboard_runs_baselines_at_the_native_loop_rate_beside_a_faster_slip_loop_agent():
    """Scoring keywords with slip_control_frequency (train.py's scoreboard on the run's keywords) run the baselines
    on torque-mode envs without it (they refuse it), on the same episodes as a scoreboard that never set it."""
    agent = ControllerSpec("agent", lambda venv: constant(venv, 0.16 / 0.4))
    keywords = {
        "scenario": "tab7",
        "action_mode": "slip_target",
        "policy_frequency": 100,
        "slip_control_frequency": 500,
    }
    board = run_scoreboard(
        MINIMUM_TIME, [baseline_spec(MINIMUM_TIME, "bang_bang_estimated"), agent], 2, 1000, keywords, record=False
    )
    baseline, _ = board.scores
    assert baseline.env_overrides == {"prior_map": "estimated", "action_mode": "torque", "slip_control_frequency": None}
    unset = {"scenario": "tab7", "policy_frequency": 100}
    plain = run_scoreboard(
        MINIMUM_TIME, [baseline_spec(MINIMUM_TIME, "bang_bang_estimated")], 2, 1000, unset, record=False
    )
    np.testing.assert_array_equal(baseline.result.metrics["t_final"], plain.scores[0].result.metrics["t_final"])


def test_a_residual_on_a_slip_target_env_is_refused():
    from agents.residual import ResidualSpec, ResidualVectorEnv

    vec = vector(TRACTION, 1, action_mode="slip_target")
    with pytest.raises(ValueError, match="acts on motor torques"):
        ResidualVectorEnv(vec, TRACTION, ResidualSpec("src", 0.5))


def test_a_scoreboard_runs_baselines_in_torque_mode_beside_a_slip_target_agent():
    agent = ControllerSpec("agent", lambda venv: constant(venv, 0.16 / 0.4))
    slip_board = run_scoreboard(
        TRACTION, [baseline_spec(TRACTION, "src"), agent], 3, 1000, {"action_mode": "slip_target"}, record=False
    )
    src, commanded = slip_board.scores
    assert src.env_overrides == {"action_mode": "torque"} and commanded.env_overrides == {}
    plain = run_scoreboard(TRACTION, [baseline_spec(TRACTION, "src")], 3, 1000, {}, record=False)
    assert plain.scores[0].env_overrides == {}  # a default scoreboard is unchanged
    for name, value in plain.scores[0].result.metrics.items():
        np.testing.assert_array_equal(src.result.metrics[name], value)
        np.testing.assert_allclose(commanded.result.metrics[name], value, rtol=0.0, atol=1e-9)
