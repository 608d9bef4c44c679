# ExpFamilyRKHSActorCritic (the paper's RKHS1, Bagnell & Schneider 2003: π ∝ exp f(s,a) on an action grid) for rl-baselines3-zoo:
#   python -m sb3_rkhs.zoo train --algo rkhs1 --env rkhs/Toy-v0 -conf zoo_configs/paper/rkhs1.yml -tb runs/
#
# Fairness with rkhs_ac.yml, as in the paper (§4): the same kernel (policy_kwargs: RBF, a tenth of
# each state range), the same centre budget (max_centres here = max_centres there: 20 Toy, 50 MountainCar,
# 100 Pendulum and Quadcopter), the same samples per iteration (n_episodes), the same line-search
# grid (step_size, n_step_candidates) and the same σ schedule (sigma_init, sigma_decay; RKHS1's
# temperature follows it relative to sigma_init). Keys other than n_timesteps, n_envs, env_kwargs, normalize,
# env_wrapper and callback go to the constructor (see its docstring).
#
# The "measured" comment above each entry is written from the paper sweep's results (its commands are
# in the README, "Paper reproduction") by
#   python benchmarks/config_curves.py --results results/paper --algos para,nat,parac,rkhs1 --write
# The Pendulum runs had a 100k-step budget, not the entry's n_timesteps. The MountainCar runs are
# evaluated on 1000 episodes (one episode's return has a standard deviation of about 13).

# rkhs/Toy-v0 measured (results/paper/toy/rkhs1): seeds 0-9; 10k env steps, deterministic evaluation
# on 10 episodes every 200 steps: final returns 14.85, 16.09, 15.89, 14.83, 15.44, 15.26, 15.71,
# 14.92, 15.08, 16.09 (mean 15.42, median 15.35 = 91% of the DP optimum 16.9; discounted 13.75).
# Median curve: 8.1 at 200, 14.0 at 2k, 14.4 at 4k, 14.8 at 6k, 15.4 at 8k, 15.3 at 10k.
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'ExpFamilyPolicy'
  max_centres: 20
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  n_step_candidates: 50
  sigma_decay: 0.93
  policy_kwargs: "dict(action_grid=21, sigma_init=0.5, kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# rkhs/MountainCar-v0 measured (results/paper/mountaincar/rkhs1): seeds 0-2; 200k env steps,
# deterministic evaluation on 1000 episodes every 10k steps: final returns 14.96, 12.20, 5.57 (mean
# 10.91, median 12.20 = 59% of the DP optimum 20.71; discounted 5.25). Median curve: 1.4 at 10k, 2.4
# at 50k, 6.6 at 90k, 8.4 at 120k, 10.8 at 160k, 12.2 at 200k.
rkhs/MountainCar-v0:
  policy: 'ExpFamilyPolicy'
  max_centres: 50
  n_timesteps: 200000
  gamma: 0.99
  n_episodes: 20
  step_size: importance
  min_ess_fraction: 0.45
  sigma_decay: 0.99
  bootstrap_truncated: false
  n_step_candidates: 50
  policy_kwargs: "dict(action_grid=21, sigma_init=2.0, kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# The paper abandoned RKHS1 on the pendulum for the cost of acting; it runs, slowly.
# rkhs/PendulumSwingup-v0 measured: no finished run in results/paper/pendulum/rkhs1
rkhs/PendulumSwingup-v0:
  policy: 'ExpFamilyPolicy'
  max_centres: 100
  n_timesteps: 1000000
  gamma: 0.99
  n_episodes: 10
  step_size: importance
  min_ess_fraction: 0.45
  sigma_decay: 0.995
  n_step_candidates: 50
  policy_kwargs: "dict(action_grid=21, sigma_init=1.0, kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# rkhs/Quadcopter-v0 is left out for RKHS1: its three action dimensions make the grid 21^3 = 9261
# actions per state (the paper also dropped RKHS1 where acting was too expensive).
