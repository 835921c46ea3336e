"""MinimumTime-v0's `reward_shaping="oracle"`: potential-based shaping Φ(s') − Φ(s) (γ = 1, Φ = 0 on the
step that ends), Φ = −w_t·(oracle's time to go from X) − w_b·speed_weight·(speed error at the line of full
braking from (X, V) on the true map). Off (the default) is bit-identical to the option omitted; the
episode's shaping telescopes to −Φ(s0) = w_t·oracle_t_final; the metrics never depend on it; the oracle's
own plan earns ≈ 0 on the time part and no braking charge; a car that never brakes is charged before
it reaches the line."""

import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_passes_env_checkers, assert_vector_matches_singles

from agents.evaluation import rollout
from baselines import make_baseline
from baselines.slip_control import FullThrottle
from envs.core.constants import GRAVITY
from envs.core.limits.minimum_time import braking_limit_curve
from envs.core.roads.surfaces import map_mu_max, road_from_segments
from envs.core.vehicles.longitudinal import VehicleArrays, driving_resistance
from envs.minimum_time import MinimumTimeEnv, MinimumTimeVectorEnv

ENV_ID = "chassis/MinimumTime-v0"
#: Short random tracks so that episodes end within a few hundred steps.
SHORT = dict(x_final=(8.0, 12.0))


def _vec(num_envs: int, **kwargs) -> MinimumTimeVectorEnv:
    return gym.make_vec(ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point", **kwargs)


def _trace(seed: int, steps: int, num_envs: int = 3, **kwargs) -> list:
    """Observations, rewards, ends, reward terms and finished episodes' metrics under fixed random actions."""
    vec = _vec(num_envs, **SHORT, **kwargs)
    obs, _ = vec.reset(seed=seed)
    rng = np.random.default_rng(seed)
    trace = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = vec.step(rng.uniform(0.0, 1.0, vec.action_space.shape))
        terms = {k: v for k, v in info.items() if k.startswith("reward_")}
        final = info.get("final_info", {})
        trace.append((obs, reward, terminated, truncated, terms, final.get("episode_metrics")))
    return trace


def _equal(a, b) -> None:
    """Bit-identical nested traces (dicts of arrays, NaN equal to NaN)."""
    if isinstance(a, dict):
        assert sorted(a) == sorted(b)
        for key in a:
            _equal(a[key], b[key])
    elif isinstance(a, (tuple, list)):
        assert len(a) == len(b)
        for x, y in zip(a, b):
            _equal(x, y)
    elif a is None:
        assert b is None
    else:
        np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("seed", [0, 7])
def test_none_is_bit_identical_to_the_option_omitted(seed):
    """Observations, rewards, ends, reward terms (no `reward_shaping` key) and metrics, batched, with
    non-default weights that "none" ignores."""
    omitted = _trace(seed, 1500)
    none = _trace(seed, 1500, reward_shaping="none", shaping_time_weight=3.0, shaping_brake_weight=0.5)
    _equal(omitted, none)
    assert sum(step[5] is not None for step in omitted[1:]) >= 2  # through autoresets
    assert all("reward_shaping" not in step[4] for step in none[1:])


def test_the_metrics_and_observations_do_not_depend_on_the_shaping_but_the_reward_does():
    off, on = _trace(3, 1500), _trace(3, 1500, reward_shaping="oracle")
    _equal(off[0], on[0])
    ended = 0
    for a, b in zip(off[1:], on[1:]):
        for k in (0, 2, 3, 5):  # observation, terminated, truncated, metrics
            _equal(a[k], b[k])
        for key in ("reward_time", "reward_terminal"):
            np.testing.assert_array_equal(a[4][key], b[4][key])
        np.testing.assert_array_equal(b[1], b[4]["reward_time"] + b[4]["reward_terminal"] + b[4]["reward_shaping"])
        ended += a[5] is not None
    assert ended >= 2
    assert any(np.any(a[1] != b[1]) for a, b in zip(off[1:], on[1:]))


def _oracle_curves(task, row: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The oracle's t*(X) and V_lim(X) on the env's grid for the row's episode, computed here: V_lim by
    the public braking_limit_curve, the traction arc by a separate explicit integration of
    d(V²)/dX = 2(μmax M g (1 + K_DF V²) − F_DR(V))/M on a grid ten times finer, t* = ∫ dX / min(V_trac, V_lim)."""
    episode = task.episode.take([row])
    x_final, v_initial, v_final = episode.x_final, episode.v_initial, episode.v_final
    road = road_from_segments(episode.true_segments, episode.true_default, task.lambda_p0)
    grid, v_limit = braking_limit_curve(road, task.car, np.zeros(1), x_final, v_final, task.oracle_points)
    fine = np.linspace(0.0, x_final[0], 10 * (task.oracle_points - 1) + 1)
    mu = map_mu_max(episode.true_segments, episode.true_default, fine[None, :])[0]
    v = VehicleArrays.from_params(task.car)
    dx = fine[1] - fine[0]
    energy = np.empty(fine.size)
    energy[0] = v_initial[0] ** 2
    for k in range(fine.size - 1):
        speed = np.sqrt(energy[k])
        grip = mu[k] * GRAVITY * v.mass * (1.0 + v.downforce_coeff * speed * speed)
        energy[k + 1] = energy[k] + 2.0 * dx * (grip - driving_resistance(speed, v.drag)) / v.mass
    path = np.minimum(np.sqrt(energy), np.interp(fine, grid[0], v_limit[0]))
    time = np.concatenate(([0.0], np.cumsum(2.0 * dx / (path[1:] + path[:-1]))))
    return grid[0], np.interp(grid[0], fine, time), v_limit[0]


def test_the_potential_follows_its_definition_computed_independently():
    weights = dict(shaping_time_weight=2.0, shaping_brake_weight=0.5, speed_weight=1.5)
    env = MinimumTimeEnv(**SHORT, reward_shaping="oracle", **weights)
    task = env.unwrapped.task
    env.reset(seed=5)
    grid, times, v_limit = _oracle_curves(task, 0)
    v_final = task.episode.v_final[0]
    checked = 0
    for step in range(10_000):
        x, v = task.state.position[0], task.state.speed[0]
        time_part, brake_part = task.potential()
        excess = max(v * v - np.interp(x, grid, v_limit) ** 2, 0.0)
        expected_brake = -0.5 * 1.5 * (np.sqrt(v_final**2 + excess) - v_final)
        # The explicit traction arc on a 10x finer grid agrees with the env's Heun integration to ~1e-4 s.
        assert time_part[0] == pytest.approx(-2.0 * (times[-1] - np.interp(x, grid, times)), abs=5e-4)
        assert brake_part[0] == pytest.approx(expected_brake, abs=1e-9)
        checked += excess > 0
        # Full throttle to 70 % of the track, then full braking: first below, then above the curve.
        action = np.ones(2) if x < 0.7 * task.episode.x_final[0] else -np.ones(2)
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            break
    assert checked > 10  # the braking part was tested where it is not 0


@pytest.mark.parametrize("kwargs", [{}, {"scenario": "tab6", "prior_map": "true"}, {"shaping_time_weight": 0.5}])
def test_the_episode_shaping_telescopes_to_minus_the_start_potential(kwargs):
    """Φ = 0 on the step that ends, so per episode Σ reward_shaping = −Φ(s0) = w_t·oracle_t_final (the time
    part at X = 0; a start lies on or below the braking-limit curve), with or without the car arriving, and
    every other step's shaping is Φ(s') − Φ(s) of the env's own potential."""
    n = 4
    kwargs = {**SHORT, **kwargs} if "scenario" not in kwargs else kwargs
    vec = _vec(n, reward_shaping="oracle", **kwargs)
    task = vec.unwrapped.task
    weight = vec.unwrapped.config["shaping_time_weight"]
    obs, _ = vec.reset(seed=11)
    rng = np.random.default_rng(11)
    start = np.add(*task.potential())
    np.testing.assert_allclose(start, -weight * task.episode.oracle_t_final, rtol=1e-12)
    sums, previous, episodes = np.zeros(n), start, 0
    for _ in range(2500):
        obs, reward, terminated, truncated, info = vec.step(rng.uniform(-0.2, 1.0, (n, 2)))
        done = terminated | truncated
        shaping = np.where(done, info.get("final_info", {}).get("reward_shaping", 0.0), info.get("reward_shaping", 0))
        now = np.add(*task.potential())  # the new episode's start where a row reset
        np.testing.assert_allclose(shaping[~done], (now - previous)[~done], rtol=0, atol=1e-12)
        sums += shaping
        for i in np.flatnonzero(done):
            oracle = info["final_info"]["episode_metrics"]["oracle_t_final"][i]
            assert sums[i] == pytest.approx(weight * oracle, rel=1e-9, abs=1e-12)
            sums[i], episodes = 0.0, episodes + 1
        previous = now
    assert episodes >= n


def _oracle_run(num_envs: int, **kwargs) -> tuple[list[np.ndarray], list[np.ndarray], np.ndarray]:
    """Per row, the time part's per-step shaping over dt and the braking part of Φ at every step before the
    last, under bang_bang_true_map (the oracle's plan flown by the SRC on the true map); and success."""
    vec = _vec(num_envs, reward_shaping="oracle", prior_map="true", **kwargs)
    task = vec.unwrapped.task
    controller = make_baseline(ENV_ID, "bang_bang_true_map", vec)
    obs, info = vec.reset(seed=0)
    controller.reset(num_envs, 0)
    time_steps, brake = [[] for _ in range(num_envs)], [[] for _ in range(num_envs)]
    finished, success = np.zeros(num_envs, dtype=bool), np.zeros(num_envs)
    previous = task.potential()[0]
    while not finished.all():
        obs, _, terminated, truncated, info = vec.step(controller.act(obs, info))
        done = terminated | truncated
        time_part, brake_part = task.potential()
        for i in np.flatnonzero(~finished & ~done):
            time_steps[i].append((time_part[i] - previous[i] - task.dt) / task.dt)
            brake[i].append(brake_part[i])
        ended = done & ~finished
        if ended.any():
            success[ended] = info["final_info"]["episode_metrics"]["success"][ended]
        finished |= done
        previous = time_part
        controller.episode_done(done)
    return [np.array(t) for t in time_steps], [np.array(b) for b in brake], success


@pytest.mark.parametrize("kwargs", [{"scenario": "tab7"}, {"patch_probability": 0.0}, {}])
def test_the_oracle_plan_earns_about_zero_on_the_time_part(kwargs):
    """The time part per step is −dt + t*(X') − t*(X) ≈ dt·(V/V*(X) − 1): the car's speed deficit against the
    oracle at the same place. The SRC flies the plan on real tires (slip build-up from free rolling, the
    switch transient, force a hair under μmax·N), measured: at most 4 % of dt on a step of any finished
    episode (12 % once, in the first steps of a 1 m/s start) and 0.1-0.6 % of dt on average. Bounds 15 % and
    1 %; a car on half the oracle's pace would give 50 %."""
    time_steps, _, success = _oracle_run(8, **kwargs)
    assert success.sum() >= 7
    for steps, ok in zip(time_steps, success):
        if ok:
            assert np.max(np.abs(steps)) < 0.15
            assert np.mean(np.abs(steps)) < 0.01


@pytest.mark.parametrize("kwargs", [{"scenario": "tab7"}, {"patch_probability": 0.0}])
def test_the_oracle_plan_is_not_charged_for_braking_on_a_uniform_road(kwargs):
    """On a uniform road the SRC stays on or under the true braking-limit curve: the charge (the predicted
    speed error at the line, in s at speed_weight 1) is measured 0 on tab7 and ≤ 0.026 s on random roads
    (full braking at λp0 a hair under the ideal limit), bound 0.03 s, a tenth of success_tolerance. (Across
    a patch edge the point-mass oracle's curve is met a metre early or late by the axles: see the docstring.)"""
    _, brake, success = _oracle_run(8, **kwargs)
    assert success.all()
    for charge in brake:
        assert charge.min() > -0.03


def test_a_car_that_never_brakes_is_charged_before_the_line():
    """Full throttle passes the braking-limit curve well before Xf: the braking part turns negative there,
    and grows to about the terminal speed penalty it will pay, refunded on the last step (Φ(end) = 0)."""
    vec = _vec(6, reward_shaping="oracle", **SHORT)
    task = vec.unwrapped.task
    obs, info = vec.reset(seed=2)
    finished = np.zeros(6, dtype=bool)
    first_charge = np.full(6, np.nan)
    last_brake = np.zeros(6)
    for _ in range(5000):
        obs, _, terminated, truncated, info = vec.step(np.ones((6, 2)))
        done = terminated | truncated
        live = ~finished & ~done
        brake = task.potential()[1]
        charged = live & (brake < 0) & np.isnan(first_charge)
        first_charge[charged] = task.episode.x_final[charged] - task.state.position[charged]
        last_brake = np.where(live, brake, last_brake)
        ended = done & ~finished
        if ended.any():
            final = info["final_info"]
            assert np.all(final["episode_metrics"]["success"][ended] == 0.0)
            # The charge just before the line predicted the terminal speed penalty; the last step refunds it.
            np.testing.assert_allclose(-last_brake[ended], final["episode_metrics"]["v_final_error"][ended], rtol=0.05)
            assert np.all(final["reward_shaping"][ended] > 0.9 * -last_brake[ended])
        finished |= done
        if finished.all():
            break
    assert finished.all()
    assert np.all(first_charge > 1.0)  # charged more than a metre before the line


@pytest.mark.parametrize(
    "key, value",
    [
        ("reward_shaping", "potential"),
        ("reward_shaping", True),
        ("reward_shaping", None),
        ("shaping_time_weight", -1.0),
        ("shaping_brake_weight", float("nan")),
        ("shaping_brake_weight", "1"),
    ],
)
def test_bad_shaping_keywords_are_refused_in_one_line(key, value):
    with pytest.raises(ValueError, match=key) as error:
        MinimumTimeEnv(**{key: value})
    assert "\n" not in str(error.value)


def test_the_shaped_return_is_the_raw_one_plus_the_oracle_time():
    """The shaped return is the raw one plus w_t·oracle_t_final per episode (the telescoped shaping)."""
    for controller in (FullThrottle, lambda vec: make_baseline(ENV_ID, "bang_bang_true_map", vec)):
        raw = rollout(_vec(4, **SHORT), controller(_vec(4, **SHORT)), seed=1000)
        shaped = rollout(_vec(4, reward_shaping="oracle", **SHORT), controller(_vec(4, **SHORT)), seed=1000)
        np.testing.assert_allclose(shaped.returns, raw.returns + raw.metrics["oracle_t_final"], rtol=1e-9)


def test_the_shaped_env_passes_the_env_checkers():
    assert_passes_env_checkers(ENV_ID, MinimumTimeEnv, dict(scenario="tab7", reward_shaping="oracle"))


def test_a_vector_sub_env_equals_the_single_env_with_shaping():
    """The potential is per-row state carried across steps and set again at each same-step autoreset."""
    kwargs = dict(**SHORT, speed_noise_std=0.05, reward_shaping="oracle", shaping_brake_weight=2.0)
    vec = _vec(3, **kwargs)
    singles = [MinimumTimeEnv(**kwargs) for _ in range(3)]
    ends = assert_vector_matches_singles(vec, singles, 11, lambda rng: rng.uniform(0.0, 1.0, (3, 2)), 1500)
    assert ends >= 3
