HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  refresh_interval: 5000
  policy_kwargs: "dict(bandwidth_scale=2.0)"
