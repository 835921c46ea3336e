# SAC with the action abstractions of the envs' best experimental PPOs, for the two envs whose SAC on the raw
# torques fails (configs/experimental/sac.yml): on MinimumTime-v0 the braking-limit setup of
# configs/experimental/ppo-braking-limit.yml, on Cornering-v0 the slip ratio per wheel with the env's path follower
# steering, as configs/experimental/ppo-slip-target.yml; each block the best of a search (docs/results.md, "Runs of
# the fifteenth round"). On the leaderboard (3 seeds): MinimumTime-v0's 0.740 on `default` and 0.446 on `test` at
# 600 s, the env's best learned agent (the braking-limit PPO 0.703 and 0.401), in the standard suite as
# `sac_braking_limit`; Cornering-v0's 0.922 and 0.859 at 300 s, below the slip-ratio PPO (0.946 and 0.893), not in
# the suite. Both are below their env's reference controller (bang_bang_estimated 0.908, conventional 0.960), hence
# not defaults:
#   python train.py --algo sac --env chassis/MinimumTime-v0 -c configs/experimental/sac-slip-target.yml

chassis/MinimumTime-v0:
  # The block of the search `leaderboard.py tune --env chassis/MinimumTime-v0 --algo sac -c
  # configs/experimental/sac-slip-target.yml --trials 8 --timesteps 20000000 --time-budget 300 --startup-trials 4`
  # (2026-12-25, 22 min on 2 cores; 4 random samples, then 4 of Optuna's TPE): best sample's score 0.728 on the 32
  # evaluation episodes from seed 500, the other seven 0.151 ... 0.000; 2.3 M timesteps in its 300 s (4 gradient
  # steps every 8 x 64 decisions). Over the hand-set block it started from (γ 0.995, lr 3e-4, [64, 64], gradient
  # steps every 64 decisions): γ 0.98, lr 9.5e-4, [128, 128], std e^-0.76, train_freq 8.
  env_kwargs:
    {reward_shaping: oracle, braking_limit_feature: true, action_mode: slip_target, policy_frequency: 100,
     speed_weight: 3.0}
  n_envs: 64
  n_timesteps: !!float 2e7
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 256
  train_freq: 8
  gradient_steps: 4
  gamma: 0.98
  tau: 0.005
  learning_rate: !!float 9.54e-4
  ent_coef: auto
  use_sde: true
  sde_sample_freq: 13
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-0.756)"

chassis/Cornering-v0:
  # The block of the search `leaderboard.py tune --env chassis/Cornering-v0 --algo sac -c
  # configs/experimental/sac-slip-target.yml --trials 8 --timesteps 2000000 --time-budget 300 --eval-episodes 64
  # --startup-trials 4` (2026-12-25, 21 min on 2 cores): best sample's score 0.970 on the 64 evaluation corners from
  # seed 500 (the slip-ratio PPO's block 0.958-0.960 there), the other seven 0.939 ... 0.016; 1.37 M timesteps in
  # its 300 s. The same point as MinimumTime-v0's best above (the search's second random sample): γ 0.98, lr 9.5e-4,
  # [128, 128], std e^-0.76, 4 gradient steps every 8 x 32 env steps, learning from 20,000 steps.
  env_kwargs: {action_mode: slip_target_path_following, slip_target_max: 0.2, off_path_penalty: 1.0}
  n_envs: 32
  n_timesteps: !!float 2e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 256
  train_freq: 8
  gradient_steps: 4
  gamma: 0.98
  tau: 0.005
  learning_rate: !!float 9.54e-4
  ent_coef: auto
  use_sde: true
  sde_sample_freq: 32
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-0.756)"
