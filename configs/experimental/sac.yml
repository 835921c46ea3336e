# SAC blocks measured worse than the env's reference controller on its own training distribution
# (the standard leaderboard, 3 seeds at 120 s, `default` set; docs/results.md, "Configs that are not defaults"):
#   chassis/Traction-v0: score -0.44 (below full_throttle)
#   chassis/MinimumTime-v0: fails the maneuver (score 0.008 against bang_bang_estimated's 0.908)
#   chassis/Cornering-v0: fails the section (score -0.001 against conventional's 0.960)
# They are not defaults: train.py uses them only when asked, e.g.
#   python train.py --algo sac --env chassis/Traction-v0 -c configs/experimental/sac.yml
# and configs/<algo>.yml has no entry for these envs (train.py then refuses and points here).

chassis/Traction-v0:
  n_envs: 64
  n_timesteps: !!float 4e5
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 300000
  learning_starts: 10000
  batch_size: 256
  train_freq: 1
  gradient_steps: 4
  gamma: 0.99
  tau: 0.005
  learning_rate: !!float 3e-4
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[64, 64])"

chassis/MinimumTime-v0:
  # Same gradient-step economy as Traction (4 gradient steps per 64 env steps); γ = 0.999
  # because the maneuver's terminal penalty comes 1,000–3,000 steps after the start.
  n_envs: 64
  n_timesteps: !!float 1e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 256
  train_freq: 1
  gradient_steps: 4
  gamma: 0.999
  tau: 0.005
  learning_rate: !!float 3e-4
  ent_coef: auto
  # gSDE for exploration on the maneuver's time scale, as for PPO (see configs/ppo.yml).
  use_sde: true
  sde_sample_freq: 64
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"

chassis/Cornering-v0:
  # Same gradient-step economy as the other envs (4 gradient steps per 32 env steps): SAC
  # with one gradient step per env step learns at ~100 steps/s on 2 cores. Train one agent
  # per scenario (--env-kwargs scenario:'traction' or 'braking').
  n_envs: 32
  n_timesteps: !!float 5e5
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  train_freq: 1
  gradient_steps: 4
  gamma: 0.99
  tau: 0.005
  learning_rate: !!float 3e-4
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[128, 128])"
