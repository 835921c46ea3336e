# The project's standard leaderboard suite: all six envs, PPO and SAC, the residual agents the docs
# use (StickSlip on `adaptive` and on `lugre_observer` ±5 %, Cornering on `lambda_method` ±10 %), PPO in
# Traction-v0's slip_target action mode, 3 training seeds each,
# the in-distribution test set (`default`, seeds 1000+) and the held-out one (`test`, seeds 2000+).
# Budgets fit a 2-core machine: each run stops at its config's n_timesteps or after 120 s of
# training (periodic evaluations included), whichever comes first, two runs at a time with
# OMP_NUM_THREADS=1 each; the 48 runs and the scoring take about an hour and a quarter there. These budgets are
# far below what the agents need on the harder envs: the suite measures the machinery and today's
# configs, not what learning can do. docs/leaderboard.md is this suite's report on that machine.
name: standard
envs:
  chassis/Traction-v0:
    algos: [ppo]
    agents:
      ppo_slip_target: {algo: ppo, env_kwargs: {action_mode: slip_target}, conf_file: configs/ppo-slip-target.yml}
    seeds: [0, 1, 2]
    timesteps: 1200000
    time_budget: 120
    test_sets: &sets
      default: {episodes: 64, seed: 1000}
      test: {episodes: 64, seed: 2000, env_kwargs: {scenario: test}}
  chassis/MinimumTime-v0:
    algos: []
    agents:
      ppo_experimental: {algo: ppo, conf_file: configs/experimental/ppo.yml}
    eval_freq: 200000
    seeds: [0, 1, 2]
    timesteps: 2000000
    time_budget: 120
    test_sets: *sets
  chassis/TireWorkload-v0:
    algos: [ppo]
    seeds: [0, 1, 2]
    timesteps: 2000000
    time_budget: 120
    test_sets: *sets
  chassis/StickSlip-v0:
    algos: ["residual:adaptive", "residual:lugre_observer"]
    residual_scale: 0.05
    eval_freq: 200000
    seeds: [0, 1, 2]
    timesteps: 2000000
    time_budget: 120
    test_sets: *sets
  chassis/PreviewSuspension-v0:
    algos: [ppo, sac]
    eval_freq: 200000
    seeds: [0, 1, 2]
    timesteps: 3000000
    time_budget: 120
    test_sets: *sets
  chassis/Cornering-v0:
    algos: ["residual:lambda_method"]
    seeds: [0, 1, 2]
    timesteps: 1000000
    time_budget: 120
    test_sets: *sets
