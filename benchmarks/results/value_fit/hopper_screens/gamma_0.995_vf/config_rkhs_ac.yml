Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
