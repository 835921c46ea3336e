"""PreviewSuspension-v0's action modes: `action_mode="current"` (the default) is the valve current,
unchanged; `"damping_force"` commands the damper's force on the body F* = a·damping_force_max, which the
env turns into a valve command as the semi-active baselines do (c* = damping_for_force(F*, ṡ) clipped to
the valve's range, then command_for_damping) on the deflection rate the observation shows. Commanding
skyhook's force reproduces the skyhook baseline; the baselines act on valve currents and refuse the force
mode; a scoreboard runs them in current mode beside a force-mode agent."""

import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_vector_matches_singles

import envs
from agents.evaluation import rollout
from agents.scoreboard import ControllerSpec, baseline_spec, run_scoreboard
from baselines import BASELINES, NATIVE_ACTION_MODES, baseline_env_requires, make_baseline
from envs.core.control.filters import LeakyIntegrator
from envs.core.plants.halfcar import command_for_damping, damping_for_force
from envs.preview_suspension import DAMPING_FORCE_MAX, PreviewSuspensionEnv

ENV_ID = "chassis/PreviewSuspension-v0"
FORCE = {"action_mode": "damping_force"}
#: Short noisy field episodes (bumps, random speeds): several autoresets within a trace.
SHORT = {"scenario": "field", "duration": 1.0, "speed_kmh": (3.0, 40.0), "accel_noise_std": 0.05}


def vector(n: int, **kwargs):
    return gym.make_vec(ENV_ID, num_envs=n, vectorization_mode="vector_entry_point", **kwargs)


class SkyhookForce:
    """Skyhook's wanted body force as a force-mode action: F = −c_sky v_b, v_b the leaky integral of the
    decoded body accelerometer, exactly as `baselines.suspension.Skyhook` computes it, over
    damping_force_max and clipped to [−1, 1]. The env's conversion then clips c like skyhook does."""

    name, privileged = "skyhook_force", False

    def __init__(self, env, sky_damping: float = 2.0e4, integrator_time: float = 2.0):
        self.layout = env.observation_layout
        self.force_max = env.config["damping_force_max"]
        self.sky_damping = sky_damping
        self.body_velocity = LeakyIntegrator(env.dt, integrator_time)

    def reset(self, num_envs: int, seed: int | None = None) -> None:
        self.body_velocity.reset(num_envs)

    def episode_done(self, done: np.ndarray) -> None:
        self.body_velocity.clear(done)

    def act(self, obs: np.ndarray, info: dict) -> np.ndarray:
        velocity = self.body_velocity.update(self.layout.decode(obs)["body_accel"])
        return np.clip(-self.sky_damping * velocity / self.force_max, -1.0, 1.0)[:, None]


def trace(kwargs: dict, seed: int, steps: int = 120, n: int = 3) -> list[np.ndarray]:
    """Observations, rewards, ends, reward terms and finished rows' metrics under fixed random actions
    (some outside [−1, 1]: the clip is part of the mode)."""
    vec = vector(n, **kwargs)
    obs, _ = vec.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    for _ in range(steps):
        obs, reward, terminated, truncated, info = vec.step(rng.uniform(-1.2, 1.2, vec.action_space.shape))
        out += [obs, reward, terminated, truncated]
        out += [info[key] for key in sorted(info) if key.startswith("reward_")]
        if "final_info" in info:
            metrics = info["final_info"]["episode_metrics"]
            out += [metrics[key] for key in sorted(metrics) if not key.startswith("_")]
    return out


@pytest.mark.parametrize("seed", [0, 7, 1000])
def test_current_mode_is_the_default_and_unchanged(seed):
    """Omitted, "current" and "current" with another damping_force_max are the same episodes, bit for bit."""
    omitted = trace(SHORT, seed)
    explicit = trace({**SHORT, "action_mode": "current", "damping_force_max": 2.0e3}, seed)
    assert len(omitted) == len(explicit)
    for a, b in zip(omitted, explicit):
        np.testing.assert_array_equal(a, b)
    forced = trace({**SHORT, **FORCE}, seed)
    assert not all(np.array_equal(a, b) for a, b in zip(omitted, forced))  # the keyword is read


@pytest.mark.parametrize("scenario", ["default", "field"])
def test_commanding_skyhooks_force_is_the_skyhook_baseline(scenario):
    """Tolerance, not equality: skyhook computes c = c_sky·(−v_b/ṡ), the force mode
    ((−c_sky·v_b/F_max)·F_max)/ṡ, the same value up to a few ulps of rounding; the valve and the
    dissipative physics carry such a difference on without growth (measured ≈ 1e-14 relative). 1e-9 still
    fails a conversion that reads another rate than the observation's (float32 rounding: ≈ 1e-7) or
    another force scale. The skyhook force never reaches ±damping_force_max (default 1.5e4 N), so the
    action's clip never bites."""
    kwargs = {"scenario": scenario, "duration": 8.0}
    current, forced = vector(8, **kwargs), vector(8, **kwargs, **FORCE)
    skyhook = rollout(current, make_baseline(ENV_ID, "skyhook", current), 1000)
    commanded = rollout(forced, SkyhookForce(forced), 1000, record=True)
    assert 0.0 < np.abs(commanded.traces["action"]).max() < 1.0
    for name, value in skyhook.metrics.items():
        np.testing.assert_allclose(commanded.metrics[name], value, rtol=1e-9, atol=1e-12, err_msg=name)
    np.testing.assert_allclose(commanded.returns, skyhook.returns, rtol=1e-9)
    assert np.mean(skyhook.metrics["improvement_body_accel_pct"]) > 0.0  # a real controller, not passive


@pytest.mark.parametrize("force_max", [DAMPING_FORCE_MAX, 2.0e3])
def test_a_force_action_is_the_valve_command_the_baselines_conversion_gives(force_max):
    """Random force commands (wrong signs, saturation at the small damping_force_max, values beyond ±1)
    on a force-mode env are, bit for bit, a current-mode env given the baselines' conversion of the clipped
    action at the observation's deflection rate: c = clip(damping_for_force(a·F_max, ṡ), c_min, c_max),
    then command_for_damping. `previous_action` shows the clipped force command, 0 at reset."""
    forced, current = vector(3, **SHORT, **FORCE, damping_force_max=force_max), vector(3, **SHORT)
    valve, layout = forced.tractor.valve, forced.observation_layout
    obs_force, _ = forced.reset(seed=4)
    obs_current, _ = current.reset(seed=4)
    np.testing.assert_array_equal(layout.decode(obs_force)["previous_action"], 0.0)
    rng = np.random.default_rng(4)
    saturated = wrong_sign = 0
    for _ in range(120):
        action = np.clip(rng.uniform(-1.5, 1.5, (3, 1)), -1.0, 1.0)
        rate = layout.decode(obs_force)["deflection_rate"]
        wanted = damping_for_force(action[:, 0] * force_max, rate)
        damping = np.clip(wanted, valve.damping_min, valve.damping_max)
        saturated += int(np.sum(wanted > valve.damping_max))
        wrong_sign += int(np.sum(action[:, 0] * rate < 0.0))
        obs_force, reward_force, *_, info_force = forced.step(action)
        obs_current, reward_current, *_, info_current = current.step(command_for_damping(damping, valve)[:, None])
        decoded_force, decoded_current = layout.decode(obs_force), layout.decode(obs_current)
        for name in decoded_force:
            if name != "previous_action":
                np.testing.assert_array_equal(decoded_force[name], decoded_current[name], err_msg=name)
        np.testing.assert_array_equal(reward_force, reward_current)
        ended = info_force.get("_final_obs", np.zeros(3, dtype=bool))
        shown = np.where(ended, 0.0, action[:, 0].astype(np.float32))  # a reset row shows its reset value
        np.testing.assert_array_equal(decoded_force["previous_action"], shown)
    assert saturated > 0 and wrong_sign > 0  # both ends of the clip were exercised


def test_a_force_the_damper_cannot_give_becomes_the_nearest_it_can():
    """The conversion on crafted rates: a force against ṡ, none, or at ṡ = 0 is c_min; a force beyond
    c_max·|ṡ| is c_max; one in reach is F/ṡ."""
    env = PreviewSuspensionEnv(**FORCE)
    env.reset(seed=0)
    task, valve = env.unwrapped.task, env.unwrapped.tractor.valve
    column = task.observation_layout.slice("deflection_rate").start
    cases = [  # (action, rate [m/s], damping)
        (0.5, -0.2, valve.damping_min),
        (0.0, 0.2, valve.damping_min),
        (1.0, 0.0, valve.damping_min),
        (1.0, 0.25, valve.damping_max),  # 1.5e4 N / 0.25 m/s = 6e4 > 3e4 N s/m
        (-0.5, -0.5, 1.5e4),  # −7.5e3 N / −0.5 m/s
    ]
    for action, rate, damping in cases:
        task.obs[0, column] = rate / 0.5  # the observation's scale
        np.testing.assert_allclose(
            task.command_for_force(np.array([action])), command_for_damping(np.array([damping]), valve), rtol=1e-15
        )


@pytest.mark.parametrize(
    "key,value",
    [
        ("action_mode", "force"),
        ("action_mode", "Current"),
        ("action_mode", None),
        ("action_mode", 1),
        ("damping_force_max", 0.0),
        ("damping_force_max", -1.0e4),
        ("damping_force_max", float("nan")),
        ("damping_force_max", float("inf")),
        ("damping_force_max", 1.0e6),
        ("damping_force_max", True),
        ("damping_force_max", "1.5e4"),
    ],
)
def test_invalid_action_keywords_are_refused_naming_them(key, value):
    with pytest.raises(ValueError, match=f"PreviewSuspension-v0: {key}=.* is invalid: expected"):
        gym.make(ENV_ID, **{key: value})


def test_the_refusals_say_what_is_allowed():
    with pytest.raises(ValueError, match=r"one of \['current', 'damping_force'\]"):
        gym.make(ENV_ID, action_mode="force")
    with pytest.raises(ValueError, match=r"a number in \(0.0, 500000.0\]"):
        gym.make(ENV_ID, damping_force_max=0.0)
    assert gym.make(ENV_ID, damping_force_max=5.0e5).unwrapped.config["damping_force_max"] == 5.0e5


def test_the_action_keywords_are_carried_from_training_to_scoring():
    assert {"action_mode", "damping_force_max"} <= set(envs.observation_keywords(ENV_ID))
    trained = envs.observation_overrides(ENV_ID, {"action_mode": "damping_force", "damping_force_max": 8.0e3})
    scoring = envs.observation_overrides(ENV_ID, {})
    assert (trained["action_mode"], trained["damping_force_max"]) == ("damping_force", 8.0e3)
    assert (scoring["action_mode"], scoring["damping_force_max"]) == ("current", DAMPING_FORCE_MAX)


def test_every_baseline_refuses_a_force_mode_env():
    vec = vector(1, **FORCE)
    for name in BASELINES[ENV_ID]:
        with pytest.raises(ValueError, match=f"baseline '{name}' acts on valve currents: build the env with "):
            make_baseline(ENV_ID, name, vec)
        assert baseline_env_requires(ENV_ID, name) == {"action_mode": "current"}
    with pytest.raises(ValueError, match=r"action_mode='current' \(this chassis/PreviewSuspension-v0 has "):
        make_baseline(ENV_ID, "skyhook", vec.unwrapped)
    make_baseline(ENV_ID, "skyhook", vector(1, action_mode="current"))  # the native mode is accepted


def test_every_env_with_an_action_mode_has_a_native_baseline_mode():
    for env_id in envs.ENVIRONMENTS:
        module = envs._module(env_id)
        if "action_mode" in module.VALIDATORS:
            native, _ = NATIVE_ACTION_MODES[env_id]
            assert module.make_config({})["action_mode"] == native, env_id  # the default is the baselines'


def test_a_scoreboard_runs_baselines_in_current_mode_beside_a_force_mode_agent():
    agent = ControllerSpec("agent", SkyhookForce)
    kwargs = {"duration": 4.0}
    board = run_scoreboard(ENV_ID, [baseline_spec(ENV_ID, "skyhook"), agent], 3, 1000, {**kwargs, **FORCE}, False)
    skyhook, commanded = board.scores
    assert skyhook.env_overrides == {"action_mode": "current"} and commanded.env_overrides == {}
    plain = run_scoreboard(ENV_ID, [baseline_spec(ENV_ID, "skyhook")], 3, 1000, kwargs, record=False)
    assert plain.scores[0].env_overrides == {}  # a default scoreboard is unchanged
    for name, value in plain.scores[0].result.metrics.items():
        np.testing.assert_array_equal(skyhook.result.metrics[name], value)
        np.testing.assert_allclose(commanded.result.metrics[name], value, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("force_max", [DAMPING_FORCE_MAX, 2.0e3])
def test_the_vector_env_and_the_single_env_agree_in_force_mode(force_max):
    kwargs = {**SHORT, "sensing_features": True, **FORCE, "damping_force_max": force_max}
    vec = vector(3, **kwargs)
    singles = [PreviewSuspensionEnv(**kwargs) for _ in range(3)]
    ends = assert_vector_matches_singles(vec, singles, 11, lambda rng: rng.uniform(-1.2, 1.2, (3, 1)), 120)
    assert ends >= 3  # every row went through an autoreset
