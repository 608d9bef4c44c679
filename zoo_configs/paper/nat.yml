# NaturalActorCritic (the paper's Nat: ParametricActorCritic with natural=True, F⁻¹∇ with a relative ridge fisher_ridge) for rl-baselines3-zoo:
#   python -m sb3_rkhs.zoo train --algo nat --env rkhs/Toy-v0 -conf zoo_configs/paper/nat.yml -tb runs/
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

# rkhs/Toy-v0 measured (results/paper/toy/nat): seeds 0-9; 10k env steps, deterministic evaluation
# on 10 episodes every 200 steps: final returns 16.94, 16.80, 16.98, 16.93, 16.99, 14.93, 15.29,
# 12.17, 16.97, 16.96 (mean 16.10, median 16.94 = 100% of the DP optimum 16.9; discounted 15.23).
# Median curve: 3.8 at 200, 12.7 at 2k, 15.8 at 4k, 16.7 at 6k, 16.8 at 8k, 16.9 at 10k.
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'ParametricPolicy'
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  n_step_candidates: 50
  sigma_decay: 0.93
  policy_kwargs: "dict(n_centres=20, sigma_init=0.5, kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# rkhs/MountainCar-v0 measured (results/paper/mountaincar/nat): seeds 0-9; 200k env steps,
# deterministic evaluation on 1000 episodes every 10k steps: final returns 8.38, 17.20, 16.21,
# 13.33, 6.90, 17.48, 16.20, 16.08, 5.46, 16.99 (mean 13.42, median 16.14 = 78% of the DP optimum
# 20.71; discounted 6.99). Median curve: 0.9 at 10k, 5.4 at 50k, 9.6 at 90k, 11.7 at 120k, 13.3 at
# 160k, 16.1 at 200k.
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

# rkhs/PendulumSwingup-v0 measured (benchmarks/results/paper_sweep_swingup/pendulum/nat-paper):
# seeds 0-2; 100k env steps, deterministic evaluation on 20 episodes every 10k steps: final returns
# 220.49, 217.26, 217.82 (mean 218.52, median 217.82 = 59% of the DP optimum 368.8; discounted
# 40.96). Median curve: 44.5 at 12k, 156.9 at 36k, 173.7 at 48k, 200.2 at 72k, 208.2 at 84k, 217.8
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

# rkhs/Quadcopter-v0 measured (results/paper/quadcopter/nat): seeds 0-4; 30k env steps,
# deterministic evaluation on 10 episodes every 3k steps: final returns 29.82, 30.04, 32.08, 29.94,
# 30.38 (mean 30.45, median 30.04; discounted 21.53). Median curve: 3.3 at 3k, 14.2 at 9k, 22.8 at
# 15k, 25.4 at 18k, 28.6 at 24k, 30.0 at 30k.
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
