MountainCarContinuous-v0:
  n_timesteps: 20000
  policy: 'RKHSPolicy'
  policy_kwargs: "dict(sigma_init=2.0)"
  sigma_lr: 0.05
