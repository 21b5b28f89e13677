r"""Scripted baselines for the soft-arm environments, evaluated on the environments' own metrics.

* :class:`ElasticaCatapultPolicy` (SoftArmCatapult-v0): the analysis' throw. Turn the clamp at a
  constant speed past the snap angle alpha_s(P/Pcr) (thesis ch. 4); the snap-back releases the
  stored energy E_R (ch. 5) and the mass whips forward; release it at the first maximum of the
  ballistic landing prediction (observation ``landing_prediction``) after alpha_s.
* :func:`rigid_arm_throw` (SoftArmCatapult-v0): the best throw of a *rigid* arm of the same length
  with the same clamp speed limit: the mass on a circle of radius l at speed omega_max l, released
  at the optimal angle, landing on the same ground plane. It is an upper bound for every rigid
  throw with that motor (the speed limit is reached instantly), so beating it is a fair claim.
* :class:`ElasticaReachPolicy` (SoftArmReach-v0): feed to the analytical length and turn to the
  analytical clamp angle that put the quasi-static tip on the target, then integrate the
  measured tip error into small corrections of both.
* :func:`sleeve_equilibrium_angle` (SoftArmSleeve-v0 helper): the inverse of p_eq(alpha), the
  sleeve inclination at which a load p is in quasi-static equilibrium (ch. 13). A feedback policy
  built on it (alpha -> alpha_eq(p(l)) with length and rate feedback) held the rod in at most
  1 of 8 episodes for every gain tried, so no scripted Sleeve baseline is shipped yet.
* :func:`best_open_loop_throw` (SoftArmCatapult-v0): the best throw of the simplest open-loop
  policy, a constant clamp speed with the release commanded from a fixed step on, found by
  exhaustive search on the env itself: the reference a learned throw must beat to be more than a
  timing.
* :func:`evaluate` runs a policy for N seeded episodes and returns the task metrics.
"""

from __future__ import annotations

import math

import numpy as np

from .envs.reach import SETPOINT_ANGLE

__all__ = [
    "ElasticaCatapultPolicy",
    "ElasticaReachPolicy",
    "rigid_arm_throw",
    "OpenLoopThrowPolicy",
    "open_loop_throw",
    "best_open_loop_throw",
    "sleeve_equilibrium_angle",
    "evaluate",
    "CATAPULT_SCRIPTED_SCORE",
    "REACH_SCRIPTED_SUCCESS",
]

#: Documented score of ElasticaCatapultPolicy on SoftArmCatapult-v0 with default kwargs:
#: mean landing distance / l over seeds 0..4 is at least this (checked in tests/test_envs_baselines.py).
CATAPULT_SCRIPTED_SCORE = 3.0

#: Documented score of ElasticaReachPolicy on SoftArmReach-v0 (defaults, workspace targets):
#: success rate over seeds 0..7 is at least this (measured 8 of 8; over the 100 held-out seeds of
#: training/evaluate.py 100 % on workspace and 91 % on optimal-mode targets with the feed servo's
#: armature, ``models.builder._servo_armature``: without it the chattering servo cost it 84 % and 76 %).
REACH_SCRIPTED_SUCCESS = 0.875


class ElasticaCatapultPolicy:
    """Rotate at ``speed`` (fraction of the motor limit) past alpha_s, release at the best moment.

    After the snap (observation ``snap_margin`` < 0) the mass first swings backwards, then whips
    forwards; once the ballistic landing prediction exceeds ``min_landing`` (in l), the release is
    commanded from the step at which a quadratic through the last three predictions puts their
    maximum at most ``release_hold_steps - 1`` steps ahead (the env releases after that many
    consecutive commands, acting on the state then observed), and held until the release.
    ``__call__(obs) -> action`` for SoftArmCatapult-v0; stateful: call ``reset()`` at each
    episode start.
    """

    def __init__(self, env, speed=1.0, min_landing=1.0):
        self._sl = env.unwrapped._obs_slices
        self._lead = env.unwrapped.release_hold_steps - 1
        self.speed = float(speed)
        self.min_landing = float(min_landing)
        self.reset()

    def reset(self):
        self._hist = []
        self._commanding = False

    def __call__(self, obs):
        margin = float(obs[self._sl["snap_margin"]][0])
        land = float(obs[self._sl["landing_prediction"]][0])
        if not self._commanding and margin < 0.0:
            h = self._hist
            h.append(land)
            if land > self.min_landing and len(h) >= 3:
                d1, d0 = h[-1] - h[-2], h[-2] - h[-3]
                curvature = d1 - d0
                # Steps from now to the vertex of the quadratic (the predicted maximum).
                ahead = -d1 / curvature if curvature < 0.0 else math.inf
                self._commanding = d1 < 0.0 or ahead <= self._lead + 0.5
        return np.array([self.speed, 1.0 if self._commanding else -1.0], dtype=np.float32)


def rigid_arm_throw(arm_length, max_clamp_speed, ground_depth=2.0, gravity=9.81, n=20001):
    r"""Longest landing abscissa / l of a rigid arm (length l, clamp speed <= omega) thrown ccw.

    The mass moves on the circle (x, y) = l (sin a, -cos a) with velocity omega l (cos a, sin a);
    released at clamp angle a it lands on y = -ground_depth l at
    x = l sin a + omega l cos a t, with t the positive root of -l cos a + omega l sin a t - g t^2/2
    = -ground_depth l. Maximised over a on a dense grid of [0, 2 pi). Returns (x_land / l, a_best).
    """
    a = np.linspace(0.0, 2.0 * math.pi, int(n), endpoint=False)
    ell, w, g = float(arm_length), float(max_clamp_speed), float(gravity)
    x0, y0 = ell * np.sin(a), -ell * np.cos(a)
    vx, vy = w * ell * np.cos(a), w * ell * np.sin(a)
    h = y0 + ground_depth * ell
    t = (vy + np.sqrt(vy * vy + 2.0 * g * h)) / g
    x = (x0 + vx * t) / ell
    i = int(np.argmax(x))
    return float(x[i]), float(a[i])


#: Clamp speeds (fractions of the motor limit) of the coarse grid of :func:`best_open_loop_throw`.
OPEN_LOOP_SPEEDS = (0.25, 0.5, 0.75, 1.0)
#: Spacing [control steps] of the coarse grid of release steps of :func:`best_open_loop_throw`.
OPEN_LOOP_STEP_SPACING = 5


class OpenLoopThrowPolicy:
    """Action (speed, -1) before control step ``release_step`` of the episode, (speed, +1) from it on.

    ``__call__(obs) -> action`` for SoftArmCatapult-v0 (the observation is not read); stateful:
    call ``reset()`` at each episode start. See :func:`best_open_loop_throw`.
    """

    def __init__(self, speed, release_step):
        self.speed = float(speed)
        self.release_step = int(release_step)
        self.reset()

    def reset(self):
        self._t = 0

    def __call__(self, obs):
        release = self._t >= self.release_step
        self._t += 1
        return np.array([self.speed, 1.0 if release else -1.0], dtype=np.float32)


def open_loop_throw(env, speed, release_step, seed):
    """Landing distance / l of one :class:`OpenLoopThrowPolicy` throw in the episode of ``seed``
    (0 if the mass has not landed by the episode's end)."""
    policy = OpenLoopThrowPolicy(speed, release_step)
    obs, info = env.reset(seed=int(seed))
    done = False
    while not done:
        obs, _, term, trunc, info = env.step(policy(obs))
        done = term or trunc
    return float(info.get("landing_distance", 0.0))


def best_open_loop_throw(
    env_id="SoftArmCatapult-v0",
    load_ratio=3.0,
    seeds=range(5),
    speeds=OPEN_LOOP_SPEEDS,
    release_steps=None,
    refine=2,
    **env_kwargs,
):
    r"""Best open-loop throw: a constant clamp speed, the release commanded from step k on.

    The action is (speed, -1) before step k and (speed, +1) from step k on (the env releases after
    ``release_hold_steps`` commanding steps); every throw runs on ``gym.make(env_id,
    load_ratio_range=(load_ratio, load_ratio), **env_kwargs)`` for each seed of ``seeds``, and
    is scored by its mean landing distance / l over them (one policy for all seeds: it is open
    loop). Search: every speed of ``speeds`` (fractions of the motor limit) with every release
    step of ``release_steps`` (default: every ``OPEN_LOOP_STEP_SPACING``-th step of the episode),
    then ``refine`` rounds around the best throw so far, each halving the speed spacing (the two
    neighbours of the best speed, within (0, 1]) and trying every step within the release-step
    spacing of the best step (the first round; then the spacing halves too).

    Returns a dict: ``mean_landing_distance``, ``speed``, ``release_step``, ``landing_distances``
    (per seed), ``load_ratio``, ``seeds``, ``episodes`` (throws simulated) and ``grid``: every
    throw tried as [speed, release_step, mean landing distance / l].
    """
    import gymnasium as gym

    from .envs import register_envs

    if "load_ratio_range" in env_kwargs:
        raise ValueError("pass load_ratio, not load_ratio_range: the search runs at one load ratio")
    seeds = [int(s) for s in seeds]
    if not seeds:
        raise ValueError("seeds must not be empty")
    register_envs()
    r = float(load_ratio)
    env = gym.make(env_id, load_ratio_range=(r, r), **env_kwargs)
    try:
        if release_steps is None:
            release_steps = range(0, int(env.spec.max_episode_steps), OPEN_LOOP_STEP_SPACING)
        release_steps = sorted(set(int(k) for k in release_steps))
        speeds = sorted(set(float(s) for s in speeds))
        tried = {}  # (speed, k) -> landing distances over the seeds

        def run(speed, ks):
            for k in ks:
                if (speed, k) not in tried:
                    tried[(speed, k)] = [open_loop_throw(env, speed, k, seed) for seed in seeds]

        for s in speeds:
            run(s, release_steps)
        ds = min(np.diff(speeds)) if len(speeds) > 1 else 0.5 * speeds[0]
        dk = min(np.diff(release_steps)) if len(release_steps) > 1 else 1
        for _ in range(int(refine)):
            s0, k0 = max(tried, key=lambda key: np.mean(tried[key]))
            ds, dk = 0.5 * ds, max(1, dk)
            ks = range(max(0, k0 - dk + 1), k0 + dk)
            for s in (s0 - ds, s0, s0 + ds):
                if 0.0 < s <= 1.0:
                    run(round(s, 6), ks)
            dk = max(1, dk // 2)
        (speed, k), dists = max(tried.items(), key=lambda item: np.mean(item[1]))
    finally:
        env.close()
    return {
        "mean_landing_distance": float(np.mean(dists)),
        "speed": float(speed),
        "release_step": int(k),
        "landing_distances": [float(d) for d in dists],
        "load_ratio": r,
        "seeds": seeds,
        "episodes": len(tried) * len(seeds),
        "grid": [[s, k, float(np.mean(d))] for (s, k), d in sorted(tried.items())],
    }


def evaluate(env, policy, episodes=5, seed=0):
    """Run ``policy`` for ``episodes`` seeded episodes; return a dict of the task metrics.

    Keys: episodes, mean_return, and per task mean_landing_distance (Catapult), success_rate and
    mean_final_error (Reach, Sleeve), mean_length_error_vs_optimal and length_within_5_percent
    (fraction of episodes ending with |l - l*| / l* <= 5 %; Reach in optimal mode).
    """
    returns, landing, success, final_err, len_err = [], [], [], [], []
    for k in range(int(episodes)):
        obs, info = env.reset(seed=int(seed) + k)
        if hasattr(policy, "reset"):
            policy.reset()
        total, done = 0.0, False
        while not done:
            obs, r, term, trunc, info = env.step(policy(obs))
            total += float(r)
            done = term or trunc
        returns.append(total)
        if "landing_distance" in info:
            landing.append(info["landing_distance"])
        if "is_success" in info:
            success.append(float(info["is_success"]))
        if "final_error" in info:
            final_err.append(info["final_error"])
        if "length_error_vs_optimal" in info:
            len_err.append(info["length_error_vs_optimal"])
    out = {"episodes": int(episodes), "mean_return": float(np.mean(returns))}
    if landing:
        out["mean_landing_distance"] = float(np.mean(landing))
    if success:
        out["success_rate"] = float(np.mean(success))
    if final_err:
        out["mean_final_error"] = float(np.mean(final_err))
    if len_err:
        out["mean_length_error_vs_optimal"] = float(np.mean(len_err))
        out["length_within_5_percent"] = float(np.mean(np.asarray(len_err) <= 0.05))
    return out


class ElasticaReachPolicy:
    """Servo to the analytical configuration (alpha*, l*) of the target, then correct with the tip error.

    Feedforward: ``env.unwrapped.optimal_configuration`` (the elastica solution for the current
    target, also in ``info``). Feedback (``feedback=True``): the measured tip error e = target - tip
    is integrated into corrections of the commanded angle (tangential part / r) and length (radial
    part), because a longer arm mostly moves the tip outwards and a turn mostly moves it around.
    Commands are proportional and saturated at the motor limits (in the env's ``action_mode="setpoint"``
    the commanded configuration itself, which the env's servo tracks). Stateful: ``reset()`` per episode.
    """

    def __init__(self, env, angle_gain=3.0, length_gain=20.0, feedback=True, integral_gain=1.5):
        self._env = env.unwrapped
        self._sl = self._env._obs_slices
        self.angle_gain = float(angle_gain)
        self.length_gain = float(length_gain)
        self.feedback = bool(feedback)
        self.integral_gain = float(integral_gain)
        self.reset()

    def reset(self):
        self._da = 0.0
        self._dl = 0.0

    def __call__(self, obs):
        u = self._env
        L = u.length_range[1]
        alpha_t, ell_t = u.optimal_configuration
        alpha = float(obs[self._sl["clamp_angle"]][2]) * math.pi
        ell = float(obs[self._sl["outer_length"]][0]) * L
        if self.feedback:
            tip = obs[self._sl["tip_position"]].astype(float) * L
            err = obs[self._sl["target_error"]].astype(float) * L
            r = max(math.hypot(tip[0], tip[1]), 1e-6)
            ur = tip / r
            ut = np.array([-ur[1], ur[0]])  # direction of increasing polar angle (ccw)
            near = abs(alpha - (alpha_t + self._da)) < 0.05 and abs(ell - (ell_t + self._dl)) < 0.01
            if near:  # integrate only once the servo has arrived, to avoid wind-up
                dt = u.dt
                self._da += self.integral_gain * dt * float(err @ ut) / r
                self._dl += self.integral_gain * dt * float(err @ ur)
        a_cmd = alpha_t + self._da
        l_min, l_max = u.length_range
        l_cmd = min(max(ell_t + self._dl, l_min), l_max)
        if u.action_mode == "setpoint":  # the env's own servo (gains setpoint_gains) tracks the commands
            return np.clip([a_cmd / SETPOINT_ANGLE, 2.0 * (l_cmd - l_min) / (l_max - l_min) - 1.0], -1.0, 1.0).astype(
                np.float32
            )
        a0 = np.clip(self.angle_gain * (a_cmd - alpha) / u._w_speed, -1.0, 1.0)
        a1 = np.clip(self.length_gain * (l_cmd - ell) / u._v_feed, -1.0, 1.0)
        return np.array([a0, a1], dtype=np.float32)


def sleeve_equilibrium_angle(p):
    r"""Inverse of p_eq(alpha) (thesis ch. 13): alpha = 2 arcsin( sn(K(1/2) - sqrt(p) | 1/2) / sqrt 2 ).

    From p_eq = [K(1/2) - F(arcsin(sqrt 2 sin(alpha/2)) | 1/2)]^2 (see
    ``softarm_env.elastica.sleeve_static.sleeve_equilibrium_load``); p is clipped to
    [0, K(1/2)^2] so that alpha lies in [0, pi/2].
    """
    from scipy import special

    k_half = float(special.ellipk(0.5))
    w = min(max(math.sqrt(max(p, 0.0)), 0.0), k_half)
    sn = float(special.ellipj(k_half - w, 0.5)[0])
    return 2.0 * math.asin(min(sn / math.sqrt(2.0), 1.0))
