# Pinned since these four became other defaults: advantage_scale, value_centres, value_ridge and
# value_batches, where an entry did not set them, take the values the runs were made with.
# RKHSActorCritic's defaults with a value function fitted on two batches (value_centres 1000,
# value_ridge 1e-4, value_batches 2), as each task's entry at its budget: the runs in this folder were
# made with the constructor's defaults set to these three values, which this file reproduces.

Pendulum-v1:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch

rkhs/PendulumSwingup-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch

InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch

Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch

Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch

MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch

rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch

Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
  advantage_scale: batch
