# RKHSSAC's defaults with a 2,000-step warm-up (learning_starts), screened at 40k steps
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_starts: 2000
