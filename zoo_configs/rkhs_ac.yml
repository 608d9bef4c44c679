# RKHSActorCritic (compatible RKHS actor-critic, Lever & Stafford AISTATS 2015) for rl-baselines3-zoo:
#   python -m sb3_rkhs.zoo train --algo rkhs_ac --env rkhs/Toy-v0 -conf zoo_configs/rkhs_ac.yml -tb runs/
#
# Keys other than n_timesteps, n_envs, env_kwargs, normalize, env_wrapper and callback go to the
# RKHSActorCritic constructor (see its docstring). policy_kwargs is a Python expression that the zoo
# evaluates, e.g. "dict(kernel='rbf', bandwidth='range', bandwidth_scale=1.0)". The zoo converts
# only its own schedule keys (learning_rate, clip_range, ...); step_size and sigma_init take
# "lin_X" strings themselves (sigma_init needs sigma_mode: schedule), e.g.
#   sigma_mode: schedule
#   sigma_init: lin_0.5
# -optimize samples bandwidth_scale (in policy_kwargs, which then replaces the entry's), sigma_init,
# sigma_decay, n_episodes, max_centres, tolerance and step_size (sb3_rkhs/hyperparams.py).
# Centre budgets and gamma are the paper's; the horizons are set by the envs' registration.

# Measured with `python benchmarks/zoo_targets.py --envs toy,mountaincar --seeds 5` (every env step
# counted; deterministic evaluation on 50 episodes at 20 points per run; optimum = fine-grid DP).

# Toy, seeds 0-4, 10k steps: median final return 16.84 (99.6% of 16.90), discounted 15.14;
# median steps to 95% of the optimum 3600 (target <= 10k: PASS).
rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  max_centres: 20
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  sigma_init: 0.5
  sigma_decay: 0.93

# MountainCar, seeds 0-4, 200k steps: median final return 13.79 (67% of 20.71), discounted 6.10;
# best per seed 15.84, 17.56, 11.18, 18.06, 16.47 (at 200k, 40k, 190k, 100k, 110k steps): 90% is not
# reached (target: FAIL). With bootstrap_truncated true the median final return was 14.49 (70%),
# with one seed collapsing to 2.84 after peaking at 12.08. Not yet tuned further.
rkhs/MountainCar-v0:
  n_timesteps: 200000
  policy: 'RKHSPolicy'
  max_centres: 50
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  sigma_init: 2.0   # 2 half-ranges, clipped by the env: near bang-bang exploration (0.5 and 1.0 stalled at 3% and 70%)
  sigma_decay: 0.99
  tolerance: 0.0    # always use the whole budget of 50 centres
  bootstrap_truncated: false  # the 100-step horizon is the task's end, not a time limit to see past

# PendulumSwingup: not yet measured over 5 seeds. Single-seed probes (seed 0, 1M steps, 3 evaluation
# episodes, constructor defaults plus sigma_init 1.0): sigma_decay 0.99 peaked at 52.0 discounted
# (330 undiscounted) at 400k steps and fell to 31.2 at 1M; sigma_decay 0.98 plateaued at 45.0
# (254.3) and ended at 40.4. The target (60 discounted within 1M) is not reached yet.
rkhs/PendulumSwingup-v0:
  n_timesteps: 1000000  # untuned: to be measured
  policy: 'RKHSPolicy'
  max_centres: 100
  gamma: 0.99
  n_episodes: 10  # untuned: to be measured
  step_size: 'importance'  # untuned: to be measured
  sigma_init: 0.5  # untuned: to be measured
  sigma_decay: 0.93  # untuned: to be measured

# Quadcopter race, seeds 0-2, 30k steps, 10 evaluation episodes (benchmarks/zoo_targets.py --envs
# quadcopter --seeds 3 --quadcopter-steps 30000 --eval-episodes 10 --evals 10): this entry 17.01,
# 18.12, 14.17 (mean 16.43); PPO (SB3 defaults) 28.01, 30.56, 29.08 (mean 29.22); SAC (SB3 defaults)
# 6.30, 7.50, 32.46 (mean 15.42): FAIL against PPO. Single-seed probes with the constructor
# defaults: bandwidth_scale 2 and 5 reached 20.5 at 30k steps, bandwidth_scale 0.3 only 9.7.
rkhs/Quadcopter-v0:
  n_timesteps: 200000  # untuned: to be measured
  policy: 'RKHSPolicy'
  max_centres: 100
  gamma: 0.99
  n_episodes: 10  # untuned: to be measured
  step_size: 'importance'  # untuned: to be measured
  sigma_init: 0.5  # untuned: to be measured
  sigma_decay: 0.93  # untuned: to be measured

# A standard Gymnasium task (horizon 200), to show that any Box-action env works.
Pendulum-v1:
  n_timesteps: 200000  # untuned: to be measured
  policy: 'RKHSPolicy'
  max_centres: 100
  gamma: 0.99
  n_episodes: 10  # untuned: to be measured
  policy_kwargs: "dict(bandwidth='range', bandwidth_scale=1.0)"  # untuned: to be measured
