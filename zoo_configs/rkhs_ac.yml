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

rkhs/Toy-v0:
  n_timesteps: 10000
  policy: 'RKHSPolicy'
  max_centres: 20
  gamma: 0.99
  n_episodes: 10
  step_size: 'importance'
  sigma_init: 0.5
  sigma_decay: 0.93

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

rkhs/PendulumSwingup-v0:
  n_timesteps: 1000000  # untuned: to be measured
  policy: 'RKHSPolicy'
  max_centres: 100
  gamma: 0.99
  n_episodes: 10  # untuned: to be measured
  step_size: 'importance'  # untuned: to be measured
  sigma_init: 0.5  # untuned: to be measured
  sigma_decay: 0.93  # untuned: to be measured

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
