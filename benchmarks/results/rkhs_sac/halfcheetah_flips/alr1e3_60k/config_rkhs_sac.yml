HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  actor_lr: 0.001
