# TD3 hyperparameters, keyed by env id (rl-baselines3-zoo layout): one line of why per setting.
# Start: the zoo's MuJoCo TD3 (lr 1e-3, batch 256, Gaussian exploration noise 0.1).

SoftArmCatapult-v0: &catapult
  n_timesteps: 150000  # untuned budget
  policy: MlpPolicy  # flat observation vector
  normalize: {norm_obs: true, norm_reward: false}  # observations of different scales
  learning_rate: 0.001  # zoo default
  buffer_size: 200000  # holds the whole run
  batch_size: 256  # zoo default
  learning_starts: 2000  # ~7 random episodes first
  gamma: 0.99  # zoo default
  tau: 0.005  # zoo default
  train_freq: 2  # one update per two env steps: the CPU budget
  gradient_steps: 1  # one update per train_freq steps
  noise_type: normal  # zoo default
  noise_std: 0.2  # wider than the zoo's: the release is a threshold on action[1], and more noise explores release timings
  policy_kwargs: {net_arch: [128, 128]}  # half the zoo's width, as in sac.yml

SoftArmReach-v0: &reach
  n_timesteps: 200000  # untuned budget
  policy: MlpPolicy  # flat observation vector
  normalize: {norm_obs: true, norm_reward: false}  # observations of different scales
  learning_rate: 0.001  # zoo default
  buffer_size: 200000  # holds the whole run
  batch_size: 256  # zoo default
  learning_starts: 2000  # 10 random episodes first
  gamma: 0.99  # 200-step episodes
  tau: 0.005  # zoo default
  train_freq: 2  # one update per two env steps: the CPU budget
  gradient_steps: 1  # one update per train_freq steps
  noise_type: normal  # zoo default
  noise_std: 0.1  # zoo default
  policy_kwargs: {net_arch: [128, 128]}  # half the zoo's width, as in sac.yml

SoftArmSleeve-v0: &sleeve
  n_timesteps: 100000  # untuned budget
  policy: MlpPolicy  # flat observation vector
  normalize: {norm_obs: true, norm_reward: false}  # observations of different scales
  learning_rate: 0.001  # zoo default
  buffer_size: 100000  # holds the whole run
  batch_size: 256  # zoo default
  learning_starts: 2000  # 10 random episodes first
  gamma: 0.99  # 200-step episodes
  tau: 0.005  # zoo default
  train_freq: 2  # one update per two env steps: the CPU budget
  gradient_steps: 1  # one update per train_freq steps
  noise_type: normal  # zoo default
  noise_std: 0.1  # zoo default
  policy_kwargs: {net_arch: [128, 128]}  # half the zoo's width, as in sac.yml

# The -v1 ids: the same settings; their registered defaults already are the task settings above.
SoftArmCatapult-v1: *catapult
SoftArmReach-v1: *reach
SoftArmSleeve-v1: *sleeve
