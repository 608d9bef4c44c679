# trial 10 of the gamma 0.99 swing-up search with learning_rate=0.0003 (the default)
rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.0003
  actor_lr: 0.00258
  max_centres: 500
  centre_interval: 20
  batch_size: 512
  learning_starts: 1000
  refresh_interval: 0
  policy_kwargs: "dict(bandwidth_scale=0.2697, sigma_init=0.8056, state_dependent_std=True)"
