"""The contract every registered env keeps, one parametrized test per clause (like Gymnasium's
tests/envs/test_envs.py): Gymnasium's and SB3's env checkers; sub-env i of a native vector env
reset with seed s equals the single env reset with seed s + i, step by step through same-step
autoresets (observations, rewards, ends, every info key, episode metrics); exact action shapes
and real dtypes; an error when stepped before reset; one seed rule for single and vector envs;
reset options refused or supported (reset_mask), never ignored. Env-specific behaviour is tested
beside each env."""

import importlib
import inspect

import gymnasium as gym
import numpy as np
import pytest
from env_checks import assert_passes_env_checkers, assert_vector_matches_singles
from gymnasium.error import ResetNeeded

import envs

ENV_IDS = list(envs.ENVIRONMENTS)
N = 3

#: Configurations the env checkers run, per env: the default and one with noise and options.
CHECKED = {
    "chassis/Traction-v0": [
        {},
        {"scenario": "tab15"},
        {"speed_noise_std": 0.05, "accel_noise_std": 0.2},
        {"action_mode": "slip_target", "slip_target_max": 0.2, "speed_noise_std": 0.05},
    ],
    "chassis/MinimumTime-v0": [
        {"scenario": "tab7"},
        {"prior_map": "true", "speed_noise_std": 0.05, "accel_noise_std": 0.2, "braking_limit_feature": True},
        {"scenario": "tab7", "action_mode": "slip_target", "slip_control_natural_frequency": 30.0},
    ],
    "chassis/TireWorkload-v0": [
        {},
        {"task": "slip_angle", "tire_model": "brush", "speed_noise_std": 0.05, "slip_angle_noise_std": 0.002},
        {"speed_noise_std": 0.05, "force_feature": True},
        {"action_mode": "slip_target", "slip_target_max": 0.3, "slip_angle_noise_std": 0.002},
    ],
    "chassis/StickSlip-v0": [
        {"scenario": "step"},
        {"friction_model": "karnopp", "disturbance_noise": 0.1, "position_noise_std": 1e-7},
        {"scenario": "step", "action_mode": "force_rate", "runaway_error": 1e-4},
    ],
    "chassis/PreviewSuspension-v0": [
        {},
        {
            "scenario": "field",
            "accel_noise_std": 0.05,
            "spring_model": "linear",
            "sensing_features": True,
            "reward_relative_to_passive": True,
        },
        {"action_mode": "damping_force", "damping_force_max": 4.0e3, "accel_noise_std": 0.05},
    ],
    "chassis/Cornering-v0": [
        {},
        {
            "scenario": "braking",
            "tire_model": "brush",
            "speed_noise_std": 0.05,
            "yaw_rate_noise_std": 0.01,
            "accel_noise_std": 0.1,
        },
    ],
}

#: Short, noisy, randomised episodes for the vector-vs-single test: (kwargs, steps, action range).
EQUIVALENCE = {
    "chassis/Traction-v0": (
        dict(duration=0.1, speed_noise_std=0.05, accel_noise_std=0.1, v_initial=15.0, patch_start=1.0),
        125,
        (-1.0, 1.0),
    ),
    # Sensor noise and estimated priors on random roads: the pooled episode generation must not
    # change what a row sees.
    "chassis/MinimumTime-v0": (
        dict(x_final=(8.0, 12.0), speed_noise_std=0.05, accel_noise_std=0.1, braking_limit_feature=True),
        1500,
        (0.0, 1.0),
    ),
    "chassis/TireWorkload-v0": (
        dict(duration=0.1, settle_time=0.02, speed_noise_std=0.05, slip_angle_noise_std=0.001, force_feature=True),
        120,
        (-1.0, 1.0),
    ),
    "chassis/StickSlip-v0": (
        dict(
            scenario="step",
            moves=1,
            move_duration=0.02,
            dwell_time=0.03,
            disturbance_noise=0.2,
            position_noise_std=1e-7,
            mass=(0.5, 2.0),
        ),
        160,
        (-0.05, 0.05),
    ),
    "chassis/PreviewSuspension-v0": (
        dict(scenario="field", duration=1.0, speed_kmh=(3.0, 40.0), accel_noise_std=0.02, sensing_features=True),
        120,
        (-1.0, 1.0),
    ),
    "chassis/Cornering-v0": (
        dict(
            duration=0.1, speed_noise_std=0.05, yaw_rate_noise_std=0.01, accel_noise_std=0.1, steering_column="adaptive"
        ),
        120,
        (-1.0, 1.0),
    ),
}
#: Extra configurations of the same test where an env has a mode with other state.
EQUIVALENCE_EXTRA = {
    "chassis/TireWorkload-v0": {"task": "slip_angle"},
    # The inner slip loop's integrator is per-row episode state, read from the noisy observation.
    "chassis/Traction-v0": {"action_mode": "slip_target"},
    "chassis/MinimumTime-v0": {"action_mode": "slip_target"},
    # The reward reads the passive twin's running episode sums; the force mode's conversion reads the
    # noisy observation's deflection rate.
    "chassis/PreviewSuspension-v0": {"reward_relative_to_passive": True, "action_mode": "damping_force"},
    # The force command is per-row state the rate integrates; the runaway bound ends episodes by termination.
    "chassis/StickSlip-v0": {"action_mode": "force_rate", "runaway_error": 2e-4},
}


def _single_class(env_id: str) -> type:
    return type(gym.make(env_id).unwrapped)


@pytest.mark.parametrize("env_id,kwargs", [(e, k) for e, configs in CHECKED.items() for k in configs])
def test_env_checkers(env_id, kwargs):
    assert_passes_env_checkers(env_id, _single_class(env_id), kwargs)


def test_every_env_is_covered_by_the_contract_tables():
    assert set(CHECKED) == set(EQUIVALENCE) == set(ENV_IDS)


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("extra", [False, True])
def test_vector_sub_env_equals_single_env_step_by_step(env_id, extra):
    if extra and env_id not in EQUIVALENCE_EXTRA:
        pytest.skip("no second mode")
    kwargs, steps, (low, high) = EQUIVALENCE[env_id]
    kwargs = {**kwargs, **(EQUIVALENCE_EXTRA[env_id] if extra else {})}
    vec = gym.make_vec(env_id, num_envs=N, vectorization_mode="vector_entry_point", **kwargs)
    singles = [_single_class(env_id)(**kwargs) for _ in range(N)]
    shape = vec.action_space.shape
    ends = assert_vector_matches_singles(vec, singles, 11, lambda rng: rng.uniform(low, high, shape), steps)
    assert ends >= N  # every row went through at least one autoreset


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_seed_fully_determines_the_trajectory(env_id):
    kwargs, steps, (low, high) = EQUIVALENCE[env_id]
    runs = []
    for _ in range(2):
        vec = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", **kwargs)
        obs, _ = vec.reset(seed=123)
        rng = np.random.default_rng(1)
        trace = [obs]
        for _ in range(min(steps, 60)):
            obs, reward, *_ = vec.step(rng.uniform(low, high, vec.action_space.shape))
            trace += [obs, reward]
        runs.append(trace)
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)


def _vector(env_id: str, n: int = N):
    return gym.make_vec(env_id, num_envs=n, vectorization_mode="vector_entry_point")


def _action_dim(env_id: str) -> int:
    return gym.make(env_id).unwrapped.action_space.shape[0]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_vector_env_accepts_exactly_n_by_action_dim_real_arrays(env_id):
    vec = _vector(env_id)
    vec.reset(seed=0)
    dim = vec.single_action_space.shape[0]
    good = np.zeros((N, dim))
    vec.step(good.tolist())  # a nested list of that shape is fine
    wrong = [good.T, good.ravel(), good[:1], np.zeros((N, dim + 1)), np.zeros((N, dim, 1))]
    if dim > 1:
        wrong.append(np.zeros((dim, N)))
    for action in wrong:
        with pytest.raises(ValueError, match="shape"):
            vec.step(action)
    for action in (good + 0j, good.astype(bool), good.astype(object)):
        with pytest.raises(ValueError, match="dtype"):
            vec.step(action)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_single_env_accepts_exactly_action_dim(env_id):
    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    dim = env.action_space.shape[0]
    env.step(np.zeros(dim))
    for action in (np.zeros((1, dim)), np.zeros(dim + 1), np.zeros((dim, 1)) if dim > 1 else np.zeros(())):
        with pytest.raises(ValueError, match="shape"):
            env.step(action)
    with pytest.raises(ValueError, match="dtype"):
        env.step(np.zeros(dim, dtype=complex))
    with pytest.raises(ValueError, match="NaN or inf"):
        env.step(np.full(dim, np.nan))


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_stepping_before_reset_raises_reset_needed(env_id):
    env = gym.make(env_id).unwrapped
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(env.action_space.shape))
    vec = _vector(env_id)
    with pytest.raises(ResetNeeded):
        vec.step(np.zeros(vec.action_space.shape))


def test_single_env_stepped_after_its_episode_ended_raises_reset_needed():
    env = gym.make("chassis/Traction-v0", duration=0.01).unwrapped
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.zeros(env.action_space.shape))
        done = terminated or truncated
    with pytest.raises(ResetNeeded):
        env.step(np.zeros(env.action_space.shape))
    env.reset()
    env.step(np.zeros(env.action_space.shape))


@pytest.mark.parametrize("env_id", ENV_IDS)
@pytest.mark.parametrize("scenario", [[], {}, None, 3, "nope"])
def test_a_bad_scenario_is_a_value_error_naming_it(env_id, scenario):
    with pytest.raises(ValueError, match="scenario="):
        gym.make(env_id, scenario=scenario)


BAD_SEEDS = [-1, 3.5, 2**64, "3", True, [1]]


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_one_seed_rule_for_single_and_vector_envs(env_id):
    env, vec = gym.make(env_id).unwrapped, _vector(env_id)
    for seed in BAD_SEEDS:
        with pytest.raises(ValueError, match="seed"):
            env.reset(seed=seed)
        with pytest.raises(ValueError, match="seed"):
            vec.reset(seed=seed if not isinstance(seed, list) else seed * N + [None])
    # numpy integers and the largest seeds work, and equal their Python int
    np.testing.assert_array_equal(env.reset(seed=np.int64(7))[0], env.reset(seed=7)[0])
    np.testing.assert_array_equal(vec.reset(seed=np.uint64(7))[0], vec.reset(seed=7)[0])
    env.reset(seed=2**64 - 1)
    vec.reset(seed=2**64 - N)
    with pytest.raises(ValueError, match="2\\*\\*64"):
        vec.reset(seed=2**64 - N + 1)
    vec.reset(seed=[0, 2**64 - 1, np.uint64(5)])


def test_seed_near_the_top_is_sub_env_i_of_seed_s_plus_i():
    vec = _vector("chassis/Traction-v0")
    single = gym.make("chassis/Traction-v0").unwrapped
    top = 2**64 - N
    obs, _ = vec.reset(seed=top)
    for i in range(N):
        np.testing.assert_array_equal(obs[i], single.reset(seed=top + i)[0])


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_unsupported_reset_options_are_refused(env_id):
    env, vec = gym.make(env_id).unwrapped, _vector(env_id)
    env.reset(seed=0, options={})
    with pytest.raises(ValueError, match="not supported"):
        env.reset(seed=0, options={"reset_mask": np.ones(1, dtype=bool)})
    with pytest.raises(ValueError, match="not supported"):
        vec.reset(seed=0, options={"scenario": "default"})


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_reset_mask_resets_only_the_masked_sub_envs(env_id):
    vec, reference = _vector(env_id), _vector(env_id)
    vec.reset(seed=0)
    reference.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(5):
        action = rng.uniform(-1, 1, vec.action_space.shape)
        before, *_ = vec.step(action)
        reference.step(action)
    mask = np.array([False, True, False])
    obs, info = vec.reset(seed=100, options={"reset_mask": mask})
    np.testing.assert_array_equal(obs[~mask], before[~mask])  # untouched rows keep their observation
    fresh, _ = _vector(env_id).reset(seed=100)
    np.testing.assert_array_equal(obs[1], fresh[1])  # the masked row is sub-env 1 of seed 100
    assert all(np.array_equal(info["_" + k], mask) for k in info if not k.startswith("_"))
    # the untouched rows go on exactly as an env that was not partly reset
    action = rng.uniform(-1, 1, vec.action_space.shape)
    np.testing.assert_array_equal(vec.step(action)[0][~mask], reference.step(action)[0][~mask])
    for bad in (mask.astype(int), np.ones(N + 1, dtype=bool), np.zeros(N, dtype=bool), [True, False, True]):
        with pytest.raises(ValueError, match="reset_mask"):
            vec.reset(options={"reset_mask": bad})


def test_reset_mask_needs_a_full_reset_first():
    vec = _vector("chassis/Traction-v0")
    with pytest.raises(ResetNeeded):
        vec.reset(options={"reset_mask": np.ones(N, dtype=bool)})


def test_readme_documents_every_car_field_and_the_contract():
    from pathlib import Path

    from envs.core.vehicles.presets import VEHICLE_BOUNDS

    readme = (Path(__file__).parent.parent / "README.md").read_text()
    missing = [field for field in (*VEHICLE_BOUNDS, "driven") if f"`{field}`" not in readme]
    assert not missing, f"README's car parameter table lacks {missing}"
    for phrase in ("ResetNeeded", "reset_mask", "2**64", "MAY_BE_NAN"):
        assert phrase in readme


def test_numpy_scalars_are_numbers_and_non_finite_weights_are_refused():
    env = gym.make("chassis/Traction-v0", v_initial=np.float32(3.0), policy_frequency=np.int64(500))
    assert env.unwrapped.config["v_initial"] == (3.0, 3.0)
    assert _vector("chassis/Traction-v0", np.int64(2)).num_envs == 2
    with pytest.raises(ValueError, match="surface_weights"):
        gym.make("chassis/Traction-v0", surface=["ice", "snow"], surface_weights=[1.0, float("inf")])


def test_a_ragged_action_is_a_value_error_about_its_shape():
    env = gym.make("chassis/Traction-v0").unwrapped
    env.reset(seed=0)
    with pytest.raises(ValueError, match="rectangular"):
        env.step([[1.0], [1.0, 2.0]])


def _probe_values(domain) -> list:
    """A few valid values of a keyword's domain: its edges, options or examples."""
    kind = domain.kind
    if kind in ("number", "number_or_range"):
        return [domain.low, domain.high]
    if kind == "choice":
        return list(domain.options)
    if kind == "optional":
        return [None, *_probe_values(domain.inner)]
    if kind == "examples":
        return list(domain.examples)
    if kind == "fields":
        return [{name: value} for name, field in domain.fields for value in _probe_values(field)[:2]]
    if kind == "pair":
        return [(value, value) for value in _probe_values(domain.inner)]
    raise AssertionError(kind)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_declared_keywords_determine_the_spaces(env_id):
    """evaluate.py rebuilds an agent's env with the trained env's resolved values of the declared
    observation keywords (envs.observation_overrides). For any keyword value (its edges, options,
    examples; the scenario's included) an env built with only those values must have the same
    observation and action shapes; else an agent would be scored on an env it cannot read."""
    from envs.config import domain_of

    module = importlib.import_module(envs.ENVIRONMENTS[env_id][0].split(":")[0])
    cls = _single_class(env_id)
    undeclared = set()
    for key, validator in module.VALIDATORS.items():
        for value in _probe_values(domain_of(validator)):
            try:
                env = cls(**{key: value})
            except (ValueError, TypeError):
                continue
            rebuilt = cls(**envs.observation_overrides(env_id, {key: value}))
            if (env.observation_space.shape, env.action_space.shape) != (
                rebuilt.observation_space.shape,
                rebuilt.action_space.shape,
            ):
                undeclared.add(key)
    assert not undeclared, f"{env_id}: keywords that shape the spaces through undeclared values: {undeclared}"


def _module(env_id: str):
    return importlib.import_module(envs.ENVIRONMENTS[env_id][0].split(":")[0])


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_docstring_shows_the_observation_layout(env_id):
    """The observation table a user reads is the layout the env builds its observation from."""
    table = _module(env_id).OBSERVATION.table()
    assert table in inspect.cleandoc(_single_class(env_id).__doc__), (
        f"{env_id}: the docstring's observation table is not OBSERVATION.table():\n{table}"
    )


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_layout_builds_the_space_and_decodes_what_the_env_observed(env_id):
    """The space's bounds are the layout's; every observation decodes to finite values by name,
    and re-encoding the decoded values gives the observation back."""
    vec = _vector(env_id)
    layout = vec.observation_layout
    assert vec.single_observation_space == layout.space()
    assert {b.name for b in layout.blocks} <= set(_module(env_id).OBSERVATION.table().replace("`", " ").split())
    obs, _ = vec.reset(seed=5)
    rng = np.random.default_rng(5)
    for _ in range(20):
        obs, *_ = vec.step(rng.uniform(-1.0, 1.0, vec.action_space.shape))
    decoded = layout.decode(obs)
    assert list(decoded) == [b.name for b in layout.blocks]
    assert all(np.all(np.isfinite(value)) for value in decoded.values())
    again = layout.zeros(N)
    layout.write(again, slice(None), **decoded)
    np.testing.assert_allclose(again, obs, rtol=1e-5, atol=1e-6)
