# RKHSSAC's defaults with trial 10's bandwidth scale only
rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
