# Pinned since these four became other defaults: advantage_scale, value_centres, value_ridge and
# value_batches, where an entry did not set them, take the values the runs were made with.
# The zoo entries of zoo_configs/rkhs_ac.yml that the constructor's default scale changes, with
# advantage_scale='running' (the runs of suite10/zoo were made with it as the constructor default).
rkhs/PendulumSwingup-v0:
  n_timesteps: 30000
  policy: RKHSPolicy
  gamma: 0.97
  n_steps: 512
  policy_kwargs: dict(bandwidth_scale=0.55)
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Pendulum-v1:
  n_timesteps: 20000
  policy: RKHSPolicy
  gamma: 0.95
  n_steps: 1000
  step_kl: 0.01
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
MountainCarContinuous-v0:
  n_timesteps: 20000
  policy: RKHSPolicy
  policy_kwargs: dict(sigma_init=2.0)
  sigma_lr: 0.05
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
rkhs/Quadcopter-v0:
  n_timesteps: 30000
  policy: RKHSPolicy
  advantage_scale: running
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
