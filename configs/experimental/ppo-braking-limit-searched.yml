# configs/experimental/ppo-braking-limit.yml's MinimumTime-v0 block with the hyperparameters of the best of an
# 8-sample search over it (docs/results.md, "Runs of the ninth round"):
#   python leaderboard.py tune --env chassis/MinimumTime-v0 -c configs/experimental/ppo-braking-limit.yml \
#       --trials 8 --timesteps 20000000 --time-budget 300 --eval-episodes 32
# whose samples' final models scored 0.661, 0.597, 0.565, 0.501, 0.456, 0.226, 0.022 and 0.000 on the 32
# evaluation episodes (seed 500…). Beside the kept block, both at 300 s side by side (seed 0, final models): 0.542
# (5.7 M decisions; success 0.88) against 0.510 (6.4 M; 0.72). On the standard leaderboard (3 seeds, 600 s) 0.693 on
# `default` and 0.336 on `test` against the kept block's 0.703 and 0.401: no better. Below the env's reference
# controller on its own training distribution, like the block it came from, hence experimental; the standard suite
# trains it beside it:
#   python train.py --env chassis/MinimumTime-v0 -c configs/experimental/ppo-braking-limit-searched.yml

chassis/MinimumTime-v0:
  env_kwargs:
    {reward_shaping: oracle, braking_limit_feature: true, action_mode: slip_target, policy_frequency: 100,
     speed_weight: 3.0}
  # The search changed the discount (0.99 against 0.995: a horizon of 1 s instead of 2 at 100 Hz), the batch
  # (1024 of the 64 × 512 collection against 4096 of 64 × 256), GAE λ (0.934), an entropy bonus (0.0098) and the
  # initial exploration (e^-1.1 against e^-1); gSDE resampled every 13 decisions as before.
  n_envs: 64
  n_timesteps: !!float 2e7
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 512
  batch_size: 1024
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.9337388308726696
  learning_rate: 0.0003177675308838387
  clip_range: 0.2
  ent_coef: 0.009841970056895894
  use_sde: true
  sde_sample_freq: 13
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.105)"
