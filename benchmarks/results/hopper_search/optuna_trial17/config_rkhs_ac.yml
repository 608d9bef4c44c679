# Pinned since these four became other defaults: advantage_scale, value_centres, value_ridge and
# value_batches, where an entry did not set them, take the values the runs were made with.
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
  advantage_scale: batch
  value_centres: 300
  value_ridge: 0.001
  value_batches: 1
