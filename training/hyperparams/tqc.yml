# TQC (sb3-contrib) hyperparameters, keyed by env id (rl-baselines3-zoo layout): the SAC settings of
# sac.yml for the same task, with TQC's distributional critics (the zoo's 25 quantiles, 2 drop per
# net). Screened in the learner study (training/RESULTS.md).

SoftArmCatapult-v1:
  n_timesteps: 1000000  # an upper bound: runs are cut by --max-minutes or --timesteps
  policy: MlpPolicy
  train_env_kwargs: {start_wind_up: 1.2, fast_flight: true}  # as for SAC
  ent_coef: 0.001  # as for SAC: the automatic one kept agents from releasing
  n_steps: 5  # as for SAC
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.995
  tau: 0.005
  top_quantiles_to_drop_per_net: 2  # zoo default
  policy_kwargs: {net_arch: [128, 128], n_quantiles: 25}
  eval_freq: 10000
  eval_episodes: 10

SoftArmReach-v1:
  n_timesteps: 1000000
  policy: MlpPolicy
  env_kwargs: {}
  n_steps: 3  # as for SAC
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  ent_coef: 0.0005  # as for SAC
  top_quantiles_to_drop_per_net: 2
  policy_kwargs: {net_arch: [128, 128], n_quantiles: 25}
  eval_freq: 10000
  eval_episodes: 10
