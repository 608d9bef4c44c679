Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
