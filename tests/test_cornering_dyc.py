"""lambda_method_dyc (Cornering-v0): the λ-Method plus direct yaw-moment control by a left/right slip
difference (Kamachi-Walters 2006). The law's pieces on known signals, and its property in the `traction`
corner: a tighter line than `lambda_method` at an equal or better limit ratio, on every tire model."""

import gymnasium as gym
import numpy as np
import pytest

from agents.evaluation import rollout
from baselines import baseline_names, make_baseline
from baselines.cornering import LambdaMethodDYC
from envs.core.constants import GRAVITY
from envs.core.control.cornering import PathFollowerGains
from envs.core.vehicles.planar import normal_loads

ENV_ID = "chassis/Cornering-v0"
RESULTS: dict = {}


def make_env(scenario: str = "traction", model: str = "magic_formula", num_envs: int = 1):
    return gym.make_vec(
        ENV_ID, num_envs=num_envs, vectorization_mode="vector_entry_point", scenario=scenario, tire_model=model
    )


def metrics(scenario: str, model: str, name: str, **kwargs) -> dict:
    """One episode's metrics (the scenarios are deterministic: one row is all of them)."""
    key = (scenario, model, name, tuple(sorted(kwargs.items())))
    if key not in RESULTS:
        vec = make_env(scenario, model)
        controller = LambdaMethodDYC(vec, **kwargs) if kwargs else make_baseline(ENV_ID, name, vec)
        RESULTS[key] = {k: float(v[0]) for k, v in rollout(vec, controller, seed=0).metrics.items()}
    return RESULTS[key]


def signals(num_envs: int, **values: np.ndarray) -> dict[str, np.ndarray]:
    """A decoded observation: a car on the lane's centre line of a left arc (R 15 m) at 6 m/s."""
    base = {
        "forward_velocity": np.full(num_envs, 6.0),
        "lateral_velocity": np.zeros(num_envs),
        "yaw_rate": np.full(num_envs, 0.4),
        "long_accel": np.zeros(num_envs),
        "lat_accel": np.full(num_envs, 2.4),
        "lateral_offset": np.zeros(num_envs),
        "heading_error": np.zeros(num_envs),
        "curvature_preview": np.full((num_envs, 5), 1.0 / 15.0),
        "direction": np.ones(num_envs),
        "slip_angle": np.full((num_envs, 4), 0.05),
    }
    return base | values


def test_listed_and_unprivileged():
    assert "lambda_method_dyc" in baseline_names(ENV_ID)
    vec = make_env(num_envs=2)
    assert make_baseline(ENV_ID, "lambda_method_dyc", vec).privileged is False


def test_conventional_keywords_reach_the_slip_control_and_steering():
    """LambdaMethodDYC takes `Conventional`'s keywords by name: the SRC gains and the steering gains follow them."""
    vec = make_env(num_envs=1)
    dyc = LambdaMethodDYC(vec, natural_frequency=30.0, lateral_gain=5.0, heading_gain=2.0, yaw_rate_gain=0.1)
    base = LambdaMethodDYC(vec)
    np.testing.assert_allclose(dyc.slip_control.kp, 2.0 * base.slip_control.kp)
    np.testing.assert_allclose(dyc.slip_control.ki, 4.0 * base.slip_control.ki)
    assert dyc.path_follower.gains == PathFollowerGains(5.0, 2.0, 0.1)
    with pytest.raises(TypeError):
        LambdaMethodDYC(vec, unknown_gain=1.0)


def test_yaw_rate_reference_is_the_path_yaw_rate_and_corrects_the_path_errors():
    vec = make_env(num_envs=3)
    dyc = LambdaMethodDYC(vec)
    on_path = signals(3, yaw_rate=np.array([0.4, 0.3, 0.5]))
    np.testing.assert_allclose(dyc.yaw_rate_error(on_path), [0.0, 0.1, -0.1], atol=1e-12)  # r* = V κ
    # Wide of a left turn (right of the lane, e_y < 0) or heading out of it (e_c < 0): turn more left.
    wide = signals(3, lateral_offset=np.array([-0.1, 0.0, 0.1]), heading_error=np.array([0.0, -0.01, 0.0]))
    np.testing.assert_allclose(dyc.yaw_rate_error(wide), [2.5 * 0.1, 10.0 * 0.01, -2.5 * 0.1], atol=1e-12)


def test_feedforward_is_the_reference_yaw_acceleration():
    """On an arc that ends 2 m ahead (κ 1/15 → 0 between the first two preview points) with no
    yaw-rate error, M_z = I_z (a_x κ + V² dκ/ds)."""
    vec = make_env(num_envs=1)
    dyc = LambdaMethodDYC(vec)
    dyc.reset(1)
    preview = np.array([[1 / 15, 0.0, 0.0, 0.0, 0.0]])
    s = signals(1, curvature_preview=preview, long_accel=np.array([0.5]))
    expected = vec.car.yaw_inertia * (0.5 / 15 + 36.0 * (-1 / 15) / 2.0)
    np.testing.assert_allclose(dyc.yaw_moment(s), [expected], rtol=1e-12)


def test_slip_shift_carries_the_yaw_moment_as_a_left_right_torque_difference():
    """Unclipped, the shifted slips' nominal forces C_λ N_i Δλ_i give back ΔT = M_z r_w / d per
    axle (right minus left) and so M_z about the CG; + on the right for a left-turning moment;
    clipped at Δλ_max; no shift when braking by default."""
    vec = make_env(num_envs=2)
    dyc = LambdaMethodDYC(vec, slip_shift_max=1.0)
    car, geometry = vec.car, dyc.geometry
    s = signals(2)
    moment = np.array([300.0, -300.0])
    shift = dyc.slip_shift(s, moment)
    force = 2.0 * normal_loads(car, geometry, s["long_accel"], s["lat_accel"]) * shift
    difference = car.wheel_radius * (force[:, [1, 3]] - force[:, [0, 2]])  # per axle, right − left
    np.testing.assert_allclose(difference, np.repeat((moment * car.wheel_radius / 1.3)[:, None], 2, axis=1))
    np.testing.assert_allclose((-geometry.wheel_y * force).sum(axis=1), moment)
    assert np.all(shift[0, [1, 3]] > 0) and np.all(shift[0, [0, 2]] < 0)
    clipped = LambdaMethodDYC(vec).slip_shift(s, np.array([1e6, -1e6]))
    np.testing.assert_allclose(np.abs(clipped), 0.2)
    braking = signals(2, direction=-np.ones(2))
    np.testing.assert_array_equal(LambdaMethodDYC(vec).slip_shift(braking, moment), 0.0)
    assert car.mass * GRAVITY / 4 * 0.1 == pytest.approx(dyc.load_floor)


@pytest.mark.parametrize("model", ["lambda_method", "brush", "magic_formula"])
def test_traction_tighter_line_at_a_better_limit_ratio(model):
    """On every tire model: lower max lateral error than `lambda_method` at an
    equal or better limit ratio (measured 0.047/0.044/0.037 m against 0.123/0.081/0.067 m, limit
    ratio 0.818/0.781/0.791 against 0.565/0.529/0.597)."""
    dyc = metrics("traction", model, "lambda_method_dyc")
    lam = metrics("traction", model, "lambda_method")
    assert dyc["on_path"] == 1.0 and dyc["completed"] == 1.0
    assert dyc["max_lateral_error"] < lam["max_lateral_error"]
    assert dyc["limit_ratio"] >= lam["limit_ratio"]


def test_pure_path_yaw_rate_reference_runs_wide():
    """Without the path-error correction (r* = V κ only) the yaw control frees traction the car has
    no grip left to turn with: it runs wider than `lambda_method` (0.26 m on the Magic Formula)."""
    pure = metrics("traction", "magic_formula", "", offset_gain=0.0, course_gain=0.0)
    assert pure["max_lateral_error"] > metrics("traction", "magic_formula", "lambda_method")["max_lateral_error"]


def test_braking_brakes_as_the_lambda_method_and_a_slip_shift_would_cost_braking():
    """Off by default in braking (every wheel at its combined peak): the same episode as
    `lambda_method`; allowing Δλ_max 0.2 there costs braking (measured 0.814 against 0.990)."""
    dyc = metrics("braking", "magic_formula", "lambda_method_dyc")
    lam = metrics("braking", "magic_formula", "lambda_method")
    assert dyc == lam
    shifted = metrics("braking", "magic_formula", "", braking_slip_shift_max=0.2)
    assert shifted["limit_ratio"] < lam["limit_ratio"] - 0.1
