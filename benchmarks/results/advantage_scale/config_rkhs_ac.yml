# RKHSActorCritic's constructor defaults with advantage_scale="running": the runs of
# benchmarks/results/advantage_scale/ were made with it as the constructor default; these entries
# make the same runs with the default left at "batch".
Pendulum-v1:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
rkhs/PendulumSwingup-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  advantage_scale: running
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  advantage_scale: running
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  advantage_scale: running
