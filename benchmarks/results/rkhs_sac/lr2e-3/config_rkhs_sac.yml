# RKHSSAC's defaults with the critic step 1.966e-3 only (the swing-up pair's step, the default kernel)
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
