HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  policy_kwargs: 'dict(clip_observations=1000.0)'
