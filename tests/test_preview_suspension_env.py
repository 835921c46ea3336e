"""chassis/PreviewSuspension-v0: API contracts, Table 10 calibration, metrics, vectorisation,
validation, robustness, integration accuracy."""

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from agents.evaluation import rollout
from baselines.suspension import Passive
from envs.core.plants.halfcar import command_for_damping
from envs.preview_suspension import (
    METRICS,
    SURFACE_NAMES,
    PreviewSuspensionEnv,
    PreviewSuspensionVectorEnv,
)

ENV_ID = "chassis/PreviewSuspension-v0"
#: Lee-thesis Table 10, passive RMS body acceleration [m/s²].
TABLE10_PASSIVE = {"pave": 0.03415, "bush": 0.04606, "offroad": 0.12386, "grass": 0.19148, "pebble": 0.32429}


def test_registration_spaces_and_render():
    assert isinstance(gym.make("envs:chassis/PreviewSuspension-v0").unwrapped, PreviewSuspensionEnv)
    vec = gym.make_vec(ENV_ID, num_envs=2, vectorization_mode="vector_entry_point", preview_points=16)
    assert isinstance(vec, PreviewSuspensionVectorEnv)
    assert vec.single_action_space.shape == (1,) and vec.single_observation_space.shape == (8 + 16,)
    env = gym.make(ENV_ID, render_mode="rgb_array", scenario="bumps")
    env.reset(seed=0)
    for _ in range(20):
        env.step([0.0])
    frame = env.render()
    assert frame.ndim == 3 and frame.std() > 10


def passive_metrics(episodes: int = 16, seed: int = 0, **kwargs) -> dict:
    vec = gym.make_vec(ENV_ID, num_envs=episodes, vectorization_mode="vector_entry_point", **kwargs)
    return rollout(vec, Passive(vec), seed=seed).metrics


def test_table10_passive_body_acceleration_orders_and_magnitudes():
    """Passive RMS body acceleration at the default 8 km/h orders like Table 10 (pebble >
    grass > offroad > bush > pave) with its magnitudes (the surfaces are calibrated to
    them on seeds 0–31: here fresh seeds, within 10 %)."""
    rms = {name: float(np.mean(passive_metrics(seed=1000, surface=name)["rms_body_accel"])) for name in SURFACE_NAMES}
    order = sorted(rms, key=rms.get, reverse=True)
    assert order == ["pebble", "grass", "offroad", "bush", "pave"]
    for name, value in rms.items():
        assert 0.03 <= value <= 0.4
        assert value == pytest.approx(TABLE10_PASSIVE[name], rel=0.10)


def test_passive_controller_equals_its_passive_twin_exactly():
    """The valve starts at the passive damping's current: commanding it keeps c constant,
    so the controlled tractor and the passive twin are the same simulation."""
    m = passive_metrics(episodes=4, surface="random", scenario="field")
    np.testing.assert_array_equal(m["rms_body_accel"], m["passive_rms_body_accel"])
    np.testing.assert_array_equal(m["improvement_body_accel_pct"], 0.0)
    assert set(METRICS) <= set(m)


def test_rear_wheel_follows_the_front_track_a_wheelbase_later():
    env = PreviewSuspensionEnv(surface="pebble")
    env.reset(seed=0)
    task = env.unwrapped.task
    from envs.core.roads.profiles import profile_at
    from envs.preview_suspension import ROAD_DX

    t = np.array([[3.0]])
    delay = task.tractor_params.wheelbase / task.speed[0]
    front = profile_at(task.heights, ROAD_DX, task.start + task.speed[0] * (t - delay))[0]
    rear = profile_at(task.heights, ROAD_DX, task.start + task.speed[0] * t - task.tractor_params.wheelbase)[0]
    assert rear[0, 0] == pytest.approx(front[0, 0], abs=1e-12)


def test_observation_decodes_to_the_physical_signals():
    env = PreviewSuspensionEnv(scenario="field", lidar_noise=0.0)
    obs, _ = env.reset(seed=2)
    for _ in range(37):
        obs, *_ = env.step(np.array([0.3]))
    task = env.unwrapped.task
    signals = env.unwrapped.observation_layout.decode(obs[None, :])
    assert signals["deflection"][0] == pytest.approx(task.last.compression[0, 0], rel=1e-6, abs=1e-9)
    assert signals["speed"][0] == pytest.approx(task.speed[0], rel=1e-6)
    assert signals["previous_action"][0] == pytest.approx(0.3)
    assert 0.0 <= signals["scan_age"][0] < task.scan_period
    x_scan = task.front_position(np.array([0]), np.array([37 * task.dt - signals["scan_age"][0]]))
    from envs.core.roads.profiles import preview_scan
    from envs.preview_suspension import ROAD_DX

    np.testing.assert_allclose(
        signals["scan"][0], preview_scan(task.heights, ROAD_DX, x_scan, task.distances)[0], atol=1e-6
    )


def test_sensing_features_announce_each_bump_and_integrate_the_accelerometer():
    """With sensing_features the bump flag rises before every bump and the time to its crest
    counts down to the crest's passage under the front axle; the velocity feature is the
    leaky integral of the observed accelerometer (what the skyhook baseline computes)."""
    from envs.core.control.filters import LeakyIntegrator
    from envs.preview_suspension import VELOCITY_LEAK_TIME

    env = PreviewSuspensionEnv(scenario="bumps", speed_kmh=10.0, duration=20.0, sensing_features=True)
    obs, _ = env.reset(seed=4)
    task = env.unwrapped.task
    decode = env.unwrapped.observation_layout.decode
    crests = 0.5 * (task.bump_start[0] + task.bump_end[0])
    crests = crests[np.isfinite(crests)]
    integrator = LeakyIntegrator(task.dt, VELOCITY_LEAK_TIME)
    integrator.reset(1)
    flagged_before = np.zeros(crests.size, dtype=bool)
    for _ in range(task.max_steps - 1):
        obs, *_ = env.step(np.array([0.0]))
        signals = {name: value[0] for name, value in decode(obs[None, :]).items()}
        velocity = integrator.update(np.array([signals["body_accel"]]))[0]
        assert signals["body_velocity"] == pytest.approx(velocity, rel=1e-5, abs=1e-6)
        x = task.front_position()[0]
        if signals["bump_ahead"] == 1.0:
            arrival = x + task.speed[0] * signals["time_to_bump"]
            nearest = np.argmin(np.abs(crests - arrival))
            assert abs(crests[nearest] - arrival) < 0.3  # the countdown points at a real crest
            flagged_before[nearest] |= crests[nearest] > x
    assert crests.size >= 2 and flagged_before.all()


def test_firm_damping_reduces_deflection_and_soft_damping_hurts_comfort():
    firm, soft = [], []
    for damping, out in ((3e4, firm), (5e3, soft)):
        vec = gym.make_vec(ENV_ID, num_envs=4, vectorization_mode="vector_entry_point", surface="grass")
        rollout(vec, Passive(vec, damping=damping), seed=0)
        out.append(rollout(vec, Passive(vec, damping=damping), seed=0).metrics)
    passive = passive_metrics(episodes=4, surface="grass")
    assert np.all(firm[0]["max_deflection"] < passive["max_deflection"])
    assert np.all(soft[0]["max_deflection"] > passive["max_deflection"])
    assert np.all(soft[0]["improvement_body_accel_pct"] < 0)


def test_invalid_input_is_rejected_with_a_clear_message():
    for kwargs, words in (
        ({"surface": "ice"}, "surface"),
        ({"speed_kmh": 60.0}, "speed_kmh"),
        ({"preview_window": (5.0, 1.0)}, "preview_window"),
        ({"damping_min": 4e4}, "damping_min"),
        ({"tractor_params": {"wheel_count": 4}}, "wheel_count"),
        ({"tractor_params": {"body_mass": -1.0}}, "body_mass"),
        ({"tractor_params": {"rod_pressure": 10e5}}, "precharge_rod"),
        ({"simulation_frequency": 525}, "simulation_frequency"),
        ({"bumps": 1.5}, "bumps"),
        ({"simulation_frequency": 100}, "simulation_frequency"),
        ({"damping_max": 2e5, "simulation_frequency": 200}, "simulation_frequency"),
        ({"tractor_params": {"front_axle_mass": 50.0}}, "simulation_frequency"),
        ({"damping_min": 2e4}, "passive_damping"),
        ({"damper": 1.0}, "unknown"),
    ):
        with pytest.raises(ValueError, match=words):
            PreviewSuspensionEnv(**kwargs)
    env = PreviewSuspensionEnv()
    env.reset(seed=0)
    with pytest.raises(ValueError, match="NaN"):
        env.step(np.array([np.nan]))


@settings(max_examples=10, deadline=None)
@given(spring=st.sampled_from(["gas", "linear"]), edge=st.sampled_from([0, 1]), seed=st.integers(0, 2**31))
def test_no_nan_at_the_parameter_edges(spring, edge, seed):
    """Bang-bang valve commands over the roughest surface with the tallest, shortest bumps
    at the lowest and highest speeds and valve settings: every state stays finite and the
    buffers keep the travel bounded."""
    kwargs = dict(
        surface="pebble",
        bumps=8,
        bump_height=0.15,
        bump_length=0.2,
        duration=4.0,
        speed_kmh=(1.0, 40.0)[edge],
        spring_model=spring,
    )
    valve = dict(valve_time_constant=(1e-3, 0.5)[edge], damping_min=(0.0, 1.5e4)[edge], damping_max=(1.5e4, 2e5)[edge])
    kwargs.update(valve, lidar_noise=(0.0, 0.05)[edge])
    env = PreviewSuspensionEnv(**kwargs)
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    task = env.unwrapped.task
    for _ in range(200):
        obs, reward, _, truncated, info = env.step(rng.choice([-1.0, 1.0], 1))
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
        assert all(np.all(np.isfinite(a)) for a in task.state.arrays())
    assert info["episode_metrics"]["max_deflection"] < task.tractor_params.travel + 0.05
    assert info["episode_metrics"]["max_damper_power"] <= 0.0


@pytest.mark.parametrize("frequency", [250, 500])
def test_the_lowest_accepted_physics_rates_stay_finite(frequency):
    """Rates the stability check accepts (default tractor, full valve range) survive
    bang-bang commands on tall, short bumps at 40 km/h; a rate it rejects is refused."""
    env = PreviewSuspensionEnv(
        scenario="transport",
        speed_kmh=40.0,
        bumps=3,
        bump_height=0.15,
        bump_length=0.2,
        simulation_frequency=frequency,
        duration=6.0,
    )
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(299):
        obs, reward, *_ = env.step(rng.choice([-1.0, 1.0], 1))
        assert np.all(np.isfinite(obs)) and np.isfinite(reward)
    with pytest.raises(ValueError, match="simulation_frequency"):
        PreviewSuspensionEnv(simulation_frequency=100)


def test_damper_power_stays_non_positive_under_any_command():
    """Energy check through the env: the largest damper power input over every substep of
    random valve commands on bumpy roads is ≤ 0 W."""
    vec = gym.make_vec(
        ENV_ID, num_envs=8, vectorization_mode="vector_entry_point", scenario="field", speed_kmh=(3.0, 40.0)
    )
    vec.reset(seed=0)
    rng = np.random.default_rng(0)
    for _ in range(999):
        vec.step(rng.uniform(-1, 1, (8, 1)))
    _, _, _, truncated, info = vec.step(rng.uniform(-1, 1, (8, 1)))
    assert truncated.all()
    power = info["final_info"]["episode_metrics"]["max_damper_power"]
    assert np.all(power <= 0.0) and np.all(np.isfinite(power))


def test_default_substep_matches_a_fine_reference():
    """Metrics at the default 1 kHz physics against 4 kHz, on pebble, on bumps at 10 km/h and
    in transport at up to 40 km/h, under a fixed soft and a fixed firm valve: within 1 %
    (measured ≤ 0.7 %; at 500 Hz up to 2 %)."""
    for kwargs in ({"surface": "pebble"}, {"scenario": "bumps", "speed_kmh": 10.0}, {"scenario": "transport"}):
        for damping in (5e3, 3e4):
            out = []
            for frequency in (1000, 4000):
                vec = gym.make_vec(
                    ENV_ID,
                    num_envs=2,
                    vectorization_mode="vector_entry_point",
                    simulation_frequency=frequency,
                    duration=10.0,
                    **kwargs,
                )
                assert frequency != 1000 or vec.unwrapped.config["simulation_frequency"] == 1000  # the default
                vec.reset(seed=0)
                command = np.full((2, 1), command_for_damping(np.array(damping), vec.unwrapped.task.valve))
                out.append(rollout(vec, _Constant(command), seed=0).metrics)
            for key in ("rms_body_accel", "rms_tire_force_dyn", "max_deflection"):
                np.testing.assert_allclose(out[0][key], out[1][key], rtol=0.01)


class _Constant:
    """A fixed valve command (test helper)."""

    name, privileged = "constant", False

    def __init__(self, command: np.ndarray):
        self.command = command

    def reset(self, num_envs, seed=None):
        pass

    def act(self, obs, info):
        return self.command

    def episode_done(self, done):
        pass


def test_a_huge_tractor_is_refused_naming_the_field():
    """cg_to_rear = 1e9 m once sized a 149 GiB road buffer: the field's bound refuses it."""
    with pytest.raises(ValueError, match=r"tractor_params\['cg_to_rear'\].*\[0\.\d+, \d"):
        PreviewSuspensionEnv(tractor_params={"cg_to_rear": 1e9})


@pytest.mark.parametrize(
    "params",
    [
        {"body_mass": 50.0},
        {"body_mass": 1e6},
        {"front_axle_mass": 1e4},
        {"pitch_inertia": 1e-3},
        {"tire_stiffness": 1e3},
        {"travel": 2.0},
        {"polytropic": 3.0},
        {"cylinders": 7},
        {"precharge_piston": 1e9},
        {"accumulator_rod": 1.0},
    ],
)
def test_tractor_fields_out_of_their_physical_range_are_refused(params):
    (name,) = params
    with pytest.raises(ValueError, match=rf"tractor_params\['{name}'\]=.* is invalid: expected"):
        PreviewSuspensionEnv(tractor_params=params)


@pytest.mark.parametrize(
    "params, words",
    [
        ({"rod_diameter": 0.06}, "rod_diameter"),
        ({"piston_diameter": 0.025, "rod_diameter": 0.012, "cylinders": 1, "body_mass": 2e4}, "piston-side pressure"),
        ({"accumulator_piston": 0.1e-3}, "accumulator_piston"),
        ({"tire_stiffness": 1e5, "body_mass": 20000.0}, "tire_stiffness"),
        # A light pitching body on a heavy axle diverged to inf at 100 Hz physics.
        (
            {"front_axle_mass": 2e3, "rear_axle_mass": 100.0, "pitch_inertia": 100.0, "cg_to_front": 2.5},
            "simulation_frequency",
        ),
    ],
)
def test_tractors_outside_the_models_validity_are_refused(params, words):
    with pytest.raises(ValueError, match=words):
        PreviewSuspensionEnv(tractor_params=params, simulation_frequency=100)


def test_sensing_features_run_on_the_shortest_scans():
    """Two samples per scan: the bump search has no interior sample (it raised on reset)."""
    env = PreviewSuspensionEnv(sensing_features=True, preview_points=2, duration=1.0, scenario="bumps")
    obs, _ = env.reset(seed=0)
    for _ in range(49):
        obs, reward, *_ = env.step(np.array([0.5]))
    assert np.all(np.isfinite(obs)) and np.isfinite(reward)


def test_a_preview_window_too_short_for_a_ground_line_is_refused():
    """(0, 1e-300) once overflowed the bump search's span in samples."""
    with pytest.raises(ValueError, match=r"preview_window=.*far - near >= 0.5"):
        PreviewSuspensionEnv(preview_window=(0.0, 1e-300), sensing_features=True)


def test_keyword_ranges_are_physical():
    for kwargs, words in (
        ({"damping_max": 1e6}, "damping_max"),
        ({"valve_time_constant": 5.0}, "valve_time_constant"),
        ({"simulation_frequency": 50000}, "simulation_frequency"),
    ):
        with pytest.raises(ValueError, match=words):
            PreviewSuspensionEnv(**kwargs)


def test_the_memory_guard_names_the_road_keywords():
    """A batch whose roads would not fit in memory is refused before allocating them."""
    with pytest.raises(ValueError, match="duration, speed_kmh"):
        PreviewSuspensionVectorEnv(num_envs=10**6, duration=120.0, speed_kmh=40.0)


@settings(max_examples=40, deadline=None)
@given(data=st.data())
def test_any_accepted_keywords_run_to_finite_results(data):
    """Keyword sets drawn from the validators' domains (edges and inside, tractor fields at
    their edges): construction refuses them naming a key, or random, bang-bang and
    far-outside actions run an episode through its autoreset with finite observations
    inside the space, finite rewards and finite metrics (none is documented as NaN)."""
    from domain_draws import construct, keyword_sets, run_finite

    from envs.preview_suspension import VALIDATORS

    kwargs = data.draw(keyword_sets(VALIDATORS, {"duration": st.sampled_from([1.0, 1.3])}))
    vec = construct(ENV_ID, kwargs, VALIDATORS)
    if vec is None:
        return
    task = vec.unwrapped.task
    steps = min(task.max_steps + 1, max(2, 20000 // task.n_substeps))
    kind = data.draw(st.sampled_from(["uniform", "bang_bang", "outside"]))
    ends = run_finite(vec, steps, data.draw(st.integers(0, 2**32)), kind, lambda name: False, task.state.arrays)
    assert ends == vec.num_envs or steps <= task.max_steps
