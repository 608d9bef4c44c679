# RKHSSAC's defaults with random_steps: 3000
Pendulum-v1:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  random_steps: 3000
rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  random_steps: 3000
InvertedPendulum-v5:
  n_timesteps: 20000
  policy: 'RKHSSACPolicy'
  random_steps: 3000
InvertedDoublePendulum-v5:
  n_timesteps: 50000
  policy: 'RKHSSACPolicy'
  random_steps: 3000
