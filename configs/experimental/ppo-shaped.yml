# PPO on MinimumTime-v0 with the potential-based reward (`reward_shaping: oracle`): the oracle's time to go and
# the speed error that full braking from the state would leave, charged when the car crosses the braking-limit
# curve rather than at the line. Measured below the env's reference controller (bang_bang_estimated: success
# 0.906 against this PPO's 0.172 in 7 minutes, 0.047 without the shaping; docs/results.md, "Learned agents: what
# was tried"), hence not a default:
#   python train.py --env chassis/MinimumTime-v0 -c configs/experimental/ppo-shaped.yml

chassis/MinimumTime-v0:
  env_kwargs: {reward_shaping: oracle}
  # Episodes last 1,000–3,000 steps at 500 Hz and the reward is −dt per step plus a terminal
  # speed penalty, so the discount must reach across the whole maneuver: γ = 0.999
  # (horizon ≈ 1,000 steps = 2 s). n_timesteps is the short default budget; docs/results.md
  # records the longer runs (-n 10000000, about 10 minutes).
  n_envs: 64
  n_timesteps: !!float 2e6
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
  # Exploration: at 500 Hz independent Gaussian noise per step averages out in the car's
  # speed, so the agent never tries "brake for half a second". gSDE (state-dependent,
  # resampled every 64 steps = 0.128 s) explores on the maneuver's time scale; without it a
  # first run learned full throttle only (docs/results.md).
  use_sde: true
  sde_sample_freq: 64
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
