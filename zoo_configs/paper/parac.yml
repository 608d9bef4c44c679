# ParametricCentresActorCritic (the paper's ParaC: ParametricActorCritic with adapt_centres=True; random initial weights) for rl-baselines3-zoo:
#   python -m sb3_rkhs.zoo train --algo parac --env rkhs/Toy-v0 -conf zoo_configs/paper/parac.yml -tb runs/
#
# Fairness with rkhs_ac.yml, as in the paper (§4): the same kernel (policy_kwargs: RBF, a tenth of
# each state range), the same centre budget (n_centres here = max_centres there: 20 Toy, 50 MountainCar,
# 100 Pendulum and Quadcopter), the same samples per iteration (n_episodes), the same line-search
# grid (step_size, n_step_candidates) and the same σ schedule (sigma_init, sigma_decay). Keys other than n_timesteps, n_envs, env_kwargs, normalize,
# env_wrapper and callback go to the constructor (see its docstring).
#
# The "measured" comment above each entry is written from the paper sweep's results (its commands are
# in the README, "Paper reproduction") by
#   python benchmarks/config_curves.py --results results/paper --algos para,nat,parac,rkhs1 --write
# The Pendulum runs had a 100k-step budget, not the entry's n_timesteps. The MountainCar runs are
# evaluated on 1000 episodes (one episode's return has a standard deviation of about 13).

# rkhs/Toy-v0 measured (results/paper/toy/parac): seeds 0-9; 10k env steps, deterministic evaluation
# on 10 episodes every 200 steps: final returns 16.89, 17.00, 16.67, 16.97, 16.96, 16.96, 16.96,
# 16.92, 16.60, 16.71 (mean 16.86, median 16.94 = 100% of the DP optimum 16.9; discounted 15.23).
# Median curve: 4.7 at 200, 15.8 at 2k, 16.5 at 4k, 16.8 at 6k, 16.9 at 8k, 16.9 at 10k.
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'ParametricPolicy'
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  n_step_candidates: 50
  sigma_decay: 0.93
  policy_kwargs: "dict(n_centres=20, sigma_init=0.5, kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# rkhs/MountainCar-v0 measured (results/paper/mountaincar/parac): seeds 0-9; 200k env steps,
# deterministic evaluation on 1000 episodes every 10k steps: final returns 16.75, 17.28, 19.36,
# 17.79, 19.14, 16.79, 17.49, 19.47, 13.48, 16.99 (mean 17.45, median 17.38 = 84% of the DP optimum
# 20.71; discounted 7.53). Median curve: 2.1 at 10k, 14.4 at 50k, 16.2 at 90k, 18.2 at 120k, 17.4 at
# 160k, 17.4 at 200k.
rkhs/MountainCar-v0:
  policy: 'ParametricPolicy'
  n_timesteps: 200000
  gamma: 0.99
  n_episodes: 20
  step_size: importance
  min_ess_fraction: 0.45
  sigma_decay: 0.99
  bootstrap_truncated: false
  n_step_candidates: 50
  policy_kwargs: "dict(n_centres=50, sigma_init=2.0, kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# rkhs/PendulumSwingup-v0 measured (benchmarks/results/paper_sweep_swingup/pendulum/parac-paper):
# seeds 0-2; 100k env steps, deterministic evaluation on 20 episodes every 10k steps: final returns
# 190.38, 212.75, 201.80 (mean 201.64, median 201.80 = 55% of the DP optimum 368.8; discounted
# 36.19). Median curve: 80.7 at 12k, 152.8 at 36k, 161.7 at 48k, 188.1 at 72k, 198.8 at 84k, 201.8
# at 100k.
rkhs/PendulumSwingup-v0:
  policy: 'ParametricPolicy'
  n_timesteps: 1000000
  gamma: 0.99
  n_episodes: 10
  step_size: importance
  min_ess_fraction: 0.45
  sigma_decay: 0.995
  n_step_candidates: 50
  policy_kwargs: "dict(n_centres=100, sigma_init=1.0, kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# rkhs/Quadcopter-v0 measured (results/paper/quadcopter/parac): seeds 0-4; 30k env steps,
# deterministic evaluation on 10 episodes every 3k steps: final returns 33.60, 34.78, 33.99, 34.56,
# 35.29 (mean 34.44, median 34.56; discounted 25.31). Median curve: 12.5 at 3k, 29.6 at 9k, 32.3 at
# 15k, 32.8 at 18k, 33.6 at 24k, 34.6 at 30k.
rkhs/Quadcopter-v0:
  policy: 'ParametricPolicy'
  # Fixed centres on the first batch's states: spread over the 13-D observation box (±50 m) with
  # 1 m bandwidths, almost none lies near the flown path (measured: Para ended at 0.06-0.6 on 4
  # seeds). The RKHS methods also take their centres from visited states.
  centres: 'batch'
  n_timesteps: 30000
  gamma: 0.99
  n_episodes: 10
  step_size: importance
  min_ess_fraction: 0.6
  sigma_decay: 0.97
  n_step_candidates: 50
  policy_kwargs: "dict(n_centres=100, sigma_init=0.5, bandwidth=[1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 2.0, 2.0, 2.0, 6.0, 6.0, 6.0, 30.0])"
