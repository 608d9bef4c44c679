MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  gamma: 0.995
  gae_lambda: 0.9
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  gamma: 0.995
  gae_lambda: 0.9
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  gae_lambda: 0.9
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  gae_lambda: 0.9
