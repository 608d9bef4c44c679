rkhs/PendulumSwingup-v0:
  n_timesteps: 30000
  policy: 'RKHSPolicy'
  gamma: 0.97
  step_kl: 0.01
  target_kl: 0.04
