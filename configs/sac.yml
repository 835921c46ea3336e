# SAC hyperparameters per env id, in the rl-baselines3-zoo format.
# SAC's cost is its gradient steps: one gradient step per env step runs at only ~100 steps/s
# on 2 CPU cores. These configs therefore collect from many batched envs and take few
# gradient steps per env step: with n_envs = 64, train_freq = 1 and gradient_steps = 4, SAC
# makes 4 gradient steps per 64 env steps (1 per 16); the searched blocks of PreviewSuspension-v0 and
# TireWorkload-v0 every 4 × 64.

chassis/PreviewSuspension-v0:
  # The reward relative to the passive twin, scaled per road (reward_relative_to_passive): the raw
  # squared accelerations differ 86x between pave and pebble and the part a damper changes is 1/16
  # of the raw reward's spread; with the raw reward SAC converged to a soft constant damping, 9.6 %
  # worse than passive. A firmer valve costs at once and pays 0.15-0.6 s later through the body
  # velocity the agent does not observe: n-step returns (n_steps 16) carry that credit, which
  # one-step TD did not. docs/results.md ("Why SAC did not learn") has the diagnosis and the runs.
  # The rest from the search `leaderboard.py tune --env chassis/PreviewSuspension-v0 --algo sac --trials 8
  # --timesteps 3600000 --time-budget 300` (2026-12-25, 21 min on 2 cores): best sample's score 0.077 on the 32
  # evaluation episodes from seed 500 (the others 0.074 ... 0.011), 1.96 M timesteps in its 300 s. Its model scored
  # 0.080 on `default` and 0.101 on `test`; the earlier block (4 gradient steps every 64 env steps, lr 3e-4, γ 0.99,
  # batch 256) 0.059 and 0.055 on the leaderboard, this block 0.072 / 0.065 and, on a faster day, 0.089 / 0.054
  # (3 seeds, 420 s). docs/results.md records the search (the fourteenth round).
  n_envs: 64
  n_timesteps: !!float 3.6e6
  policy: MlpPolicy
  env_kwargs: {reward_relative_to_passive: true}
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 128
  train_freq: 4
  gradient_steps: 4
  gamma: 0.98
  n_steps: 16
  tau: 0.005
  learning_rate: !!float 1.895e-3
  ent_coef: auto_0.01
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=0.544)"

chassis/StickSlip-v0:
  # Same gradient-step economy as the other envs (4 gradient steps per 64 env steps). It learns slowly in
  # timesteps: at 120 s (0.26-0.29 M timesteps) it was below pid (score -0.28 on the leaderboard); one seed at 600 s
  # (2.67 M timesteps) scored 0.297 on `default`, above `adaptive`, and 0.250 on `test`, above every baseline; on
  # the leaderboard at 4 M timesteps (3 seeds) 0.387 and 0.271 (docs/results.md, the seventh round). n_timesteps is
  # what 14 minutes train here. The best of an 8-sample search (the fourteenth round: 4 gradient steps every 8 x 64
  # env steps, gamma 0.98) trained the 4 M timesteps in 9 minutes but scored 0.381 and 0.261 there: not adopted.
  n_envs: 64
  n_timesteps: !!float 4e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 1000000
  learning_starts: 10000
  batch_size: 256
  train_freq: 1
  gradient_steps: 4
  gamma: 0.99
  tau: 0.005
  learning_rate: !!float 3e-4
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[64, 64])"

chassis/TireWorkload-v0:
  # The agent observes the tire force (force_feature, a hub load cell: what extremum_seeking climbs on). Without it
  # and with the hand-set block (1 gradient step per 16 env steps, [64, 64]) SAC scored -0.31 on the leaderboard,
  # below fixed_slip. The block is the best of the search `leaderboard.py tune --env chassis/TireWorkload-v0 --algo
  # sac -c <that block with force_feature> --trials 8 --timesteps 2500000 --time-budget 300` (2026-12-25, 19 min):
  # score 0.421 on the 32 evaluation episodes from seed 500 (the others 0.387 ... -20.3), 1.01 M timesteps in its
  # 300 s. Seeds 0 and 1 at 600 s (1.9 M timesteps) scored 0.556 / 0.543 on `default` (extremum_seeking 0.570) and
  # 0.001 / 0.153 on `test` (0.407; docs/results.md, the fourteenth round). One config for every tire model.
  n_envs: 64
  n_timesteps: !!float 2.5e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 1000000
  learning_starts: 20000
  batch_size: 256
  train_freq: 4
  gradient_steps: 4
  gamma: 0.95
  tau: 0.02
  learning_rate: !!float 2.29e-4
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=0.891)"
  env_kwargs: {force_feature: true}
