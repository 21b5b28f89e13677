env_id: SoftArmSleeve-v0
algo: sac
seed: 0
timesteps: 100000
n_envs: 1
vec_env: DummyVecEnv
env_kwargs: {}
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
  16 --log-folder training/logs
started: '2026-12-13T23:56:48'
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
wall_time_s: 898.4
trained_timesteps: 100000
max_minutes: 16.0
stopped_by_wall_clock: false
finished: '2026-12-14T00:11:53'
shipped_checkpoint:
  file: best_model.zip of the run (EvalCallback best on its own seeds 10000+)
  timesteps: 40000
  eval_return: 184.7796415
