# PPO for Cornering-v0's slip-ratio action mode with the env's path follower steering (README, "Action modes"),
# measured below the env's reference controller on its own training distribution: on the standard leaderboard
# (3 seeds, 2 M timesteps in about 2 minutes each) 0.946 on `default` against `conventional`'s 0.960 (and
# `lambda_method_dyc`'s 0.971), 0.893 on `test` (0.932, 0.988); docs/results.md, "Runs of the sixth round" and of the
# ninth (0.868 on `test` until agents were fed the inputs their training held constant at its value). Not a
# default; the standard suite trains it as Cornering-v0's non-residual agent:
#   python train.py --env chassis/Cornering-v0 -c configs/experimental/ppo-slip-target.yml
# And PPO for TireWorkload-v0's slip-ratio action mode without the operating point's inputs, measured below
# extremum_seeking on `default`: on the standard leaderboard (3 seeds, 600 s) 0.563 against 0.570, and 0.241 on `test`
# against 0.407, where the default PPO scores 0.042 (docs/results.md, "Runs of the tenth round"); the standard suite
# trains it beside the env's default PPO:
#   python train.py --env chassis/TireWorkload-v0 -c configs/experimental/ppo-slip-target.yml

chassis/Cornering-v0:
  # `action_mode: slip_target_path_following`: a slip ratio per wheel, the env's path follower (the baselines'
  # steering law) steers. slip_target_max 0.2 puts the tire's peak slip λp0 = 0.16 at a = ±0.8 (at 0.16 the agent
  # saturates its commands at ±1 and is the `conventional` baseline); exploration std e^-2 ≈ 0.14 in a (±0.03 in
  # λ: at e^-1 the agent learned to use the 0.2 m path band and ran past it on unseen corners); the path band in
  # the reward (`off_path_penalty: 1`, the metric's cliff; two seeds without it scored within the seeds' spread).
  # The rest as the residual block (configs/ppo-residual.yml): 500 Hz control, sections of 300–600 steps, dense
  # per-step rewards, γ = 0.99, gSDE held for 32 steps (64 ms); the best periodic evaluations come within 2 M
  # timesteps (4 M did no better); an 8-sample search found no better block.
  env_kwargs: {action_mode: slip_target_path_following, slip_target_max: 0.2, off_path_penalty: 1.0}
  n_envs: 32
  n_timesteps: !!float 2e6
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
  use_sde: true
  sde_sample_freq: 32
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"

chassis/TireWorkload-v0:
  # The searched block of configs/ppo.yml (the tire force observed) with `action_mode: slip_target`: the agent
  # commands the pair (λ*, α*) that the baselines' SRC and steering loop track, so what it must choose, the pair at
  # the friction limit along θ, does not depend on the speed or the load. `hidden_observations` keeps those inputs
  # (and the wheel speed) from it: `test` moves them up to 4–5 training standard deviations away. Measured, that
  # makes no difference: three seeds each, hidden 0.537 on `default` and 0.141 on `test`, shown 0.556 and 0.124
  # (docs/results.md, "Runs of the tenth round"); the slip-ratio action does (the torque PPO: 0.042 on `test`).
  # Kept as the leaderboard trained it.
  env_kwargs: {force_feature: true, action_mode: slip_target}
  hidden_observations: [speed, wheel_speed, normal_load]
  n_envs: 64
  n_timesteps: !!float 2.5e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.986
  learning_rate: !!float 2.29e-4
  clip_range: 0.1
  ent_coef: 5.1e-8
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=0.891)"
