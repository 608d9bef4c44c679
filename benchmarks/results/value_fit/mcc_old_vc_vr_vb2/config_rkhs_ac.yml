# Pinned since these four became other defaults: advantage_scale, value_centres, value_ridge and
# value_batches, where an entry did not set them, take the values the runs were made with.
MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  value_centres: 300
  value_ridge: 0.001
  value_batches: 2
  advantage_scale: batch
