HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  policy_kwargs: "dict(state_dependent_std=True)"
