# RKHSSAC's defaults with the swing-up's critic step and bandwidth scale (trial 10's) only
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
