# PPO on MinimumTime-v0 with what a control engineer would give the learner: the slip-ratio action
# (`action_mode: slip_target`, the env's SRC tracks λ* per axle), the prior map's braking-limit speed at the car in
# the observation (`braking_limit_feature: true`, the curve the bang-bang baselines switch on) and the
# potential-based reward (`reward_shaping: oracle`). Seeds 0 and 1 in 7 and 10 minutes: limit ratio 0.519 and
# 0.480 on 32 episodes from seed 1000 (the feature in the torque action: 0.373 and 0.426), against ppo-shaped.yml's
# 0.136 in 7 minutes on 64 (docs/results.md, "Runs of the fourth round"); on the leaderboard (3 seeds, 10 minutes)
# 0.550 against bang_bang_estimated's 0.908, the env's reference controller, hence not a default:
#   python train.py --env chassis/MinimumTime-v0 -c configs/experimental/ppo-braking-limit.yml

chassis/MinimumTime-v0:
  env_kwargs: {reward_shaping: oracle, braking_limit_feature: true, action_mode: slip_target}
  # The rest as configs/experimental/ppo-shaped.yml but n_timesteps (γ = 0.999 over 1,000–3,000 steps at 500 Hz;
  # gSDE resampled every 64 steps explores on the maneuver's time scale). With slip_target_max 0.16 (a = ±1 at the
  # tires' peak slip, so that the bang-bang plan is a saturated action) two seeds learned less and their returns
  # fell after 2 minutes, and less noise (log_std_init −2) learned less too: the default 0.4 and −1 are kept.
  n_envs: 64
  n_timesteps: !!float 2e7
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.999
  gae_lambda: 0.98
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: true
  sde_sample_freq: 64
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
