r"""SoftArmReach-v1: the elastica compass with a controllable arm length (reaching at optimal lengths)."""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from scipy.interpolate import CubicSpline

from ..elastica import optimal_arm, reaching_arm
from ..elastica.clamp_fast import stable_branch_state
from ..elastica.tables import SnapAngleTable, branch_prediction_tabulated
from ..models import ArmModel, Damping
from ..models.params import PRESETS
from .base import SoftArmEnv
from .validation import check_bool, check_choice, check_number, check_range

__all__ = ["SoftArmReachEnv", "optimal_arm_table"]

TARGET_MODES = ("workspace", "optimal", "mixed")
ACTION_MODES = ("velocity", "setpoint")
# Clamp setpoints span +-1.25 pi: the optimal arms of eq. (5.9) turn the clamp up to 1.19 pi (phi = 3 pi/4).
SETPOINT_ANGLE = 1.25 * math.pi
# Scale of the observed length error when no optimal_length_tolerance is set: the task's 5 %
# criterion (final length within 5 % of l*).
OPTIMAL_LENGTH_SCALE = 0.05
_N_OPTIMAL_NODES = 11


@lru_cache(maxsize=8)
def optimal_arm_table(phi_lo, phi_hi):
    r"""Cubic splines in phi of the optimal arm of eq. (5.9) on [phi_lo, phi_hi] within [pi/4, pi].

    Returns (length(phi), radius(phi), alpha(phi)): l* sqrt(P/B), r_max sqrt(P/B) and the clamp
    angle alpha* [rad], from ``softarm_env.elastica.optimal_arm`` at 11 Chebyshev-spaced nodes
    (~2 s, once per process). Interpolation error < 1e-3 relative on [pi/4, 3 pi/4] (the curves
    are smooth there; the kink at 0.794 pi must not lie inside the range).
    """
    k = np.arange(_N_OPTIMAL_NODES)
    nodes = 0.5 * (phi_lo + phi_hi) - 0.5 * (phi_hi - phi_lo) * np.cos(math.pi * k / (_N_OPTIMAL_NODES - 1))
    arms = [optimal_arm(float(p)) for p in nodes]
    return (
        CubicSpline(nodes, [a.arm_length for a in arms]),
        CubicSpline(nodes, [a.radius for a in arms]),
        CubicSpline(nodes, [a.alpha for a in arms]),
    )


class SoftArmReachEnv(SoftArmEnv):
    r"""
    ## Description
    The elastica compass of thesis ch. 4-5 with a variable arm length. A polycarbonate strip
    slides through a feed sleeve carried by a motor-driven rotating clamp, so both the clamp angle
    alpha and the protruding length l in [`length_range`] are controlled; a mass m hangs at the
    tip. For a fixed weight P = m g and stiffness B the load ratio P/Pcr = 4 P l^2 / (pi^2 B) grows
    with l, so the length decides how the arm bends. The task is to bring the tip mass to a target
    and hold it there. Targets are sampled where a stable equilibrium with an allowed length puts
    the tip (`target_mode="workspace"`), or near the largest radial reach r_max(phi) of their
    direction, which the optimal arm length l* of eq. (5.9) attains (`target_mode="optimal"`:
    reaching at optimal arm lengths; `info` gives the analytical optimum (alpha*, l*); the reach
    is so flat in l there that arms 13 % longer or shorter also reach such a target, so the
    length itself is asked for by `length_weight`), or from either distribution with equal
    probability (`target_mode="mixed"`, to train one agent for both). Lengths with P > Pcr can
    snap back when alpha passes alpha_s(P/Pcr): this is simulated, not forbidden.

    Frames: x horizontal, y up, origin at the clamp (sleeve exit); alpha from the downward
    vertical, counterclockwise. L = `length_range`[1] is the length unit of the observations.

    ## Action Space
    `Box(-1, 1, (2,), float32)`. Both motors are velocity servos limited to `max_clamp_speed` and
    `max_feed_speed`; `action_mode` decides what the agent commands them.

    `action_mode="velocity"` (default): the speeds themselves.

    | Num | Action      | Min | Max | Actuator    | Scaling (unit) |
    |-----|-------------|-----|-----|-------------|----------------|
    | 0   | clamp speed | -1  | 1   | clamp_motor | velocity servo target a0 `max_clamp_speed` (rad/s) |
    | 1   | feed speed  | -1  | 1   | feed_motor  | velocity servo target a1 `max_feed_speed` (m/s), cut to keep l in `length_range` (and back into it at most at `max_feed_speed`) |

    `action_mode="setpoint"`: where the motors should go; a proportional servo of this env turns
    the setpoint into the speed command, saturated at the same limits (so the physics, the speed
    limits and the snap-back are those of the velocity mode).

    | Num | Action         | Min | Max | Actuator    | Scaling (unit) |
    |-----|----------------|-----|-----|-------------|----------------|
    | 0   | clamp setpoint | -1  | 1   | clamp_motor | alpha_c = 1.25 pi a0 (rad); speed = clip(`setpoint_gains`[0] (alpha_c - alpha), +-`max_clamp_speed`) |
    | 1   | length setpoint | -1 | 1   | feed_motor  | l_c = l_min + (a1 + 1)/2 (l_max - l_min) (m); speed = clip(`setpoint_gains`[1] (l_c - l), +-`max_feed_speed`) |

    ## Observation Space
    `Box(-inf, inf, (27,), float32)` at the defaults: 20 entries, 4 more with
    `precision_observation=True` and 3 more with `optimal_length_observation=True` (both on by
    default), 2 more with `reaching_arm_observation=True`; `Box(-inf, inf, (20,), float32)` with
    the three off (the -v0 defaults). `env.observation_structure` gives the slices in this order.

    | Num   | Key            | Observation                                                        | Unit |
    |-------|----------------|--------------------------------------------------------------------|------|
    | 0-1   | tip_position   | tip mass (x, y) / L                                                | -    |
    | 2-3   | tip_velocity   | tip velocity / sqrt(g L)                                           | -    |
    | 4-6   | clamp_angle    | cos alpha, sin alpha, alpha / pi                                   | -    |
    | 7     | clamp_velocity | d alpha/dt / `max_clamp_speed`                                     | -    |
    | 8     | outer_length   | l / L                                                              | -    |
    | 9     | length_rate    | dl/dt / `max_feed_speed`                                           | -    |
    | 10-11 | target         | target (x, y) / L                                                  | -    |
    | 12-13 | target_error   | (target - tip) / L                                                 | -    |
    | 14-15 | elastica_tip   | quasi-static tip of the elastica at (alpha, l), on the branch the rod is on, / L (tabulated, error < 2e-5 l) | - |
    | 16-17 | elastica_error | (target - elastica tip) / L                                        | -    |
    | 18    | snap_margin    | (alpha_s(l) - abs(alpha)) / pi, clipped to [-2, 2] (2 if P <= Pcr) | -    |
    | 19    | load_ratio     | P / Pcr at the current length                                      | -    |
    | 20-21 | elastica_configuration | only with `reaching_arm_observation=True`: (alpha_e / pi, l_e / L), the shortest arm in `length_range` whose quasi-static tip is the target, and its clamp angle (`softarm_env.elastica.reaching_arm`, solved at each reset: 5-30 ms) | - |
    | +2    | precision_error | only with `precision_observation=True`: e / (\|e\| + `success_tolerance`), e = target - tip | - |
    | +2    | precision_speed | only with `precision_observation=True`: v / (\|v\| + `success_speed`), v = tip velocity | - |
    | +3    | optimal_length | only with `optimal_length_observation=True`: for an optimal-mode target (1, l* / L, d / (\|d\| + s)), d = (l* - l) / l*, s = `optimal_length_tolerance` (0.05 if None); (0, 0, 0) for a workspace target | - |

    The optimal_length entries tell the agent whether the target asks for the optimal arm and the
    analytical l* of eq. (5.9) for the target's direction (an elastica feature of the target, like
    elastica_tip: the scripted servo is handed (alpha*, l*) itself); what is left to learn is to
    reach the target with that arm, next to the snap-back.

    The precision entries are the error and the tip velocity in units of the success condition
    the env was made with (`set_success_tolerance` does not rescale them), saturating at 1: 1 cm of
    error is 0.024 in target_error (/ L) but 0.5 here. An agent trained on
    the other entries alone stopped 1.5-3 cm from its targets with actions of ~1 % of their range
    (training/RESULTS.md).

    ## Rewards
    reward = reward_distance + reward_shaping + reward_proximity + reward_settle + reward_length +
    reward_ctrl + reward_success (all in `info`; their sum is the reward exactly).

    - *reward_distance*: `-distance_weight` |tip - target| / L.
    - *reward_shaping*: potential-based, `shaping_weight` (`shaping_gamma` Phi(s') - Phi(s)) with
      Phi = -|elastica tip(alpha, l) - target| / L (the analytical prediction at the current clamp
      angle and length) and Phi = 0 at a terminal state; it leaves the optimal policy unchanged
      when `shaping_gamma` equals the agent's discount (Ng et al. 1999).
    - *reward_proximity*: potential-based in the same way, `proximity_weight` (`shaping_gamma`
      Psi(s') - Psi(s)) with Psi = exp(-|tip - target| / `proximity_scale` - |tip velocity| /
      `proximity_speed_scale`) (0 at a terminal state): a proximity in position *and* speed, whose
      slope steepens near the target at rest, where -|tip - target| / L alone is too flat to ask
      for the centimetre and the stop that the success needs (an agent trained on the position
      alone learned to swing the mass through the target at up to 2 m/s).
    - *reward_settle*: `-settle_weight` exp(-|tip - target| / `proximity_scale`) |tip velocity| /
      `proximity_speed_scale`: a penalty on the tip speed near the target. Unlike the two
      potential-based terms it changes the advantages (those cannot: Ng et al. 1999), so that
      stopping at the target pays before the success bonus has ever been seen; it is <= 0, so
      hovering near the target never pays more than succeeding.
    - *reward_length*: optimal-mode targets only (0 for workspace targets), `-length_weight`
      |l - l*| / l*, with l* the optimal arm length of eq. (5.9) for the target's direction. The
      reach is flat in l at its maximum: a 5 % change of l costs 0.6-0.8 mm of reach, and arms
      13 % away from l* still reach a target at 0.98 r_max within the 1 cm tolerance
      (`tests/test_envs_reach_optimal.py`), so a reward on the tip position alone cannot ask for
      the optimal length; this term guides the length towards l* on the way, and
      `optimal_length_tolerance` makes the final length part of the success.
    - *reward_ctrl*: `-ctrl_cost_weight` |a|^2.
    - *reward_success*: `success_bonus` at every step that meets the success condition (once, if
      `terminate_on_success`).

    Success (`info["is_success"]`): |tip - target| < `success_tolerance` and tip speed <
    `success_speed`; for an optimal-mode target with `optimal_length_tolerance` set, also
    |l - l*| / l* < `optimal_length_tolerance` (the task "reach with the optimal arm": without it
    an episode ends at the first success, whatever the length, so no per-step length term can ask
    for the final length).

    `info` (SI units): every reward term; tip_position, tip_velocity, clamp_angle, clamp_velocity,
    outer_length, clamp_moment, feed_force, load_ratio, target, distance, final_error (= distance,
    m), is_success, optimal_alpha and optimal_length (the analytical (alpha*, l*) of the target: in
    optimal mode the optimum of eq. 5.9, in workspace mode the configuration the target was drawn
    from), length_error_vs_optimal (|l - l*| / l*), elastica_tip, elastica_branch; the
    verification pair verification_tip_sim, verification_tip_elastica, verification_error (/ l);
    unstable.

    ## Starting State
    Straight rod at rest, alpha0 ~ U(-`reset_noise_scale`, `reset_noise_scale`) rad, l0 ~
    U(`length_range`); with `load_length_range`, the load length l_P ~ U(`load_length_range`)
    (tip mass B / (g l_P^2)), so that l*(phi) = l_P lambda*(phi) moves with the load. Target:
    workspace mode: l_t ~ U(`length_range`), alpha_t ~ U(0.15 pi, min(0.95 alpha_s(l_t), pi)),
    side ~ U{-1, +1}; the target is the stable elastica tip at
    (side alpha_t, l_t). Optimal mode: phi ~ U(`optimal_phi_range`), side ~ U{-1, +1}; the target
    is (1 - `optimal_margin`) r_max(phi) in direction side phi. Mixed mode: either, with
    probability 1/2 each.

    `reset(options=...)` fixes any of these draws (the others are drawn as above):
    `"clamp_angle"` alpha0 [rad, in [-pi, pi]], `"length"` l0 [m, in `length_range`],
    `"load_length"` l_P [m, in `load_length_range`, when that is set], and the
    target either by `"target_configuration"` (alpha_t, l_t) [rad, m] (the stable elastica tip at
    that clamp angle and length, the sign of alpha_t the side; l_t in `length_range`, 0 < |alpha_t|
    <= min(alpha_s(l_t), pi)) or by `"target_direction"` phi [rad] (the optimal-mode target in
    direction phi, |phi| in `optimal_phi_range`, the sign the side). With `reset_noise_scale=0`,
    "length", one target key ("target_configuration" or "target_direction") and, where
    `load_length_range` is set (as in -v1), "load_length", the start is the same for every seed.

    ## Episode End
    Termination: success (if `terminate_on_success`), or divergence (`info["unstable"]`).
    Truncation: `max_episode_steps` = 200 at registration (4 s with the 0.02 s control step).

    ## Arguments
    | Parameter              | Type  | Default                                  | Unit  | Description |
    |------------------------|-------|------------------------------------------|-------|-------------|
    | `preset`               | str   | `"catapult_short"`                       | -     | material and section preset (its length is replaced by the range) |
    <backend>
    | `n_elements`           | int   | `None`                                     | -     | bending elements over the mid length, or None for the backend's default (chain: 16; the -v0 flex rod's 10 gave a static tip error vs the elastica of 0.2 % l at l = 0.33 m, alpha = pi/2, tests/test_models_feed.py) |
    <sleeve>
    | `load_length`          | float | `0.1`                                    | m     | sqrt(B/P): fixes the tip mass m = B / (g load_length^2) |
    | `load_length_range`    | tuple | `(0.08, 0.11)`                                   | m     | sqrt(B/P) sampled uniformly at each reset (the tip mass set accordingly), within (0, 10]; None: `load_length` in every episode |
    | `length_range`         | tuple | `(0.18, 0.45)`                            | m     | allowed outer lengths [l_min, l_max] |
    | `target_mode`          | str   | `"mixed"`                            | -     | "workspace", "optimal" or "mixed" |
    | `optimal_phi_range`    | tuple | `(0.7853981633974483, 2.356194490192345)` | rad  | target directions in optimal mode, within [pi/4, 0.79 pi] |
    | `optimal_margin`       | float | `0.02`                                   | -     | target radius = (1 - margin) r_max(phi) |
    | `success_tolerance`    | float | `0.01`                                   | m     | distance for success |
    | `success_speed`        | float | `0.05`                                   | m/s   | tip speed for success |
    | `terminate_on_success` | bool  | `True`                                   | -     | end the episode at success |
    | `max_clamp_speed`      | float | `2.0`                                    | rad/s | clamp motor speed limit |
    | `max_feed_speed`       | float | `0.2`                                    | m/s   | feed motor speed limit |
    | `action_mode`          | str   | `"velocity"`                             | -     | "velocity" (motor speeds) or "setpoint" (motor positions, see Action Space; experimental: it did not help in training) |
    | `setpoint_gains`       | tuple | `(3.0, 20.0)`                            | 1/s   | proportional gains of the setpoint servo (clamp, feed) |
    | `tip_damping_ratio`    | float | `0.5`                                    | -     | zeta of the tip damper of eq. (12.3) |
    <frame_skip>
    <timestep>
    | `distance_weight`      | float | `1.0`                                    | -     | weight of the distance term |
    | `shaping_weight`       | float | `1.0`                                    | -     | weight of the elastica shaping |
    | `proximity_weight`     | float | `5.0`                                    | -     | weight of the proximity shaping |
    | `proximity_scale`      | float | `0.02`                                   | m     | length scale of the proximity potential |
    | `proximity_speed_scale` | float | `0.1`                                   | m/s   | speed scale of the proximity potential |
    | `settle_weight`        | float | `0.1`                                    | -     | weight of the speed penalty near the target |
    | `length_weight`        | float | `1.0`                                    | -     | weight of the optimal-length term (optimal-mode targets) |
    | `reaching_arm_observation` | bool | `False`                               | -     | observe the elastica's reaching arm of the target (2 more entries; experimental: it did not help in training) |
    | `precision_observation` | bool | `True`                                  | -     | observe the error and tip speed in units of the success condition (4 more entries) |
    | `optimal_length_tolerance` | float | `0.05`                              | -     | optimal-mode success also needs \|l - l*\| / l* below it, in (0, 1]; None: not needed |
    | `optimal_length_observation` | bool | `True`                            | -     | observe the optimal length l* of an optimal-mode target (3 more entries) |
    | `shaping_gamma`        | float | `0.99`                                   | -     | discount of the shaping (set it to the agent's) |
    | `ctrl_cost_weight`     | float | `0.01`                                   | -     | weight of the control cost |
    | `success_bonus`        | float | `10.0`                                   | -     | reward at success |
    | `reset_noise_scale`    | float | `0.05`                                   | rad   | half-width of the initial clamp-angle noise |
    <render>

    ## Version History
    * v0: initial version (flex rod in a feed sleeve, 10 elements over the mid length, 2 ms physics
      step, 20 ms control step). Revised before the first release: `target_mode="mixed"`, the
      reward terms reward_proximity, reward_settle and reward_length, `action_mode`, and the
      optional observations elastica_configuration, precision_error, precision_speed and
      optimal_length, the success option `optimal_length_tolerance`; the servo armature of the
      clamp and the feed (their saturated forces chattered between the
      limits, `models.builder._servo_armature`) and the feed command capped at `max_feed_speed`
      also when it returns the arm into `length_range`.
    * v1 (this class at its defaults): the task the -v0 agent solved: `target_mode="mixed"`,
      `precision_observation`, `optimal_length_observation`, `optimal_length_tolerance=0.05`,
      `length_weight=1`, the load sampled per episode (`load_length_range=(0.08, 0.11)`,
      `length_range=(0.18, 0.45)`), and the readings at the final state (the tip is read after
      the last physics step). Rod: body chain (backend chain), ideal sleeve. The frozen v0 is
      ``softarm_env.envs.legacy_v0.SoftArmReachEnv``.
    """

    #: The quasi-static elastica tip of the features (tabulated, error < 2e-5 l).
    _predict = staticmethod(branch_prediction_tabulated)
    _reward_keys = (
        "reward_distance",
        "reward_shaping",
        "reward_proximity",
        "reward_settle",
        "reward_length",
        "reward_ctrl",
        "reward_success",
    )

    def __init__(
        self,
        preset: str = "catapult_short",
        backend: str = "chain",
        n_elements: int | None = None,
        sleeve: str = "ideal",
        load_length: float = 0.1,
        load_length_range: tuple | None = (0.08, 0.11),
        length_range: tuple = (0.18, 0.45),
        target_mode: str = "mixed",
        optimal_phi_range: tuple = (0.7853981633974483, 2.356194490192345),
        optimal_margin: float = 0.02,
        success_tolerance: float = 0.01,
        success_speed: float = 0.05,
        terminate_on_success: bool = True,
        max_clamp_speed: float = 2.0,
        max_feed_speed: float = 0.2,
        action_mode: str = "velocity",
        setpoint_gains: tuple = (3.0, 20.0),
        tip_damping_ratio: float = 0.5,
        frame_skip: int = 10,
        timestep: float = 0.002,
        distance_weight: float = 1.0,
        shaping_weight: float = 1.0,
        proximity_weight: float = 5.0,
        proximity_scale: float = 0.02,
        proximity_speed_scale: float = 0.1,
        settle_weight: float = 0.1,
        length_weight: float = 1.0,
        reaching_arm_observation: bool = False,
        precision_observation: bool = True,
        optimal_length_tolerance: float | None = 0.05,
        optimal_length_observation: bool = True,
        shaping_gamma: float = 0.99,
        ctrl_cost_weight: float = 0.01,
        success_bonus: float = 10.0,
        reset_noise_scale: float = 0.05,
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
        n_resolved = self._check_rod(kwargs)
        self._load_length = check_number("load_length", load_length, 0.0, 10.0, low_open=True)
        # None: every episode has load_length (no draw)
        self._load_length_range = (
            None if load_length_range is None else check_range("load_length_range", load_length_range, 0.0, 10.0)
        )
        if self._load_length_range is not None and self._load_length_range[0] <= 0.0:
            raise ValueError(f"load_length_range must have low > 0 [m], got {load_length_range!r}")
        s_lo, s_hi = self._load_length_range or (self._load_length, self._load_length)
        l_min, l_max = check_range("length_range", length_range, 0.0, 10.0, allow_equal=False)
        if l_min <= 0.0:
            raise ValueError(f"length_range must have l_min > 0 [m], got {length_range!r}")
        self._mode = check_choice("target_mode", target_mode, TARGET_MODES)
        self._phi_range = check_range("optimal_phi_range", optimal_phi_range, math.pi / 4, 0.79 * math.pi)
        self._margin = check_number("optimal_margin", optimal_margin, 0.0, 0.5)
        self._tol = check_number("success_tolerance", success_tolerance, 0.0, low_open=True)
        self._v_tol = check_number("success_speed", success_speed, 0.0, low_open=True)
        self._precision_tol = (
            self._tol
        )  # fixed: a curriculum (set_success_tolerance) changes only the success condition
        if not isinstance(terminate_on_success, (bool, np.bool_)):
            raise ValueError(f"terminate_on_success must be True or False, got {terminate_on_success!r}")
        self._terminate_on_success = bool(terminate_on_success)
        self._w_speed = check_number("max_clamp_speed", max_clamp_speed, 0.0, 100.0, low_open=True)
        self._v_feed = check_number("max_feed_speed", max_feed_speed, 0.0, 100.0, low_open=True)
        self._setpoint = check_choice("action_mode", action_mode, ACTION_MODES) == "setpoint"
        try:
            k_clamp, k_feed = setpoint_gains
        except (TypeError, ValueError):
            raise ValueError(f"setpoint_gains must be a pair (clamp, feed) [1/s], got {setpoint_gains!r}") from None
        self._k_clamp = check_number("setpoint_gains[0]", k_clamp, 0.0, 1e4, low_open=True)
        self._k_feed = check_number("setpoint_gains[1]", k_feed, 0.0, 1e4, low_open=True)
        zeta = check_number("tip_damping_ratio", tip_damping_ratio, 0.0, 10.0)
        self._w_dist = check_number("distance_weight", distance_weight, 0.0)
        self._w_shape = check_number("shaping_weight", shaping_weight, 0.0)
        self._w_prox = check_number("proximity_weight", proximity_weight, 0.0)
        self._prox_scale = check_number("proximity_scale", proximity_scale, 0.0, low_open=True)
        self._prox_speed = check_number("proximity_speed_scale", proximity_speed_scale, 0.0, low_open=True)
        self._w_settle = check_number("settle_weight", settle_weight, 0.0)
        self._w_length = check_number("length_weight", length_weight, 0.0)
        self._observe_reaching = check_bool("reaching_arm_observation", reaching_arm_observation)
        self._observe_precision = check_bool("precision_observation", precision_observation)
        self._len_tol = (
            None
            if optimal_length_tolerance is None
            else check_number("optimal_length_tolerance", optimal_length_tolerance, 0.0, 1.0, low_open=True)
        )
        self._observe_optimal_length = check_bool("optimal_length_observation", optimal_length_observation)
        # the scale of the saturating length error: the task's tolerance, or the 5 % criterion
        self._len_scale = OPTIMAL_LENGTH_SCALE if self._len_tol is None else self._len_tol
        self._gamma = check_number("shaping_gamma", shaping_gamma, 0.0, 1.0)
        self._w_ctrl = check_number("ctrl_cost_weight", ctrl_cost_weight, 0.0)
        self._bonus = check_number("success_bonus", success_bonus)
        self._noise = check_number("reset_noise_scale", reset_noise_scale, 0.0, math.pi)

        base = PRESETS[preset]
        bending = base.bending_stiffness
        tip_mass = bending / (base.gravity * self._load_length**2)
        l_mid = 0.5 * (l_min + l_max)
        h = l_mid / (n_resolved + 0.5)
        # The tip damper of eq. (12.3) is applied by this env once per control step (c depends on l,
        # which the feed changes slowly); ArmModel's own per-physics-step update is left off.
        params = base.replace(length=l_mid, tip_mass=tip_mass, damping=Damping(1e-2, 5e-3, 0.0), name=f"{preset}_reach")
        self._zeta = zeta
        self._length_range = (l_min, l_max)
        self._ell_ref = l_max
        self._g = params.gravity
        self._load = params.load
        self._bending = bending
        self._vscale = math.sqrt(self._g * l_max)
        self.arm = ArmModel(
            params,
            backend=backend,
            n_elements=n_resolved,
            sleeve=sleeve,
            slide="feed",
            clamp_control="velocity",
            feed_control="velocity",
            rod_length=l_max + 2.0 * h,
            timestep=timestep,
        )
        if self._mode != "workspace":
            lengths, _, _ = optimal_arm_table(*self._phi_range)
            unit = [float(lengths(p)) for p in np.linspace(*self._phi_range, 33)]
            need = (min(unit) * s_lo, max(unit) * s_hi)
            if need[0] < l_min or need[1] > l_max:
                which = "load_length" if self._load_length_range is None else "load_length_range"
                raise ValueError(
                    f"length_range must contain the optimal lengths [{need[0]:.4g}, {need[1]:.4g}] m of "
                    f"optimal_phi_range {self._phi_range!r} for {which} [{s_lo}, {s_hi}] m; got {length_range!r}"
                )
        import mujoco

        m = self.arm.model
        tip_j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "tip_free")
        self._tip_dofs = slice(m.jnt_dofadr[tip_j], m.jnt_dofadr[tip_j] + 3)
        self._tip_base_damping = m.dof_damping[self._tip_dofs].copy()  # A m of the build-time mass
        self._rayleigh_mass = self.arm.layout["rayleigh_mass"]  # A [1/s]
        self._tip_base_damping_floats = tuple(self._tip_base_damping.tolist())
        self._dof_damping = m.dof_damping  # one view (an MjModel attribute builds a new array on each access)
        self._tip_mass = tip_mass
        # tabulated up to the heaviest load of the range
        self._alpha_s = SnapAngleTable(min(4.0 * l_max * l_max / (math.pi**2 * s_lo * s_lo), 25.0))
        self._branch = 0
        self._target = np.zeros(2)
        self._txy = (0.0, 0.0)
        self._opt = (0.0, l_mid)
        self._optimal_target = False
        self._reaching = (0.0, l_mid)
        self._phi = 0.0
        self._psi = 0.0
        self._init_base(
            n_actions=2,
            obs_structure={
                "tip_position": 2,
                "tip_velocity": 2,
                "clamp_angle": 3,
                "clamp_velocity": 1,
                "outer_length": 1,
                "length_rate": 1,
                "target": 2,
                "target_error": 2,
                "elastica_tip": 2,
                "elastica_error": 2,
                "snap_margin": 1,
                "load_ratio": 1,
                **({"elastica_configuration": 2} if self._observe_reaching else {}),
                **({"precision_error": 2, "precision_speed": 2} if self._observe_precision else {}),
                **({"optimal_length": 3} if self._observe_optimal_length else {}),
            },
            kwargs=kwargs,
        )
        self._dt = self.dt  # fixed: model timestep x frame_skip (MujocoEnv computes it on each access)

    # ------------------------------------------------------------------------------------------
    def load_ratio_at(self, length):
        """P/Pcr = 4 P l^2 / (pi^2 B) at outer length ``length`` [m]."""
        return 4.0 * self._load * length * length / (math.pi**2 * self._bending)

    @property
    def success_tolerance(self):
        """Distance for success [m] (``success_tolerance``, or what :meth:`set_success_tolerance` set)."""
        return self._tol

    def set_success_tolerance(self, tolerance):
        """Change the success distance [m, > 0] from the next step on (a training curriculum).

        The precision observation keeps the scale it was built with (the ``success_tolerance`` the
        env was made with), so an agent's inputs mean the same throughout a curriculum.
        """
        self._tol = check_number("tolerance", tolerance, 0.0, low_open=True)

    @property
    def target(self):
        return self._target.copy()

    @property
    def elastica_configuration(self):
        """(alpha_e [rad], l_e [m]): the shortest allowed arm whose quasi-static tip is the target
        (solved at reset with ``reaching_arm_observation=True``, else the placeholder (0, l_mid))."""
        return self._reaching

    @property
    def action_mode(self):
        """ "velocity" or "setpoint" (see Action Space)."""
        return "setpoint" if self._setpoint else "velocity"

    @property
    def length_range(self):
        return self._length_range

    @property
    def load_length_range(self):
        """(low, high) [m] of the load length sampled at each reset, or None (fixed load)."""
        return self._load_length_range

    @property
    def load_length(self):
        """The episode's load length l_P = sqrt(B/P) [m]."""
        return self._load_length

    @property
    def optimal_configuration(self):
        """(alpha* [rad], l* [m]) for the current target (see the class docstring)."""
        return self._opt

    def _sample_target(self, configuration=None, direction=None):
        """Draw the target (see Starting State); ``configuration`` (alpha_t, l_t) or ``direction`` phi fixes it."""
        rng = self.np_random
        l_min, l_max = self._length_range
        if configuration is not None:
            mode = "workspace"
        elif direction is not None:
            mode = "optimal"
        else:
            side = 1.0 if rng.uniform() < 0.5 else -1.0  # side ~ U{-1, +1}
            mode = self._mode
            if mode == "mixed":
                mode = "workspace" if rng.uniform() < 0.5 else "optimal"  # U{workspace, optimal}
        if mode == "workspace":
            if configuration is None:
                ell = float(rng.uniform(l_min, l_max))  # l_t ~ U(length_range)
                r = self.load_ratio_at(ell)
                a_hi = min(0.95 * self._snap_angle(r), math.pi)
                alpha = float(rng.uniform(0.15 * math.pi, a_hi))  # alpha_t ~ U(0.15 pi, a_hi)
            else:
                alpha, ell = configuration
                side, alpha = math.copysign(1.0, alpha), abs(alpha)
                r = self.load_ratio_at(ell)
            st = stable_branch_state(r, alpha)
            self._target = np.array([side * float(st.x) * ell, float(st.y) * ell])
            self._txy = tuple(self._target.tolist())
            self._opt = (side * alpha, ell)
            self._optimal_target = False
        else:
            if direction is None:
                phi = float(rng.uniform(*self._phi_range))  # phi ~ U(optimal_phi_range)
            else:
                side, phi = math.copysign(1.0, direction), abs(direction)
            lengths, radii, alphas = optimal_arm_table(*self._phi_range)
            radius = (1.0 - self._margin) * float(radii(phi)) * self._load_length
            self._target = np.array([side * radius * math.sin(phi), -radius * math.cos(phi)])
            self._txy = tuple(self._target.tolist())
            self._opt = (side * float(alphas(phi)), float(lengths(phi)) * self._load_length)
            self._optimal_target = True
        if self._observe_reaching:
            self._reaching = self._reaching_configuration(self._target)

    def _reaching_configuration(self, target):
        """(alpha_e [rad], l_e [m]) of the shortest allowed arm whose quasi-static tip is ``target``."""
        x, y = float(target[0]), float(target[1])
        phi = math.atan2(abs(x), -y)  # polar angle from the downward vertical, in [0, pi]
        s = self._load_length
        arm = reaching_arm(phi, math.hypot(x, y) / s, (self._length_range[0] / s, self._length_range[1] / s))
        return (math.copysign(arm.alpha, x), arm.arm_length * s)

    _reset_option_keys = ("clamp_angle", "length", "load_length", "target_configuration", "target_direction")

    def _set_load_length(self, load_length):
        """The load of the episode: l_P = sqrt(B/P) [m], so the tip mass is m = B / (g l_P^2)."""
        mass = self._bending / (self._g * load_length * load_length)
        # The tip's own damping is mass-proportional (Rayleigh A m), as the arm's; computed from the
        # mass itself, never by rescaling the last episode's value, so that it does not depend on
        # the episodes before (rounding would accumulate over resets).
        self._tip_base_damping = np.full(3, self._rayleigh_mass * mass)
        self._tip_base_damping_floats = tuple(self._tip_base_damping.tolist())
        self._load_length = load_length
        self._tip_mass = mass
        self._load = mass * self._g
        self._set_tip_mass(mass)

    def _parse_reset_options(self, options):
        out = {}
        l_min, l_max = self._length_range
        if "clamp_angle" in options:
            out["clamp_angle"] = check_number("options['clamp_angle']", options["clamp_angle"], -math.pi, math.pi)
        if "length" in options:
            out["length"] = check_number("options['length']", options["length"], l_min, l_max)
        if "load_length" in options:
            if self._load_length_range is None:
                raise ValueError("options['load_length'] needs load_length_range (the load is fixed at load_length)")
            out["load_length"] = check_number(
                "options['load_length']", options["load_length"], *self._load_length_range
            )
        if "target_configuration" in options and "target_direction" in options:
            raise ValueError("options may hold target_configuration or target_direction, not both")
        if "target_configuration" in options:
            value = options["target_configuration"]
            try:
                alpha, ell = value
            except (TypeError, ValueError):
                raise ValueError(
                    f"options['target_configuration'] must be a pair (alpha [rad], l [m]), got {value!r}"
                ) from None
            ell = check_number("options['target_configuration'][1]", ell, l_min, l_max)
            a_max = min(self._snap_angle(self.load_ratio_at(ell)), math.pi)
            alpha = check_number("options['target_configuration'][0]", alpha, -a_max, a_max)
            if alpha == 0.0:
                raise ValueError("options['target_configuration'][0] must be nonzero (its sign is the side), got 0.0")
            out["target_configuration"] = (alpha, ell)
        if "target_direction" in options:
            lo, hi = self._phi_range
            phi = check_number("options['target_direction']", options["target_direction"], -hi, hi)
            if abs(phi) < lo:
                raise ValueError(
                    f"options['target_direction'] must have |phi| in optimal_phi_range {self._phi_range!r} rad, got {phi!r}"
                )
            out["target_direction"] = phi
        return out

    def _reset_task(self):
        rng = self.np_random
        opts = self._reset_options
        l_min, l_max = self._length_range
        if "clamp_angle" in opts:
            alpha0 = opts["clamp_angle"]
        else:
            alpha0 = float(rng.uniform(-self._noise, self._noise)) if self._noise > 0 else 0.0  # U(-s, s) rad
        ell0 = opts["length"] if "length" in opts else float(rng.uniform(l_min, l_max))  # l0 ~ U(length_range)
        if self._load_length_range is not None:
            s = opts["load_length"] if "load_length" in opts else float(rng.uniform(*self._load_length_range))
            self._set_load_length(s)  # l_P ~ U(load_length_range), before the target that depends on it
        self._sample_target(opts.get("target_configuration"), opts.get("target_direction"))
        self.arm.reset(alpha=alpha0, length=ell0)
        self._success = False
        self._branch = 0
        self._update_features()
        self._phi = self._potential()
        self._psi = self._proximity()

    def _apply_action(self, a):
        ell = self.arm.outer_length()
        dt = self._dt
        l_min, l_max = self._length_range
        if self._setpoint:
            w = self._k_clamp * (a[0] * SETPOINT_ANGLE - self.arm.clamp_angle())
            w = min(max(w, -self._w_speed), self._w_speed)
            v = self._k_feed * (l_min + 0.5 * (a[1] + 1.0) * (l_max - l_min) - ell)  # saturated below
        else:
            w = a[0] * self._w_speed
            v = a[1] * self._v_feed
        self.arm.set_clamp_target(w)
        # Cut to stay in length_range over the next control step, then to the speed limit: back
        # from outside the range the motor returns at most at max_feed_speed (an uncapped return
        # speed (l_max - l) / dt fed a saturated bang-bang oscillation of the slide at up to
        # 4 m/s, in 16 % of the shipped agent's held-out episodes before this cap).
        v = min(max(v, (l_min - ell) / dt), (l_max - ell) / dt)
        v = min(max(v, -self._v_feed), self._v_feed)
        self.arm.set_feed_target(v)
        # Tip damper c = 2 zeta sqrt(3 m B / l^3) (eq. 12.3), l floored at 0.05 l_max.
        ell_d = max(ell, 0.05 * l_max)
        c = 2.0 * self._zeta * math.sqrt(3.0 * self._tip_mass * self._bending / ell_d**3)
        b0, b1, b2 = self._tip_base_damping_floats
        # the same float64 sums as the array expression, without a ufunc call
        self._dof_damping[self._tip_dofs] = (
            b0 + c,
            b1 + c,
            b2 + c,
        )  # (view cached: MjModel attributes build a new array)

    def _update_features(self):
        """Everything the observation, reward and info of a step read from the simulation, read once
        (positions as Python floats: the same IEEE operations as on the numpy scalars)."""
        arm = self.arm
        self._tip = tip = arm.tip_position()
        self._vel = vel = arm.tip_velocity()
        self._xy = (x, y) = tip.tolist()
        self._vxy = (vx, vy) = vel.tolist()
        self._alpha = arm.clamp_angle()
        self._ell = ell = max(arm.outer_length(), 1e-6)
        self._ell_rate = arm.outer_length_rate()
        self._clamp_vel = arm.clamp_velocity()
        self._clamp_mom = arm.clamp_moment()
        self._feed_force = arm.feed_force()
        self._r = min(max(self.load_ratio_at(ell), 1e-9), 25.0)
        px, py, k = self._predict(self._r, self._alpha, (x / ell, y / ell), prefer=self._branch)
        px *= ell
        py *= ell
        self._pxy = (px, py)
        self._pred = np.array([px, py])
        self._branch = k
        tx, ty = self._txy
        hypot = self._hypot
        self._dist = hypot(x - tx, y - ty)
        self._speed = hypot(vx, vy)
        self._verr = hypot(x - px, y - py) / ell
        self._length_offset = (self._opt[1] - ell) / self._opt[1]  # (l* - l) / l*
        self._length_error = abs(self._length_offset)  # |l - l*| / l*, bit for bit

    def _potential(self):
        (px, py), (tx, ty) = self._pxy, self._txy
        return -self._hypot(px - tx, py - ty) / self._ell_ref

    def _proximity(self):
        return math.exp(-self._dist / self._prox_scale - self._speed / self._prox_speed)

    def _observe(self):
        L = self._ell_ref
        a = self._alpha
        a_s = self._alpha_s(self._r)
        margin = 2.0 if not math.isfinite(a_s) else min(max((a_s - abs(a)) / math.pi, -2.0), 2.0)
        (x, y), (vx, vy), (px, py), (tx, ty) = self._xy, self._vxy, self._pxy, self._txy
        vs = self._vscale
        # one list, one float32 conversion: each entry is rounded once, as by separate arrays
        vals = [
            x / L,
            y / L,
            vx / vs,
            vy / vs,
            math.cos(a),
            math.sin(a),
            a / math.pi,
            self._clamp_vel / self._w_speed,
            self._ell / L,
            self._ell_rate / self._v_feed,
            tx / L,
            ty / L,
            (tx - x) / L,
            (ty - y) / L,
            px / L,
            py / L,
            (tx - px) / L,
            (ty - py) / L,
            margin,
            self._r,
        ]
        if self._observe_reaching:
            vals += (self._reaching[0] / math.pi, self._reaching[1] / L)
        if self._observe_precision:
            e = 1.0 / (self._dist + self._precision_tol)
            w = 1.0 / (self._speed + self._v_tol)
            vals += ((tx - x) * e, (ty - y) * e, vx * w, vy * w)
        if self._observe_optimal_length:
            if self._optimal_target:
                d = self._length_offset
                vals += (1.0, self._opt[1] / L, d / (self._length_error + self._len_scale))
            else:
                vals += (0.0, 0.0, 0.0)
        return np.array(vals, dtype=np.float32)

    def _task_step(self, a):
        self._update_features()
        speed = self._speed
        success = self._dist < self._tol and speed < self._v_tol
        if success and self._optimal_target and self._len_tol is not None:
            success = self._length_error < self._len_tol  # reach with the optimal arm
        terminated = success and self._terminate_on_success
        phi_new = 0.0 if terminated else self._potential()
        psi_new = 0.0 if terminated else self._proximity()
        terms = (
            -self._w_dist * self._dist / self._ell_ref,
            self._w_shape * (self._gamma * phi_new - self._phi),
            self._w_prox * (self._gamma * psi_new - self._psi),
            -self._w_settle * math.exp(-self._dist / self._prox_scale) * speed / self._prox_speed,
            -self._w_length * self._length_error if self._optimal_target else 0.0,
            -self._w_ctrl * float(a[0] * a[0] + a[1] * a[1]),
            self._bonus if success else 0.0,
        )
        self._phi = phi_new
        self._psi = psi_new
        self._success = success
        # summed in the order of _reward_keys, starting from 0.0 (the reward is their sum exactly)
        reward = 0.0 + terms[0] + terms[1] + terms[2] + terms[3] + terms[4] + terms[5] + terms[6]
        return reward, terminated, self._info(terms)

    def _info(self, terms=(0.0,) * 7):
        """The info dict of a step (its reward terms, in the order of _reward_keys) or of a reset (all 0), in one literal.

        ``_tip``, ``_vel`` and ``_pred`` are replaced, never written, by the next ``_update_features``:
        each is handed out once and copied for its second entry.
        """
        alpha_opt, ell_opt = self._opt
        return {
            "tip_position": self._tip,
            "tip_velocity": self._vel,
            "clamp_angle": self._alpha,
            "clamp_velocity": self._clamp_vel,
            "outer_length": self._ell,
            "clamp_moment": self._clamp_mom,
            "feed_force": self._feed_force,
            "load_ratio": self._r,
            "target": self._target.copy(),
            "distance": self._dist,
            "final_error": self._dist,
            "is_success": bool(self._success),
            "optimal_alpha": alpha_opt,
            "optimal_length": ell_opt,
            "length_error_vs_optimal": self._length_error,
            "elastica_tip": self._pred,
            "elastica_branch": self._branch,
            "verification_tip_sim": self._tip.copy(),
            "verification_tip_elastica": self._pred.copy(),
            "verification_error": self._verr,
            "reward_distance": terms[0],
            "reward_shaping": terms[1],
            "reward_proximity": terms[2],
            "reward_settle": terms[3],
            "reward_length": terms[4],
            "reward_ctrl": terms[5],
            "reward_success": terms[6],
        }

    def _reset_info(self):
        return self._info()
