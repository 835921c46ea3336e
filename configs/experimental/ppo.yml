# PPO blocks measured worse than the env's reference controller on its own training distribution
# (the standard leaderboard, 3 seeds at 120 s, `default` set; docs/results.md, "Configs that are not defaults"):
#   chassis/MinimumTime-v0: fails the maneuver (score 0.017 against bang_bang_estimated's 0.908)
#   chassis/Cornering-v0: leaves the path (score 0.016 against conventional's 0.960)
# They are not defaults: train.py uses them only when asked, e.g.
#   python train.py --algo ppo --env chassis/MinimumTime-v0 -c configs/experimental/ppo.yml
# and configs/<algo>.yml has no entry for these envs (train.py then refuses and points here).

chassis/MinimumTime-v0:
  # Episodes last 1,000–3,000 steps at 500 Hz and the reward is −dt per step plus a terminal
  # speed penalty, so the discount must reach across the whole maneuver: γ = 0.999
  # (horizon ≈ 1,000 steps = 2 s). n_timesteps is the short default budget; docs/results.md
  # records the longer runs (-n 10000000, about 10 minutes).
  n_envs: 64
  n_timesteps: !!float 2e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  # Exploration: at 500 Hz independent Gaussian noise per step averages out in the car's
  # speed, so the agent never tries "brake for half a second". gSDE (state-dependent,
  # resampled every 64 steps = 0.128 s) explores on the maneuver's time scale; without it a
  # first run learned full throttle only (docs/results.md).
  use_sde: true
  sde_sample_freq: 64
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"

chassis/Cornering-v0:
  # 500 Hz control (slip control needs it), sections of 0.6–1.2 s (300–600 steps). Dense
  # per-step rewards (speed gained or lost, distance, lateral error): γ = 0.99 (horizon ≈
  # 100 steps = 0.2 s, the slip and yaw dynamics' time scale). Train one agent per scenario:
  # --env-kwargs scenario:'traction' (or 'braking'). docs/results.md records the 11-minute runs.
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
