"""Every env's held-out `test` scenario and its leaderboard score (`SCORE`, an `envs.task.Score`).

The `test` scenario is a distribution shifted from `default` that builds, is documented (the env
docstring's scenario row, the README's scenario table) and leaves every keyword that shapes or
scales the spaces alone, so an agent trained on `default` is scored on it as it is. `SCORE` maps
the env's primary metric per episode to 0 at a named reference controller and 1 at the physical
limit: on 8 default episodes the reference scores exactly 0, a controller at the limit 1 (fed as
synthetic metrics), and a better baseline scores above 0.
"""

from __future__ import annotations

import functools
import importlib
import inspect
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import envs
from agents.evaluation import rollout
from baselines import BASELINES, baseline_env_overrides, make_baseline
from envs.task import Score

ENV_IDS = list(envs.ENVIRONMENTS)
ROOT = Path(__file__).resolve().parents[1]
EPISODES = 8
SEED = 1000  # the scoreboard's first seed: `default` from 1000 on is the in-distribution test set

#: The controller that realises a score's 0 where the reference is not a baseline but built into the
#: metric (PreviewSuspension-v0: the passive twin, which the `passive` baseline drives exactly). Cornering-v0
#: scores limit_ratio itself (0: a section not completed on the path), which no baseline realises.
ZERO_CONTROLLER = {"chassis/PreviewSuspension-v0": "passive"}

#: Per env, a baseline that beats the reference on default episodes.
BETTER = {
    "chassis/Traction-v0": "src",
    "chassis/MinimumTime-v0": "bang_bang_estimated",
    "chassis/TireWorkload-v0": "lambda_method",
    "chassis/StickSlip-v0": "adaptive",
    "chassis/PreviewSuspension-v0": "skyhook",
    "chassis/Cornering-v0": "lambda_method",
}

#: Keywords of the default episodes run here: StickSlip-v0's with two moves instead of four (half the
#: steps; the moves, the dwells and the plant are drawn as in `default`).
SHORT = {"chassis/StickSlip-v0": {"moves": 2}}


def module(env_id: str) -> Any:
    return importlib.import_module(envs.ENVIRONMENTS[env_id][0].split(":")[0])


def single_class(env_id: str) -> Any:
    path, name = envs.ENVIRONMENTS[env_id][0].split(":")
    return getattr(importlib.import_module(path), name)


@functools.lru_cache(maxsize=None)
def _metrics(env_id: str, controller: str, kwargs: tuple) -> dict[str, np.ndarray]:
    """Episode metrics of a baseline on EPISODES episodes from SEED, on its own env keywords (a
    two-phase method's prior map) as the scoreboard runs it: same seeds, same episodes."""
    env_kwargs = {**dict(kwargs), **baseline_env_overrides(env_id, controller)}
    vec = gym.make_vec(env_id, num_envs=EPISODES, vectorization_mode="vector_entry_point", **env_kwargs)
    try:
        return rollout(vec, make_baseline(env_id, controller, vec), SEED).metrics
    finally:
        vec.close()


def metrics(env_id: str, controller: str) -> dict[str, np.ndarray]:
    return _metrics(env_id, controller, tuple(sorted(SHORT.get(env_id, {}).items())))


def reference_metrics(env_id: str) -> dict[str, np.ndarray] | None:
    score = module(env_id).SCORE
    return None if score.reference is None else metrics(env_id, score.reference)


# ---------------------------------------------------------------- the test scenario


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_every_env_has_a_test_scenario_that_differs_from_default_and_builds(env_id):
    mod = module(env_id)
    assert "test" in mod.SCENARIOS, f"{env_id}: no held-out `test` scenario"
    shifted = mod.SCENARIOS["test"]
    assert shifted, f"{env_id}: the `test` scenario sets no keyword"
    default, test = mod.make_config({}), mod.make_config({"scenario": "test"})
    changed = {key for key in default if key != "scenario" and default[key] != test[key]}
    assert changed, f"{env_id}: the `test` scenario resolves to the default configuration"
    vec = gym.make_vec(env_id, num_envs=2, vectorization_mode="vector_entry_point", scenario="test")
    try:
        obs, _ = vec.reset(seed=SEED)
        assert vec.observation_space.contains(obs)
        assert vec.unwrapped.config["scenario"] == "test"
    finally:
        vec.close()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_test_scenario_leaves_the_spaces_alone(env_id):
    """An agent trained on `default` is scored on `test` with the keywords it was trained with."""
    shaping = set(envs.observation_keywords(env_id))
    assert not shaping & set(module(env_id).SCENARIOS["test"]), f"{env_id}: `test` sets {shaping}"
    assert envs.observation_overrides(env_id, {"scenario": "test"}) == envs.observation_overrides(env_id, {})
    default, test = single_class(env_id)(), single_class(env_id)(scenario="test")
    assert default.observation_space == test.observation_space
    assert default.action_space == test.action_space


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_test_scenario_is_documented(env_id):
    doc = inspect.cleandoc(single_class(env_id).__doc__)
    row = next(line for line in doc.splitlines() if line.startswith("| `scenario` |"))
    assert '`"test"`' in row, f"{env_id}: the docstring's scenario row does not describe `test`"
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    section = readme.split(f"### {env_id}\n", 1)[1].split("\n#", 1)[0]
    assert "\n| `test` |" in section, f"{env_id}: the README's scenario table has no `test` row"


# ---------------------------------------------------------------- the score


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_score_is_declared_on_the_primary_metric(env_id):
    mod = module(env_id)
    score = mod.SCORE
    assert isinstance(score, Score)
    assert score.metric in mod.METRICS, f"{env_id}: {score.metric} is not an episode metric"
    assert score.metric not in getattr(mod, "MAY_BE_NAN", ()), f"{env_id}: {score.metric} may be NaN"
    if isinstance(score.limit, str):
        assert score.limit in mod.METRICS, f"{env_id}: the limit {score.limit} is not an episode metric"
    assert score.reference is None or score.reference in BASELINES[env_id]
    assert score.kind in ("linear", "log") and score.floor > 0.0 and score.why
    vec = gym.make_vec(env_id, num_envs=1, vectorization_mode="vector_entry_point")
    try:
        metric, sign = vec.unwrapped.primary_metric
    finally:
        vec.close()
    assert (metric, sign > 0) == (score.metric, score.higher_is_better)
    doc = inspect.cleandoc(single_class(env_id).__doc__)
    assert doc.index("## Episode End") < doc.index("## Score") < doc.index("## Arguments")


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_the_reference_scores_exactly_zero(env_id):
    score = module(env_id).SCORE
    ref = reference_metrics(env_id)
    if score.reference is None:  # the metric's own zero: synthetic episodes at the reference value
        zero = {score.metric: np.full(EPISODES, score.reference_value)}
        np.testing.assert_array_equal(score(zero), 0.0)
        if env_id not in ZERO_CONTROLLER:
            return
    own = ref if ref is not None else metrics(env_id, ZERO_CONTROLLER[env_id])
    assert np.all(np.isfinite(own[score.metric]))
    np.testing.assert_array_equal(score(own, ref), 0.0)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_controller_at_the_limit_scores_one(env_id):
    """Synthetic metrics: the reference's episodes (or a better baseline's, where the reference is a
    number) with the score's metric at the limit (the oracle's episode metric, the stated number, or
    the log score's floor). It scores 1 wherever the reference leaves at least `floor` to gain; where
    it is already at the limit the floor holds the span and the score stays at or below 1."""
    score = module(env_id).SCORE
    ref = reference_metrics(env_id)
    base = dict(ref if ref is not None else metrics(env_id, BETTER[env_id]))
    ref_value = ref[score.metric] if ref is not None else np.full(EPISODES, score.reference_value)
    at_limit = dict(base)
    if score.kind == "log":
        at_limit[score.metric] = np.full(EPISODES, score.floor)
        room = np.log10(ref_value / score.floor) >= 0.1
    else:
        limit = base[score.limit] if isinstance(score.limit, str) else np.full(EPISODES, float(score.limit))
        at_limit[score.metric] = limit
        sign = 1.0 if score.higher_is_better else -1.0
        room = sign * (limit - ref_value) >= score.floor
    scores = score(at_limit, ref)
    assert room.any(), f"{env_id}: the reference is at the limit on every episode"
    np.testing.assert_allclose(scores[room], 1.0, rtol=0, atol=1e-12)
    assert np.all(scores[~room] <= 1.0 + 1e-12)


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_a_better_baseline_scores_above_zero(env_id):
    score = module(env_id).SCORE
    name = BETTER[env_id]
    scores = score(metrics(env_id, name), reference_metrics(env_id))
    assert np.all(np.isfinite(scores))
    assert scores.mean() > 0.0, f"{env_id}: {name} scores {scores}"
