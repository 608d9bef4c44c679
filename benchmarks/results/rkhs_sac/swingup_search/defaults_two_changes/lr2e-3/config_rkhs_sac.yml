# RKHSSAC's defaults with trial 10's critic step only
rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
