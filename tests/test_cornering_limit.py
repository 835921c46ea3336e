"""The friction-circle limit through an arc (Cornering-v0's oracle)."""

import numpy as np
import pytest

from envs.core.constants import GRAVITY as G
from envs.core.limits.cornering import arc_limit


def test_straight_line_limits_are_constant_accelerations():
    r = arc_limit(
        np.array([6.0, 6.0]),
        np.array([1e12, 1e12]),
        np.array([0.4, 0.4]),
        np.array([20.0, 20.0]),
        np.array([False, True]),
    )
    assert r["exit_speed"][0] == pytest.approx(np.sqrt(36 + 2 * 0.4 * G * 20), rel=1e-6)
    assert r["mean_long_accel"][0] == pytest.approx(0.4 * G, rel=1e-6)
    assert r["exit_speed"][1] == 0.0  # stops within 4.6 m
    assert r["section_time"][1] == pytest.approx(6.0 / (0.4 * G), rel=1e-6)
    assert r["mean_long_accel"][1] == pytest.approx(-0.4 * G, rel=1e-6)


def test_an_arc_leaves_less_grip_than_a_straight():
    kw = dict(mu=np.array([0.4]), length=np.array([20.0]))
    for braking in (False, True):
        arc = arc_limit(np.array([6.0]), np.array([15.0]), braking=np.array([braking]), **kw)["mean_long_accel"][0]
        line = arc_limit(np.array([6.0]), np.array([1e12]), braking=np.array([braking]), **kw)["mean_long_accel"][0]
        assert abs(arc) < abs(line)


def test_entry_at_the_lateral_limit_leaves_no_traction():
    """V²/R = μg at entry: the whole circle is lateral, the speed cannot grow."""
    speed = np.sqrt(0.4 * G * 15.0)
    r = arc_limit(np.array([speed]), np.array([15.0]), np.array([0.4]), np.array([10.0]), np.array([False]))
    assert r["exit_speed"][0] == pytest.approx(speed, rel=1e-6)
    assert r["section_time"][0] == pytest.approx(10.0 / speed, rel=1e-6)


def test_driving_resistance_slows_traction_and_helps_braking():
    resistance = (109.0 / 847.0, 0.0, 0.0)  # a/M only: a constant deceleration
    kw = dict(radius=np.array([1e12]), mu=np.array([0.4]), length=np.array([20.0]))
    traction = arc_limit(np.array([6.0]), braking=np.array([False]), resistance=resistance, **kw)
    braking = arc_limit(np.array([6.0]), braking=np.array([True]), resistance=resistance, **kw)
    assert traction["mean_long_accel"][0] == pytest.approx(0.4 * G - resistance[0], rel=1e-6)
    assert braking["mean_long_accel"][0] == pytest.approx(-(0.4 * G + resistance[0]), rel=1e-6)


def test_braking_ends_at_the_stop_speed_and_the_step_does_not_matter():
    kw = dict(
        entry_speed=np.array([6.0]),
        radius=np.array([15.0]),
        mu=np.array([0.35]),
        length=np.array([30.0]),
        braking=np.array([True]),
    )
    coarse = arc_limit(**kw, resistance=(0.13, 0.0, 7e-4), stop_speed=0.5, dt=5e-3)
    fine = arc_limit(**kw, resistance=(0.13, 0.0, 7e-4), stop_speed=0.5, dt=1e-5)
    assert coarse["exit_speed"][0] == pytest.approx(0.5, abs=1e-9)
    for key in ("section_time", "mean_long_accel"):
        assert coarse[key][0] == pytest.approx(fine[key][0], rel=1e-5)
