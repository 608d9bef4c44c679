# RKHSSAC's defaults with trial 10's critic step and bandwidth scale only
rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
