rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001
  policy_kwargs: "dict(bandwidth_scale=0.5)"
