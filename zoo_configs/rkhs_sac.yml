# RKHSSAC for rl-baselines3-zoo: Soft Actor-Critic with a kernel actor.
#   python -m sb3_rkhs.zoo train --algo rkhs_sac --env Pendulum-v1 -tb runs/
#
# Keys other than n_timesteps, n_envs, env_kwargs, normalize, env_wrapper and callback go to the
# RKHSSAC constructor (see its docstring and docs/rkhs_sac.md); policy_kwargs holds the actor's
# kernel, bandwidth_scale, linear, sigma_init and state_dependent_std and the critics' net_arch.
# These entries run the constructor's defaults at the budgets of the targets in docs/rkhs_sac.md,
# except rkhs/PendulumSwingup-v0's (tuned) and HalfCheetah-v5's (a longer warm-up); their comments
# say why. -optimize samples gamma, the critics' and the actor's steps, the dictionary's budget and
# growth, the minibatch, the warm-up, random_steps, the bandwidth scale, sigma_init,
# state_dependent_std and refresh_interval (sb3_rkhs/hyperparams.py).

Pendulum-v1:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'

# Tuned at gamma 0.99 (the default horizon): the best of 11 trials of a seeded Optuna search of
# -optimize's space with gamma held at 0.99 (benchmarks/seeded_search.py, seeds 100-101, 10k steps).
# Seeds 0-9 at 10k (10 deterministic episodes): IQM 362.1 [360.6, 363.0], worst 354.5 (seed 6), all
# ten at >= 95% of the DP optimum (368.8); the defaults score 170.3, 170.6, 153.2 on seeds 0-2
# (benchmarks/results/rkhs_sac/swingup_search/gamma099_seeded). The entry before (gamma 0.925,
# learning_rate 1.3e-3, bandwidth_scale 0.47) held 8 of 10. The defaults' policy swings up within
# about 50 steps but does not hold the top; of this entry's changes the faster critic step and
# the narrow kernel are what hold it (put back one at a time, each other change leaves seeds
# 0-1 within 5 of the entry's returns; benchmarks/results/rkhs_sac/swingup_search/trial10_ablation).
rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'
  learning_rate: 0.001966
  actor_lr: 0.00258
  max_centres: 500
  centre_interval: 20
  batch_size: 512
  learning_starts: 1000
  # tuned and measured without the actor's refresh
  refresh_interval: 0
  policy_kwargs: "dict(bandwidth_scale=0.2697, sigma_init=0.8056, state_dependent_std=True)"

InvertedPendulum-v5:
  n_timesteps: 20000
  policy: 'RKHSSACPolicy'

InvertedDoublePendulum-v5:
  n_timesteps: 50000
  policy: 'RKHSSACPolicy'

# A 10,000-step warm-up of random actions, rl_zoo3's own SAC setting for the MuJoCo tasks
# (hyperparams/sac.yml, HalfCheetah-v4 and the others). With the constructor's 100 most runs
# learn to run on the cheetah's back: 8 of 10 seeds are upside down after 40k steps
# (benchmarks/halfcheetah_flip_screen.py), and seeds 0-2 end at 1252.2, 1472.1, 3913.8 at 100k.
# With this entry none of seeds 0-9 is on its back at 40k, and seeds 0-2 end at 4976.9, 4272.2,
# 4450.7 at 100k (median 4450.7; SB3's SAC defaults on the same seeds: 1112.5, 4392.5, 4204.4;
# benchmarks/results/rkhs_sac/halfcheetah_ls10k). The other tasks' targets hold with 100.
HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
  learning_starts: 10000

Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'

Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'

Ant-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
