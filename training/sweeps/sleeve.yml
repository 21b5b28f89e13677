# SoftArmSleeve-v1, the registered task: SAC of hyperparams/sac.yml over 5 training seeds; one command:
#   python training/sweep.py training/sweeps/sleeve.yml
name: sleeve_sac_5_seeds
env: SoftArmSleeve-v1
algo: sac
# n_timesteps of hyperparams/sac.yml, the steps of the shipped agent.
timesteps: 100000
search: grid
metric: success_rate
mode: max
cpus_per_trial: 1
train: {eval_freq: 10000, eval_episodes: 10}
# 100 held-out episodes (seeds 1000000..), the agent and the baseline on the same ones.
evaluation: {episodes: 100, seed: 1000000, baselines: true}
space:
  seed: {grid: [0, 1, 2, 3, 4]}
