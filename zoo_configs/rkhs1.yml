# ExpFamilyRKHSActorCritic (the paper's RKHS1, Bagnell & Schneider 2003: π ∝ exp f(s,a) on an action grid) for rl-baselines3-zoo:
#   python -m sb3_rkhs.zoo train --algo rkhs1 --env rkhs/Toy-v0 -conf zoo_configs/rkhs1.yml -tb runs/
#
# Fairness with rkhs_ac.yml, as in the paper (§4): the same kernel (policy_kwargs: RBF, a tenth of
# each state range), the same centre budget (max_centres here = max_centres there: 20 Toy, 50 MountainCar,
# 100 Pendulum and Quadcopter), the same samples per iteration (n_episodes), the same line-search
# grid (step_size, n_step_candidates) and the same σ schedule (sigma_init, sigma_decay; RKHS1's
# temperature follows it relative to sigma_init). Keys other than n_timesteps, n_envs, env_kwargs, normalize,
# env_wrapper and callback go to the constructor (see its docstring).

rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'ExpFamilyPolicy'
  max_centres: 20
  action_grid: 21
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  n_step_candidates: 50
  sigma_init: 0.5
  sigma_decay: 0.93
  policy_kwargs: "dict(kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

rkhs/MountainCar-v0:
  policy: 'ExpFamilyPolicy'
  max_centres: 50
  action_grid: 21
  n_timesteps: 200000
  gamma: 0.99
  n_episodes: 20
  step_size: importance
  min_ess_fraction: 0.45
  sigma_init: 2.0
  sigma_decay: 0.99
  bootstrap_truncated: false
  n_step_candidates: 50
  policy_kwargs: "dict(kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# The paper abandoned RKHS1 on the pendulum for the cost of acting; it runs, slowly.
rkhs/PendulumSwingup-v0:
  policy: 'ExpFamilyPolicy'
  max_centres: 100
  action_grid: 21
  n_timesteps: 1000000
  gamma: 0.99
  n_episodes: 10
  step_size: importance
  min_ess_fraction: 0.45
  sigma_init: 1.0
  sigma_decay: 0.99
  n_step_candidates: 50
  policy_kwargs: "dict(kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

# rkhs/Quadcopter-v0 is left out for RKHS1: its three action dimensions make the grid 21^3 = 9261
# actions per state (the paper also dropped RKHS1 where acting was too expensive).
