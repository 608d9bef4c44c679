# RKHSSAC's defaults with bandwidth_scale 0.2697 only (the swing-up pair's kernel, SAC's critic step)
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  policy_kwargs: "dict(bandwidth_scale=0.2697)"
