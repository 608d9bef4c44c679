# RKHSActorCritic's defaults with step_kl_scaling="advantage" on the defaults table's tasks and budgets
Pendulum-v1:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
rkhs/PendulumSwingup-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
Swimmer-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
Reacher-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
MountainCarContinuous-v0:
  n_timesteps: 50000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
