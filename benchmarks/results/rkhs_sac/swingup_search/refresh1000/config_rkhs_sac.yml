rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  refresh_interval: 1000
