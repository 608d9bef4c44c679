rkhs/PendulumSwingup-v0:
  n_timesteps: 30000
  policy: 'RKHSPolicy'
  gamma: 0.97
  n_steps: 512
  policy_kwargs: "dict(bandwidth_scale=0.55)"
