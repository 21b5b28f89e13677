# SoftArmCatapult-v1, the registered task: SAC of hyperparams/sac.yml over 5 training seeds; the
# results table (IQM and 95 % CI across seeds) comes from one command:
#   python training/sweep.py training/sweeps/catapult.yml
name: catapult_sac_5_seeds
env: SoftArmCatapult-v1
algo: sac
# A fixed step budget, not a wall-clock one, so that seeds and machines compare: the steps the
# shipped seeds trained in their 25-30 min on two shared cores.
timesteps: 52000
search: grid
metric: mean_landing_distance
mode: max
cpus_per_trial: 1
train: {eval_freq: 10000, eval_episodes: 10}
# 100 held-out episodes (seeds 1000000..), the agent and the baselines on the same ones.
# At each fixed load as well, with the best open-loop throw (searched once per load, kept in the table).
evaluation:
  {episodes: 100, seed: 1000000, baselines: true, load_ratios: [1.5, 2, 3, 5, 8], open_loop: true,
   open_loop_table: training/models/SoftArmCatapult-v1/open_loop.json}
space:
  seed: {grid: [0, 1, 2, 3, 4]}
