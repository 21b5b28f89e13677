r"""SoftArmSleeve-v1: holding a rod in a frictionless sliding sleeve against the configurational force."""

from __future__ import annotations

import bisect
import math
from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline

from ..elastica.tables import branch_prediction_tabulated, equilibrium_load_table, transition_load_values
from ..models import ArmModel, ArmParams, Damping
from .base import SoftArmEnv
from .validation import check_number, check_range

__all__ = ["SoftArmSleeveEnv", "transition_load_table"]

_N_PTR_NODES = 5
# Loose settings of transition_load: the observation needs p_tr to ~2 %, not the thesis' 5e-4.
_PTR_KW = dict(rtol=2e-2, scan_step=0.1, tau_max=30.0)


@lru_cache(maxsize=8)
def transition_load_table(alpha_lo, alpha_hi, damping_ratio=0.04):
    r"""Cubic spline of log p_tr(alpha) on [alpha_lo, alpha_hi] (sleeve inclination, rad).

    Nodes: 5 Chebyshev points; values from ``softarm_env.elastica.sleeve_map.transition_load``
    (thesis ch. 13) with rtol 2e-2. Each node costs about ten seconds, so the values are stored
    (``softarm_env.elastica.tables.transition_load_values``): shipped with the package for the
    default ``alpha_range`` and zeta, computed once and cached on disk (``$SOFTARM_CACHE`` or
    ``~/.cache/softarm_env``) for any other. Returns a function alpha -> p_tr.
    """
    k = np.arange(_N_PTR_NODES)
    nodes = 0.5 * (alpha_lo + alpha_hi) - 0.5 * (alpha_hi - alpha_lo) * np.cos(math.pi * k / (_N_PTR_NODES - 1))
    values = transition_load_values(nodes, damping_ratio, **_PTR_KW)
    if not alpha_hi > alpha_lo:
        v0 = values[0]
        return lambda a: v0
    return _ExpSpline(CubicSpline(nodes, np.log(values)), alpha_lo, alpha_hi)


class _ExpSpline:
    """a -> exp(spline(clip(a, lo, hi))) for a scalar, evaluated in plain Python (~1.5 us instead of ~7).

    The same floating-point operations as ``scipy.interpolate.PPoly.__call__`` (interval search
    closed on the right at the last node, then sum_k c[3 - k] s^k with s^k built by repeated
    multiplication) and the same ``np.exp``, so the value is bitwise that of
    ``float(np.exp(spline(a)))`` (tests/test_envs_sleeve_optimised.py).
    """

    def __init__(self, spline, lo, hi):
        self.lo, self.hi = float(lo), float(hi)
        self._x = spline.x.tolist()
        self._c = spline.c.T.tolist()  # per interval: c[0..3], highest power first
        self._last = len(self._x) - 2

    def _log_value(self, a):
        a = min(max(a, self.lo), self.hi)
        i = min(max(bisect.bisect_right(self._x, a) - 1, 0), self._last)
        s = a - self._x[i]
        c = self._c[i]
        z = 1.0
        res = 0.0
        for k in range(3, -1, -1):
            res = res + c[k] * z
            z *= s
        return res

    def __call__(self, a):
        return float(np.exp(self._log_value(a)))

    def fast(self, a):
        """The same with math.exp (its last bit may differ from np.exp's; no numpy call)."""
        return math.exp(self._log_value(a))


class SoftArmSleeveEnv(SoftArmEnv):
    r"""
    ## Description
    Part II of the thesis (ch. 10-14): an elastic strip slides without friction in a sleeve whose
    inclination alpha (from the upward vertical) is turned by a motor; a mass m is fixed at the
    outer end. At the sleeve exit the bending moment M produces the outward configurational force
    M^2/(2B), while the weight pulls the rod in. Released from straight at rest, the rod either
    slides in (injection) or is thrown out (ejection); the transition load p_tr(alpha) of the
    dimensionless load p = m g l0^2 / B separates the two (ch. 13), and the quasi-static
    equilibrium p_eq(alpha) is unstable. The task: keep the outer length l near `target_length_ratio`
    l0 by tilting the sleeve, neither injected nor ejected.

    Frames: x horizontal, y up, origin at the sleeve exit; alpha from the upward vertical,
    clockwise towards +x (alpha = pi - clamp angle, docs/design.md).

    ## Action Space
    `Box(-1, 1, (1,), float32)`.

    | Num | Action        | Min | Max | Actuator    | Scaling (unit) |
    |-----|---------------|-----|-----|-------------|----------------|
    | 0   | sleeve speed  | -1  | 1   | clamp_motor | d alpha/dt target a0 `max_sleeve_speed` (rad/s) |

    ## Observation Space
    `Box(-inf, inf, (16,), float32)`; `env.observation_structure` gives the slices in this order.

    | Num   | Key             | Observation                                              | Unit |
    |-------|-----------------|----------------------------------------------------------|------|
    | 0     | length_ratio    | l / l0                                                   | -    |
    | 1     | length_rate     | (dl/dt) / sqrt(g l0)                                     | -    |
    | 2-4   | sleeve_angle    | cos alpha, sin alpha, alpha / pi                         | -    |
    | 5     | sleeve_velocity | (d alpha/dt) / `max_sleeve_speed`                        | -    |
    | 6-7   | tip_position    | tip (x, y) / l0                                          | -    |
    | 8-9   | tip_velocity    | tip velocity / sqrt(g l0)                                | -    |
    | 10    | load            | p(l) = m g l^2 / B, the load of the current outer length | -    |
    | 11    | release_load    | p = m g l0^2 / B of the episode                          | -    |
    | 12    | p_eq            | quasi-static equilibrium load p_eq(alpha) (0 for alpha outside [0, pi/2]; tabulated, error < 1e-7) | - |
    | 13    | p_tr            | transition load p_tr(alpha) (alpha clipped to `alpha_range`) | - |
    | 14    | p_minus_p_eq    | p(l) - p_eq(alpha): distance to the sleeve equilibrium   | -    |
    | 15    | elastica_error  | distance / l between the simulated tip and the clamped elastica at (l, alpha) (its tip tabulated, error < 2e-5 l) | - |

    ## Rewards
    reward = reward_hold + reward_length + reward_ctrl + reward_termination (all in `info`; their
    sum is the reward exactly).

    - *reward_hold*: `hold_reward` for every step the rod is neither injected nor ejected.
    - *reward_length*: `-length_weight` |l / l0 - `target_length_ratio`|.
    - *reward_ctrl*: `-ctrl_cost_weight` a0^2.
    - *reward_termination*: `-termination_penalty` at injection or ejection.

    `info`: every reward term; tip_position, tip_velocity [m, m/s], sleeve_angle, clamp_angle,
    clamp_velocity, outer_length [m], length_ratio, clamp_moment [N m], load, release_load, p_eq,
    p_tr, outcome ("held", "injection", "ejection"), is_success, final_error (|l/l0 - target|),
    elastica_tip and the verification pair verification_tip_sim, verification_tip_elastica,
    verification_error (/ l: the clamped elastica of the current outer length at the sleeve
    angle, the quasi-static shape without the sleeve balance); unstable. p_tr comes from
    ``softarm_env.elastica.sleeve_map.transition_load`` for the massless-rod model with zeta = 0.04
    (thesis ch. 12-13), the reference the MuJoCo rod is compared with, not a property of it.

    ## Starting State
    Straight rod at rest with l = l0 (the preset length), released at t = 0 at sleeve inclination
    alpha0 ~ U(`alpha_range`) rad and load p ~ U(`p_range`) (the tip mass is set accordingly).
    `reset(options=...)` fixes either draw: `"release_angle"` alpha0 [rad, in `alpha_range`] and
    `"release_load"` p (in `p_range`); with both (or degenerate ranges) the start is the same for
    every seed.

    ## Episode End
    Termination: injection (l < `length_limits`[0] l0), ejection (l > `length_limits`[1] l0), or
    divergence (`info["unstable"]`). Truncation: `max_episode_steps` = 200 at registration (4 s
    with the 0.02 s control step). `info["is_success"]` is True at truncation when the rod was held.

    ## Arguments
    | Parameter             | Type  | Default                                  | Unit  | Description |
    |-----------------------|-------|------------------------------------------|-------|-------------|
    | `preset`              | str   | `"sleeve_pc_550"`                        | -     | physical preset (l0 = its length) |
    <backend>
    | `n_elements`          | int   | `None`                                      | -     | bending elements over l0, or None for the backend's default |
    <sleeve>
    | `p_range`             | tuple | `(1.0, 3.0)`                             | -     | release load p = m g l0^2 / B, sampled uniformly |
    | `alpha_range`         | tuple | `(0.5235987755982988, 1.0471975511965976)` | rad | release inclination, sampled uniformly, within (0, pi/2) |
    | `target_length_ratio` | float | `1.0`                                    | -     | target l / l0 |
    | `length_limits`       | tuple | `(0.2, 1.8)`                             | -     | injection / ejection thresholds of l / l0 |
    | `max_sleeve_speed`    | float | `3.0`                                    | rad/s | sleeve motor speed limit |
    <frame_skip>
    <timestep>
    | `hold_reward`         | float | `1.0`                                    | -     | reward per step while held |
    | `length_weight`       | float | `1.0`                                    | -     | weight of the length error |
    | `ctrl_cost_weight`    | float | `0.01`                                   | -     | weight of the control cost |
    | `termination_penalty` | float | `10.0`                                   | -     | penalty at injection or ejection |
    <render>

    ## Version History
    * v0: initial version (flex rod, 8 elements over l0, rod length 2 l0, 2 ms physics step,
      20 ms control step). Revised before the first release: the clamp servo's armature (its
      saturated force chattered between the limits, `models.builder._servo_armature`).
    * v1 (this class at its defaults): the readings at the final state (the tip is read after the
      last physics step); the task is v0's, on which the shipped agent was trained. Rod: body
      chain (backend chain), ideal sleeve. The frozen v0 is
      ``softarm_env.envs.legacy_v0.SoftArmSleeveEnv``.
    """

    #: The quasi-static elastica tip of the features (tabulated, error < 2e-5 l).
    _predict = staticmethod(branch_prediction_tabulated)
    _reward_keys = ("reward_hold", "reward_length", "reward_ctrl", "reward_termination")

    def __init__(
        self,
        preset: str = "sleeve_pc_550",
        backend: str = "chain",
        n_elements: int | None = None,
        sleeve: str = "ideal",
        p_range: tuple = (1.0, 3.0),
        alpha_range: tuple = (0.5235987755982988, 1.0471975511965976),
        target_length_ratio: float = 1.0,
        length_limits: tuple = (0.2, 1.8),
        max_sleeve_speed: float = 3.0,
        frame_skip: int = 10,
        timestep: float = 0.002,
        hold_reward: float = 1.0,
        length_weight: float = 1.0,
        ctrl_cost_weight: float = 0.01,
        termination_penalty: float = 10.0,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera_name: str | None = "side",
        camera_id: int | None = None,
        default_camera_config: dict | None = None,
        max_geom: int = 1000,
        visual_options: dict | None = None,
    ):
        kwargs = self._pickle_kwargs(locals())
        self._check_rod(kwargs)
        self._p_range = check_range("p_range", p_range, 0.0, 50.0)
        if self._p_range[0] <= 0.0:
            raise ValueError(f"p_range must have p > 0, got {p_range!r}")
        self._alpha_range = check_range("alpha_range", alpha_range, 0.0, 0.5 * math.pi)
        if self._alpha_range[0] <= 0.0:
            raise ValueError(f"alpha_range must lie in (0, pi/2] rad (p_tr is infinite at 0), got {alpha_range!r}")
        self._lim = check_range("length_limits", length_limits, 0.0, 2.0, allow_equal=False)
        self._target = check_number(
            "target_length_ratio", target_length_ratio, self._lim[0], self._lim[1], low_open=True, high_open=True
        )
        self._w_speed = check_number("max_sleeve_speed", max_sleeve_speed, 0.0, 100.0, low_open=True)
        self._w_hold = check_number("hold_reward", hold_reward, 0.0)
        self._w_len = check_number("length_weight", length_weight, 0.0)
        self._w_ctrl = check_number("ctrl_cost_weight", ctrl_cost_weight, 0.0)
        self._penalty = check_number("termination_penalty", termination_penalty, 0.0)

        p_mid = 0.5 * sum(self._p_range)
        params = ArmParams.from_p(p_mid, preset=preset, damping=Damping.fe_model())
        self.arm = ArmModel(
            params,
            backend=backend,
            n_elements=n_elements,
            sleeve=sleeve,
            slide="free",
            clamp_control="velocity",
            timestep=timestep,
        )
        self._ell0 = params.length
        self._g = params.gravity
        self._bending = params.bending_stiffness
        self._vscale = math.sqrt(self._g * self._ell0)
        p_tr = transition_load_table(*self._alpha_range)
        self._p_tr = getattr(p_tr, "fast", p_tr)  # math.exp (a degenerate alpha_range gives a constant)
        self._equilibrium_load = equilibrium_load_table()  # tabulated p_eq, error < 1e-7
        self._p = p_mid
        self._init_base(
            n_actions=1,
            obs_structure={
                "length_ratio": 1,
                "length_rate": 1,
                "sleeve_angle": 3,
                "sleeve_velocity": 1,
                "tip_position": 2,
                "tip_velocity": 2,
                "load": 1,
                "release_load": 1,
                "p_eq": 1,
                "p_tr": 1,
                "p_minus_p_eq": 1,
                "elastica_error": 1,
            },
            kwargs=kwargs,
        )

    @property
    def release_load(self):
        """p = m g l0^2 / B of the current episode."""
        return self._p

    @property
    def arm_length(self):
        return self._ell0

    _reset_option_keys = ("release_angle", "release_load")

    def _parse_reset_options(self, options):
        out = {}
        if "release_angle" in options:
            out["release_angle"] = check_number(
                "options['release_angle']", options["release_angle"], *self._alpha_range
            )
        if "release_load" in options:
            out["release_load"] = check_number("options['release_load']", options["release_load"], *self._p_range)
        return out

    def _reset_task(self):
        rng = self.np_random
        opts = self._reset_options
        p = opts["release_load"] if "release_load" in opts else float(rng.uniform(*self._p_range))  # p ~ U(p_range)
        # alpha0 ~ U(alpha_range) [rad]
        alpha0 = opts["release_angle"] if "release_angle" in opts else float(rng.uniform(*self._alpha_range))
        mass = p * self._bending / (self._g * self._ell0**2)
        self._set_tip_mass(mass)
        self._mass = mass
        self._p = p
        self.arm.reset(alpha=math.pi - alpha0, length=self._ell0)
        self._outcome = None
        self._branch = 0
        self._update_features()

    def _apply_action(self, a):
        # d(alpha_sleeve)/dt = -d(alpha_clamp)/dt.
        self.arm.set_clamp_target(-a[0] * self._w_speed)

    def _update_features(self):
        """Everything the observation, reward and info of a step read from the simulation, read once
        (positions as Python floats: the same IEEE operations as on the numpy scalars)."""
        arm = self.arm
        self._tip = tip = arm.tip_position()
        self._vel = vel = arm.tip_velocity()
        self._xy = (x, y) = tip.tolist()
        self._vxy = vel.tolist()
        self._alpha = a = math.pi - arm.clamp_angle()
        self._ell = arm.outer_length()
        self._ell_rate = arm.outer_length_rate()
        self._clamp_vel = arm.clamp_velocity()
        self._clamp_mom = arm.clamp_moment()
        self._lam = self._ell / self._ell0
        self._p_now = self._mass * self._g * self._ell**2 / self._bending
        self._p_eq = self._equilibrium_load(a)
        self._ptr_now = self._p_tr(a)
        # Quasi-static clamped elastica of the current outer length (the sleeve exit as a clamp).
        ell = max(self._ell, 1e-6)
        r = min(max(self._p_now * math.pi**2 / 4.0, 1e-9), 25.0)
        px, py, self._branch = self._predict(r, math.pi - a, (x / ell, y / ell), prefer=self._branch)
        px *= ell
        py *= ell
        self._pred = np.array([px, py])
        self._verr = self._hypot(x - px, y - py) / ell

    def _observe(self):
        a = self._alpha
        x, y = self._xy
        vx, vy = self._vxy
        return np.array(
            [
                self._lam,
                self._ell_rate / self._vscale,
                math.cos(a),
                math.sin(a),
                a / math.pi,
                -self._clamp_vel / self._w_speed,
                x / self._ell0,
                y / self._ell0,
                vx / self._vscale,
                vy / self._vscale,
                self._p_now,
                self._p,
                self._p_eq,
                self._ptr_now,
                self._p_now - self._p_eq,
                self._verr,
            ],
            dtype=np.float32,
        )

    def _task_step(self, a):
        self._update_features()
        if self._lam < self._lim[0]:
            self._outcome = "injection"
        elif self._lam > self._lim[1]:
            self._outcome = "ejection"
        ended = self._outcome is not None
        r_hold = 0.0 if ended else self._w_hold
        r_length = -self._w_len * abs(self._lam - self._target)
        r_ctrl = -self._w_ctrl * float(a[0]) ** 2
        r_termination = -self._penalty if ended else 0.0
        # summed in the order of _reward_keys, starting from 0.0 (the reward is their sum exactly)
        reward = 0.0 + r_hold + r_length + r_ctrl + r_termination
        return reward, ended, self._info(r_hold, r_length, r_ctrl, r_termination)

    def _info(self, r_hold=0.0, r_length=0.0, r_ctrl=0.0, r_termination=0.0):
        """The info dict of a step (the reward terms given) or of a reset (all terms 0), in one literal.

        Every array is the caller's own: ``_tip`` and ``_pred`` are replaced, never written, by the
        next ``_update_features``, so they are handed out once and copied for their second entry.
        """
        return {
            "tip_position": self._tip,
            "tip_velocity": self._vel,
            "sleeve_angle": self._alpha,
            "clamp_angle": math.pi - self._alpha,
            "clamp_velocity": self._clamp_vel,
            "outer_length": self._ell,
            "length_ratio": self._lam,
            "clamp_moment": self._clamp_mom,
            "load": self._p_now,
            "release_load": self._p,
            "p_eq": self._p_eq,
            "p_tr": self._ptr_now,
            "outcome": self._outcome or "held",
            "is_success": self._outcome is None,
            "final_error": abs(self._lam - self._target),
            "elastica_tip": self._pred,
            "verification_tip_sim": self._tip.copy(),
            "verification_tip_elastica": self._pred.copy(),
            "verification_error": self._verr,
            # the reward terms, in the order of _reward_keys
            "reward_hold": r_hold,
            "reward_length": r_length,
            "reward_ctrl": r_ctrl,
            "reward_termination": r_termination,
        }

    def _reset_info(self):
        return self._info()
