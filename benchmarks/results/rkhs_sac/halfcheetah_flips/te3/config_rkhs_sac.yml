HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  target_entropy: -3.0
