MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
