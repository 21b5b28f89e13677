# SAC hyperparameters, keyed by env id (rl-baselines3-zoo layout).
# Keys other than n_timesteps / n_envs / normalize / env_kwargs / eval_* are SAC constructor args.
# How they were chosen: start from the zoo's MuJoCo SAC settings (lr 3e-4, batch 256, tau 0.005,
# auto entropy), then shrink what the 2-core CPU budget (~1 h per run) cannot afford: 128-unit
# nets instead of 256 (the observations are 15-20 low-level features; a 128x128 critic fits the
# short-run curves as well), and one gradient step per FOUR env steps: on the shared 2-core
# machine one SAC update costs ~50 ms (torch op overhead under contention, measured with
# 64- to 256-unit nets alike), so a 1:1 update ratio caps training at ~20 env steps/s, i.e.
# ~70k steps an hour; 1:4 trades sample efficiency for ~3x more experience in the same hour.
# gamma = 0.99 matches the envs' default shaping_gamma (train.py passes gamma to shaping_gamma so
# the potential-based shaping stays policy invariant).

SoftArmCatapult-v0:
  n_timesteps: 150000
  policy: MlpPolicy
  # Exploration is the hard part: a random clamp speed is a random walk that never reaches
  # alpha_s (1.35 pi at P/Pcr = 3, ~106 steps at full speed) within the 200-step limit, and a
  # first run with only the default landing shaping (40k steps) learned to hold the mass but never
  # rotated through the snap. The env's own potential-based shaping from the analysis (snap angle
  # and stored energy) gives the rotation an immediate signal; 5-step returns carry the landing
  # reward back to the release decision.
  # The release is irreversible and fires at action[1] > release_threshold: with the default 0,
  # SAC's high-entropy start releases within ~15 steps in every episode (second run, 15k steps:
  # 1000 episodes, mean length 15, none past the snap). With 0.99 (third run, 50k steps) the
  # agent stopped releasing altogether: the snap potential is <= 0, and with shaping_gamma < 1 a
  # constant negative potential pays (1 - gamma) |Phi| a step for merely holding on, a survival
  # bonus the time limit makes real; the deterministic policy sat still and never threw.
  # Hence release_threshold 0.9 (accidental releases ~7 % a step at the start, and the policy
  # can still reach the trigger) and shaping_gamma 1 (pure differences, no survival bonus; the
  # residual (1 - gamma) bias favours states of high potential, i.e. near the snap).
  env_kwargs: {snap_shaping_weight: 1.0, energy_shaping_weight: 0.5, release_threshold: 0.9, shaping_gamma: 1.0}
  n_steps: 5
  # Observations mix angles, speeds and landing predictions of different scales.
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.0003
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 4
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  eval_episodes: 10

SoftArmReach-v0:
  n_timesteps: 200000
  policy: MlpPolicy
  # 3-step returns carry the success bonus (+10, terminal) back faster than 1-step TD; a first
  # 1-step run reached a mean evaluation distance of only ~0.25 L after 40k steps (25 min).
  n_steps: 3
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.0003
  buffer_size: 200000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 4
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  # 200-step episodes: 5 evaluation episodes keep the EvalCallback at ~10 % of the hour.
  eval_episodes: 5

SoftArmSleeve-v0:
  # Not tuned (one run, 15 min, held 93 % of 100 held-out episodes): the settings of Reach
  # (3-step returns, 1:4 update ratio) worked at the first try.
  n_timesteps: 100000
  policy: MlpPolicy
  n_steps: 3
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.0003
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 4
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  eval_episodes: 10
