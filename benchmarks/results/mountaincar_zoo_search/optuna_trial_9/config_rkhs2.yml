# Tuned entries of PaperRKHSActorCritic (zoo key rkhs2), the paper's Algorithm 1.
# Optuna trial 9 of benchmarks/results/mountaincar_zoo_search/optuna/trials.csv (rounded).

rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  n_episodes: 20
  step_size: 'line_search'
  gradient: vanilla
  sigma_mode: decay
  sigma_decay: 0.987
  max_centres: 50
  tolerance: 0.0041
  bootstrap_truncated: false  # the 100-step horizon is the task's end, not a time limit to see past
  policy_kwargs: "dict(sigma_init=2.53, bandwidth='range', bandwidth_scale=1.51, linear=False)"
