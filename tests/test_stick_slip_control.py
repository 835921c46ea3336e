"""Jeon-2000 reference behaviour of the positioning laws on the LuGre plant (DESIGN §2.5):
the paper's reference (eq. 36) at its 0.1 ms control period, the plant at the same step."""

import numpy as np
import pytest

from baselines.stick_slip import AdaptiveLaw, PIDLaw
from envs.core.friction import LuGreParams, PlantState, lugre_step
from envs.core.positioning import paper_moves, reference

DT = 1e-4


def track(law, period: float = 16.0) -> tuple[np.ndarray, np.ndarray]:
    """(max |e| per dwell [m], RMS error [m]) of one plant (m = 1 kg, Table 1 LuGre)."""
    moves = paper_moves(period)[None]
    state = PlantState.zeros(1)
    law.reset(1)
    steps = int(round(period / DT))
    dwell_errors = np.zeros(4)
    square_sum = 0.0
    for i in range(steps):
        t = np.array([i * DT])
        x_ref, v_ref, a_ref, moving = reference(moves, t)
        error, error_rate = x_ref - state.position, v_ref - state.velocity
        u = law.control(error, error_rate, a_ref, state.velocity, DT)
        lugre_step(state, u, np.ones(1), LuGreParams(), DT)
        square_sum += float(error[0] ** 2)
        if not moving[0]:
            k = int(t[0] // (period / 4))
            dwell_errors[k] = max(dwell_errors[k], abs(float(error[0])))
    return dwell_errors, np.sqrt(square_sum / steps)


@pytest.fixture(scope="module")
def runs():
    return {name: track(law) for name, law in (("adaptive", AdaptiveLaw()), ("no_pe", AdaptiveLaw(nonlinear_term=False)), ("pid", PIDLaw()))}


def test_adaptive_dwell_error_falls_over_successive_dwells(runs):
    dwell, _ = runs["adaptive"]
    assert np.all(np.diff(dwell) < 0)
    assert dwell[-1] < 3e-6  # micrometre positioning (paper reconstruction: 1.6 µm)


def test_adaptive_ends_at_least_five_times_below_pid(runs):
    adaptive, _ = runs["adaptive"]
    pid, _ = runs["pid"]
    assert adaptive[-1] * 5 <= pid[-1]
    assert 2e-5 < pid[-1] < 2e-4  # the paper's well-tuned PID holds ~60 µm


def test_the_nonlinear_term_lowers_the_dwell_error(runs):
    adaptive, _ = runs["adaptive"]
    ablation, _ = runs["no_pe"]
    assert np.all(adaptive < ablation)
