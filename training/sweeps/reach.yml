# SoftArmReach-v1, the registered task with the env kwargs of hyperparams/sac.yml (mixed targets,
# scored on workspace and on optimal-mode targets): SAC over 5 training seeds; one command:
#   python training/sweep.py training/sweeps/reach.yml
name: reach_sac_5_seeds
env: SoftArmReach-v1
algo: sac
# A fixed step budget, not a wall-clock one, so that seeds and machines compare: about the steps
# the shipped seeds trained in their 25 min on two shared cores (65k-75k).
timesteps: 70000
search: grid
metric: success_rate
mode: max
cpus_per_trial: 1
train: {eval_freq: 10000, eval_episodes: 10}
# 100 held-out episodes (seeds 1000000..), the agent and the baselines on the same ones.
evaluation: {episodes: 100, seed: 1000000, baselines: true}
space:
  seed: {grid: [0, 1, 2, 3, 4]}
