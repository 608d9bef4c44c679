HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  policy_kwargs: "dict(bandwidth_scale=2.0)"
  actor_lr: 0.001
