# ParametricActorCritic (the paper's Para: fixed centres, Euclidean gradient in W) for rl-baselines3-zoo:
#   python -m sb3_rkhs.zoo train --algo para --env rkhs/Toy-v0 -conf zoo_configs/paper/para.yml -tb runs/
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

# rkhs/Toy-v0 measured (results/paper/toy/para): seeds 0-9; 10k env steps, deterministic evaluation
# on 10 episodes every 200 steps: final returns 16.65, 17.00, 16.87, 16.95, 16.97, 16.93, 16.93,
# 16.97, 16.85, 16.91 (mean 16.90, median 16.93 = 100% of the DP optimum 16.9; discounted 15.22).
# Median curve: 6.6 at 200, 15.9 at 2k, 16.7 at 4k, 16.9 at 6k, 16.9 at 8k, 16.9 at 10k.
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'ParametricPolicy'
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  n_step_candidates: 50
  sigma_decay: 0.93
  policy_kwargs: "dict(n_centres=20, sigma_init=0.5, kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# rkhs/MountainCar-v0 measured (results/paper/mountaincar/para): seeds 0-9; 200k env steps,
# deterministic evaluation on 1000 episodes every 10k steps: final returns 18.44, 1.86, 19.38,
# 18.12, 19.27, 15.15, 16.81, 18.69, 12.63, 15.66 (mean 15.60, median 17.47 = 84% of the DP optimum
# 20.71; discounted 7.49). Median curve: 2.2 at 10k, 14.7 at 50k, 14.9 at 90k, 17.0 at 120k, 16.3 at
# 160k, 17.5 at 200k.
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

# rkhs/PendulumSwingup-v0 measured (benchmarks/results/paper_sweep_swingup/pendulum/para-paper):
# seeds 0-2; 100k env steps, deterministic evaluation on 20 episodes every 10k steps: final returns
# 211.17, 184.92, 205.13 (mean 200.41, median 205.13 = 56% of the DP optimum 368.8; discounted
# 32.18). Median curve: 72.0 at 12k, 143.4 at 36k, 158.6 at 48k, 185.2 at 72k, 192.5 at 84k, 205.1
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

# rkhs/Quadcopter-v0 measured (results/paper/quadcopter/para): seeds 0-4; 30k env steps,
# deterministic evaluation on 10 episodes every 3k steps: final returns 33.59, 34.75, 33.99, 34.39,
# 35.27 (mean 34.40, median 34.39; discounted 25.15). Median curve: 12.5 at 3k, 29.6 at 9k, 32.3 at
# 15k, 32.8 at 18k, 33.9 at 24k, 34.4 at 30k.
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
