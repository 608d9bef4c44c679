# rl_zoo3's SAC entry for the MuJoCo v4 tasks (hyperparams/sac.yml, HalfCheetah-v4), for v5
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'MlpPolicy'
  learning_starts: 10000
