# RKHSSAC's defaults with the critics' step 1.966e-3 for the first 20,000 env steps (then 3e-4) and bandwidth_scale 0.2697
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  early_learning_rate: 0.001966
  early_steps: 20000
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  early_learning_rate: 0.001966
  early_steps: 20000
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
