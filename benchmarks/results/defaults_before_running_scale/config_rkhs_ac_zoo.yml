# RKHSActorCritic's zoo entries as they ran before advantage_scale='running', value_centres=1000,
# value_ridge=1e-4 and value_batches=2 became the constructor's defaults: each entry of
# zoo_configs/rkhs_ac.yml with the four values it took then (the runs of suite10/zoo/ and of
# ../hopper_search/gamma_0.995/).
rkhs/PendulumSwingup-v0:
  n_timesteps: 30000
  policy: 'RKHSPolicy'
  gamma: 0.97
  n_steps: 512
  policy_kwargs: "dict(bandwidth_scale=0.55)"
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
Pendulum-v1:
  n_timesteps: 20000
  policy: 'RKHSPolicy'
  gamma: 0.95
  n_steps: 1000
  step_kl: 0.01
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
MountainCarContinuous-v0:
  n_timesteps: 20000
  policy: 'RKHSPolicy'
  policy_kwargs: "dict(sigma_init=2.0)"
  sigma_lr: 0.05
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
rkhs/Quadcopter-v0:
  n_timesteps: 30000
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
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
