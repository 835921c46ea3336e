"""Minimum-time bang-bang oracle with the ideal force limit (docs/design.md#minimum-time, Fuse-thesis §4)."""

import numpy as np
import pytest

from envs.core.limits.minimum_time import arrival_speed, bang_bang_plan
from envs.core.roads.surfaces import RoadBatch, magic_formula_surface
from envs.core.vehicles.presets import FPEV2_KANON


def make_road(maps):
    """maps: list of (mu_default, [(x_start, x_end, mu), …]) → RoadBatch."""
    road = RoadBatch.zeros(len(maps), patches=max(1, max(len(p) for _, p in maps)))
    for i, (base, patches) in enumerate(maps):
        road.set_row(
            i, magic_formula_surface(base, 0.16), [(a, b, magic_formula_surface(m, 0.16)) for a, b, m in patches]
        )
    road.refresh_families()
    return road


def arr(*values):
    return np.array(values, dtype=float)


TAB7 = (0.27, [])
TAB6 = (0.5, [(20.0, 25.0, 0.2)])


def test_tab7_and_tab6_reference_times():
    plan = bang_bang_plan(make_road([TAB7, TAB6]), FPEV2_KANON, arr(0, 0), arr(3, 3), arr(12, 30), arr(3, 3))
    # docs/design.md#reference-numbers (verified): Tab. 7 t_s = 1.349 s at X = 6.33 m, V = 6.38 m/s, t_f = 2.559 s;
    # Tab. 6 t_s = 1.882 s, t_f = 3.983 s. The criterion is ±0.5 %.
    np.testing.assert_allclose(plan.t_switch, [1.349, 1.882], rtol=5e-3)
    np.testing.assert_allclose(plan.t_final, [2.559, 3.983], rtol=5e-3)
    assert plan.x_switch[0] == pytest.approx(6.33, abs=0.02) and plan.v_switch[0] == pytest.approx(6.38, abs=0.02)
    assert plan.feasible.all()


def test_uniform_prior_breaks_the_terminal_condition_on_tab6():
    """Planning with μmax = 0.5 everywhere and flying the plan on the true Tab. 6 road arrives
    at 30 m at 6.17 m/s (docs/design.md#reference-numbers) instead of 3 m/s."""
    plan = bang_bang_plan(make_road([(0.5, [])]), FPEV2_KANON, arr(0), arr(3), arr(30), arr(3))
    v_end = arrival_speed(make_road([TAB6]), FPEV2_KANON, arr(0), arr(3), plan.x_switch, arr(30))
    assert v_end[0] == pytest.approx(6.17, abs=0.03)
    # With the true map the same procedure meets the terminal speed.
    plan_true = bang_bang_plan(make_road([TAB6]), FPEV2_KANON, arr(0), arr(3), arr(30), arr(3))
    assert arrival_speed(make_road([TAB6]), FPEV2_KANON, arr(0), arr(3), plan_true.x_switch, arr(30))[
        0
    ] == pytest.approx(3.0, abs=0.02)


def test_grid_convergence_and_batch_rows():
    road = make_road([TAB6, TAB7])
    coarse = bang_bang_plan(road, FPEV2_KANON, arr(0, 0), arr(3, 3), arr(30, 12), arr(3, 3), step=0.005)
    fine = bang_bang_plan(road, FPEV2_KANON, arr(0, 0), arr(3, 3), arr(30, 12), arr(3, 3), step=0.001)
    np.testing.assert_allclose(coarse.t_final, fine.t_final, rtol=1e-3)
    single = bang_bang_plan(make_road([TAB7]), FPEV2_KANON, arr(0), arr(3), arr(12), arr(3), step=0.001)
    assert single.t_final[0] == pytest.approx(fine.t_final[1], rel=2e-3)  # a row of a batch = a batch of one


def test_start_above_the_braking_curve_is_infeasible():
    plan = bang_bang_plan(make_road([TAB7]), FPEV2_KANON, arr(0), arr(12), arr(12), arr(0))
    assert not plan.feasible[0]
