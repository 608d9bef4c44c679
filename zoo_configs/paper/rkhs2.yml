# RKHSActorCritic (compatible RKHS actor-critic, Lever & Stafford AISTATS 2015) for rl-baselines3-zoo:
#   python -m sb3_rkhs.zoo train --algo rkhs_ac --env rkhs/Toy-v0 -conf zoo_configs/paper/rkhs_ac.yml -tb runs/
#
# Keys other than n_timesteps, n_envs, env_kwargs, normalize, env_wrapper and callback go to the
# RKHSActorCritic constructor (see its docstring). policy_kwargs (what the policy is: kernel,
# bandwidth, B, the initial sigma_init) is a Python expression that the zoo evaluates, e.g.
# "dict(kernel='rbf', bandwidth='range', sigma_init=0.5)". The zoo converts only its own schedule
# keys (learning_rate, clip_range, ...); step_size and sigma_schedule take "lin_X" strings
# themselves (sigma_schedule needs sigma_mode: schedule), e.g.
#   sigma_mode: schedule
#   sigma_schedule: lin_0.5
# -optimize samples bandwidth_scale and sigma_init (in policy_kwargs, which then replaces the
# entry's), sigma_decay, n_episodes, max_centres, tolerance, step_size and min_ess_fraction
# (sb3_rkhs/hyperparams.py).
# Centre budgets and gamma are the paper's; the horizons are set by the envs' registration.

# Measured with `python benchmarks/zoo_targets.py --envs toy,mountaincar --seeds 5` (every env step
# counted; deterministic evaluation at 20 points per run, on 50 episodes, 1000 on MountainCar;
# optimum = fine-grid DP of benchmarks/optimum_dp.py).

# Toy, seeds 0-4, 10k steps: final returns 16.80, 16.84, 16.82, 16.87, 16.85 (mean 16.83, median
# 16.84 = 99.6% of 16.90), discounted 15.14; median steps to 95% of the optimum 3600 (target <= 10k: PASS).
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  gradient: vanilla
  sigma_mode: decay
  tolerance: 1.0e-4
  max_centres: 20
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  sigma_decay: 0.93
  policy_kwargs: "dict(sigma_init=0.5, bandwidth='range', linear=False)"

# MountainCar, seeds 0-4, 200k env steps, deterministic evaluation on 1000 episodes every 10k steps
# (python benchmarks/zoo_targets.py --envs mountaincar --seeds 5): final returns 18.41, 18.61, 19.15,
# 18.91, 19.16 (mean 18.85, median 18.91 = 91% of the DP optimum 20.71; discounted 8.32; the DP's greedy policy
# scores 20.35 on the same 1000 episodes); steps to 90% (18.64) per seed 90k, 80k, 40k, 200k, 130k
# (median 90k): target PASS; best per seed 18.9-19.4. About 45 s per run. Median curve: 6.9 at 20k,
# 12.8 at 30k, 16.4 at 50k, 18.1 at 70k, 18.7 at 90k, 19.2 at 110k, 19.1 at 160k, 18.9 at 200k. Earlier measurements on 50 evaluation episodes
# read 85% for the same config: one episode's return has a standard deviation of about 13, and the
# 50 episodes of seeds 10000-10049 are hard ones (the DP policy scores 18.9 on them). 4-seed probes
# (30 evaluation episodes, so only their ranking is meaningful): 10 episodes per iteration with an
# ESS floor of 0.3 gave curves that peaked then fell (17.6 -> 7.9); floors 0.6 / 0.8 were worse than
# 0.45; σ decay 0.98 or 0.97, bandwidth_scale 0.5 / 0.7 / 1.5 and 100 centres were no better.
rkhs/MountainCar-v0:
  n_timesteps: 200000
  policy: 'RKHSPolicy'
  gradient: vanilla
  sigma_mode: decay
  max_centres: 50
  gamma: 0.99
  n_episodes: 20    # 10 episodes per iteration gave noisy gradients and curves that peaked then fell
  step_size: 'importance'
  min_ess_fraction: 0.45  # the IS line search may not rely on fewer than 9 of the 20 episodes
  sigma_decay: 0.99
  tolerance: 0.0    # always use the whole budget of 50 centres
  bootstrap_truncated: false  # the 100-step horizon is the task's end, not a time limit to see past
  # sigma_init 2.0: 2 half-ranges, clipped by the env: near bang-bang exploration (0.5 and 1.0 stalled at 3% and 70%)
  policy_kwargs: "dict(sigma_init=2.0, bandwidth='range', linear=False)"

# PendulumSwingup, seeds 0-9, 1M env steps, deterministic evaluation on 50 episodes every 50k steps
# (python benchmarks/paper_targets.py --envs pendulum --seeds 10 --workers 1 --results
# benchmarks/results/paper_targets10): final discounted returns 65.3, 67.2, 67.0, 65.7, 65.8, 66.0,
# 67.6, 65.5, 69.9, 67.9 (IQM 66.55 = 93% of the DP optimum 71.7; undiscounted IQM 360.68 [359.40,
# 362.36], worst 358.89 = 97% of 368.8): 10 of 10 seeds at 60, target (IQM and 8 of 10) PASS.
# 650-840 s of training per run, two runs at a time. Median discounted curve: 36.0 at 104k, 44.3 at
# 208k, 56.3 at 312k, 63.1 at 416k, 64.6 at 728k, 66.5 at 1M.
# σ decay 0.995 per iteration (10 episodes of 400 steps): with 0.99, σ was down to 0.37 half-ranges
# at 400k steps, and 3 of 10 seeds (final discounted 64.3, 58.2, 57.7, 63.1, 63.5, 62.8, 64.2, 60.2,
# 64.3, 58.9; IQM 62.13, 7 of 10: FAIL) stayed on a first plateau near 58, with a policy that takes
# extra swings from some start states; with 0.995, σ is still 0.61 there. Those runs:
# benchmarks/results/paper_targets10/sigma_decay_0.99/.
# Single-seed probes (seed 0, 10 evaluation episodes): the default tolerance (1e-4, 14-16 centres
# used) with ESS floor 0.3 peaked at 52.0 at 400k and fell to 31.2; tolerance 0 with floor 0.6
# reached 58.6, floor 0.45 64.6; σ decay 0.985 plateaued at 52.2, 0.98 at 45.
rkhs/PendulumSwingup-v0:
  n_timesteps: 1000000
  policy: 'RKHSPolicy'
  gradient: vanilla
  sigma_mode: decay
  max_centres: 100
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  min_ess_fraction: 0.45
  sigma_decay: 0.995  # 0.99 left 3 of 10 seeds on a plateau near 58 discounted; 0.985 and 0.98 lower still
  tolerance: 0.0    # use all 100 centres (the default tolerance 1e-4 kept only 14-16)
  # sigma_init 1.0: one half-range (3 N m)
  policy_kwargs: "dict(sigma_init=1.0, bandwidth='range', linear=False)"

# Quadcopter race, seeds 0-4, 30k env steps, deterministic evaluation on 10 episodes every 3k steps
# (python benchmarks/zoo_targets.py --envs quadcopter --seeds 5 --quadcopter-steps 30000
# --eval-episodes 10 --evals 10): final returns 36.69, 35.69, 35.40, 36.41, 35.52 (mean 35.94,
# discounted 26.43; about 50 s each); PPO (SB3 defaults) 28.01, 30.56, 29.08, 25.65, 29.11 (mean
# 28.48, about 75 s); SAC (SB3 defaults) 6.30, 7.50, 32.46, 6.37, 7.35 (mean 12.00, about 670 s):
# PASS. The optimum is not known (an episode's return is at most 50). The curves rise at every
# evaluation after 9k steps (seed 0: 12.3 at 3k, 29.1 at 9k, 36.7 at 30k).
rkhs/Quadcopter-v0:
  n_timesteps: 30000  # the race's budget (SAC takes about 12 minutes per run here)
  policy: 'RKHSPolicy'
  gradient: vanilla
  sigma_mode: decay
  max_centres: 100
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  min_ess_fraction: 0.6
  sigma_decay: 0.97
  tolerance: 0.0
  # Per-dimension bandwidths in the state's units (px, py, pz m; φ, θ, ψ rad; u, v, w m/s; p, q, r
  # rad/s; F N): the kernel resolves position at 1 m and velocity at 2 m/s and is nearly flat in
  # attitude, rates and thrust. "range" (10 m in position) could not tell the start from the
  # target: 3 seeds at 30k steps ended at 19.3 mean with bandwidth_scale 3, against 35.9 with these.
  policy_kwargs: "dict(sigma_init=0.5, bandwidth=[1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 2.0, 2.0, 2.0, 6.0, 6.0, 6.0, 30.0], linear=False)"

# A standard Gymnasium task (horizon 200), to show that any Box-action env works. Measured on one
# seed only (seed 0, 10 evaluation episodes every 20k steps): -1071.7 at the start, -232.7 at 40k,
# -136.3 at 100k, -137.0 at 200k (110 s). The constructor defaults (σ decay 0.93, tolerance 1e-4:
# 34 centres) stalled at -850 after 200k steps.
Pendulum-v1:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gradient: vanilla
  sigma_mode: decay
  max_centres: 100
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  min_ess_fraction: 0.45
  sigma_decay: 0.98
  tolerance: 0.0
  policy_kwargs: "dict(sigma_init=1.0, bandwidth='range', bandwidth_scale=1.0, linear=False)"
