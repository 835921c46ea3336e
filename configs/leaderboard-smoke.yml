# A tiny suite that runs end to end in CI (a few minutes on 2 CPUs): two envs, PPO, two seeds,
# budgets far too small to learn anything. It checks the machinery, not the agents.
name: smoke
envs:
  chassis/Traction-v0:
    algos: [ppo]
    agents:
      ppo_smooth: {algo: ppo, env_kwargs: {action_rate_weight: 0.1}}
    seeds: [0, 1]
    timesteps: 2048
    n_envs: 8
    eval_freq: 1024
    checkpoint_freq: 1024
    env_kwargs: {duration: 0.5}
    baselines: [full_throttle, src]
    test_sets:
      default: {episodes: 8, seed: 1000, env_kwargs: {duration: 0.5}}
      test: {episodes: 8, seed: 2000, env_kwargs: {scenario: test, duration: 0.5}}
  chassis/StickSlip-v0:
    algos: []
    agents:  # a block through an explicit conf_file: the machinery is what is tested
      ppo_conf_file: {algo: ppo, conf_file: configs/ppo.yml}
    seeds: [0]
    timesteps: 2048
    n_envs: 8
    eval_freq: 100000   # none: a StickSlip evaluation (10 kHz physics) costs more than this training
    checkpoint_freq: 2048
    env_kwargs: {moves: 1}   # episodes of one move and its dwell: 1-4 s instead of 4-16
    baselines: [pid, adaptive]
    test_sets:
      default: {episodes: 4, seed: 1000, env_kwargs: {moves: 1}}
