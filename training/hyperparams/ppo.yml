# PPO hyperparameters, keyed by env id (rl-baselines3-zoo layout): one line of why per setting.
# Start: the zoo's MuJoCo PPO (GAE 0.95, clip 0.2, 10 epochs, lr 3e-4).

SoftArmCatapult-v0: &catapult
  n_timesteps: 3000000  # an upper bound: runs are cut by --max-minutes or --timesteps
  n_envs: 4  # four envs in one process (--vec-env dummy on the shared cores)
  policy: MlpPolicy  # flat observation vector
  train_env_kwargs: {start_wind_up: 1.2, fast_flight: true}  # exploring starts and the flight inside the release step, as for SAC
  normalize: {norm_obs: true, norm_reward: true}  # one landing reward per episode: reward scaling matters for the value fit
  n_steps: 1024  # 4 x 1024 steps per update: at least 14 episodes of at most 300 steps
  batch_size: 256  # 16 minibatches per epoch
  n_epochs: 10  # zoo default
  learning_rate: 0.0003  # zoo default
  gamma: 0.995  # the throw lands ~140 steps in
  gae_lambda: 0.95  # zoo default
  clip_range: 0.2  # zoo default
  ent_coef: 0.0  # no entropy bonus for holding on: why PPO was tried on the throw after SAC learned never to release
  policy_kwargs: {net_arch: [64, 64]}  # zoo default
  eval_freq: 40000  # ~75 evaluations over the budget
  eval_episodes: 10  # enough to rank checkpoints

SoftArmReach-v0: &reach
  n_timesteps: 500000  # untuned budget
  n_envs: 2  # one env per core
  policy: MlpPolicy  # flat observation vector
  normalize: {norm_obs: true, norm_reward: true}  # observations and rewards of different scales
  n_steps: 1024  # 2 x 1024 = the zoo's 2048 steps per update
  batch_size: 64  # zoo default
  n_epochs: 10  # zoo default
  learning_rate: 0.0003  # zoo default
  gamma: 0.99  # 200-step episodes
  gae_lambda: 0.95  # zoo default
  clip_range: 0.2  # zoo default
  ent_coef: 0.0  # zoo default
  policy_kwargs: {net_arch: [64, 64]}  # zoo default

SoftArmSleeve-v0: &sleeve
  n_timesteps: 300000  # untuned budget
  n_envs: 2  # one env per core
  policy: MlpPolicy  # flat observation vector
  normalize: {norm_obs: true, norm_reward: true}  # observations and rewards of different scales
  n_steps: 1024  # 2 x 1024 = the zoo's 2048 steps per update
  batch_size: 64  # zoo default
  n_epochs: 10  # zoo default
  learning_rate: 0.0003  # zoo default
  gamma: 0.99  # 200-step episodes
  gae_lambda: 0.95  # zoo default
  clip_range: 0.2  # zoo default
  ent_coef: 0.0  # zoo default
  policy_kwargs: {net_arch: [64, 64]}  # zoo default

# The -v1 ids: the same settings; their registered defaults already are the task settings above.
SoftArmCatapult-v1: *catapult
SoftArmReach-v1: *reach
SoftArmSleeve-v1: *sleeve
