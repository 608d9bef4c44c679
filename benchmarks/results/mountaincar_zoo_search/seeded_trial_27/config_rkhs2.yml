# rkhs2.yml with the MountainCar entry set to trial 27 of benchmarks/results/mountaincar_zoo_search/seeded (values rounded to 4 digits)
rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  n_episodes: 15
  step_size: 'importance'
  gradient: vanilla
  min_ess_fraction: 0.2887
  sigma_mode: decay
  sigma_decay: 0.9931
  max_centres: 50
  tolerance: 0.0
  bootstrap_truncated: false
  policy_kwargs: "dict(sigma_init=2.993, bandwidth='range', linear=False, bandwidth_scale=1.356)"
