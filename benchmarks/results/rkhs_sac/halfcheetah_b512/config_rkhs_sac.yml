HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  batch_size: 512
