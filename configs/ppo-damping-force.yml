# PPO for PreviewSuspension-v0's damping_force action mode (`-c configs/ppo-damping-force.yml`): the agent
# commands the damper force F* = a · damping_force_max, the env converts it on the observed deflection rate like
# the semi-active baselines (c* = F*/ṡ clipped to the valve's range, then the inverse valve map), and the
# sensing features give it the body velocity from the accelerometer's leaky integral. Skyhook is then a linear
# policy (F* = −c_sky·v_body), where in the current mode it is a quotient the network must learn to divide.
# The rest is configs/ppo.yml's block (the relative reward, GAE λ 0.99) with a smaller initial exploration:
# skyhook uses about ±16 % of the force range on `default`, so std e^-2 ≈ 0.14 (2 kN) instead of e^-1.
# 7.2 M timesteps: the periodic evaluations rise until 5–6 M (about 8 minutes two at a time on the idle 2-core
# development machine; the standard suite caps a run at 840 s).
# docs/results.md ("Learned agents: what was tried") records the runs.

chassis/PreviewSuspension-v0:
  n_envs: 64
  n_timesteps: !!float 7.2e6
  policy: MlpPolicy
  env_kwargs: {reward_relative_to_passive: true, action_mode: damping_force, sensing_features: true}
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.99
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-2.0)"
