MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  gamma: 0.995
  sigma_lr: 0.05
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  gamma: 0.995
  sigma_lr: 0.05
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  sigma_lr: 0.05
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  sigma_lr: 0.05
