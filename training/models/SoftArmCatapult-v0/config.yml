env_id: SoftArmCatapult-v0
algo: sac
seed: 0
timesteps: 150000
n_envs: 1
vec_env: DummyVecEnv
env_kwargs:
  snap_shaping_weight: 1.0
  energy_shaping_weight: 0.5
  release_threshold: 0.9
  shaping_gamma: 1.0
hyperparams:
  n_timesteps: 150000
  policy: MlpPolicy
  env_kwargs:
    snap_shaping_weight: 1.0
    energy_shaping_weight: 0.5
    release_threshold: 0.9
    shaping_gamma: 1.0
  n_steps: 5
  normalize:
    norm_obs: true
    norm_reward: false
  learning_rate: 0.0003
  buffer_size: 200000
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
command: training/train.py --env SoftArmCatapult-v0 --algo sac --seed 0 --max-minutes
  22 --log-folder training/logs
started: '2026-12-13T23:45:09'
versions:
  python: 3.11.7
  stable_baselines3: 2.9.2
  torch: 2.13.0+cpu
  gymnasium: 1.4.0
shipped_checkpoint:
  file: best_model.zip of the run (EvalCallback best, eval seeds 10000+)
  timesteps: 50000
  eval_return: 4.352307099999999
wall_time_s: 660.0
note: run stopped by hand at ~75k steps (collapsed to immediate release, see RESULTS.md);
  shipped the best EvalCallback checkpoint
