# PPO for the slip-ratio action modes (`-c configs/ppo-slip-target.yml`, whose blocks set them; README, "Action
# modes"): the agent commands slip ratios and the env's inner SRC loop tracks them.
# Traction-v0 (`action_mode: slip_target`, one slip ratio per driven axle): the hyperparameters of configs/ppo.yml's
# block except the initial exploration: a = ±1 is λ* = ±0.4, so the torque block's std e^0.5 would spread the slip
# command over the whole range (λ* = 0 at the mean); e^-1 ≈ 0.37 explores ±0.15 around it.
# docs/results.md ("Learned agents: what was tried") records the runs.

chassis/Traction-v0:
  n_envs: 64
  n_timesteps: !!float 1.2e6
  policy: MlpPolicy
  env_kwargs: {action_mode: slip_target}
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 128
  batch_size: 2048
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"

chassis/Cornering-v0:
  # `action_mode: slip_target_path_following`: a slip ratio per wheel, the env's path follower (the baselines'
  # steering law) steers. slip_target_max 0.2 puts the tire's peak slip λp0 = 0.16 at a = ±0.8 (at 0.16 the agent
  # saturates its commands at ±1 and is the `conventional` baseline); exploration std e^-2 ≈ 0.14 in a (±0.03 in
  # λ: at e^-1 the agent learned to use the 0.2 m path band and ran past it on unseen corners); the path band in
  # the reward (`off_path_penalty: 1`, the metric's cliff: without it the agent traded a tighter line for less
  # traction or ran wide). The rest as the residual block (configs/ppo-residual.yml): 500 Hz control, sections
  # of 300–600 steps, dense per-step rewards, γ = 0.99, gSDE held for 32 steps (64 ms); periodic evaluations peak
  # by 1–2 M timesteps. docs/results.md ("Runs of the sixth round") records the runs.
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
