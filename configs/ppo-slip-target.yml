# PPO for the longitudinal envs' slip_target action mode (`--env-kwargs "action_mode:'slip_target'"` or
# `-c configs/ppo-slip-target.yml`, whose blocks set it): the agent commands a slip ratio per driven axle and the
# env's inner SRC loop tracks it (README, "Action modes"). Same hyperparameters as configs/ppo.yml's Traction-v0
# block except the initial exploration: a = ±1 is λ* = ±0.4, so the torque block's std e^0.5 would spread the
# slip command over the whole range (λ* = 0 at the mean); e^-1 ≈ 0.37 explores ±0.15 around it.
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
