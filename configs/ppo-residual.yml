# PPO hyperparameters of the residual agents (train.py --residual BASELINE reads this file unless -c is
# given): the agent's correction is added to the baseline's action (agents/residual.py). The blocks are
# the ones the residual agents were measured with (docs/results.md, docs/leaderboard.md). Plain PPO on the
# Cornering-v0 block is not a default (configs/experimental/ppo.yml says why); on StickSlip-v0 it is, with a
# runaway bound (configs/ppo.yml).

chassis/StickSlip-v0:
  # 1 kHz control, episodes of 4 moves and dwells (5–16 s = 5,000–16,000 steps); the reward
  # is a per-step log error, so γ = 0.99 (horizon ≈ 100 steps = 0.1 s, the closed loop's
  # time scale). Small initial exploration: ±100 N actions, friction of 1–1.5 N.
  n_envs: 64
  n_timesteps: !!float 2e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"

chassis/Cornering-v0:
  # 500 Hz control (slip control needs it), sections of 0.6–1.2 s (300–600 steps). Dense
  # per-step rewards (speed gained or lost, distance, lateral error): γ = 0.99 (horizon ≈
  # 100 steps = 0.2 s, the slip and yaw dynamics' time scale). Train one agent per scenario:
  # --env-kwargs scenario:'traction' (or 'braking'). docs/results.md records the 11-minute runs.
  # Around `lambda_method_dyc` (--residual lambda_method_dyc) it is above conventional, the env's reference, on
  # the leaderboard's `default` set (0.969 against 0.960); around `lambda_method` it is 0.0005 below it (0.959,
  # worse on 181 of 192 episodes), so that pairing is scored on the leaderboard but is not a default.
  n_envs: 32
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 2048
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  # gSDE: exploration noise held for 32 steps (64 ms); independent noise per 2 ms step
  # averages out in the wheels and the car (a first traction run without it learned to hold
  # the line but not to accelerate: docs/results.md).
  use_sde: true
  sde_sample_freq: 32
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
