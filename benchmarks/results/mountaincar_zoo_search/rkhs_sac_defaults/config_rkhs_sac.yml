rkhs/MountainCar-v0:
  n_timesteps: 30000  # 20000 for the 20k run
  policy: 'RKHSSACPolicy'
