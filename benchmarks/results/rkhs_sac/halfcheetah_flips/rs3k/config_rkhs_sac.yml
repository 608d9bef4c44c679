# RKHSSAC's defaults with random_steps: 3000 (uniformly random actions for the first 3,000 env steps,
# while the critics and the actor train from learning_starts = 100 on), screened at 40k steps
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  random_steps: 3000
