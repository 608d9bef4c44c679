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

rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'

# The paper's setting: with batches of env steps and GAE the finite 100-step horizon and the noisy
# returns (one episode's return has a standard deviation near 13) kept the trust-region learner
# at 1-17 (of an optimum of 20.71) at 100k steps over the settings tried: batches of 400-2000
# steps, gamma 0.97-1, lambda 0.95-1, sigma_init 1-2 with learned, scheduled or fixed sigma,
# with and without the linear part, step KL 0.005-0.02. Whole episodes of 20, the
# importance-sampled line search with an ESS floor of 0.45, and sigma decayed per iteration learn it.
rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  n_steps: null      # whole episodes (n_episodes), the paper's batches
  n_episodes: 20
  advantage: returns  # returns-to-go regressed jointly by the baseline and the compatible critic
  step_size: 'importance'
  gradient: vanilla
  min_ess_fraction: 0.45
  sigma_mode: decay
  sigma_decay: 0.99
  max_centres: 50
  tolerance: 0.0
  bootstrap_truncated: false  # the 100-step horizon is the task's end, not a time limit to see past
  policy_kwargs: "dict(sigma_init=2.0, bandwidth='range', linear=False)"

rkhs/PendulumSwingup-v0:
  n_timesteps: 30000
  policy: 'RKHSPolicy'

rkhs/Quadcopter-v0:
  n_timesteps: 30000
  policy: 'RKHSPolicy'

# Searched at 20k steps on seeds 0-2: gamma 0.9 and 0.95, batches of 500 and 1000 steps, step KL
# 0.005-0.02, trust region 0.02 and 0.05 (24 settings). Batches of whole episodes (1000 steps, 5
# episodes) were better than batches that cut them (with gamma 0.9: -139 median against -215
# for 500 steps and -283 for 1024), the cut segments bootstrapped by a value function still poor
# at this budget; gamma 0.95 with step KL 0.01 was the most even (-133, -132, -124).
Pendulum-v1:
  n_timesteps: 20000
  policy: 'RKHSPolicy'
  gamma: 0.95
  n_steps: 1000
  step_kl: 0.01

# A broad start (sigma_init 2 action half-ranges) reaches the goal on every seed tried; the
# natural step on log sigma then narrows it.
MountainCarContinuous-v0:
  n_timesteps: 20000
  policy: 'RKHSPolicy'
  policy_kwargs: "dict(sigma_init=2.0)"

InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'

Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'

Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
