HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  max_centres: 1000
