# RKHSSAC's defaults with the swing-up's critic step and bandwidth scale (trial 10's) only
Pendulum-v1:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
