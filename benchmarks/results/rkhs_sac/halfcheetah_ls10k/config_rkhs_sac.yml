HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_starts: 10000
