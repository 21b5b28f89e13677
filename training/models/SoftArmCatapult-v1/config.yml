env_id: SoftArmCatapult-v1
algo: sac
seed: 4
timesteps: 1000000
n_envs: 1
vec_env: DummyVecEnv
env_kwargs:
  shaping_gamma: 0.995
train_env_kwargs:
  shaping_gamma: 0.995
  start_wind_up: 1.2
  fast_flight: true
hyperparams:
  n_timesteps: 1000000
  policy: MlpPolicy
  train_env_kwargs:
    start_wind_up: 1.2
    fast_flight: true
  ent_coef: 0.001
  n_steps: 5
  normalize:
    norm_obs: true
    norm_reward: false
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  gamma: 0.995
  tau: 0.005
  train_freq: 1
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
  gamma: 0.995
eval_freq: 5000
eval_episodes: 10
warm_start: training/models/SoftArmCatapult-v0
command: training/train.py --env SoftArmCatapult-v1 --algo sac --seed 4 --max-minutes
  10 --warm-start training/models/SoftArmCatapult-v0 --eval-freq 5000 --eval-episodes
  10 --log-folder /work/study/final/logs_cat --no-progress --ship /work/study/final/cat_s4
  --ship-best
argv:
- --env
- SoftArmCatapult-v1
- --algo
- sac
- --seed
- '4'
- --log-folder
- /work/study/final/logs_cat
- --eval-freq
- '5000'
- --eval-episodes
- '10'
- --no-progress
- --max-minutes
- '10.0'
- --ship
- /work/study/final/cat_s4
- --ship-best
- --warm-start
- training/models/SoftArmCatapult-v0
started: '2026-12-21T16:07:25'
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
  mujoco: 4.0.1
wall_time_s: 600.0
trained_timesteps: 37922
steps_per_second: 63.2
steps_per_second_learning: 55.8
max_minutes: 10.0
stopped_by_wall_clock: true
finished: '2026-12-21T16:17:28'
shipped_checkpoint:
  file: best_model.zip of the run (EvalCallback best on its own seeds 10000+)
  timesteps: 35000
  eval_return: 3.7887605
