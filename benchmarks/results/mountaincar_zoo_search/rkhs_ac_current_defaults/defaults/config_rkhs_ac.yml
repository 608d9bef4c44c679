rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
