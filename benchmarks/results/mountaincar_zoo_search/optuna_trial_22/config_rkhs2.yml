# Tuned entries of PaperRKHSActorCritic (zoo key rkhs2), the paper's Algorithm 1.
# Optuna trial 22 of benchmarks/results/mountaincar_zoo_search/optuna/trials.csv (rounded).

rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  n_episodes: 20
  step_size: 'line_search'
  gradient: vanilla
  sigma_mode: decay
  sigma_decay: 0.9335
  max_centres: 20
  tolerance: 0.0017
  bootstrap_truncated: false  # the 100-step horizon is the task's end, not a time limit to see past
  policy_kwargs: "dict(sigma_init=1.59, bandwidth='range', bandwidth_scale=1.33, linear=False)"
