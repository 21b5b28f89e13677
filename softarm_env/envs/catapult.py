r"""SoftArmCatapult-v1: throwing a mass with the snap-back instability of an elastic arm."""

from __future__ import annotations

import math
from functools import lru_cache

import mujoco
import numpy as np

from ..elastica import energy_difference, energy_release
from ..elastica._elliptic import TWO_PI
from ..elastica.tables import ballistic_landing, branch_table
from ..models import ArmModel, ArmParams, Damping
from .base import SoftArmEnv
from .validation import (
    check_bool,
    check_int,
    check_load_ratio_value,
    check_number,
    check_range,
)

__all__ = ["SoftArmCatapultEnv"]

_ENERGY_TABLE_POINTS = 41
_MAX_FLIGHT_STEPS = 1000  # control steps (20 s at the defaults): a bound, flights last < 1 s


@lru_cache(maxsize=64)
def _energy_table(load_ratio):
    """(Delta E(alpha) - min Delta E) / (E_R - min Delta E) on a uniform grid of the bistable range
    [2 pi - alpha_s, alpha_s] (eq. 5.12-5.16; P/Pcr > 1): the stored-energy potential in [0, 1]."""
    from ..elastica import snap_angle

    a_s = snap_angle(load_ratio)
    grid = np.linspace(TWO_PI - a_s, a_s, _ENERGY_TABLE_POINTS)
    e_r = energy_release(load_ratio)
    vals = np.array([energy_difference(load_ratio, float(a)) for a in grid])
    lo = float(vals.min())
    return grid, (vals - lo) / (e_r - lo)


class SoftArmCatapultEnv(SoftArmEnv):
    r"""
    ## Description
    An elastic strip (the short polycarbonate catapult of thesis ch. 7 by default) is clamped in a
    motor-driven rotating clamp and carries a lumped mass at its free end, held by a releasable
    weld. The load ratio P/Pcr exceeds 1, so when the clamp turns past the snap angle
    alpha_s(P/Pcr) the rod snaps back onto the mirrored stable branch and releases the elastic
    energy E_R (thesis ch. 4-5): a catapult. The agent turns the clamp (within the motor's speed
    limit) and decides when to release the mass; the mass then flies ballistically until it reaches
    the ground plane y = -`ground_depth` l. The goal is to throw it as far as possible in the +x
    direction. A rigid arm with the same motor limit throws the mass at most at speed
    `max_clamp_speed` l; the snap-back beats that (see ``softarm_env.baselines``).

    Frames: x horizontal, y up, origin at the clamp; clamp angle alpha from the downward
    vertical, counterclockwise (alpha = 0: hanging rod).

    ## Action Space
    `Box(-1, 1, (2,), float32)`.

    | Num | Action          | Min | Max | Actuator    | Scaling (unit)                                   |
    |-----|-----------------|-----|-----|-------------|--------------------------------------------------|
    | 0   | clamp speed     | -1  | 1   | clamp_motor | velocity servo target a0 `max_clamp_speed` (rad/s) |
    | 1   | release trigger | -1  | 1   | tip_weld    | releases the mass once a1 > `release_threshold` for `release_hold_steps` consecutive steps (irreversible) |

    The release needs a sustained command because an irreversible one-step trigger is pulled
    within a few steps by any stochastic policy that starts at zero mean (SAC, PPO): with the
    defaults (a1 > 0.9 for 2 steps) a uniformly random a1 releases with probability 1/400 a step,
    and SAC's initial policy (tanh of a unit normal) with about 1/200, while a policy that means
    to throw loses one control step (20 ms) of reaction.

    ## Observation Space
    `Box(-inf, inf, (16,), float32)`; `env.observation_structure` gives the slices in this order.
    Lengths are divided by l, speeds by sqrt(g l).

    | Num   | Key                 | Observation                                                    | Unit |
    |-------|---------------------|----------------------------------------------------------------|------|
    | 0-1   | tip_position        | tip mass (x, y) / l                                            | -    |
    | 2-3   | tip_velocity        | tip mass (vx, vy) / sqrt(g l)                                  | -    |
    | 4-6   | clamp_angle         | cos alpha, sin alpha, alpha / pi                               | -    |
    | 7     | clamp_velocity      | d alpha/dt / `max_clamp_speed`                                 | -    |
    | 8     | clamp_moment        | M(0) / (P l), bending moment at the clamp (ccw +)              | -    |
    | 9     | released            | 1 after the release, else 0                                    | -    |
    | 10-11 | elastica_tip        | quasi-static tip (x, y) / l of the elastica at alpha, on the branch the rod is on | - |
    | 12    | snap_margin         | (alpha_s - alpha) / pi, clipped to [-2, 2] (2 if P <= Pcr)     | -    |
    | 13    | load_ratio          | P / Pcr                                                        | -    |
    | 14    | landing_prediction  | x / l where the mass would land if released now (ballistic)    | -    |
    | 15    | release_command     | consecutive steps with a1 > `release_threshold` / `release_hold_steps` (1 at the release) | - |

    ## Rewards
    reward = reward_distance + reward_landing_shaping + reward_snap_shaping + reward_energy_shaping
    + reward_ctrl (each term is in `info`; their sum is the reward exactly).

    - *reward_distance*: at the landing step only, `distance_weight` x_land / l, x_land the
      simulated landing abscissa (linear interpolation of the crossing of y = -`ground_depth` l).
    - *reward_*_shaping*: potential-based, F = `shaping_gamma` Phi(s') - Phi(s), with Phi = 0 only
      at a terminal state (Ng et al. 1999: it does not change the optimal policy when
      `shaping_gamma` equals the agent's discount). Potentials, all non-negative (snap and
      energy at most their weight) before the release and frozen at their release values
      during the flight (so the release itself pays nothing and holding on earns no survival
      bonus): landing `landing_shaping_weight`
      max(x_pred, 0) / l (x_pred the ballistic landing point of the mass if released now; frozen
      it is the landing point); snap `snap_shaping_weight` min(max(alpha, 0), alpha_s) / alpha_s,
      the progress of the wind-up towards the snap angle (thesis ch. 4); energy
      `energy_shaping_weight` (Delta E(alpha) - Delta E_min) / (E_R - Delta E_min) (eq. 5.12-5.16,
      Delta E from ``energy_difference``, alpha clipped to the bistable range
      [2 pi - alpha_s, alpha_s]: it rises to 1 at the snap, where the energy E_R is released).
      All three are off by default: being potential-based they leave every advantage unchanged,
      and in training (training/RESULTS.md) they slowed learning down rather than guiding it;
      the landing prediction is an observation instead, and exploring starts (`start_wind_up`)
      bring the snap within reach of a random policy.
    - *reward_ctrl*: `-ctrl_cost_weight` a0^2.

    `info` (SI units unless "/ l"): every reward term; tip_position, tip_velocity, clamp_angle,
    clamp_velocity, outer_length, clamp_moment, load_ratio, snap_angle, released, landed,
    landing_distance (/ l, 0 until landing), landing_prediction (/ l), elastica_tip,
    elastica_branch (k: the rod is on the primary branch shifted by 2 pi k); the verification pair
    verification_tip_sim, verification_tip_elastica and verification_error (/ l; the analysis'
    load case only while the mass is attached); unstable. The elastica tip comes from a table of
    the fast path per load ratio (``softarm_env.elastica.tables.BranchTable``, error < 1e-5 l).

    ## Starting State
    Straight rod at rest, weld on, clamp angle alpha0 ~ U(-`reset_noise_scale`, `reset_noise_scale`)
    rad, load ratio P/Pcr ~ U(`load_ratio_range`) (the tip mass is set accordingly). With
    `start_wind_up` w > 0 (a training aid: exploring starts), the motor then winds the clamp up at
    full speed through an angle ~ U(0, w alpha_s) before the first observation, as the first part
    of a throw would; the episode starts from that moving state, with w > 1 sometimes in the
    middle of the snap-back (w = 0, the default, is the task that is evaluated).

    `reset(options=...)` fixes any of these draws (the others are drawn as above):
    `"clamp_angle"` alpha0 [rad, in [-pi, pi]], `"load_ratio"` P/Pcr (in `load_ratio_range`) and
    `"wind_up_angle"` [rad, in [0, 1.5 alpha_s)], the angle the motor winds the clamp up through
    (applied whatever `start_wind_up`). With `reset_noise_scale=0`, "load_ratio" given (or a
    degenerate `load_ratio_range`) and, where `start_wind_up` > 0, "wind_up_angle", the start is
    the same for every seed.

    ## Episode End
    Termination: the released mass reaches the ground plane (with `fast_flight`, in the step that
    releases it: the flight is simulated inside that step), or the simulation diverges
    (`info["unstable"] = True`; the next reset recovers). Truncation: the time limit,
    `max_episode_steps` = 300 at registration (6 s with the default 0.02 s control step: the
    wind-up to alpha_s = 1.35 pi at full speed takes 2.1 s, the flight ~0.6 s).

    ## Arguments
    | Parameter                | Type  | Default            | Unit  | Description |
    |--------------------------|-------|--------------------|-------|-------------|
    | `preset`                 | str   | `"catapult_short"` | -     | physical preset of ``softarm_env.models.PRESETS`` (material, section, length l) |
    <backend>
    | `n_elements`             | int   | `None`               | -     | bending elements over l, or None for the backend's default (chain: 16; the -v0 flex rod's 12 gave a static tip error vs the elastica of 0.6 % l at alpha = pi/2, 2.4 % l at alpha = pi, P/Pcr = 3) |
    | `load_ratio_range`       | tuple | `(1.5, 8.0)`       | -     | P/Pcr sampled uniformly in this range at each reset, within (0, 25] |
    | `max_clamp_speed`        | float | `2.0`              | rad/s | motor speed limit of the clamp |
    | `release_threshold`      | float | `0.9`              | -     | action[1] above it commands the release |
    | `release_hold_steps`     | int   | `2`                | -     | consecutive commanding steps that release the mass |
    | `ground_depth`           | float | `2.0`              | l     | ground plane at y = -ground_depth l (must exceed 1) |
    <frame_skip>
    <timestep>
    | `distance_weight`        | float | `1.0`              | -     | weight of the landing distance |
    | `landing_shaping_weight` | float | `0.0`              | -     | weight of the landing-prediction potential (experimental: shaping slowed training down) |
    | `snap_shaping_weight`    | float | `0.0`              | -     | weight of the snap-angle potential (experimental: shaping slowed training down) |
    | `energy_shaping_weight`  | float | `0.0`              | -     | weight of the stored-energy potential (experimental: shaping slowed training down) |
    | `shaping_gamma`          | float | `0.99`             | -     | discount used in the shaping terms (set it to the agent's) |
    | `ctrl_cost_weight`       | float | `0.001`            | -     | weight of the control cost |
    | `reset_noise_scale`      | float | `0.05`             | rad   | half-width of the initial clamp-angle noise |
    | `start_wind_up`          | float | `0.0`              | -     | exploring starts: wind up through U(0, w alpha_s) at full speed before the episode, w in [0, 1.5) |
    | `fast_flight`            | bool  | `False`            | -     | simulate the whole flight inside the release step (training aid: the landing reward comes with the release decision) |
    <render>

    ## Version History
    * v0: initial version (flex rod, 12 elements, 2 ms physics step, 20 ms control step). Revised
      before the first release: the release needs a sustained command (observation 15 added),
      300-step episodes, non-negative shaping potentials frozen in flight and off by default,
      and the training aids `start_wind_up` and `fast_flight`; the clamp servo's armature (its
      saturated force chattered between the limits, `models.builder._servo_armature`).
    * v1 (this class at its defaults): the load ratio sampled per episode, P/Pcr ~ U(1.5, 8)
      (`load_ratio_range`); the readings at the final state (the tip is read after the last
      physics step). Rod: body chain (backend chain). The frozen v0 is
      ``softarm_env.envs.legacy_v0.SoftArmCatapultEnv``.
    """

    _reward_keys = (
        "reward_distance",
        "reward_landing_shaping",
        "reward_snap_shaping",
        "reward_energy_shaping",
        "reward_ctrl",
    )

    def __init__(
        self,
        preset: str = "catapult_short",
        backend: str = "chain",
        n_elements: int | None = None,
        load_ratio_range: tuple = (1.5, 8.0),
        max_clamp_speed: float = 2.0,
        release_threshold: float = 0.9,
        release_hold_steps: int = 2,
        ground_depth: float = 2.0,
        frame_skip: int = 10,
        timestep: float = 0.002,
        distance_weight: float = 1.0,
        landing_shaping_weight: float = 0.0,
        snap_shaping_weight: float = 0.0,
        energy_shaping_weight: float = 0.0,
        shaping_gamma: float = 0.99,
        ctrl_cost_weight: float = 0.001,
        reset_noise_scale: float = 0.05,
        start_wind_up: float = 0.0,
        fast_flight: bool = False,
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
        lo, hi = check_range("load_ratio_range", load_ratio_range, 0.0, 25.0)
        check_load_ratio_value("load_ratio_range[0]", lo)
        self._load_ratio_range = (lo, hi)
        self._max_speed = check_number("max_clamp_speed", max_clamp_speed, 0.0, 100.0, low_open=True)
        self._release_threshold = check_number("release_threshold", release_threshold, -1.0, 1.0, high_open=True)
        self._release_hold = check_int("release_hold_steps", release_hold_steps, 1, 1000)
        self._ground_depth = check_number("ground_depth", ground_depth, 1.0, 100.0, low_open=True)
        self._w_distance = check_number("distance_weight", distance_weight, 0.0)
        self._w_landing = check_number("landing_shaping_weight", landing_shaping_weight, 0.0)
        self._w_snap = check_number("snap_shaping_weight", snap_shaping_weight, 0.0)
        self._w_energy = check_number("energy_shaping_weight", energy_shaping_weight, 0.0)
        self._gamma = check_number("shaping_gamma", shaping_gamma, 0.0, 1.0)
        self._w_ctrl = check_number("ctrl_cost_weight", ctrl_cost_weight, 0.0)
        self._noise = check_number("reset_noise_scale", reset_noise_scale, 0.0, math.pi)
        self._wind_up = check_number("start_wind_up", start_wind_up, 0.0, 1.5, high_open=True)
        self._fast_flight = check_bool("fast_flight", fast_flight)

        # The model is built at the middle of the load range; resets change only the tip mass.
        r_mid = 0.5 * (lo + hi)
        params = ArmParams.from_load_ratio(r_mid, preset=preset, damping=Damping.fe_model())
        self.arm = ArmModel(
            params,
            backend=backend,
            n_elements=n_elements,
            slide="locked",
            clamp_control="velocity",
            timestep=timestep,
        )
        m = self.arm.model
        tip_j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "tip_free")
        self._tip_dofs = slice(m.jnt_dofadr[tip_j], m.jnt_dofadr[tip_j] + 6)
        self._ell = params.length
        self._g = params.gravity
        self._pcr = params.critical_load
        self._vscale = math.sqrt(self._g * self._ell)
        self._ground_y = -self._ground_depth * self._ell
        self._load_ratio = r_mid
        self._alpha_s = self._snap_angle(r_mid)
        self._table = branch_table(r_mid)
        self._released = False
        self._landed = False
        self._release_count = 0
        self._phi_parts = (0.0, 0.0, 0.0)
        self._prev_tip = np.zeros(2)
        self._pred = (0.0, -1.0, 0)
        self._init_base(
            n_actions=2,
            obs_structure={
                "tip_position": 2,
                "tip_velocity": 2,
                "clamp_angle": 3,
                "clamp_velocity": 1,
                "clamp_moment": 1,
                "released": 1,
                "elastica_tip": 2,
                "snap_margin": 1,
                "load_ratio": 1,
                "landing_prediction": 1,
                "release_command": 1,
            },
            kwargs=kwargs,
        )

    # ------------------------------------------------------------------------------------------
    @property
    def load_ratio(self):
        """P/Pcr of the current episode."""
        return self._load_ratio

    @property
    def load_ratio_range(self):
        """(low, high) of the load ratio P/Pcr sampled at each reset."""
        return self._load_ratio_range

    @property
    def snap_angle(self):
        """alpha_s [rad] of the current episode (inf if P <= Pcr)."""
        return self._alpha_s

    @property
    def arm_length(self):
        return self._ell

    @property
    def ground_y(self):
        return self._ground_y

    @property
    def max_clamp_speed(self):
        return self._max_speed

    @property
    def release_hold_steps(self):
        """Consecutive commanding steps (action[1] > release_threshold) that release the mass."""
        return self._release_hold

    def _set_load_ratio(self, r):
        self._set_tip_mass(r * self._pcr / self._g)
        self._load_ratio = r
        self._table = branch_table(r)
        self._alpha_s = self._table.alpha_s if r > 1.0 else math.inf

    _reset_option_keys = ("clamp_angle", "load_ratio", "wind_up_angle")

    def _parse_reset_options(self, options):
        out = {}
        if "clamp_angle" in options:
            out["clamp_angle"] = check_number("options['clamp_angle']", options["clamp_angle"], -math.pi, math.pi)
        if "load_ratio" in options:
            lo, hi = self._load_ratio_range
            out["load_ratio"] = check_number("options['load_ratio']", options["load_ratio"], lo, hi)
        if "wind_up_angle" in options:
            r = out.get("load_ratio", self._load_ratio_range[1])
            top = 1.5 * self._snap_angle(r) if r > 1.0 else 1.5 * math.pi
            out["wind_up_angle"] = check_number(
                "options['wind_up_angle']", options["wind_up_angle"], 0.0, top, high_open=True
            )
        return out

    def _reset_task(self):
        lo, hi = self._load_ratio_range
        opts = self._reset_options
        # P/Pcr ~ U(lo, hi) (degenerate when lo == hi); alpha0 ~ U(-noise, noise) [rad].
        if "load_ratio" in opts:
            r = opts["load_ratio"]
        else:
            r = float(self.np_random.uniform(lo, hi)) if hi > lo else lo
        if "clamp_angle" in opts:
            alpha0 = opts["clamp_angle"]
        else:
            alpha0 = float(self.np_random.uniform(-self._noise, self._noise)) if self._noise > 0 else 0.0
        self._set_load_ratio(r)
        self.arm.reset(alpha=alpha0)
        turn = opts.get("wind_up_angle")
        if turn is None and self._wind_up > 0.0 and math.isfinite(self._alpha_s):
            turn = float(self.np_random.uniform(0.0, self._wind_up * self._alpha_s))  # U(0, w alpha_s) rad
        if turn is not None:
            self.arm.set_clamp_target(self._max_speed)
            self._advance(int(round(turn / (self._max_speed * self.arm.timestep))))
        self._released = False
        self._landed = False
        self._release_count = 0
        self._landing_x = 0.0
        self._prev_tip = self.arm.tip_position()
        self._pred = (0.0, -1.0, 0)
        self._update_features()
        self._phi_parts = self._potential_parts()

    def _apply_action(self, a):
        self.arm.set_clamp_target(a[0] * self._max_speed)
        if not self._released:
            self._release_count = self._release_count + 1 if a[1] > self._release_threshold else 0
            if self._release_count >= self._release_hold:
                self.arm.release_tip()
                # Free flight exactly ballistic: drop the (Rayleigh) damping of the tip dofs.
                self.arm.model.dof_damping[self._tip_dofs] = 0.0
                self._released = True
        if self._released:  # the landing interpolation, the only reader of the previous tip, is for the flight
            self._prev_tip = self.arm.tip_position()

    def _update_features(self):
        """Everything the observation, reward and info of a step read from the simulation, read once.

        Positions as Python floats for the arithmetic (the same IEEE operations as on the numpy
        scalars they come from).
        """
        arm = self.arm
        self._tip = tip = arm.tip_position()
        self._vel = vel = arm.tip_velocity()
        self._xy = (x, y) = tip.tolist()
        self._vxy = (vx, vy) = vel.tolist()
        self._alpha = alpha = arm.clamp_angle()
        ell = self._ell
        self._pred = self._table.predict(alpha, (x / ell, y / ell), prefer=self._pred[2])
        self._land_pred = ballistic_landing(x, y, vx, vy, self._ground_y, self._g)
        self._clamp_vel = arm.clamp_velocity()
        self._clamp_mom = arm.clamp_moment()

    def _observe(self):
        ell = self._ell
        a = self._alpha
        x, y = self._xy
        vx, vy = self._vxy
        vs = self._vscale
        margin = 2.0 if not math.isfinite(self._alpha_s) else min(max((self._alpha_s - a) / math.pi, -2.0), 2.0)
        return np.array(
            [
                x / ell,
                y / ell,
                vx / vs,
                vy / vs,
                math.cos(a),
                math.sin(a),
                a / math.pi,
                self._clamp_vel / self._max_speed,
                self._clamp_mom / (self._load_ratio * self._pcr * ell),
                1.0 if self._released else 0.0,
                self._pred[0],
                self._pred[1],
                margin,
                self._load_ratio,
                self._land_pred / ell,
                self._release_count / self._release_hold,
            ],
            dtype=np.float32,
        )

    def _detect_landing(self):
        """Landed between the previous and the current control step: interpolate the crossing."""
        if self._released and not self._landed and self._tip[1] <= self._ground_y:
            (x0, y0), (x1, y1) = self._prev_tip, self._tip
            frac = (y0 - self._ground_y) / (y0 - y1) if y0 > y1 else 1.0
            self._landing_x = float(x0 + (x1 - x0) * min(max(frac, 0.0), 1.0))
            self._landed = True

    def _fly_to_the_ground(self):
        """Simulate the free flight to the landing inside this step, control step by control step
        (the same states and landing as stepping on; the clamp keeps its last command, which the
        free mass does not feel)."""
        for _ in range(_MAX_FLIGHT_STEPS):
            self._detect_landing()
            if self._landed or not np.all(np.isfinite(self._tip)):
                return
            self._prev_tip = self._tip
            self._advance(self.frame_skip)
            self._update_features()

    def _task_step(self, a):
        self._update_features()
        was_landed = self._landed
        if self._released:
            if self._fast_flight:
                self._fly_to_the_ground()
            self._detect_landing()
        r_distance = self._w_distance * self._landing_x / self._ell if self._landed and not was_landed else 0.0
        # One potential per shaping term, so that each is reported on its own.
        new = self._potential_parts()
        old = self._phi_parts
        self._phi_parts = new
        gamma = self._gamma
        r_landing = gamma * new[0] - old[0]
        r_snap = gamma * new[1] - old[1]
        r_energy = gamma * new[2] - old[2]
        r_ctrl = -self._w_ctrl * a[0] * a[0]
        # summed in the order of _reward_keys, starting from 0.0 (the reward is their sum exactly)
        reward = 0.0 + r_distance + r_landing + r_snap + r_energy + r_ctrl
        return reward, self._landed, self._info(r_distance, r_landing, r_snap, r_energy, r_ctrl)

    def _potential_parts(self):
        """(landing, snap, energy) shaping potentials, all >= 0; see the class docstring."""
        if self._landed:
            return (0.0, 0.0, 0.0)
        if self._released:
            return self._phi_parts
        landing = self._w_landing * max(self._land_pred, 0.0) / self._ell
        snap = energy = 0.0
        if self._w_snap and math.isfinite(self._alpha_s):
            snap = self._w_snap * min(max(self._alpha, 0.0), self._alpha_s) / self._alpha_s
        if self._w_energy and self._load_ratio > 1.0:
            grid, vals = _energy_table(round(self._load_ratio, 6))
            energy = self._w_energy * float(np.interp(self._alpha, grid, vals))
        return (landing, snap, energy)

    def _info(self, r_distance=0.0, r_landing=0.0, r_snap=0.0, r_energy=0.0, r_ctrl=0.0):
        """The info dict of a step (the reward terms given) or of a reset (all terms 0), in one literal."""
        ell = self._ell
        px = self._pred[0] * ell
        py = self._pred[1] * ell
        pred = np.array([px, py])
        x, y = self._xy
        err = self._hypot(x - px, y - py)
        tip = self._tip
        return {
            "tip_position": tip,
            "tip_velocity": self._vel,
            "clamp_angle": self._alpha,
            "clamp_velocity": self._clamp_vel,
            "outer_length": ell,
            "clamp_moment": self._clamp_mom,
            "load_ratio": self._load_ratio,
            "snap_angle": self._alpha_s,
            "released": self._released,
            "landed": self._landed,
            "landing_distance": self._landing_x / ell if self._landed else 0.0,
            "landing_prediction": self._land_pred / ell,
            "elastica_tip": pred,
            "elastica_branch": self._pred[2],
            # Verification pair (meaningful while the mass is attached: the analysis' load case).
            "verification_tip_sim": tip,
            "verification_tip_elastica": pred,
            "verification_error": err / ell,
            # the reward terms, in the order of _reward_keys
            "reward_distance": r_distance,
            "reward_landing_shaping": r_landing,
            "reward_snap_shaping": r_snap,
            "reward_energy_shaping": r_energy,
            "reward_ctrl": r_ctrl,
        }

    def _reset_info(self):
        return self._info()
