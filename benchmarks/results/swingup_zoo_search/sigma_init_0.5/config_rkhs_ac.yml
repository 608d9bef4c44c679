rkhs/PendulumSwingup-v0:
  n_timesteps: 30000
  policy: 'RKHSPolicy'
  gamma: 0.97
  policy_kwargs: "dict(sigma_init=0.5)"
