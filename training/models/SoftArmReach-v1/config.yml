env_id: SoftArmReach-v1
algo: sac
seed: 4
timesteps: 1000000
n_envs: 1
vec_env: DummyVecEnv
env_kwargs:
  shaping_gamma: 0.99
train_env_kwargs:
  shaping_gamma: 0.99
hyperparams:
  n_timesteps: 1000000
  policy: MlpPolicy
  env_kwargs: {}
  n_steps: 3
  normalize:
    norm_obs: true
    norm_reward: false
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  target_entropy: -4.0
  ent_coef: 0.0005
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
eval_freq: 5000
eval_episodes: 10
warm_start: training/models/SoftArmReach-v0
command: training/train.py --env SoftArmReach-v1 --algo sac --seed 4 --max-minutes
  10 --warm-start training/models/SoftArmReach-v0 --eval-freq 5000 --eval-episodes
  10 --log-folder /work/study/final/logs_reach --no-progress --ship /work/study/final/reach_s4
  --ship-best
argv:
- --env
- SoftArmReach-v1
- --algo
- sac
- --seed
- '4'
- --log-folder
- /work/study/final/logs_reach
- --eval-freq
- '5000'
- --eval-episodes
- '10'
- --no-progress
- --max-minutes
- '10.0'
- --ship
- /work/study/final/reach_s4
- --ship-best
- --warm-start
- training/models/SoftArmReach-v0
started: '2026-12-21T16:08:12'
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  mujoco: 4.0.1
wall_time_s: 600.0
trained_timesteps: 31741
steps_per_second: 52.9
steps_per_second_learning: 49.9
max_minutes: 10.0
stopped_by_wall_clock: true
finished: '2026-12-21T16:18:15'
shipped_checkpoint:
  file: best_model.zip of the run (EvalCallback best on its own seeds 10000+)
  timesteps: 30000
  eval_return: -19.572456600000002
