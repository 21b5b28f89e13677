# PPO hyperparameters, keyed by env id (rl-baselines3-zoo layout).
# How they were chosen: the zoo's MuJoCo PPO settings (n_steps 2048 in total, batch 64, 10 epochs,
# GAE 0.95, clip 0.2) with VecNormalize on observations and rewards (the landing reward arrives
# once per episode and the shaping terms are small, so reward scaling matters for the value fit).
# n_envs 2: one SubprocVecEnv worker per core of the 2-core machine.

SoftArmCatapult-v0:
  # Session 2: PPO for the throw because it has no entropy bonus (ent_coef 0) and learns from
  # returns, not from a bootstrapped Q: SAC's soft value pays its entropy bonus for every step
  # an episode lasts, so releasing (which ends the episode) looked worse than holding on, and
  # six SAC runs learned never to release (training/RESULTS.md). Four envs in one process
  # (--vec-env dummy: the 2 cores are shared with other runs), exploring starts and fast_flight
  # as for SAC (see sac.yml), gamma 0.995 (the throw lands ~140 steps in).
  n_timesteps: 3000000
  n_envs: 4
  policy: MlpPolicy
  train_env_kwargs: {start_wind_up: 1.2, fast_flight: true}
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 1024
  batch_size: 256
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.995
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64]}
  eval_freq: 40000
  eval_episodes: 10

SoftArmReach-v0:
  n_timesteps: 500000
  n_envs: 2
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 1024
  batch_size: 64
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64]}

SoftArmSleeve-v0:
  n_timesteps: 300000
  n_envs: 2
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 1024
  batch_size: 64
  n_epochs: 10
  learning_rate: 0.0003
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
  policy_kwargs: {net_arch: [64, 64]}
