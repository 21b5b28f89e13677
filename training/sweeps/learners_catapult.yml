# The learner study on SoftArmCatapult-v1: every learner gets the same wall-clock budget per seed
# (train.max_minutes), one training per CPU (cpus_per_trial 1, one torch thread), and the same
# 100 held-out episodes at the mixed loads and at five fixed loads, against the scripted throw and
# the best open-loop throw of each load. One command:
#   python training/sweep.py training/sweeps/learners_catapult.yml --num-cpus 1
# (--num-cpus 2: two trials at once; say so when reporting wall-clock results.)
name: learners_catapult
env: SoftArmCatapult-v1
search: grid
metric: mean_landing_distance
mode: max
cpus_per_trial: 1
# The step budget is an upper bound; the wall clock ends each run. Evaluations every ~2 min.
train: {max_minutes: 10, eval_freq: 25000, eval_episodes: 10, torch_threads: 1}
evaluation:
  {episodes: 100, seed: 1000000, baselines: true, load_ratios: [1.5, 2, 3, 5, 8], open_loop: true,
   open_loop_table: training/models/SoftArmCatapult-v1/open_loop.json}
learners:
  sac: {algo: sac}  # hyperparams/sac.yml: one update of a [128, 128] net per env step
  sac_update_every_8: {algo: sac, hyperparams: {train_freq: 8}}  # 8x the samples per update
  sac_warm_v0: {algo: sac, train: {warm_start: training/models/SoftArmCatapult-v0}}  # same spaces
  tqc: {algo: tqc}  # hyperparams/tqc.yml
  crossq: {algo: crossq}  # hyperparams/crossq.yml, a 256-wide critic
  ppo_8_envs:  # 8 envs in one process: cheap batched updates, many samples
    algo: ppo
    train: {n_envs: 8, vec_env: dummy}
    hyperparams: {n_steps: 256, batch_size: 256, normalize: {norm_obs: true, norm_reward: false}}
  ppo_16_envs:
    algo: ppo
    train: {n_envs: 16, vec_env: dummy}
    hyperparams: {n_steps: 128, batch_size: 256, normalize: {norm_obs: true, norm_reward: false}}
space:
  learner: {grid: [sac, sac_update_every_8, sac_warm_v0, tqc, crossq, ppo_8_envs, ppo_16_envs]}
  seed: {grid: [0, 1]}
