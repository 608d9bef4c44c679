# RKHSSAC for rl-baselines3-zoo: Soft Actor-Critic with a kernel actor.
#   python -m sb3_rkhs.zoo train --algo rkhs_sac --env Pendulum-v1 -tb runs/
#
# Keys other than n_timesteps, n_envs, env_kwargs, normalize, env_wrapper and callback go to the
# RKHSSAC constructor (see its docstring and docs/rkhs_sac.md); policy_kwargs holds the actor's
# kernel, bandwidth_scale, linear and sigma_init and the critics' net_arch. These entries run the
# constructor's defaults at the budgets of the targets in docs/rkhs_sac.md; -optimize samples
# gamma, the critics' and the actor's steps, the dictionary's budget and growth, the minibatch, the
# warm-up, the bandwidth scale and sigma_init (sb3_rkhs/hyperparams.py).

Pendulum-v1:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'

rkhs/PendulumSwingup-v0:
  n_timesteps: 10000
  policy: 'RKHSSACPolicy'

InvertedPendulum-v5:
  n_timesteps: 20000
  policy: 'RKHSSACPolicy'

InvertedDoublePendulum-v5:
  n_timesteps: 50000
  policy: 'RKHSSACPolicy'

HalfCheetah-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'

Hopper-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'

Walker2d-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'

Ant-v5:
  n_timesteps: 100000
  policy: 'RKHSSACPolicy'
