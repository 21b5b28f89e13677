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
* :func:`sleeve_equilibrium_angle` (SoftArmSleeve helper): the inverse of p_eq(alpha), the
  sleeve inclination at which a load p is in quasi-static equilibrium (ch. 13). Tracking it
  directly (alpha -> alpha_eq(p(l)) with length and rate feedback) held the rod in at most 1 of 8
  episodes for every gain tried: turning the sleeve first bends the rod further (more
  configurational force) before the lagging tip mass follows to the new equilibrium.
* :class:`SleeveEquilibriumPolicy` (SoftArmSleeve-v0/-v1): predictive control on the massless-rod
  dynamics of ch. 11-12 (the tip mass in the potential of the admissible shapes, plus the sliding
  rod's inertia); its plans turn the sleeve and then settle it near alpha_eq(p(l)). It holds 70 %
  of the held-out SoftArmSleeve-v1 episodes (the fixed sleeve holds none of seeds 0..3).
* :func:`best_open_loop_throw` (SoftArmCatapult-v0): the best throw of the simplest open-loop
  policy, a constant clamp speed with the release commanded from a fixed step on, found by
  exhaustive search on the env itself: the reference a learned throw must beat to be more than a
  timing.
* :func:`best_fixed_length_throw` (SoftArmCatapult-v1): that search over a grid of arm lengths of
  one device (a fixed rod B, tip load P, motor and ground), the distances in metres: the simulated
  best length to throw with, beside ``softarm_env.elastica.optimal_throw_length``.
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
    "best_fixed_length_throw",
    "sleeve_equilibrium_angle",
    "SleeveEquilibriumPolicy",
    "evaluate",
    "CATAPULT_SCRIPTED_SCORE",
    "REACH_SCRIPTED_SUCCESS",
    "SLEEVE_SCRIPTED_SUCCESS",
]

#: Documented score of ElasticaCatapultPolicy on SoftArmCatapult-v0 with default kwargs:
#: mean landing distance / l over seeds 0..4 is at least this (checked in tests/test_envs_baselines.py).
CATAPULT_SCRIPTED_SCORE = 3.0

#: Documented score of ElasticaReachPolicy on SoftArmReach-v0 (defaults, workspace targets):
#: success rate over seeds 0..7 is at least this (measured 8 of 8; over the 100 held-out seeds of
#: training/evaluate.py 100 % on workspace and 91 % on optimal-mode targets with the feed servo's
#: armature, ``models.builder._servo_armature``: without it the chattering servo cost it 84 % and 76 %).
REACH_SCRIPTED_SUCCESS = 0.875

#: Documented score of SleeveEquilibriumPolicy on SoftArmSleeve-v1 (defaults): the share of held
#: episodes over seeds 0..3 is at least this (checked in tests/test_envs_baselines.py; measured 4 of
#: 4, where the fixed sleeve holds none; 11 of 16 over seeds 0..15, the lost ones with p > 2.6;
#: 70 % over the 100 held-out seeds of training/evaluate.py).
SLEEVE_SCRIPTED_SUCCESS = 0.75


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


#: Load ratios P/Pcr at the lengths of the default grid of :func:`best_fixed_length_throw` (the
#: lengths l = l0 sqrt(r / r_ref) of its device).
FIXED_LENGTH_LOAD_RATIOS = (1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0)


def best_fixed_length_throw(
    env_id="SoftArmCatapult-v1",
    lengths=None,
    reference_load_ratio=3.0,
    seeds=range(5),
    speeds=OPEN_LOOP_SPEEDS,
    release_steps=None,
    refine=2,
    **env_kwargs,
):
    r"""The simulated best arm length of one device: :func:`best_open_loop_throw` at each length.

    **The device** is the env's own at its reference length l0 (its preset's length): the rod's
    bending stiffness B, the tip load P = ``reference_load_ratio`` Pcr(l0), the ground at the depth
    H = ``ground_depth`` l0 below the clamp and the motor's speed limit omega = ``max_clamp_speed``
    [rad/s] (the env's values, defaults or those passed in ``env_kwargs``). Only its arm length l
    changes, as a sleeve would set it, so that P/Pcr = 4 P l^2 / (pi^2 B) = r_ref (l / l0)^2.

    **How one length is simulated.** The env's arm is l0 long, but at a fixed load ratio the
    tip-mass dynamics in Froude units (lengths / l, time / sqrt(l / g)) depend only on P/Pcr, the
    ground depth / l and the motor speed omega sqrt(l / g) (the rod's own inertia and damping
    aside). The arm of length l is therefore the env at P/Pcr = r_ref (l / l0)^2 with
    ``ground_depth`` = H / l and ``max_clamp_speed`` = omega sqrt(l / l0) (time runs
    sqrt(l / l0) times slower on the long arm), and its landing distance in metres is the env's
    landing distance / l times l. What the map does not carry over: the rod's mass relative to
    the tip mass, rho A l / m, is (l / l0)^3 times the env's on the real arm; the env's Rayleigh
    damping (``Damping.fe_model``) is per second, not per sqrt(l / g); and the control step of
    the real arm is the env's times sqrt(l / l0). At l = l0 the simulated arm is the env itself.

    ``lengths`` [m]: the arm lengths (default: those of the load ratios
    ``FIXED_LENGTH_LOAD_RATIOS``); each one must put P/Pcr in (1, 25] (a snap-back) and the
    clamp above the ground, l < H. ``seeds``, ``speeds``, ``release_steps`` and ``refine`` are
    those of :func:`best_open_loop_throw` (one search per length).

    Returns a dict: the device (``reference_length`` l0 [m], ``bending_stiffness`` [N m^2],
    ``tip_load`` [N], ``ground_depth`` H [m], ``max_clamp_speed`` [rad/s], ``gravity``), ``seeds``,
    and per length (lists in the order of ``lengths``) ``lengths`` [m], ``load_ratios``,
    ``distances`` [m] (mean over the seeds), ``distances_over_reference`` (/ l0), ``throws`` (the
    search's best throw: speed, release_step, landing_distances / l, episodes, and the env
    arguments it ran with); then ``best_length`` [m], ``best_load_ratio``, ``best_distance`` [m]
    and ``best_distance_over_reference`` of the farthest of them.
    """
    import gymnasium as gym

    from .envs import register_envs

    if "load_ratio_range" in env_kwargs:
        raise ValueError("pass lengths, not load_ratio_range: each length sets its own load ratio")
    seeds = [int(s) for s in seeds]
    r_ref = float(reference_load_ratio)
    if not (1.0 < r_ref <= 25.0):
        raise ValueError(f"reference_load_ratio must lie in (1, 25] (a snap-back), got {reference_load_ratio!r}")
    register_envs()
    env = gym.make(env_id, load_ratio_range=(r_ref, r_ref), **env_kwargs)
    try:
        u = env.unwrapped
        l0 = float(u.arm_length)
        prm = u.arm.params
        depth = -float(u.ground_y)  # H [m] below the clamp
        omega = float(u.max_clamp_speed)
    finally:
        env.close()
    stiffness, gravity = float(prm.bending_stiffness), float(prm.gravity)
    load = r_ref * float(prm.critical_load)
    if lengths is None:
        lengths = [l0 * math.sqrt(r / r_ref) for r in FIXED_LENGTH_LOAD_RATIOS]
    lengths = [float(v) for v in lengths]
    if not lengths:
        raise ValueError("lengths must not be empty")
    ratios = []
    for ell in lengths:
        r = r_ref * (ell / l0) ** 2
        if not (1.0 < r <= 25.0) or not (0.0 < ell < depth):
            raise ValueError(
                f"lengths must give P/Pcr in (1, 25] and lie above the ground, l < H = {depth:.6g} m "
                f"(l in ({l0 * math.sqrt(1.0 / r_ref):.6g}, {min(depth, l0 * math.sqrt(25.0 / r_ref)):.6g}) m "
                f"for this device); got l = {ell!r} m (P/Pcr = {r:.6g})"
            )
        ratios.append(r)
    kw = {k: v for k, v in env_kwargs.items() if k not in ("ground_depth", "max_clamp_speed")}
    distances, throws = [], []
    for ell, r in zip(lengths, ratios):
        scale = ell / l0
        run_kwargs = dict(kw, ground_depth=depth / ell, max_clamp_speed=omega * math.sqrt(scale))
        best = best_open_loop_throw(
            env_id, load_ratio=r, seeds=seeds, speeds=speeds, release_steps=release_steps, refine=refine, **run_kwargs
        )
        distances.append(best["mean_landing_distance"] * ell)
        throws.append(
            {
                "speed": best["speed"],
                "release_step": best["release_step"],
                "landing_distances": best["landing_distances"],
                "episodes": best["episodes"],
                "env_kwargs": {key: run_kwargs[key] for key in ("ground_depth", "max_clamp_speed")},
            }
        )
    i = int(np.argmax(distances))
    return {
        "env_id": env_id,
        "reference_length": l0,
        "reference_load_ratio": r_ref,
        "bending_stiffness": stiffness,
        "tip_load": load,
        "ground_depth": depth,
        "max_clamp_speed": omega,
        "gravity": gravity,
        "seeds": seeds,
        "lengths": lengths,
        "load_ratios": ratios,
        "distances": distances,
        "distances_over_reference": [d / l0 for d in distances],
        "throws": throws,
        "best_length": lengths[i],
        "best_load_ratio": ratios[i],
        "best_distance": distances[i],
        "best_distance_over_reference": distances[i] / l0,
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


def _family_grid(n=1501, phi_max=1.5):
    """(h, table) of the massless rod's admissible family on a uniform grid of |phi| in [0, phi_max]:
    table[j] = (w, G, L, dL/d|phi|) at |phi| = j h (see ``softarm_env.elastica.sleeve_family``)."""
    from .elastica import sleeve_family

    fam = sleeve_family.table()
    phi = np.linspace(0.0, phi_max, n)
    w, G, L = fam(phi)
    dL = fam.length_slope(phi)
    dL[0] = 0.0  # L is even in phi: its slope vanishes at the straight rod
    return phi[1] - phi[0], np.stack([w, G, L, dL], axis=1)


class SleeveEquilibriumPolicy:
    r"""Hold the rod in the sliding sleeve by predictive control on the massless-rod dynamics.

    **Model** (thesis ch. 11-12; dimensionless: lengths / l0, time / sqrt(l0/g), forces / m g, with
    p = m g l0^2 / B the episode's release load). The tip mass sits at r from the sleeve exit, at
    polar angle phi from the sleeve axis. A massless rod that satisfies the sleeve balance takes one
    of a one-parameter family of shapes (``softarm_env.elastica.sleeve_family``): its energy is
    W = w(|phi|) / (p rho) and its outer length l = rho L(|phi|), rho = |r|. The rod pushes the
    mass outwards by w / (p rho^2) (the configurational force M0^2/(2B) seen at the tip) and back
    towards the sleeve axis by G / (p rho^2), G = dw/dphi. The MuJoCo rod is not massless: the
    whole rod (mass m_r, 2 l0 long) slides at dl/dt, and 33/140 of its outer part moves with the
    tip, so the Lagrangian is

        T = m_t |r'|^2 / 2 + m_r l'^2 / 2,   V = y + W(r, alpha),   m_t = 1 + (33/140) rho_l l0 / m,

    with the tip damper c = 2 zeta sqrt(3 / (p l^3)) (eq. 12.3, zeta = 0.04) on the velocity
    relative to the turning sleeve. Turning the sleeve by d alpha at a fixed tip changes phi by
    d alpha at once: this is how the sleeve acts on the rod. The sleeve rate follows the command
    with the motor's acceleration limit (``sleeve_acceleration``, measured on the envs' clamp
    servo: 58 % of the top speed per 20 ms step).

    **Plans.** Every control step the model is integrated from the observed state (tip position and
    velocity, sleeve angle and rate) for ``horizon`` control steps under each plan of the sleeve
    angle: turn by d1 (``first_turns``, deg) from the current angle alpha, hold that for n1
    (``turn_steps``) control steps, then settle at alpha_eq(p(l)) + d2 (``settle_offsets``, deg),
    where alpha_eq(p(l)) (:func:`sleeve_equilibrium_angle`) is the angle at which the current load
    p(l) = m g l^2 / B is the quasi-static equilibrium load p_eq (thesis ch. 13); the plans stay
    within ``angle_limits`` (rad). Each plan is tracked by a proportional servo (``servo_gain``, per
    unit time sqrt(l0/g)) within the motor limits; the best plan of the previous step, shifted by
    one step, is a candidate too. A plan costs 1000 for every predicted step lost to leaving the
    safe band (l / l0 in ``length_bounds``, |phi| <= ``max_bend`` rad: about the bend at which the
    rod's support G peaks, 1.23 rad, well before the fold of the family at 1.74 rad) plus the sum
    of (l / l0 - target_length_ratio)^2. The first
    step of the cheapest plan is applied: a0 = clip(servo_gain (alpha_plan - alpha) / w_max, -1, 1),
    w_max = ``max_sleeve_speed`` sqrt(l0/g) (both rates per unit time sqrt(l0/g), angles in rad).

    Why a plan and not the quasi-static law: turning the sleeve towards vertical raises p_eq, but
    its first effect is to bend the rod further and push it out, before the tip mass follows; the
    plans see both effects. Released from straight, the plans turn the sleeve at full speed to bend
    the rod under the falling mass (it is pulled in while straight), then settle near alpha_eq.

    Measured with :func:`evaluate` (defaults): on SoftArmSleeve-v1 held 11 of 16 episodes over
    seeds 0..15 (the lost ones have p > 2.6, where even at l = l0 the equilibrium sleeve is within
    20 deg of vertical) and 70 of 100 over the evaluation seeds 1000000..1000099; on
    SoftArmSleeve-v0 (the flex rod in its spring channel) 19 of 100 over the same seeds, most of
    the lost ones by injection (7 of the first 12 episodes), which this model does not foresee.
    ``__call__(obs) -> action``; stateful: call ``reset()`` at each episode start (the load is read
    from the first observation after it).
    """

    def __init__(
        self,
        env,
        horizon=50,
        first_turns=(-30.0, -20.0, -10.0, 0.0, 10.0, 20.0, 30.0),
        turn_steps=(4, 10, 20),
        settle_offsets=(-20.0, -10.0, 0.0, 10.0, 20.0),
        servo_gain=10.0,
        length_bounds=(0.35, 1.6),
        max_bend=1.25,
        angle_limits=(0.0, 1.7),
        sleeve_acceleration=87.0,
        damping_ratio=0.04,
        substeps=2,
    ):
        u = env.unwrapped
        self._sl = u._obs_slices
        prm = u.arm.params
        self._l0 = u.arm_length
        self._tau = math.sqrt(self._l0 / prm.gravity)  # the time unit sqrt(l0/g) [s]
        self._mass_per_p = prm.bending_stiffness / (prm.gravity * self._l0**2)  # tip mass m / p [kg]
        self._rod_density = prm.density * prm.width * prm.thickness  # [kg/m]
        self._rod_length = u.arm.layout["rod_length"]  # the whole rod slides [m]
        self._target = float(u._target)
        self._dt = u.dt / self._tau
        self._speed = u._w_speed * self._tau  # top sleeve speed [rad per time unit]
        self._accel = float(sleeve_acceleration) * self._tau**2
        self.horizon = int(horizon)
        self.substeps = int(substeps)
        self.servo_gain = float(servo_gain)
        self.length_bounds = tuple(float(v) for v in length_bounds)
        self.max_bend = float(max_bend)
        self.angle_limits = tuple(float(v) for v in angle_limits)
        self.damping_ratio = float(damping_ratio)
        # Plans as (offset, settle mask) over the horizon: the offset is added to the current angle
        # before step n1 and to alpha_eq(p(l)) from it on.
        offsets, settle = [], []
        steps = np.arange(self.horizon)
        for d1 in first_turns:
            for n1 in turn_steps:
                for d2 in settle_offsets:
                    offsets.append(np.where(steps < n1, math.radians(d1), math.radians(d2)))
                    settle.append(steps >= n1)
        self._offsets = np.array(offsets).T
        self._settle = np.array(settle).T
        self._h, self._family = _family_grid()
        self.reset()

    def reset(self):
        self._p = None
        self._plan = None

    def _start_episode(self, p):
        self._p = p
        m = p * self._mass_per_p
        self._m_rod = self._rod_density * self._rod_length / m  # sliding rod / tip mass
        self._m_tip = 1.0 + (33.0 / 140.0) * self._rod_density * self._l0 / m
        self._damper = 2.0 * self.damping_ratio * math.sqrt(3.0 / p)

    def _rod(self, x, y, alpha):
        """Rod force on the tip (fx, fy), outer length l, phi, dl/dr (jx, jy) and dl/dalpha."""
        rho = np.sqrt(x * x + y * y)
        phi = alpha - np.arctan2(x, y)  # alpha and the tip's angle both run clockwise from up
        side = np.where(phi < 0.0, -1.0, 1.0)
        s = np.minimum(np.abs(phi) / self._h, len(self._family) - 1.001)
        j = s.astype(np.intp)
        f = s - j
        t = self._family[j] * (1.0 - f)[:, None] + self._family[j + 1] * f[:, None]
        w, G, L, dL = t[:, 0], t[:, 1], t[:, 2], t[:, 3]
        ex, ey = x / rho, y / rho  # radial unit vector; (ey, -ex) points clockwise (+ phi is ccw)
        k = 1.0 / (self._p * rho * rho)
        fx = k * (w * ex + side * G * ey)
        fy = k * (w * ey - side * G * ex)
        jx = L * ex - side * dL * ey
        jy = L * ey + side * dL * ex
        return fx, fy, rho * L, phi, jx, jy, rho * side * dL

    def _velocity(self, px, py, jx, jy, la, w):
        # Solve (m_t I + m_r j j^T) v = P - m_r la w j (the momentum with dl/dt = j.v + la w).
        qx = px - self._m_rod * la * w * jx
        qy = py - self._m_rod * la * w * jy
        k = self._m_rod * (jx * qx + jy * qy) / (self._m_tip + self._m_rod * (jx * jx + jy * jy))
        return (qx - k * jx) / self._m_tip, (qy - k * jy) / self._m_tip

    def predict(self, state, plans):
        """Outer lengths l / l0 and tip angles phi [rad], each (horizon, n), of the model started at
        ``state`` = (x, y, vx, vy, alpha, alpha') (dimensionless) under the sleeve-angle ``plans``
        (horizon, n) [rad]."""
        n = plans.shape[1]
        x, y, vx, vy, a, w = (np.full(n, float(v)) for v in state)
        fx, fy, ell, phi, jx, jy, la = self._rod(x, y, a)
        ld = jx * vx + jy * vy + la * w
        px = self._m_tip * vx + self._m_rod * ld * jx
        py = self._m_tip * vy + self._m_rod * ld * jy
        h = self._dt / self.substeps
        dw = h * self._accel
        lengths = np.empty(plans.shape)
        bends = np.empty(plans.shape)
        for k in range(plans.shape[0]):
            for _ in range(self.substeps):
                cmd = np.clip(self.servo_gain * (plans[k] - a), -self._speed, self._speed)
                w = w + np.clip(cmd - w, -dw, dw)
                a = a + h * w
                vx, vy = self._velocity(px, py, jx, jy, la, w)
                ld = jx * vx + jy * vy + la * w
                x = x + h * vx
                y = y + h * vy
                jx0, jy0 = jx, jy
                fx, fy, ell, phi, jx, jy, la = self._rod(x, y, a)
                c = self._damper / np.maximum(ell, 0.05) ** 1.5
                # Lagrange: dP/dt = F + m_r l' d(dl/dr)/dt (the sliding rod's share of dT/dr).
                px = px + h * (fx - c * (vx - w * y)) + self._m_rod * ld * (jx - jx0)
                py = py + h * (fy - 1.0 - c * (vy + w * x)) + self._m_rod * ld * (jy - jy0)
            lengths[k] = ell
            bends[k] = phi
        return lengths, bends

    def __call__(self, obs):
        sl = self._sl
        if self._p is None:
            self._start_episode(float(obs[sl["release_load"]][0]))
        x, y = (float(v) for v in obs[sl["tip_position"]])
        vx, vy = (float(v) for v in obs[sl["tip_velocity"]])
        alpha = float(obs[sl["sleeve_angle"]][2]) * math.pi
        rate = float(obs[sl["sleeve_velocity"]][0]) * self._speed
        settle_at = sleeve_equilibrium_angle(float(obs[sl["load"]][0]))
        plans = np.clip(np.where(self._settle, settle_at, alpha) + self._offsets, *self.angle_limits)
        if self._plan is not None:
            plans = np.concatenate([plans, np.append(self._plan[1:], self._plan[-1])[:, None]], axis=1)
        lengths, bends = self.predict((x, y, vx, vy, alpha, rate), plans)
        lo, hi = self.length_bounds
        out = (lengths < lo) | (lengths > hi) | (np.abs(bends) > self.max_bend)
        kept = np.where(out.any(axis=0), out.argmax(axis=0), self.horizon)  # steps before the first exit
        cost = 1000.0 * (self.horizon - kept) + ((lengths - self._target) ** 2).sum(axis=0)
        best = int(np.argmin(cost))
        self._plan = plans[:, best].copy()
        a0 = self.servo_gain * (self._plan[0] - alpha) / self._speed
        return np.array([min(max(a0, -1.0), 1.0)], dtype=np.float32)
