"""StickSlip-v0 `lugre_observer`: observer-based friction compensation with the LuGre model (Canudas de Wit et
al. 1995) on the `pid` baseline's position loop, and the observer law itself."""

import gymnasium as gym
import numpy as np
import pytest

from baselines import make_baseline
from envs.core.control.friction_compensation import LuGreCompensationLaw, LuGreObserver, PIDLaw
from envs.core.plants.friction import LuGreParams, stribeck_force

ENV_ID = "chassis/StickSlip-v0"
DWELLS = [f"dwell_{k}_error_um" for k in range(1, 5)]


def test_at_constant_velocity_the_estimate_settles_on_the_stribeck_curve():
    """e = 0, v held: ẑ → sgn(v) g(v)/σ0 and F̂ → g(v) sgn(v) + σ2 v, at 1 kHz where a dt reaches 600."""
    velocity = np.array([-1.0, -2e-3, 5e-4, 0.3])
    observer = LuGreObserver(LuGreParams(), gain=100.0)
    observer.reset(4)
    for _ in range(20000):
        friction = observer.friction(np.zeros(4), velocity, 1e-3)
    assert friction == pytest.approx(stribeck_force(velocity, LuGreParams()), rel=1e-6)


def test_at_rest_the_correction_integrates_the_error_towards_the_reference():
    """v = 0: dẑ/dt = −k (x − x_d) = k e, so F̂ = σ0 ẑ + σ1 k e grows in the error's direction."""
    p, k, dt = LuGreParams(), 100.0, 1e-3
    observer = LuGreObserver(p, gain=k)
    observer.reset(2)
    error = np.array([2e-6, -1e-6])
    forces = [observer.friction(error, np.zeros(2), dt) for _ in range(3)]
    assert observer.bristle == pytest.approx(3 * dt * k * error)
    assert forces[-1] == pytest.approx(p.sigma0 * observer.bristle + p.sigma1 * k * error)
    assert np.all(np.sign(forces[-1]) == np.sign(error)) and np.all(np.abs(np.diff(forces, axis=0)) > 0)
    observer.clear(np.array([True, False]))
    assert observer.bristle[0] == 0.0 and observer.bristle[1] != 0.0
    with pytest.raises(ValueError, match="gain"):
        LuGreObserver(gain=-1.0)


def test_the_law_is_the_pid_plus_the_estimate_and_uses_the_nominal_model_only():
    law, pid = LuGreCompensationLaw(observer_gain=0.0, mass=None), PIDLaw()  # None: the PID's m̂₀
    law.reset(1)
    pid.reset(1)
    args = (np.array([1e-5]), np.array([1e-3]), np.array([2.0]), np.array([0.5]), 1e-3)
    for _ in range(3):  # from ẑ = 0 the first step's σ1 dẑ/dt is a transient; a dt = 50 relaxes ẑ at once
        expected = pid.control(*args) + stribeck_force(np.array([0.5]), LuGreParams())
        actual = law.control(*args)
    assert actual == pytest.approx(expected, rel=1e-9)
    vec = gym.make_vec(ENV_ID, num_envs=1, vectorization_mode="vector_entry_point", scenario="test")
    controller = make_baseline(ENV_ID, "lugre_observer", vec)
    assert not controller.privileged and controller.law.observer.params == LuGreParams()
    assert controller.law.position_loop.mass == 1.0  # Table 1's mass, whatever the episode draws


@pytest.fixture(scope="module")
def paper_reference(side_by_side):
    """Eq. 36 (T = 16 s) at the default 1 kHz control: `scenario="paper"` runs it at 10 kHz (docs/results.md)."""
    return side_by_side(ENV_ID, ("pid", "lugre_observer"), [1000], reference="paper")


def test_dwell_error_below_pid_in_every_dwell_of_the_paper_reference(paper_reference):
    pid, lugre = (np.array([paper_reference[name][key][0] for key in DWELLS]) for name in ("pid", "lugre_observer"))
    assert np.all(lugre * 10 < pid)


@pytest.fixture(scope="module")
def short_default(side_by_side):
    """2 episodes of `default` with 2 moves each (the plant is Table 1, the observer's nominal model)."""
    from baselines.stick_slip import LuGreObserverCompensation

    controllers = {name: name for name in ("pid", "adaptive", "lugre_observer")}
    controllers["pid_mass"] = lambda vec: LuGreObserverCompensation(vec, mass=1.5)  # the PID's nominal mass
    return side_by_side(ENV_ID, controllers, [1000, 1001], moves=2)


def test_on_the_default_moves_it_beats_pid_and_adaptive_in_every_episode(short_default):
    lugre = short_default["lugre_observer"]["dwell_error_um"]
    assert np.all(lugre < short_default["adaptive"]["dwell_error_um"])
    assert np.all(lugre < short_default["pid"]["dwell_error_um"])


def test_without_the_nominal_mass_the_observer_still_beats_pid(short_default):
    """The feed-forward on the PID's m̂₀ = 1.5 kg (the plant has 1 kg): the observer alone carries the gain."""
    wrong_mass = short_default["pid_mass"]["dwell_error_um"]
    assert np.all(wrong_mass * 2 < short_default["pid"]["dwell_error_um"])
    assert np.all(wrong_mass > short_default["lugre_observer"]["dwell_error_um"])
