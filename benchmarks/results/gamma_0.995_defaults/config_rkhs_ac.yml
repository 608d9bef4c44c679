# The constructor's defaults with gamma=0.995 (instead of 0.99), every defaults-table task.
Pendulum-v1:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
rkhs/PendulumSwingup-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  gamma: 0.995
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  gamma: 0.995
