MountainCarContinuous-v0:
  n_timesteps: 20000
  policy: 'RKHSPolicy'
  sigma_lr: 0.05
