HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  policy_kwargs: "dict(sigma_init=0.5)"
