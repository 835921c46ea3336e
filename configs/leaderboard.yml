# The project's standard leaderboard suite: all six envs, the default agent configs (configs/<algo>.yml, the
# action-mode blocks configs/ppo-slip-target.yml and configs/ppo-damping-force.yml, on PreviewSuspension-v0 also
# without the LiDAR's scan and the bump flag, configs/ppo-damping-force-feedback.yml, the residual agents'
# configs/ppo-residual.yml: StickSlip on `adaptive` and on `lugre_observer` ±5 %, Cornering on `lambda_method_dyc`
# ±10 % and, scored though 0.0005 below `conventional` on `default`, on `lambda_method`) and five experimental
# agents: on MinimumTime-v0, which has no default agent, the PPO with the slip-ratio action at 100 Hz, the prior
# map's braking-limit speed and the shaped reward (configs/experimental/ppo-braking-limit.yml), the same with the
# hyperparameters of a search over it (configs/experimental/ppo-braking-limit-searched.yml) and SAC with the same
# setup and a searched block, the env's best (configs/experimental/sac-slip-target.yml), and on
# Cornering-v0, whose defaults are residuals, the slip-ratio PPO with the env's path follower steering
# (configs/experimental/ppo-slip-target.yml), and on TireWorkload-v0 the slip-ratio PPO that is not shown the speed,
# wheel speed and load (the same file); 3 training seeds each, the in-distribution test set (`default`, seeds
# 1000+) and the held-out one (`test`, seeds 2000+).
# Budgets fit a 2-core machine: each run stops at `timesteps` or after `time_budget` seconds of training
# (periodic evaluations included), whichever comes first, two runs at a time with OMP_NUM_THREADS=1 each:
# 120 s for Cornering-v0's residuals, 300 s for its slip-ratio PPO (2 M timesteps in about 2 minutes); 300 s on
# StickSlip-v0's residuals; 420 s on Traction-v0 (its PPO and TQC runs stop at 1.2 M timesteps, in 3–7 and 4–5
# minutes; `tqc_10min` is the same TQC to 2.4 M, 8 minutes) and PreviewSuspension-v0's PPO and SAC;
# 840 s for PreviewSuspension-v0's two damping-force PPOs, whose periodic evaluations rise until 5–6 M timesteps,
# and for StickSlip-v0's SAC (4 M timesteps in 13–14 minutes; at 120 s it was below pid); 600 s on MinimumTime-v0
# (its PPO runs train 13–17 M of their 20 M timesteps in the 10 minutes, 14 minutes found no better checkpoint; its
# SAC 5.4–5.7 M), StickSlip-v0's PPO (the searched block: about 5 of its 10 M timesteps) and TireWorkload-v0's three
# (the searched PPO block: 2.5 M timesteps in about 10 minutes beside another run; the slip-ratio one as many at most;
# the SAC 2.0–2.1 M). The 63 runs and the scoring take about 4 hours there, by the machine's speed on the day (the
# last full run's 33 took 70 minutes, the 6 added on Cornering-v0 5 more, the 6 on StickSlip-v0 about 45,
# TireWorkload-v0's searched block about 15 more than its earlier one, MinimumTime-v0's searched one about 20,
# TireWorkload-v0's slip-ratio PPO about 20, PreviewSuspension-v0's feedback PPO about 25, Traction-v0's tqc_10min
# about 17, TireWorkload-v0's SAC about 21, MinimumTime-v0's SAC about 22).
# docs/leaderboard.md is this suite's report on that machine.
name: standard
envs:
  chassis/Traction-v0:
    algos: [ppo, tqc]
    agents:
      ppo_slip_target: {algo: ppo, env_kwargs: {action_mode: slip_target}, conf_file: configs/ppo-slip-target.yml}
      tqc_10min: {algo: tqc, timesteps: 2400000, time_budget: 600}
    seeds: [0, 1, 2]
    timesteps: 1200000
    time_budget: 420
    test_sets: &sets
      default: {episodes: 64, seed: 1000}
      test: {episodes: 64, seed: 2000, env_kwargs: {scenario: test}}
  chassis/MinimumTime-v0:
    algos: []
    agents:
      ppo_braking_limit: {algo: ppo, conf_file: configs/experimental/ppo-braking-limit.yml}
      ppo_braking_limit_searched: {algo: ppo, conf_file: configs/experimental/ppo-braking-limit-searched.yml}
      sac_braking_limit: {algo: sac, conf_file: configs/experimental/sac-slip-target.yml}
    eval_freq: 400000
    seeds: [0, 1, 2]
    timesteps: 20000000
    time_budget: 600
    test_sets: *sets
  chassis/TireWorkload-v0:
    algos: [ppo, sac]
    agents:
      ppo_slip_target_hidden: {algo: ppo, conf_file: configs/experimental/ppo-slip-target.yml}
    seeds: [0, 1, 2]
    timesteps: 2500000
    time_budget: 600
    test_sets: *sets
  chassis/StickSlip-v0:
    algos: ["residual:adaptive", "residual:lugre_observer"]
    agents:
      ppo_10min: {algo: ppo, timesteps: 10000000, time_budget: 600}
      sac_14min: {algo: sac, timesteps: 4000000, time_budget: 840}
    residual_scale: 0.05
    eval_freq: 200000
    seeds: [0, 1, 2]
    timesteps: 2000000
    time_budget: 300
    test_sets: *sets
  chassis/PreviewSuspension-v0:
    algos: [ppo, sac]
    agents:
      ppo_damping_force: {algo: ppo, conf_file: configs/ppo-damping-force.yml, timesteps: 7200000, time_budget: 840}
      ppo_damping_force_feedback:
        {algo: ppo, conf_file: configs/ppo-damping-force-feedback.yml, timesteps: 7200000, time_budget: 840}
    eval_freq: 400000
    seeds: [0, 1, 2]
    timesteps: 3600000
    time_budget: 420
    test_sets: *sets
  chassis/Cornering-v0:
    algos: ["residual:lambda_method", "residual:lambda_method_dyc"]
    agents:
      ppo_slip_target_path:
        {algo: ppo, conf_file: configs/experimental/ppo-slip-target.yml, timesteps: 2000000, time_budget: 300}
    seeds: [0, 1, 2]
    timesteps: 1000000
    time_budget: 120
    test_sets: *sets
