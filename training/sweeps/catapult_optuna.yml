# An Optuna search (Ray Tune's OptunaSearch) on SoftArmCatapult-v1: SAC's learning rate, entropy
# coefficient and discount, 20 trials of one seed each; rerun the best with catapult.yml's seeds.
#   python training/sweep.py training/sweeps/catapult_optuna.yml
name: catapult_sac_optuna
env: SoftArmCatapult-v1
algo: sac
timesteps: 100000
search: optuna
num_samples: 20
search_seed: 0
metric: mean_landing_distance
mode: max
cpus_per_trial: 1
train: {eval_freq: 10000, eval_episodes: 10}
# No baselines: they do not depend on the agent and every trial would rerun them.
evaluation: {episodes: 100, seed: 1000000, baselines: false}
space:
  seed: 0
  hyperparams:
    learning_rate: {loguniform: [0.0001, 0.001]}
    ent_coef: {loguniform: [0.0001, 0.01]}
    gamma: {choice: [0.99, 0.995, 0.998]}
