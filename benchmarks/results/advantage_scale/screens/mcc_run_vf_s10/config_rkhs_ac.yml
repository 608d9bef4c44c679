MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
