# Tuned entries of PaperRKHSActorCritic (zoo key rkhs2), the paper's Algorithm 1.

# rkhs/MountainCar-v0 measured (benchmarks/results/suite10/zoo/mountaincar_100k/mountaincar/rkhs2):
# seeds 0-9; 100k env steps, deterministic evaluation on 1000 episodes every 10k steps: final
# returns 18.93, 19.49, 18.98, 18.53, 18.24, 16.86, 12.88, 18.73, 17.82, 19.36 (mean 17.98, median
# 18.63 = 90% of the DP optimum 20.71; discounted 8.15). Median curve: 3.6 at 10k, 12.5 at 30k, 16.8
# at 50k, 16.4 at 60k, 17.7 at 80k, 18.6 at 100k.
rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  n_episodes: 20
  step_size: 'importance'
  gradient: vanilla
  min_ess_fraction: 0.3
  sigma_mode: natural
  max_centres: 100
  tolerance: 0.0
  bootstrap_truncated: false  # the 100-step horizon is the task's end, not a time limit to see past
  policy_kwargs: "dict(sigma_init=2.0, bandwidth='range', linear=False)"
