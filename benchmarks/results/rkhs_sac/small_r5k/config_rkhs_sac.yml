Pendulum-v1:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  refresh_interval: 5000
InvertedPendulum-v5:
  n_timesteps: 20000
  policy: 'RKHSSACPolicy'
  refresh_interval: 5000
InvertedDoublePendulum-v5:
  n_timesteps: 50000
  policy: 'RKHSSACPolicy'
  refresh_interval: 5000
rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  refresh_interval: 5000
