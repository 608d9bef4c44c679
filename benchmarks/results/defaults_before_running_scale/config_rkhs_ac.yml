# RKHSActorCritic's constructor defaults before advantage_scale='running', value_centres=1000,
# value_ridge=1e-4 and value_batches=2 became the defaults: these entries make the runs of
# suite10/ (and of ../rkhs_sac/hopper_100k/ for Hopper-v5) with the current code.
Pendulum-v1:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
rkhs/PendulumSwingup-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
