# PPO hyperparameters per env id, in the rl-baselines3-zoo format (`default:` applies to env
# ids without an entry). The same file works with rl_zoo3:
#   python -m rl_zoo3.train --algo ppo --env chassis/Traction-v0 --gym-packages envs -c configs/ppo.yml
# train.py runs the env as one native batched vector env (n_envs rows, no subprocesses).

default:
  n_envs: 16
  n_timesteps: !!float 2e5
  policy: MlpPolicy
  normalize: true

chassis/Traction-v0:
  # n_timesteps is the short budget of `python train.py` (about 1 minute of training on 2
  # CPU cores at ~20,000 steps/s, then the scoreboard); docs/results.md records longer runs
  # (-n 3000000) with the same hyperparameters.
  n_envs: 64
  n_timesteps: !!float 1.2e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 128
  batch_size: 2048
  n_epochs: 5
  gamma: 0.99            # horizon ≈ 100 steps = 0.2 s at 500 Hz: slip dynamics are fast
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  # A wide initial exploration (std e^0.5 ≈ 1.6 before clipping) mattered most in a sweep
  # (docs/results.md): log_std_init −1 plateaued at limit_ratio 0.959, 0.5 reached 0.981.
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=0.5)"
