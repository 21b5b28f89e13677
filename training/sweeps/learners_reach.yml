# The learner study on SoftArmReach-v1 (mixed targets, scored on workspace and optimal-length
# targets): the same wall-clock budget per seed for every learner. One command:
#   python training/sweep.py training/sweeps/learners_reach.yml --num-cpus 1
name: learners_reach
env: SoftArmReach-v1
search: grid
metric: success_rate
mode: max
cpus_per_trial: 1
train: {max_minutes: 10, eval_freq: 25000, eval_episodes: 10, torch_threads: 1}
evaluation: {episodes: 100, seed: 1000000, baselines: true}
learners:
  sac: {algo: sac}
  sac_update_every_8: {algo: sac, hyperparams: {train_freq: 8}}
  sac_warm_v0: {algo: sac, train: {warm_start: training/models/SoftArmReach-v0}}
  tqc: {algo: tqc}
  crossq: {algo: crossq}
  ppo_8_envs:
    algo: ppo
    train: {n_envs: 8, vec_env: dummy}
    hyperparams: {n_steps: 256, batch_size: 256}
  ppo_16_envs:
    algo: ppo
    train: {n_envs: 16, vec_env: dummy}
    hyperparams: {n_steps: 128, batch_size: 256}
space:
  learner: {grid: [sac, sac_update_every_8, sac_warm_v0, tqc, crossq, ppo_8_envs, ppo_16_envs]}
  seed: {grid: [0, 1]}
