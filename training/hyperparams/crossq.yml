# CrossQ (sb3-contrib) hyperparameters, keyed by env id: no target networks, batch-normalised
# critics, one update per env step. The paper's critic (2 x 2048) makes 9 env steps/s on a 2-core
# CPU; a 256-wide critic is what fits. Screened in the learner study (training/RESULTS.md).

SoftArmCatapult-v1:
  n_timesteps: 1000000
  policy: MlpPolicy
  train_env_kwargs: {start_wind_up: 1.2, fast_flight: true}  # as for SAC
  ent_coef: 0.001  # as for SAC
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.001  # CrossQ's default
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.995
  policy_kwargs: {net_arch: {pi: [128, 128], qf: [256, 256]}}  # narrow enough for this CPU
  eval_freq: 10000
  eval_episodes: 10

SoftArmReach-v1:
  n_timesteps: 1000000
  policy: MlpPolicy
  env_kwargs: {}
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.001
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  ent_coef: 0.0005  # as for SAC
  policy_kwargs: {net_arch: {pi: [128, 128], qf: [256, 256]}}
  eval_freq: 10000
  eval_episodes: 10
