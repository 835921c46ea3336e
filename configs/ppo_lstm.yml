# RecurrentPPO (sb3-contrib, `--algo ppo_lstm`): an LSTM policy and critic for tasks whose state the observation
# does not hold. No `default:` entry: an env without a block here is refused.

chassis/PreviewSuspension-v0:
  # The agent sees accelerations, not the body velocity skyhook needs, nor the valve's lagged state: the LSTM
  # (64 units, a separate one for the critic) can integrate them. configs/ppo.yml's block otherwise. Measured
  # (docs/results.md, "Learned agents: what was tried"): +5.8 % body acceleration at 1.2 M timesteps, what the
  # feed-forward PPO reaches at 3.6 M, but each timestep costs about 3x the wall time on 2 CPU cores.
  n_envs: 64
  n_timesteps: !!float 1.2e6
  policy: MlpLstmPolicy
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
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-1.0, lstm_hidden_size=64, enable_critic_lstm=True)"
