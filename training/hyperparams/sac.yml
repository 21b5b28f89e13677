# SAC hyperparameters, keyed by env id (rl-baselines3-zoo layout).
# Keys other than n_timesteps / n_envs / normalize / env_kwargs / eval_* are SAC constructor args.
# How they were chosen: start from the zoo's MuJoCo SAC settings (lr 3e-4, batch 256, tau 0.005,
# auto entropy), then shrink what the 2-core CPU budget (~1 h per run) cannot afford: 128-unit
# nets instead of 256 (the observations are 15-20 low-level features; a 128x128 critic fits the
# short-run curves as well), and one gradient step per FOUR env steps: on the shared 2-core
# machine one SAC update costs ~50 ms (torch op overhead under contention, measured with
# 64- to 256-unit nets alike), so a 1:1 update ratio caps training at ~20 env steps/s, i.e.
# ~70k steps an hour; 1:4 trades sample efficiency for ~3x more experience in the same hour.
# gamma = 0.99 matches the envs' default shaping_gamma (train.py passes gamma to shaping_gamma so
# the potential-based shaping stays policy invariant).

SoftArmCatapult-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  # Session 2 (env changed after session 1's four failed runs, see training/RESULTS.md): the
  # release needs a1 > 0.9 on two consecutive steps (accidental releases ~1/200 a step at SAC's
  # start instead of ~1/2), the shaping potentials are non-negative and frozen after the release
  # (no release bonus, no survival bonus), and episodes have 300 steps. The reward is the env
  # default: the landing distance alone (no shaping; a third run with landing + snap + energy
  # potentials, weight 1 each, and exploring starts learned in 65k steps never to release: the
  # potentials are refunded at the landing, so a throw's immediate rewards there are -2 l).
  # Exploring starts: potential-based shaping leaves every advantage unchanged, so it cannot
  # make a policy that does not turn the clamp start turning it (a second run of this session,
  # gamma 0.998, shaping only: 80k steps, clamp speed ~0, never past 0.25 pi). The training
  # envs therefore start part of the way through the motor's wind-up (U(0, 0.95 alpha_s) at full
  # speed; up to 1.2 alpha_s, so that ~1 start in 6 is in the middle of the snap-back), so that
  # snaps and throws are met from the first episodes; the EvalCallback and every evaluation
  # start from rest (start_wind_up = 0, the task). A fourth run (unshaped, wind-up to 0.95
  # alpha_s) released in 15 of its first 40 episodes, mostly before the snap (mean 0.17 l, some
  # backwards), then learned never to release within 26k steps: releases during a snap were too
  # rare to be learned from. Two runs with wind-up to 1.2 alpha_s (release thresholds 0.5 and
  # 0.9) learned the same within 20k steps. Hence also fast_flight: the flight is simulated
  # inside the release step, so the landing distance is the immediate reward of the release
  # decision instead of a reward ~30 steps later that the critic must bootstrap towards.
  train_env_kwargs: {start_wind_up: 1.2, fast_flight: true}
  # A fixed, small entropy coefficient: with SAC's automatic one (0.03-0.1 here) the entropy
  # bonus, paid for every step an episode lasts, made holding on worth more than any early
  # throw, and the runs above learned never to release. 0.001 x ~2 nats x 250 steps ~ 0.5 l,
  # less than a good throw (the run that used it is the shipped agent).
  ent_coef: 0.001
  # 5-step returns carry the landing reward (~30 steps after the release) back faster.
  n_steps: 5
  # Observations mix angles, speeds and landing predictions of different scales.
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 5000
  # gamma 0.998, not 0.99: the snap throw lands ~170 steps into an episode, and at 0.99 its
  # 4 l is worth 4 * 0.99^170 = 0.72 at the start, barely more than releasing at once near
  # the rigid-arm optimum (0.9 l after ~45 steps: 0.57); a first run of this session (60k
  # steps) settled there. At 0.998 the throw is worth 2.8 against 0.8; with fast_flight (no
  # flight steps) 0.995 gives 4 * 0.995^140 = 1.99 against 0.9 * 0.995^15 = 0.84.
  gamma: 0.995
  tau: 0.005
  # One update per env step: on an idle core a SAC update costs a few ms, so the 1:4 ratio that
  # session 1's loaded machine forced is no longer needed.
  train_freq: 1
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  eval_episodes: 10

SoftArmReach-v0:
  n_timesteps: 1000000
  policy: MlpPolicy
  # One agent for both target distributions: trained on target_mode=mixed, evaluated on
  # workspace targets (success) and on optimal-mode targets (final length vs l*).
  # Session 3 tried, on top of these settings, the env's length_weight, action_mode=setpoint,
  # reaching_arm_observation and training episodes that go on after a success (runs 7-11 of
  # training/RESULTS.md): each did worse than without then; the setpoint mode and the reaching
  # arm are not used. Session 4: length_weight 1 and 3 alone traded reaching for l* (runs 16-17).
  # precision_observation (session 4, run 14): the error and tip speed in units of the success
  # condition; without them the agents stopped 1.5-3 cm short with near-zero actions.
  # Session 5 (run 18, shipped): the optimal-length task is posed by the success condition itself
  # (optimal_length_tolerance 0.05: an optimal-mode target counts as reached only with |l - l*| /
  # l* < 5 %; before, the episode ended at the first success whatever the length, so no per-step
  # length term could ask for the final length), the length term guides the length on the way
  # (length_weight 1; 3 in run 19 did as well on length but reached 2 % fewer targets on the
  # validation seeds), and the agent observes l* of the target (optimal_length_observation).
  env_kwargs:
    target_mode: mixed
    precision_observation: true
    optimal_length_tolerance: 0.05
    optimal_length_observation: true
    length_weight: 1.0
  # 3-step returns carry the success bonus (+10, terminal) back faster than 1-step TD; a first
  # 1-step run reached a mean evaluation distance of only ~0.25 L after 40k steps (25 min).
  n_steps: 3
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.0003
  buffer_size: 300000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  # Success needs |tip - target| < 1 cm and a tip speed < 5 cm/s; session 1's run with SAC's
  # default target entropy (-dim A = -2) settled at ~5 cm. A lower target entropy lets the
  # training policy become precise enough to meet the success condition it is rewarded for.
  target_entropy: -4.0
  # A fixed, small entropy coefficient, as for the Catapult: the automatic one (~0.006 here)
  # kept the training policy too noisy to stop at a target; with 0.0005 a 28-minute run reached
  # 50-70 % evaluation success (10 episodes) where the 55-minute automatic one peaked at 20 %.
  # (target_entropy is then unused.)
  ent_coef: 0.0005
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  # 200-step episodes: 10 evaluation episodes keep the EvalCallback at a few % of the hour.
  eval_episodes: 10

SoftArmSleeve-v0:
  # Not tuned (one run, 15 min, held 93 % of 100 held-out episodes): the settings of Reach
  # (3-step returns, 1:4 update ratio) worked at the first try.
  n_timesteps: 100000
  policy: MlpPolicy
  n_steps: 3
  normalize: {norm_obs: true, norm_reward: false}
  learning_rate: 0.0003
  buffer_size: 100000
  batch_size: 256
  learning_starts: 2000
  gamma: 0.99
  tau: 0.005
  train_freq: 4
  gradient_steps: 1
  policy_kwargs: {net_arch: [128, 128]}
  eval_freq: 10000
  eval_episodes: 10
