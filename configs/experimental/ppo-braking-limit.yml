# PPO on MinimumTime-v0 with what a control engineer would give the learner: the slip-ratio action
# (`action_mode: slip_target`, the env's SRC tracks λ* per axle), the prior map's braking-limit speed at the car in
# the observation (`braking_limit_feature: true`, the curve the bang-bang baselines switch on), decisions at 100 Hz
# (`policy_frequency: 100`: each slip command held for 10 ms, 5 physics steps) and the potential-based reward
# (`reward_shaping: oracle`), with the terminal speed error charged 3 s per m/s (`speed_weight: 3`): the metric
# fails a finish more than 0.3 m/s off Vf, and with the default 1 s per m/s the agent's failures were nearly all
# overspeeds; charged 3 s it brakes with a margin (more successes, on the held-out `test` set above all, at a cost
# in time). On the leaderboard (3 seeds, 10 minutes a run) 0.703 on `default` and 0.401 on `test`; without it 0.699
# and 0.184 at 100 Hz, 0.550 and 0.114 at 500 Hz (docs/results.md, "Runs of the fourth round" and the fifth): below
# the env's reference controller (bang_bang_estimated, 0.908 and 0.598), hence not a default:
#   python train.py --env chassis/MinimumTime-v0 -c configs/experimental/ppo-braking-limit.yml

chassis/MinimumTime-v0:
  env_kwargs:
    {reward_shaping: oracle, braking_limit_feature: true, action_mode: slip_target, policy_frequency: 100,
     speed_weight: 3.0}
  # As configs/experimental/ppo-shaped.yml but n_timesteps and the two time constants, kept in seconds at the
  # fifth of the decisions: γ = 0.995 (0.999 per 2 ms step: a horizon of about 2 s) and gSDE resampled every 13
  # decisions (0.13 s, the maneuver's time scale). At 500 Hz, slip_target_max 0.16 (a = ±1 at the tires' peak
  # slip) and less noise (log_std_init −2) learned less, the torque action at 100 Hz nothing: not kept.
  n_envs: 64
  n_timesteps: !!float 2e7
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.995
  gae_lambda: 0.98
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  use_sde: true
  sde_sample_freq: 13
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
