# TD3 hyperparameters, keyed by env id (rl-baselines3-zoo layout).
# How they were chosen: the zoo's MuJoCo TD3 settings (lr 1e-3, batch 256, Gaussian exploration
# noise 0.1) with the same CPU-budget reductions as sac.yml (128-unit nets, one gradient step per
# two env steps). Noise 0.2 on Catapult: the release trigger is a threshold on action[1], and a
# wider noise explores release timings early on.

SoftArmCatapult-v0:
  n_timesteps: 150000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 2
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.2
  policy_kwargs: {net_arch: [128, 128]}

SoftArmReach-v0:
  n_timesteps: 200000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.001
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 2
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
  policy_kwargs: {net_arch: [128, 128]}

SoftArmSleeve-v0:
  n_timesteps: 100000
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.001
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 2
  gradient_steps: 1
  noise_type: normal
  noise_std: 0.1
  policy_kwargs: {net_arch: [128, 128]}
