# Hopper-v5's zoo entry without its pins: gamma 0.995 on the constructor's current defaults (the
# running advantage scale, value_centres=1000, value_ridge=1e-4, value_batches=2).
Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.995
