# PPO for PreviewSuspension-v0's damping_force action mode as a feedback controller: the block of
# configs/ppo-damping-force.yml (the damper force command, the sensing features' body velocity, the reward
# relative to the passive twin) with the LiDAR's preview scan and the bump detector's flag and time to bump hidden
# (`hidden_observations`: they reach the agent as 0, in training and wherever it is scored). Trained at `default`'s
# 8 km/h on roads without bumps, a policy learns what the scan means at that one speed and never sees a bump; on
# `test` (10–16 km/h, two bumps) that learned response presumably misleads it. Without them (seed 0, 64 episodes):
# 0.104 on `default` as with them, and 0.115 on `test` against 0.097 with them and `lq_preview`'s 0.102.
#   python train.py --env chassis/PreviewSuspension-v0 -c configs/ppo-damping-force-feedback.yml
# docs/results.md ("Runs of the eleventh round") records the runs.

chassis/PreviewSuspension-v0:
  n_envs: 64
  n_timesteps: !!float 7.2e6
  policy: MlpPolicy
  env_kwargs: {reward_relative_to_passive: true, action_mode: damping_force, sensing_features: true}
  hidden_observations: [bump_ahead, time_to_bump, scan]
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
