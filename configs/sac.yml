# SAC hyperparameters per env id, in the rl-baselines3-zoo format.
# SAC's cost is its gradient steps: one gradient step per env step runs at only ~100 steps/s
# on 2 CPU cores. These configs therefore collect from many batched envs and take few
# gradient steps per env step: with n_envs = 64, train_freq = 1 and gradient_steps = 4, SAC
# makes 4 gradient steps per 64 env steps (1 per 16); the searched blocks every 4 × 64 (PreviewSuspension-v0)
# and 8 × 64 (StickSlip-v0).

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
  # batch 256) 0.059 and 0.055 on the leaderboard. docs/results.md records the search (the fourteenth round).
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
  # It learns slowly in timesteps: with SAC's economy (4 gradient steps every 64 env steps) it was below pid at 120 s
  # (0.26-0.29 M timesteps, score -0.28 on the leaderboard) and at 4 M timesteps in 14 minutes 0.387 on `default` and
  # 0.271 on `test` (docs/results.md, the seventh round). The block is the best of the search `leaderboard.py tune
  # --env chassis/StickSlip-v0 --algo sac --trials 8 --timesteps 4000000 --time-budget 300` (2026-12-25, 23 min on 2
  # cores): score 0.413 on the 32 evaluation episodes from seed 500 (the others 0.268 ... -0.763), 2.74 M timesteps in
  # its 300 s (4 gradient steps every 8 x 64 env steps: half as many per timestep). Its model scored 0.392 on `default`
  # and 0.185 on `test`. n_timesteps is the suite's sac_14min budget.
  n_envs: 64
  n_timesteps: !!float 4e6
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
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-0.756)"
