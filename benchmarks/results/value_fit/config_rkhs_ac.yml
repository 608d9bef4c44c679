# RKHSActorCritic's defaults with a value function fitted on two batches (value_centres 1000,
# value_ridge 1e-4, value_batches 2), as each task's entry at its budget: the runs in this folder were
# made with the constructor's defaults set to these three values, which this file reproduces.

Pendulum-v1:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2

rkhs/PendulumSwingup-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2

InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2

Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2

Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2

MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2

rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2

Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  value_centres: 1000
  value_ridge: 0.0001
  value_batches: 2
