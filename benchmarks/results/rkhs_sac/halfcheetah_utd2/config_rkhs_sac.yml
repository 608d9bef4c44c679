HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  gradient_steps: 2
