# RKHSSAC's defaults with the swing-up's critic step and bandwidth scale (trial 10's) only
rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
InvertedPendulum-v5:
  n_timesteps: 20000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
InvertedDoublePendulum-v5:
  n_timesteps: 50000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
