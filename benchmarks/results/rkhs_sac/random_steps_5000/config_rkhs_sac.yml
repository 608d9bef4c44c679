# RKHSSAC's defaults with random_steps: 5000 (uniformly random actions for the first 5,000 env steps,
# while the learners train from learning_starts = 100 on)
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  random_steps: 5000

Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  random_steps: 5000
