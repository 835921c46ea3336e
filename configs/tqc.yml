# TQC (sb3-contrib, `--algo tqc`): SAC with a distributional critic whose top quantiles are dropped, which
# curbs the value overestimation SAC showed here. No `default:` entry: an env without a block is refused.

chassis/Traction-v0:
  # configs/experimental/sac.yml's block (SAC fell below full_throttle at the leaderboard's budget) with TQC's
  # critic (5 critics × 25 quantiles, 2 dropped per critic: sb3-contrib's defaults). Measured in 7 minutes,
  # one seed (docs/results.md, "Learned agents: what was tried"): mean_accel 3.144 m/s² against full_throttle's
  # 2.951 and src's 3.197 on `default`; below full_throttle on `test`. Off-policy learning costs ~0.5–1 k
  # steps/s on 2 CPU cores: n_timesteps is about 7 minutes.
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
