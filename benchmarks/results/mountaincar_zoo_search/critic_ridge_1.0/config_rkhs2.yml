# zoo_configs/rkhs2.yml's rkhs/MountainCar-v0 entry with critic_ridge: 1.0
rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  n_episodes: 20
  step_size: 'importance'
  gradient: vanilla
  min_ess_fraction: 0.3
  sigma_mode: decay
  sigma_decay: 0.99
  max_centres: 100
  tolerance: 0.0
  bootstrap_truncated: false  # the 100-step horizon is the task's end, not a time limit to see past
  critic_ridge: 1.0
  policy_kwargs: "dict(sigma_init=2.0, bandwidth='range', linear=False)"
