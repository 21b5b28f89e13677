env_id: SoftArmSleeve-v0
algo: sac
seed: 0
timesteps: 100000
n_envs: 1
vec_env: DummyVecEnv
env_kwargs: {}
train_env_kwargs: {}
hyperparams:
  n_timesteps: 100000
  policy: MlpPolicy
  n_steps: 3
  normalize:
    norm_obs: true
    norm_reward: false
  learning_rate: 0.0003
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 4
  gradient_steps: 1
  policy_kwargs:
    net_arch:
    - 128
    - 128
  eval_freq: 10000
  eval_episodes: 10
normalize:
  norm_obs: true
  norm_reward: false
  gamma: 0.99
eval_freq: 10000
eval_episodes: 10
command: training/train.py --env SoftArmSleeve-v0 --algo sac --seed 0 --max-minutes
  30 --log-folder training/logs --torch-threads 1 --no-progress --ship training/models/SoftArmSleeve-v0
  --ship-best --final-eval 100
started: '2026-12-16T19:10:07'
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
wall_time_s: 715.7
trained_timesteps: 100000
max_minutes: 30.0
stopped_by_wall_clock: false
finished: '2026-12-16T19:22:04'
shipped_checkpoint:
  file: best_model.zip of the run (EvalCallback best on its own seeds 10000+)
  timesteps: 90000
  eval_return: 183.70470830000002
