# RKHSActorCritic's defaults with step_kl_scaling="advantage"
InvertedDoublePendulum-v5:
  n_timesteps: 100000
  policy: 'RKHSPolicy'
  step_kl_scaling: advantage
