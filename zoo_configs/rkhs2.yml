# Tuned entries of PaperRKHSActorCritic (zoo key rkhs2), the paper's Algorithm 1.

rkhs/MountainCar-v0:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  n_episodes: 20
  step_size: 'importance'
  gradient: vanilla
  min_ess_fraction: 0.3
  sigma_mode: decay
  sigma_decay: 0.99
  max_centres: 100
  tolerance: 0.0
  bootstrap_truncated: false  # the 100-step horizon is the task's end, not a time limit to see past
  policy_kwargs: "dict(sigma_init=2.0, bandwidth='range', linear=False)"

# Searched at 30k steps on seeds 0-2 from the defaults (median 306): batches of 400, 800 and 1200
# steps, 20 epochs, step KL 0.01 with trust region 0.05, sigma_lr 0.5, gamma 0.95 and 0.97, lambda
# 0.9, and their pairs (13 settings). gamma 0.97 alone was the most even (357, 358, 353): the
# 400-step episode is long against the 100-step horizon of gamma 0.99, whose value function is
# still poor at this budget.
# rkhs/PendulumSwingup-v0 measured (results/suite/zoo/pendulum_30k/pendulum/rkhs_ac): seeds 0-2; 30k
# env steps, deterministic evaluation on 20 episodes every 3k steps: final returns 356.56, 357.82,
# 353.35 (mean 355.91, median 356.56 = 97% of the DP optimum 368.8; discounted 65.84). Median curve:
# 152.8 at 3k, 209.0 at 9k, 268.2 at 15k, 281.7 at 18k, 335.4 at 24k, 356.6 at 30k.
