# RKHSSAC's defaults with a 5,000-step warm-up (learning_starts), between SB3's 100 and rl_zoo3's 10,000
Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_starts: 5000
