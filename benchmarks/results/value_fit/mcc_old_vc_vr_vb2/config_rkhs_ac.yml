MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  value_centres: 300
  value_ridge: 0.001
  value_batches: 2
