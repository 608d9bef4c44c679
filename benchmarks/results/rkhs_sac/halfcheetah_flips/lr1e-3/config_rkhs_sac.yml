# RKHSSAC's defaults with the critic step 1e-3 only (between SAC's 3e-4 and the swing-up pair's 1.966e-3)
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001
Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001
