# ParametricCentresActorCritic (the paper's ParaC: ParametricActorCritic with adapt_centres=True; random initial weights) for rl-baselines3-zoo:
#   python -m sb3_rkhs.zoo train --algo parac --env rkhs/Toy-v0 -conf zoo_configs/parac.yml -tb runs/
#
# Fairness with rkhs_ac.yml, as in the paper (§4): the same kernel (policy_kwargs: RBF, a tenth of
# each state range), the same centre budget (n_centres here = max_centres there: 20 Toy, 50 MountainCar,
# 100 Pendulum and Quadcopter), the same samples per iteration (n_episodes), the same line-search
# grid (step_size, n_step_candidates) and the same σ schedule (sigma_init, sigma_decay). Keys other than n_timesteps, n_envs, env_kwargs, normalize,
# env_wrapper and callback go to the constructor (see its docstring).

rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'ParametricPolicy'
  n_centres: 20
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  n_step_candidates: 50
  sigma_init: 0.5
  sigma_decay: 0.93
  policy_kwargs: "dict(kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

rkhs/MountainCar-v0:
  policy: 'ParametricPolicy'
  n_centres: 50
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

rkhs/PendulumSwingup-v0:
  policy: 'ParametricPolicy'
  n_centres: 100
  n_timesteps: 1000000
  gamma: 0.99
  n_episodes: 10
  step_size: importance
  min_ess_fraction: 0.45
  sigma_init: 1.0
  sigma_decay: 0.99
  n_step_candidates: 50
  policy_kwargs: "dict(kernel='rbf', bandwidth='range', bandwidth_scale=1.0)"

rkhs/Quadcopter-v0:
  policy: 'ParametricPolicy'
  n_centres: 100
  # Fixed centres on the first batch's states: spread over the 13-D observation box (±50 m) with
  # 1 m bandwidths, almost none lies near the flown path (measured: Para ended at 0.06-0.6 on 4
  # seeds). The RKHS methods also take their centres from visited states.
  centres: 'batch'
  n_timesteps: 30000
  gamma: 0.99
  n_episodes: 10
  step_size: importance
  min_ess_fraction: 0.6
  sigma_init: 0.5
  sigma_decay: 0.97
  n_step_candidates: 50
  policy_kwargs: "dict(bandwidth=[1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 2.0, 2.0, 2.0, 6.0, 6.0, 6.0, 30.0])"
