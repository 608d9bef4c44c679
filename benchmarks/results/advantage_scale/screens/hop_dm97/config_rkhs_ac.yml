Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
