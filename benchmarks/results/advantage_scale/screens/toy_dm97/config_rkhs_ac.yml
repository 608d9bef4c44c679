rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
