# RKHSSAC's defaults with the critics' step 1.966e-3 for the first 10,000 env steps, then the default 3e-4
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  early_learning_rate: 0.001966
  early_steps: 10000
Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  early_learning_rate: 0.001966
  early_steps: 10000
