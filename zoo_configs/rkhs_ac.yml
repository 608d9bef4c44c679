# RKHSActorCritic for rl-baselines3-zoo: the default trust-region learner, tuned per task.
#   python -m sb3_rkhs.zoo train --algo rkhs_ac --env Pendulum-v1 -tb runs/
#
# Keys other than n_timesteps, n_envs, env_kwargs, normalize, env_wrapper and callback go to the
# RKHSActorCritic constructor (see its docstring and docs/rkhs_ac.md). policy_kwargs (what the
# policy is: kernel, bandwidth, B, linear, the initial sigma_init) is a Python expression that the
# zoo evaluates, e.g. "dict(sigma_init=2.0)". An entry that sets nothing but n_timesteps and the
# policy runs the constructor's defaults. -optimize samples gamma, gae_lambda, n_steps, n_epochs,
# step_kl, target_kl, sigma_init, sigma_lr, bandwidth_scale and max_centres (sb3_rkhs/hyperparams.py).
# n_timesteps is the budget the entry was measured at. The paper's Algorithm 1 entries (whole
# episodes, the compatible critic, the importance-sampled line search) are zoo_configs/paper/.
#
# Each entry's "measured:" block is written by
#   python -m sb3_rkhs.experiments comments --results <a results folder> --set zoo --write
# from the runs of benchmarks/suite_targets.py (deterministic evaluation on 20 episodes, 1000 on
# rkhs/MountainCar-v0, the same episodes for every run).

# The constructor's defaults, measured with them (defaults table of benchmarks/suite_targets.py,
# docs/results.md): 16.4, 16.8, 16.6, 16.9, 16.9, 16.9, 16.3, 16.2, 16.5, 16.9 at 10k steps on
# seeds 0-9 (IQM 16.7, 98% of the optimum 16.96).
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'

# The paper's setting: with batches of env steps and GAE the finite 100-step horizon and the noisy
# returns (one episode's return has a standard deviation near 13) kept the trust-region learner
# at 1-17 (of an optimum of 20.71) at 100k steps over the settings tried: batches of 400-2000
# steps, gamma 0.97-1, lambda 0.95-1, sigma_init 1-2 with learned, scheduled or fixed sigma,
# with and without the linear part, step KL 0.005-0.02. An Optuna search of the trust-region space
# (-optimize, 24 TPE trials of 100k steps, 12 pruned, 200 evaluation episodes each: gamma
# 0.93-0.997, lambda 0.8-1, batches of 128-2048 steps, 5-20 epochs, step KL 0.001-0.014, trust
# region 0.005-0.08, sigma_init 0.2-2, sigma_lr 0.02-0.96, bandwidth scale 0.26-3.8, 100-800
# centres; bootstrap_truncated false) found at best 16.3. Whole episodes of 20, the
# importance-sampled line search, and sigma decayed per iteration learn it. Its options were then
# chosen on seeds 0-5 (median of the six final returns on 1000 episodes): an ESS floor of 0.45 and 50
# centres 18.3 (17.4, 16.0, 17.5 on seeds 3-5); sigma decay 0.98: 17.2; 10 episodes per batch:
# 15.7-16.4; 30 episodes, decay 0.985: 15.8; sigma_init 3: 18.6; 100 centres: 18.4; 100 centres
# with an ESS floor of 0.3: 18.7 (18.9, 19.5, 19.0, 18.5, 18.2, 16.9), the entry of
# zoo_configs/rkhs2.yml (measured there on seeds 0-9); the same with sigma_init 3: 18.6, one seed at 6.9.
rkhs/MountainCar-v0:
  # the tuned entry of this task is the paper's learner's (zoo_configs/rkhs2.yml); this one sets the budget
  n_timesteps: 100000
  policy: 'RKHSPolicy'

# Chosen at 30k steps (20 deterministic evaluation episodes; target 95% of the DP optimum, 350.4).
# gamma 0.97 alone (the entry before): 5 of 10 seeds, its slow seeds still climbing at 30k. One
# change at a time on seeds 0-9: step KL 0.01: 4 of 10; 20 epochs: 4; sigma_lr 0.4: 3; batches of
# 400 steps: 5, of 500: 7; gamma 0.98: 6; step KL 0.01 with trust region 0.04: 6; sigma_init 0.5:
# 0 of 4; batches of 500 with gamma 0.98: 8 of 10 but 5 of 10 on seeds 10-19. An Optuna search
# (-optimize, 30 TPE trials of 30k steps on seed 4, 8 pruned; the trust-region space) put its best
# trials at batches of 512 steps and bandwidth scales 0.53-0.76; this entry takes those two from
# them: 18 of 20 seeds (0-19) at the target, IQM 361.0 [358.1, 362.8], worst 236.0 (seed 3), with
# the constructor's defaults before the running advantage scale and the two-batch value fit; with
# the current ones, the block below.
# rkhs/PendulumSwingup-v0 measured (benchmarks/results/suite10/zoo/pendulum_30k/pendulum/rkhs_ac):
# seeds 0-9; 30k env steps, deterministic evaluation on 20 episodes every 3k steps: final returns
# 363.03, 366.75, 359.23, 363.34, 362.88, 361.59, 365.40, 359.80, 332.91, 362.50 (mean 359.74,
# median 362.69 = 98% of the DP optimum 368.8; discounted 68.05). Median curve: 116.1 at 3k, 288.8
# at 9k, 361.8 at 15k, 361.9 at 18k, 362.3 at 24k, 362.7 at 30k.
rkhs/PendulumSwingup-v0:
  n_timesteps: 30000
  policy: 'RKHSPolicy'
  gamma: 0.97
  n_steps: 512
  policy_kwargs: "dict(bandwidth_scale=0.55)"

# rkhs/Quadcopter-v0 measured (benchmarks/results/suite10/zoo/quadcopter_30k/quadcopter/rkhs_ac):
# seeds 0-9; 30k env steps, deterministic evaluation on 20 episodes every 3k steps: final returns
# 37.93, 39.12, 39.01, 38.79, 39.09, 38.71, 38.15, 38.96, 37.34, 38.84 (mean 38.59, median 38.82;
# discounted 29.04). Median curve: 12.1 at 3k, 27.9 at 9k, 32.7 at 15k, 35.3 at 18k, 37.9 at 24k,
# 38.8 at 30k.
rkhs/Quadcopter-v0:
  n_timesteps: 30000
  policy: 'RKHSPolicy'

# Searched at 20k steps on seeds 0-2: gamma 0.9 and 0.95, batches of 500 and 1000 steps, step KL
# 0.005-0.02, trust region 0.02 and 0.05 (24 settings). Batches of whole episodes (1000 steps, 5
# episodes) were better than batches that cut them (with gamma 0.9: -139 median against -215
# for 500 steps and -283 for 1024), the cut segments bootstrapped by a value function still poor
# at this budget; gamma 0.95 with step KL 0.01 was the most even (-133, -132, -124).
# Pendulum-v1 measured (benchmarks/results/suite10/zoo/Pendulum-v1_20k/Pendulum-v1/rkhs_ac): seeds
# 0-9; 20k env steps, deterministic evaluation on 20 episodes every 2k steps: final returns -124.93,
# -131.33, -124.75, -125.40, -226.24, -122.47, -137.01, -161.03, -160.09, -132.95 (mean -144.62,
# median -132.14; discounted -109.12). Median curve: -1019.3 at 2k, -567.6 at 6k, -134.5 at 10k,
# -133.7 at 12k, -132.6 at 16k, -132.1 at 20k.
Pendulum-v1:
  n_timesteps: 20000
  policy: 'RKHSPolicy'
  gamma: 0.95
  n_steps: 1000
  step_kl: 0.01

# A broad start (sigma_init 2 action half-ranges) and a slow natural step on log sigma
# (sigma_lr 0.05): a seed that has not found the goal sees only the action cost, whose gradient
# narrows sigma, and with the default sigma_lr 0.2 it narrowed before 3 of 10 seeds found it (the
# entry without sigma_lr: 94.2, 93.3, 93.7, 94.0, 8.7, 89.8, 93.6, -0.2, 91.1, -0.4 on seeds 0-9,
# 6 of 10 at 90; sigma_lr 0.05 with sigma_init 1: 7 of 10).
# MountainCarContinuous-v0 measured
# (benchmarks/results/suite10/zoo/MountainCarContinuous-v0_20k/MountainCarContinuous-v0/rkhs_ac):
# seeds 0-9; 20k env steps, deterministic evaluation on 20 episodes every 2k steps: final returns
# 91.95, 93.35, 91.47, -8.42, 92.57, 93.93, 93.79, -0.08, 93.53, 91.10 (mean 73.32, median 92.26;
# discounted 39.22). Median curve: -27.9 at 2k, -2.9 at 6k, 88.1 at 10k, 89.8 at 12k, 91.1 at 16k,
# 92.3 at 20k.
MountainCarContinuous-v0:
  n_timesteps: 20000
  policy: 'RKHSPolicy'
  policy_kwargs: "dict(sigma_init=2.0)"
  sigma_lr: 0.05

# InvertedDoublePendulum-v5 measured
# (benchmarks/results/suite10/zoo/InvertedDoublePendulum-v5_100k/InvertedDoublePendulum-v5/rkhs_ac):
# seeds 0-9; 100k env steps, deterministic evaluation on 20 episodes every 10k steps: final returns
# 9357.03, 8911.84, 7045.89, 7507.37, 7504.72, 8481.75, 8917.68, 8921.21, 8450.23, 8912.50 (mean
# 8401.02, median 8696.79; discounted 895.55). Median curve: 190.7 at 10k, 764.8 at 30k, 9328.7 at
# 51k, 8735.4 at 61k, 8916.9 at 81k, 8696.8 at 100k.
InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'

# The constructor's defaults, measured with them (defaults table of benchmarks/suite_targets.py,
# docs/results.md): 104.1, 78.7, 103.6, 49.1, 77.5, 41.9, 48.5, 69.2, 41.5, 48.0 at 100k steps on
# seeds 0-9 (IQM 61.8). rl_zoo3's gamma for Swimmer did not help (an earlier version, seeds 0-2):
# gamma 0.999 gave 39.5, 25.4, 37.9 and 0.9999 gave 85.9, 29.2, 35.9.
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'

# The constructor's defaults, measured with them (defaults table of benchmarks/suite_targets.py,
# docs/results.md): -6.0, -6.4, -6.6, -5.9, -6.2, -6.8, -6.2, -6.5, -6.0, -6.4 at 100k steps on
# seeds 0-9 (IQM -6.3).
Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'

# The constructor's defaults before the running advantage scale and the two-batch value fit (gamma
# 0.99) left most seeds lunging once and falling at 100k steps (IQM 569.4 over seeds 0-9; PPO's
# defaults 1327.6; the current defaults: 1386.0): a fall 100 steps ahead weighs little against
# the forward reward now. gamma 0.995 alone was chosen on seeds 7-9 (against batches of 2048
# steps, 800 centres, trust region 0.04): IQM 1743.3 over seeds 0-9 (below). An Optuna search (-optimize, 30
# TPE trials of 100k steps on seed 4, 11 pruned; gamma 0.912-0.998, lambda 0.8-1, batches of
# 128-2048 steps, 5-20 epochs, step KL 0.001-0.019, trust region 0.005-0.061, sigma_init 0.1-2,
# sigma_lr 0.02-0.51, bandwidth scale 0.28-4, 100-800 centres) put each of its trials above 1000
# at gamma 0.995-0.998 with batches of 2048 steps and 20 epochs; its best (2980 on its seed:
# gamma 0.998, step KL 0.019, trust region 0.026, sigma_lr 0.048, sigma_init 1.4, bandwidth scale
# 1.8, 200 centres) scored 648.8, 2208.9, 542.0, 449.8 on seeds 0-3, below gamma 0.995 alone on
# the same seeds, and was dropped.
# The entry keeps the advantage scale and the value function it was chosen with: on the current
# defaults (the running scale, 1000 value centres, ridge 1e-4, two batches) gamma 0.995 alone gives
# 225.2, 2642.9, 711.9, 1768.4, 1020.7, 472.1, 2952.2, 269.2, 661.1, 1934.5 on seeds 0-9 (IQM 1094.8;
# benchmarks/results/hopper_defaults/gamma_0.995), below the constructor's defaults (IQM 1386.0).
# Hopper-v5 measured (benchmarks/results/hopper_search/gamma_0.995/Hopper-v5/rkhs_ac): seeds 0-9;
# 100k env steps, deterministic evaluation on 10 episodes every 10k steps: final returns 1032.26,
# 1414.69, 2177.19, 2166.62, 1600.89, 1407.95, 1219.07, 2677.67, 2257.66, 1692.59 (mean 1764.66,
# median 1646.74; discounted 205.45). Median curve: 221.5 at 10k, 354.3 at 30k, 942.1 at 51k, 926.0
# at 61k, 1426.4 at 81k, 1646.7 at 100k.
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
