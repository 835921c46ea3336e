# PPO hyperparameters per env id, in the rl-baselines3-zoo format. The same file works with rl_zoo3:
#   python -m rl_zoo3.train --algo ppo --env chassis/Traction-v0 --gym-packages envs -c configs/ppo.yml
# train.py runs the env as one native batched vector env (n_envs rows, no subprocesses).

chassis/Traction-v0:
  # From the search `leaderboard.py tune --env chassis/Traction-v0 --algo ppo --trials 12 --timesteps 1200000
  # --time-budget 120` (2026-12-23, Optuna's TPE, 10 min on 2 cores): best sample's score 0.606 on the 32
  # evaluation episodes from seed 500 (the others 0.596 … −4.96), reached at 0.42 M timesteps in its 120 s. Trained
  # to 1.2 M (358 s beside another run), seed 0: mean_accel 3.2174 m/s² on `default` (the previous block, a
  # [64, 64] net with batch 2048 and 5 epochs: 3.2037; `src` 3.1969, `src_oracle` 3.2247) and 2.2216 on `test`
  # (2.2124; `src` 2.2553). Its larger net and 10 epochs of 256-sample batches cost 5x the previous block's
  # wall time (about 6 minutes a run). docs/results.md records both.
  n_envs: 64
  n_timesteps: !!float 1.2e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.95            # horizon ≈ 20 steps = 40 ms at 500 Hz: the slip dynamics settle within it
  gae_lambda: 0.986
  learning_rate: !!float 2.29e-4
  clip_range: 0.1
  ent_coef: !!float 5.1e-8
  # A wide initial exploration (std e^0.89 ≈ 2.4 before clipping; the hand-tuned block's sweep found e^0.5 far
  # better than e^−1, docs/results.md).
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=0.891)"

chassis/TireWorkload-v0:
  # Dense per-step reward (the force along the wanted direction, at most 1), a regulation task whose slip
  # dynamics settle in ~20 ms. One config for every tire model: pick it with --env-kwargs tire_model:'brush'.
  # The agent observes the tire force (force_feature, a hub load cell: what extremum_seeking climbs on); without
  # it two seeds at 9-10 M timesteps of the earlier hand-tuned block scored 0.457 / 0.225 on `default`, -0.709 /
  # -1.097 on `test`, with it 0.411 / 0.485 and -0.360 / -0.517. The block is the best of a 10-sample search
  # (`leaderboard.py tune --env chassis/TireWorkload-v0 --trials 10 --timesteps 5000000 --time-budget 240
  # --eval-episodes 64`: 0.558 on the evaluation seeds 500…, the next 0.553, 0.528, 0.517): seeds 0 and 1 at 600 s
  # (2.8-2.9 M timesteps; best models at 1.15 and 1.9 M) scored 0.585 / 0.579 on `default` (above
  # extremum_seeking's 0.570 on 48 and 45 of 64 episodes) and 0.070 / 0.207 on `test` (docs/results.md).
  n_envs: 64
  n_timesteps: !!float 2.5e6
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.986
  learning_rate: !!float 2.29e-4
  clip_range: 0.1
  ent_coef: 5.1e-8
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=0.891)"
  env_kwargs: {force_feature: true}

chassis/StickSlip-v0:
  # 1 kHz control, episodes of 4 moves and dwells (5–16 s = 5,000–16,000 steps); the reward is a per-step log
  # error. runaway_error 0.01 ends an episode when the error passes 1 cm, charged every step it cuts off: trained
  # without it the agent ran the mass away at once (a runaway saturates the log error and leaves no gradient back).
  # The hyperparameters are the best of an 8-sample search over the earlier hand-set block (docs/results.md, the
  # twelfth round):
  #   python leaderboard.py tune --env chassis/StickSlip-v0 --trials 8 --timesteps 10000000 --time-budget 300
  # whose samples scored 0.464, 0.423, 0.338, 0.324, 0.065, 0.063, 0.062 and 0.061 on the 32 evaluation episodes
  # (seed 500…). Short rollouts (64 steps of 64 rows, two batches of 2048, 5 epochs: twice the gradient steps per
  # timestep of the earlier block's 256 steps and batches of 4096) on a [128, 128] net. With the periodic
  # evaluations it trains about 5 M of its 10 M timesteps in the suite's 600 s (the earlier block reached 10 M), and
  # seeds 0 and 1 scored 0.534 and 0.529 on `default`, 0.328 and 0.287 on `test` (the earlier block's 0.427 and
  # 0.537, 0.234 and 0.326), above lugre_observer and adaptive on both.
  env_kwargs: {runaway_error: 0.01}
  n_envs: 64
  n_timesteps: !!float 1e7
  policy: MlpPolicy
  normalize: "{'norm_obs': True, 'norm_reward': True}"
  n_steps: 64
  batch_size: 2048
  n_epochs: 5
  gamma: 0.99            # horizon ≈ 100 steps = 0.1 s, the closed loop's time scale
  gae_lambda: 0.9377983131657317
  learning_rate: 0.00047756638508070437
  clip_range: 0.2
  ent_coef: !!float 3.492450757022387e-06
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-1.331)"

chassis/PreviewSuspension-v0:
  # 50 Hz valve commands, 20 s episodes (1,000 steps) on a random surface at 8 km/h. The
  # preview reaches 2.3 s ahead and the body modes ring for ~1 s, so γ = 0.99 (horizon
  # ≈ 100 steps = 2 s). The reward relative to the passive twin (reward_relative_to_passive:
  # raw squared accelerations differ 86x between pave and pebble) and λ = 0.99: a firmer valve
  # costs at once and pays 0.15-0.6 s later, and GAE with λ 0.95 credited that net effect ≈ 0.
  # With the raw reward and λ 0.95 PPO learned a constant-like damping (+2.2 % in 12 minutes);
  # this block +5.7 % in 7 (docs/results.md, "Learned agents: what was tried").
  n_envs: 64
  n_timesteps: !!float 3e6
  policy: MlpPolicy
  env_kwargs: {reward_relative_to_passive: true}
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.99
  learning_rate: !!float 3e-4
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-1.0)"
