Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  gamma: 0.998
  gae_lambda: 0.9
  n_steps: 2048
  n_epochs: 20
  step_kl: 0.019
  target_kl: 0.026
  sigma_lr: 0.048
  max_centres: 200
  policy_kwargs: "dict(sigma_init=1.4, bandwidth_scale=1.8)"
