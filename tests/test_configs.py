"""Every hyperparameter block in configs/ builds its model on its env (its env_kwargs included), so a
documented config cannot rot unnoticed: a misspelt key, a value SB3 refuses or an env keyword the env refuses."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from agents.sb3 import build_model, frame_stack, hidden_observations, load_hyperparams, make_vec_env, stacked

ROOT = Path(__file__).resolve().parents[1]
#: (algo, file) of every hyperparameter file; leaderboard suites are checked in tests/test_leaderboard.py.
FILES = {
    "ppo": [
        "ppo.yml",
        "ppo-slip-target.yml",
        "ppo-damping-force.yml",
        "ppo-damping-force-feedback.yml",
        "ppo-residual.yml",
        "experimental/ppo.yml",
        "experimental/ppo-shaped.yml",
        "experimental/ppo-braking-limit.yml",
        "experimental/ppo-braking-limit-searched.yml",
        "experimental/ppo-slip-target.yml",
    ],
    "sac": ["sac.yml", "experimental/sac.yml", "experimental/sac-slip-target.yml"],
    "ppo_lstm": ["ppo_lstm.yml"],
    "tqc": ["tqc.yml"],
}
BLOCKS = [
    (algo, name, env_id)
    for algo, names in FILES.items()
    for name in names
    for env_id in yaml.safe_load((ROOT / "configs" / name).read_text())
    if env_id != "default"
]


def test_every_config_file_is_listed():
    listed = {name for names in FILES.values() for name in names}
    present = {
        str(p.relative_to(ROOT / "configs")) for p in (ROOT / "configs").rglob("*.yml") if "leaderboard" not in p.name
    }
    assert present == listed


@pytest.mark.parametrize(("algo", "name", "env_id"), BLOCKS, ids=[f"{n}-{e.split('/')[-1]}" for _, n, e in BLOCKS])
def test_a_config_block_builds_its_model(algo, name, env_id):
    hyperparams = load_hyperparams(algo, env_id, ROOT / "configs" / name)
    env_kwargs = hyperparams.get("env_kwargs") or {}
    venv = stacked(
        make_vec_env(env_id, 2, 0, env_kwargs, hidden=hidden_observations(hyperparams)), frame_stack(hyperparams)
    )
    off_policy = "buffer_size" in hyperparams  # a small replay buffer: the test builds, it does not train
    model = build_model(algo, venv, {**hyperparams, "buffer_size": 1000} if off_policy else hyperparams, 0, "cpu", None)
    assert model.observation_space.shape == venv.observation_space.shape
    venv.close()


def test_a_default_file_holds_no_block_of_the_experimental_one():
    """A block measured below the env's reference controller is not a default: it lives only in
    configs/experimental/, and the default files have no `default:` entry that would stand in for it."""
    for algo in ("ppo", "sac"):
        default = yaml.safe_load((ROOT / "configs" / f"{algo}.yml").read_text())
        experimental = yaml.safe_load((ROOT / "configs" / "experimental" / f"{algo}.yml").read_text())
        assert "default" not in default and not set(default) & set(experimental)


def test_an_env_without_a_default_block_is_refused_with_a_pointer(tmp_path):
    from agents.sb3 import ConfigError

    with pytest.raises(ConfigError, match=r"no entry for 'chassis/Cornering-v0' \(configs/experimental/ppo.yml"):
        load_hyperparams("ppo", "chassis/Cornering-v0")
    # A residual agent reads its own file, which has the block.
    assert load_hyperparams("ppo", "chassis/Cornering-v0", residual=True)["n_envs"] == 32
