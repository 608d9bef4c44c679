# RKHSSAC's defaults with a warm-up of a tenth of the budget (at most 10,000 steps), the rule tried
# as a default: 1,000 random-action steps at Pendulum-v1's 10k, 10,000 at Walker2d-v5's 100k.
Pendulum-v1:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  learning_starts: 1000
Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_starts: 10000
