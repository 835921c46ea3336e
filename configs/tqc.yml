# TQC (sb3-contrib, `--algo tqc`): SAC with a distributional critic whose top quantiles are dropped, which
# curbs the value overestimation SAC showed here. No `default:` entry: an env without a block is refused.

chassis/Traction-v0:
  # From the search `leaderboard.py tune --env chassis/Traction-v0 --algo tqc --trials 8 --timesteps 1200000
  # --time-budget 300` (2026-12-24, Optuna's TPE over configs/experimental/sac.yml's block with TQC's critic: 5
  # critics x 25 quantiles, 2 dropped per critic, sb3-contrib's defaults; 20 min on 2 cores): best sample's score
  # 0.623 on the 32 evaluation episodes from seed 500 (the others 0.518 ... -3.19), 1.2 M timesteps in 267 s. Its
  # model scored 0.547 on `default` and 0.074 on `test` (the earlier block, SAC's with 4 gradient steps every 64
  # env steps, on the leaderboard at 420 s: 0.361 and -0.329). 4 gradient steps every 4 x 64 env steps make it
  # four times cheaper per timestep; docs/results.md records the search.
  n_envs: 64
  n_timesteps: !!float 1.2e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  buffer_size: 300000
  learning_starts: 20000
  batch_size: 128
  train_freq: 4
  gradient_steps: 4
  gamma: 0.98
  tau: 0.005
  learning_rate: !!float 1.895e-3
  ent_coef: auto
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=0.544)"
