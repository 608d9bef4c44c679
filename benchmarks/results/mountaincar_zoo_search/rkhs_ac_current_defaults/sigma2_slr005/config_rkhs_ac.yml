rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  bootstrap_truncated: false
  sigma_lr: 0.05
  policy_kwargs: "dict(sigma_init=2.0)"
