# Pinned since these four became other defaults: advantage_scale, value_centres, value_ridge and
# value_batches, where an entry did not set them, take the values the runs were made with.
MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  gamma: 0.995
  sigma_lr: 0.05
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  gamma: 0.995
  sigma_lr: 0.05
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  sigma_lr: 0.05
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  sigma_lr: 0.05
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
