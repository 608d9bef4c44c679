# Pinned since these four became other defaults: advantage_scale, value_centres, value_ridge and
# value_batches, where an entry did not set them, take the values the runs were made with.
# RKHSActorCritic's constructor defaults with advantage_scale="running": the runs of
# benchmarks/results/advantage_scale/ were made with it as the constructor default; these entries
# make the same runs with the default left at "batch".
Pendulum-v1:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
rkhs/PendulumSwingup-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
