# Pinned since these four became other defaults: advantage_scale, value_centres, value_ridge and
# value_batches, where an entry did not set them, take the values the runs were made with.
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch
