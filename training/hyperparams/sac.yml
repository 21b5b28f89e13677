# SAC hyperparameters, keyed by env id (rl-baselines3-zoo layout): one line of why per setting.
# Keys other than n_timesteps / n_envs / normalize / env_kwargs / train_env_kwargs / eval_* are SAC
# constructor arguments. Start: the zoo's MuJoCo SAC (lr 3e-4, batch 256, tau 0.005); the runs
# behind each change are in training/RESULTS.md.

SoftArmCatapult-v0: &catapult
  n_timesteps: 1000000  # an upper bound: runs are cut by --max-minutes or --timesteps
  policy: MlpPolicy  # flat observation vector
  # exploring starts (winding up to 1.2 alpha_s: some starts mid-snap) and the flight inside the release step (the landing reward right at the release decision)
  train_env_kwargs: {start_wind_up: 1.2, fast_flight: true}
  ent_coef: 0.001  # fixed and small: the automatic coefficient's entropy bonus for every step held on outweighed any throw, and agents learned never to release
  n_steps: 5  # 5-step returns carry the landing reward back to the release faster
  normalize: {norm_obs: true, norm_reward: false}  # observations mix angles, speeds and landing predictions of different scales
  learning_rate: 0.0003  # zoo default
  buffer_size: 300000  # holds the whole run
  batch_size: 256  # zoo default
  learning_starts: 5000  # ~17 random episodes first, with snaps and releases among them (exploring starts)
  gamma: 0.995  # the throw lands ~140 steps in: at 0.99 it was worth little more than an early rigid-arm-like release
  tau: 0.005  # zoo default
  train_freq: 1  # one update per env step (zoo default)
  gradient_steps: 1  # one update per env step (zoo default)
  policy_kwargs: {net_arch: [128, 128]}  # half the zoo's width: 16 low-level features, and the CPU budget
  eval_freq: 10000  # ~10 evaluations per 100k steps
  eval_episodes: 10  # enough to rank checkpoints, a few % of the run's time

SoftArmReach-v0: &reach
  n_timesteps: 1000000  # an upper bound: runs are cut by --max-minutes or --timesteps
  policy: MlpPolicy  # flat observation vector
  env_kwargs:
    target_mode: mixed  # one agent for both target distributions (scored on workspace and on optimal-mode targets)
    precision_observation: true  # error and tip speed in units of the success condition: without them agents stopped 1.5-3 cm short
    optimal_length_tolerance: 0.05  # an optimal-mode target counts as reached only with the length within 5 % of l*
    optimal_length_observation: true  # the agent sees l* of its target
    length_weight: 1.0  # guides the length on the way; 3 reached fewer targets for no better length
  n_steps: 3  # 3-step returns carry the terminal success bonus back faster than 1-step TD
  normalize: {norm_obs: true, norm_reward: false}  # observations of different scales
  learning_rate: 0.0003  # zoo default
  buffer_size: 300000  # holds the whole run
  batch_size: 256  # zoo default
  learning_starts: 2000  # 10 random episodes first
  gamma: 0.99  # 200-step episodes
  tau: 0.005  # zoo default
  train_freq: 1  # one update per env step (zoo default)
  gradient_steps: 1  # one update per env step (zoo default)
  target_entropy: -4.0  # below -dim A, for a policy precise enough for the 1 cm success (unused with a fixed ent_coef)
  ent_coef: 0.0005  # fixed and small: the automatic one kept the policy too noisy to stop at a target
  policy_kwargs: {net_arch: [128, 128]}  # half the zoo's width: ~20 low-level features, and the CPU budget
  eval_freq: 10000  # ~10 evaluations per 100k steps
  eval_episodes: 10  # 200-step episodes: 10 keep the evaluations at a few % of the run's time

SoftArmSleeve-v0: &sleeve
  n_timesteps: 100000  # the first run held 93 % of 100 held-out episodes at this budget (not tuned)
  policy: MlpPolicy  # flat observation vector
  n_steps: 3  # as for Reach
  normalize: {norm_obs: true, norm_reward: false}  # observations of different scales
  learning_rate: 0.0003  # zoo default
  buffer_size: 100000  # holds the whole run
  batch_size: 256  # zoo default
  learning_starts: 2000  # 10 random episodes first
  gamma: 0.99  # 200-step episodes
  tau: 0.005  # zoo default
  train_freq: 4  # one update per four env steps: ~3x more experience per CPU hour
  gradient_steps: 1  # one update per train_freq steps
  policy_kwargs: {net_arch: [128, 128]}  # half the zoo's width, as for Reach
  eval_freq: 10000  # ~10 evaluations per run
  eval_episodes: 10  # enough to rank checkpoints

# The -v1 ids: the same settings; their classes' defaults are the task settings above, over a
# range of loads (softarm_env.envs.reach, .catapult, .sleeve).
SoftArmCatapult-v1: *catapult
SoftArmReach-v1:
  <<: *reach
  env_kwargs: {}  # the registered -v1 defaults are the -v0 agent's task, over a range of loads
SoftArmSleeve-v1: *sleeve
