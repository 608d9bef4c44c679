HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  refresh_interval: 0
