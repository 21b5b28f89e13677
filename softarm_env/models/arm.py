r"""``ArmModel``: the compiled MuJoCo arm with named physics queries (no magic indices).

Frames and signs (the analysis' conventions, docs/design.md):
* world x horizontal, y up, z = normal of the motion plane; origin at the clamp point (= sleeve exit);
* clamp angle alpha = hinge qpos [rad], from the downward vertical, counterclockwise;
* sleeve inclination (Part II) = pi - alpha;
* outer length l = slide qpos [m], the rod length outside the sleeve exit;
* clamp moment M(0) [N m]: the bending moment of the rod at the clamp, B psi'(0), counterclockwise
  positive, as in ``softarm_env.elastica._elliptic`` (there M(0)/(P l) = -x_tip/l in statics). It is
  read from the clamp motor's torque tau: M(0) = -tau (the clamp, sleeve and carriage inertias are
  centred on the hinge axis, so this is exact in statics and in slow motion). tau is the servo law
  evaluated at the end-of-step state, which is what the implicit (discrete) integrator applied; the
  ``clamp_torque`` sensor of the model is the explicit, start-of-step value;
* feed force [N]: the force of the feed motor on the rod along the outward sleeve axis.

Typical use (what the environments do)::

    arm = ArmModel(ArmParams.from_load_ratio(3.0), slide="locked", clamp_control="position")
    arm.reset(alpha=0.0)               # straight rod at rest; reset(alpha, length) in sleeve modes
    arm.set_clamp_target(0.5)          # rad (position servo) or rad/s (velocity servo)
    arm.step(10)                       # 10 physics steps of arm.timestep
    x, y = arm.tip_position()          # m
    arm.check()                        # raises SimulationDiverged on NaN / MuJoCo instability

API (all SI units, world frame):

=========================================  ==========================================================
``ArmModel(params, **build_kwargs)``       kwargs of ``builder.build_spec``: backend, n_elements, slide
                                           ("locked" | "feed" | "free"), clamp_control / feed_control
                                           ("position" | "velocity"), rod_weight, rod_mass, rod_length,
                                           timestep, clamp_gains, feed_gains, clamp_torque_limit,
                                           feed_force_limit, sleeve ("ideal" | "rollers"), rollers
``reset(alpha=0.0, length=None)``          straight rod at rest, servo targets at the pose
``step(n=1)``                              n physics steps
``set_clamp_target(v)``                    angle [rad] or rate [rad/s]
``set_feed_target(v)``                     outer length [m] or rate [m/s] (slide="feed")
``release_tip()`` / ``tip_attached()``     deactivate the tip weld (throws)
``set_tip_damping_ratio(zeta)``            tip damper c = 2 zeta sqrt(3 m B / l^3), eq. (12.3)
``set_tip_mass(mass)``                     change the tip mass in place (no recompilation; the
                                           result depends on the build and ``mass`` only)
``tip_position()`` / ``tip_velocity()``    (2,) arrays
``rod_end_position()``, ``rod_shape()``    rod end (2,), rod vertices (n, 2)
``clamp_angle()`` / ``clamp_velocity()``   alpha [rad], [rad/s]
``clamp_torque()`` / ``clamp_moment()``    motor torque tau [N m]; M(0) = -tau
``outer_length()`` / ``outer_length_rate``  l [m], dl/dt [m/s]
``feed_force()``                           feed motor force along the outward axis [N] (minus
                                           M_e^2/(2B) where that is not applied: feed mode)
``exit_moment()``                          bending moment at the sleeve exit [N m] (sleeve modes)
``configurational_force()``                M_e^2 / (2B) [N] at the exit in the last step (sleeve
                                           modes; applied to the slide only if
                                           ``apply_configurational_force``, True in slide="free");
                                           sleeve="rollers": the measured axial sum of the roller
                                           contact forces on the rod, never applied
``exit_tilt()``                            tilt d [rad] of the rod at the exit, in the sense of the
                                           sleeve inclination (sleeve="rollers"; 0 otherwise)
``carriage_moment()``                      bending moment at the rod's root (sleeve="rollers")
``roller_penetration()``                   deepest rod-roller penetration [m] (sleeve="rollers")
``exit_profile(B, h, k_in)``               channel stiffness table of the sleeve exit (module level)
``out_of_plane()``                         max |z| of rod and tip [m]
``is_unstable()`` / ``check()``            divergence test / raise SimulationDiverged
``save_state()`` / ``restore_state(s)``    full integration state (mjSTATE_INTEGRATION)
``time``, ``timestep``, ``model``, ``data``, ``params``, ``backend``, ``n_elements``,
``element_length``, ``slide_mode``
=========================================  ==========================================================

``arm.model`` / ``arm.data`` are the raw ``MjModel`` / ``MjData``; every id and address used by
the queries is looked up by name once, in the constructor, and the MjModel/MjData arrays the
per-step code reads are cached views. In slide="locked" ``step`` is one
``mujoco.mj_step(m, d, nstep=n)`` call; in sleeve modes it also updates the channel springs (only
the exit vertex, see ``_init_channel_window``), the configurational force and the tip damper
before every physics step (~3 us per physics step, against ~150 us for mj_step in the Reach set-up).

Ideal sleeve (chain, sleeve="ideal", see ``ideal_sleeve``): hinge stiffnesses that follow the
slide, and the exit force sum w M^2/(2B) of the exit hinges, both updated before every physics step.

Legacy sleeve of the -v0 flex rod (slide="feed" / "free", sleeve=None; kept bit for bit for the
frozen -v0 ids, in ``exit_profile`` and the ``_*channel*`` / ``_update_exit_force`` methods): the
channel acts on the vertices' material coordinate xi
from the exit, with the compliant exit profile of :func:`exit_profile`, so the bending length is
l (to the resolution of the rod) at every slide position. The configurational force M_e^2/(2B)
of the exit is computed in both sleeve modes. In slide="free" it acts on the slide. In
slide="feed" the motor imposes l, so the force only changes the motor's effort: it is not
applied, and ``feed_force()`` reports the servo force minus M_e^2/(2B) (exact in statics);
applied explicitly it once drove the feed servo into saturation and the model diverged at the
Reach loads (see ``_update_channel``). Set ``apply_configurational_force`` to change this, and
``configurational_force_on = False`` to drop the force altogether.

Roller sleeve (chain, sleeve="rollers", see ``rollers``): the rod is held by frictionless
near-rigid contacts with 33 roller pairs and nothing is applied to it; ``step`` is then
``mj_step`` with the tip damper update, and the exit readings (configurational force, exit
moment, tilt) are measurements of the current state.
"""

from __future__ import annotations

import bisect
import dataclasses
import math

import mujoco
import numpy as np

from .builder import build_spec
from .ideal_sleeve import IdealSleeve
from .params import ArmParams
from .rollers import RollerSleeve

__all__ = ["ArmModel", "SimulationDiverged", "exit_profile"]

_BADQPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)
_BADQVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


def exit_profile(bending_stiffness, h, k_in, n=401):
    r"""Channel stiffness table k(xi) [N/m] of the sleeve exit, xi = material coordinate from the exit [m].

    A discrete elastic rod whose vertices up to j-1 are pinned on the axis is clamped at the
    midpoint of its last pinned edge: the turning angle at vertex j-1 (stiffness B/h, the
    compliance h/B of its cell [xi_{j-1} - h/2, xi_{j-1} + h/2]) is the first bending dof, the
    same rule that gives the locked clamp l = (N + 1/2) h in the builder. As the rod slides,
    that cell moves across the exit, so a channel that pins every vertex below a cut makes the
    bending length jump by h (an O(h) error of up to h/2; the former taper
    k_in (1 - sin(pi xi / 2h)) / 2 over [-h, h] held vertices up to ~0.9 h outside the exit and
    shortened the bending length by up to ~h). Here the exit vertex j, at xi_j in (h/2, 3h/2),
    is held by a transverse spring

        k = B (h - c) / (h^3 c)   [N/m],   c = xi_j - h/2 in (0, h),

    so that the first edge (j-1, j) turns about vertex j-1 with the rotational stiffness
    B/h + k h^2 = B/c: the compliance c/B of the free rod between the exit and the end of that
    cell, xi_j - h/2. The bending length is then l at every slide position: k = k_in (capped)
    for xi <= h/2, where vertex j is fully pinned and clamps the rod at the exit exactly (as the
    locked clamp does), and k falls continuously to 0 at xi = 3h/2, where vertex j-1 takes over
    as the exit vertex. Measured in the Reach set-up (10 elements, h = 0.0295 m; see
    tests/test_models_feed.py): static tip error vs the elastica 0.2-1.0 % l at alpha = pi/2 over
    a whole cell of lengths (the former taper: 0.8-5.3 %; the locked clamp at the same h: 1.0 %).

    Returns (xi, k) arrays for ``np.interp`` (k = k_in below the table, 0 above).
    """
    xi = np.linspace(-1.0, 1.5, n) * h
    c = np.clip(xi - 0.5 * h, 1e-12 * h, h)
    k = np.minimum(bending_stiffness * (h - c) / (h**3 * c), k_in)
    return xi, k


class SimulationDiverged(RuntimeError):
    """The simulation became non-finite or MuJoCo reported an instability."""


class ArmModel:
    """Compiled arm model. Construct with ArmParams and the keyword arguments of ``build_spec``."""

    def __init__(self, params: ArmParams, **build_kwargs):
        self.params = params
        self.spec, self.layout = build_spec(params, **build_kwargs)
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.backend = self.layout["backend"]
        self.n_elements = self.layout["n_elements"]
        self.element_length = self.layout["h"]
        self.slide_mode = self.layout["slide"]
        self.clamp_control = self.layout["clamp_control"]
        self.feed_control = self.layout["feed_control"]
        self.timestep = float(m.opt.timestep)

        def jid(name):
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)

        self._hinge_qadr = m.jnt_qposadr[jid("clamp_hinge")]
        self._hinge_dadr = m.jnt_dofadr[jid("clamp_hinge")]
        self._has_slide = jid("sleeve_slide") >= 0  # removed in slide="locked"
        self._slide_qadr = m.jnt_qposadr[jid("sleeve_slide")] if self._has_slide else None
        self._slide_dadr = m.jnt_dofadr[jid("sleeve_slide")] if self._has_slide else None
        tip_j = jid("tip_free")
        self._tip_qadr = m.jnt_qposadr[tip_j]
        self._tip_dadr = m.jnt_dofadr[tip_j]
        self._tip_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "tip")
        self._clamp_act = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "clamp_motor")
        self._feed_act = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "feed_motor")  # -1 if locked
        self._tip_eq = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, "tip_weld")
        self._lock_eq = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_EQUALITY, "slide_lock")

        def sensor_adr(name):
            return m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)]

        self._s_clamp_torque = sensor_adr("clamp_torque")
        self._s_feed_force = sensor_adr("feed_force") if self._has_slide else None
        self._s_tip_pos = sensor_adr("tip_pos")
        self._s_tip_vel = sensor_adr("tip_vel")
        self._rod_bodies = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in self.layout["vertex_bodies"]]
        )
        self._rod_last = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.layout["last_body"])

        # Sleeve channel (see builder and _update_channel): vertex i has the material coordinate
        # xi_i = l - offset_i along the rod, measured from the exit (xi < 0: inside the sleeve), and
        # its transverse slide q_y,i feels the potential k(xi) q_y^2 / 2 of the exit profile.
        chan = self.layout["channel_bodies"]

        def qadr(name):
            return m.jnt_qposadr[jid(name)]

        self._has_channel = len(chan) > 0
        self._channel_y = np.array([qadr(f"{b}_y") for b in chan], dtype=int)
        self._channel_yjnt = np.array([jid(f"{b}_y") for b in chan], dtype=int)
        n_pts = self.layout["n_points"]
        idx = np.array([int(b.rsplit("_", 1)[1]) for b in chan], dtype=int)
        self._channel_offset = (n_pts - 1 - idx) * self.element_length
        # Stiffness inside: 1e3 bending-element stiffnesses B/h^3, so the inner rod stays straight
        # to ~1e-3 of the transverse load scale.
        self.channel_stiffness = 1e3 * params.bending_stiffness / self.element_length**3
        self._taper_x, self._taper_k = exit_profile(
            params.bending_stiffness, self.element_length, self.channel_stiffness
        )
        self.configurational_force_on = True
        # Whether the configurational force acts on the slide (free sleeve) or is only added to the
        # feed force reading (feed mode, where the motor imposes l; see _update_channel).
        self.apply_configurational_force = self.slide_mode == "free"
        # Cached array views (MjModel/MjData attribute access costs ~1 us each per step).
        self._qpos, self._qvel, self._qacc = self.data.qpos, self.data.qvel, self.data.qacc
        self._warn = self.data.warning.number  # live view of MuJoCo's warning counters
        self._xpos, self._eq_active, self._qfrc_applied = self.data.xpos, self.data.eq_active, self.data.qfrc_applied
        self._jnt_stiffness, self._dof_damping = m.jnt_stiffness, m.dof_damping
        self._ctrl, self._sensordata = self.data.ctrl, self.data.sensordata
        self._gainprm, self._biasprm, self._forcerange = m.actuator_gainprm, m.actuator_biasprm, m.actuator_forcerange
        self._gravity = np.array(m.opt.gravity)
        self._half_inv_b = 0.5 / params.bending_stiffness
        self._exit_moment = 0.0
        self._configurational_force = 0.0
        self._tip_mass = float(m.body_subtreemass[self._tip_body])
        self._init_channel_window()
        self._sleeve = None
        if self.layout["sleeve"] == "ideal":
            self._sleeve = IdealSleeve(
                m,
                self.data,
                n_segments=self.layout["n_points"] - 1,
                h=self.element_length,
                rod_length=self.layout["rod_length"],
                bending_stiffness=params.bending_stiffness,
                rayleigh_mass=params.damping.rayleigh_mass,
                rayleigh_stiffness=params.damping.rayleigh_stiffness,
                slide_joint=jid("sleeve_slide"),
            )
        self._rollers = None
        if self.layout["sleeve"] == "rollers":
            self._rollers = RollerSleeve(
                m,
                self.data,
                n_segments=self.layout["n_points"] - 1,
                sleeve_body=mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "sleeve"),
                rod_end_body=self.layout["last_body"],
            )

        # Mass-proportional Rayleigh damping, A m, on the translational dofs of rod vertices and tip.
        a_ray = self.layout["rayleigh_mass"]
        for b in self._rod_bodies:
            for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]):
                if m.jnt_type[j] == mujoco.mjtJoint.mjJNT_SLIDE:
                    m.dof_damping[m.jnt_dofadr[j]] += a_ray * m.body_mass[b]
        self._tip_base_damping = a_ray * m.body_mass[self._tip_body]
        # The tip as built: set_tip_mass scales these, never the current values, so that a reset's
        # model does not depend on the masses of earlier episodes (no accumulated rounding).
        self._tip_mass0 = float(m.body_mass[self._tip_body])
        self._tip_inertia0 = m.body_inertia[self._tip_body].copy()
        self._tip_ratio = params.damping.tip_ratio
        self._update_tip_damper()
        self._ell_for_damper = None
        self.ell0 = params.length
        self.reset()

    # ----------------------------------------------------------------------------------------------
    # State
    def reset(self, alpha=0.0, length=None):
        """Straight rod at rest at clamp angle ``alpha`` [rad] and outer length ``length`` [m]."""
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        ell = self.ell0 if length is None else float(length)
        if not (0.0 <= ell <= self.layout["rod_length"]):
            raise ValueError(f"length must be in [0, {self.layout['rod_length']:.4g}] m, got {length!r}")
        if self.slide_mode == "locked" and abs(ell - self.ell0) > 1e-12:
            raise ValueError(f"length must equal l = {self.ell0} m with slide='locked', got {length!r}")
        d.qpos[self._hinge_qadr] = alpha
        tip = ell * np.array([math.sin(alpha), -math.cos(alpha), 0.0])
        d.qpos[self._tip_qadr : self._tip_qadr + 3] = tip
        d.eq_active[self._tip_eq] = 1
        d.ctrl[self._clamp_act] = alpha if self.clamp_control == "position" else 0.0
        if self._has_slide:
            d.qpos[self._slide_qadr] = ell
            d.eq_active[self._lock_eq] = 0
            d.ctrl[self._feed_act] = ell if self.feed_control == "position" else 0.0
        if self._has_channel:
            self._update_channel()
        if self._sleeve is not None:
            self._sleeve.update()
        self._update_tip_damper(ell)
        mujoco.mj_forward(m, d)

    def step(self, n=1):
        """Advance ``n`` physics steps.

        slide="locked": one ``mj_step(m, d, nstep=n)`` call (the loop runs in C). Sleeve modes: the
        channel springs and the configurational force are updated before every physics step
        (:meth:`_update_channel`), then ``mj_step``.
        """
        m, d = self.model, self.data
        if not self._has_slide:
            mujoco.mj_step(m, d, nstep=n)
            return
        step = mujoco.mj_step
        if self._sleeve is not None:
            update = self._sleeve.update
            if self._tip_ratio > 0.0:
                # c(l) = c1 / max(l, h)^(3/2) of eq. (12.3) written into the tip dofs directly: the
                # per-physics-step Python is the cost of this sleeve beside mj_step.
                qpos, ia, h, damping = self._qpos, self._slide_qadr, self.element_length, self._dof_damping
                a, base = self._tip_dadr, self._tip_base_damping
                c1 = self.params.tip_damper(1.0)
                for _ in range(n):
                    c = base + c1 / max(float(qpos[ia]), h) ** 1.5
                    damping[a] = damping[a + 1] = damping[a + 2] = c
                    update()
                    step(m, d)
            else:
                for _ in range(n):
                    update()
                    step(m, d)
            return
        if not self._has_channel:
            if self._tip_ratio > 0.0:
                for _ in range(n):
                    self._update_tip_damper(self._qpos[self._slide_qadr])
                    step(m, d)
            else:
                step(m, d, nstep=n)
            return
        # Where the configurational force is not applied (feed mode) it only feeds the readings
        # (feed_force, configurational_force, exit_moment) of the last physics step, so it is
        # evaluated before that step only; the slide force is held at 0 as before.
        every = self.apply_configurational_force
        damper = self._tip_ratio > 0.0
        last = n - 1
        for i in range(n):
            if damper:
                self._update_tip_damper(self._qpos[self._slide_qadr])
            self._update_channel_springs()
            if every or i == last:
                self._update_exit_force()
            else:
                self._qfrc_applied[self._slide_dadr] = 0.0
            step(m, d)

    # ----------------------------------------------------------------------------------------------
    # Legacy: the transverse-spring channel of the -v0 flex rod (see the module docstring)
    def _init_channel_window(self):
        """Precompute what :meth:`_update_channel` needs to update only the exit vertex.

        k(xi) of the exit profile is exactly k_in for xi <= h/2 (its first ``lo`` nodes) and
        exactly its last value (0) for xi >= 3h/2, so at any slide position only the vertices with
        xi in (h/2, 3h/2) (one, spacing h) differ from those two constants. ``np.interp`` returns
        the constants there bit for bit (zero slope), so the channel can be written in full only
        when the slide moves that window by a vertex, and the window entries otherwise: the
        stiffnesses are bitwise those of ``np.interp`` over all vertices (tests/test_models_channel_window.py).
        """
        self._chan_window = None
        if not self._has_channel:
            return
        tx, tk = self._taper_x.tolist(), self._taper_k.tolist()
        lo = 0
        while lo + 1 < len(tk) and tk[lo + 1] == tk[0]:
            lo += 1
        self._chan_tx, self._chan_tk = tx, tk
        self._chan_x_lo, self._chan_x_hi = tx[lo], tx[-1]  # k = tk[0] at or below, tk[-1] at or above
        order = np.argsort(self._channel_offset, kind="stable")
        self._chan_sorted_off = self._channel_offset[order].tolist()
        self._chan_sorted_jnt = self._channel_yjnt[order].tolist()
        # Vertices farther than this (in xi) from the window are certainly at one of the two
        # constants (rounding of s - offset is ~1e-17 m); the window holds one vertex, two at most.
        self._chan_margin = 1e-9 * self.element_length

    def _interp_exit(self, x):
        """``np.interp(x, taper_x, taper_k)`` for a scalar, the same floating-point operations (bitwise)."""
        tx, tk = self._chan_tx, self._chan_tk
        j = bisect.bisect_right(tx, x) - 1
        if j < 0:
            return tk[0]
        if j >= len(tx) - 1:
            return tk[-1]
        if tx[j] == x:
            return tk[j]
        return (tk[j + 1] - tk[j]) / (tx[j + 1] - tx[j]) * (x - tx[j]) + tk[j]

    def _update_channel(self):
        """Channel and exit of the sleeve, evaluated before each step.

        Channel: a transverse spring k(xi) on each vertex's y slide (normal to the sleeve axis),
        with xi the vertex's material coordinate from the exit (see ``exit_profile``): the inner rod
        is held straight without friction (no axial force). xi is the arc length, not the spatial
        sleeve coordinate, so a part of the outer rod that bends back behind the exit plane (alpha
        near pi with P > Pcr) is not caught by the channel. Exit: the configurational
        force M_e^2 / (2B) (thesis eq. 10.27) pushes the rod outwards along the slide, with M_e the
        moment about the exit of the force that the tip mass exerts on the rod end,
        F = m (g - a_tip) - c v_tip (the rod itself is light, as in the massless-rod model of
        ch. 12). A discrete channel cannot produce this force by itself: its restraint acts on
        vertices, so between vertex crossings it does no work on sliding.

        Where the force goes: in slide="free" it is the generalised force of the slide. In
        slide="feed" (``apply_configurational_force = False``) the motor imposes l, so the force
        only changes the motor's effort: it is not applied but subtracted in ``feed_force()``,
        which is exact in statics (hold_in_sleeve) and whenever the servo holds its target.
        Applied explicitly at the Reach loads (P = 13 N, p up to 18), it drove the feed servo
        into its force limit and the model diverged within 0.5 s of random feed and clamp
        commands; the cause was the servo's chatter between its force limits on the light slide,
        which the servo armature of the builder (``_servo_armature``) removed: applied, the same
        run now stays finite (tests/test_models_feed.py). Applying it in feed mode would cost the
        exit-moment evaluation at every physics step (against one per control step for the
        readings) and change the Reach dynamics; it stays off by default.
        """
        self._update_channel_springs()
        self._update_exit_force()

    def _update_channel_springs(self):
        """k(xi) of the exit profile on the channel springs (see ``_update_channel``)."""
        s = float(self._qpos[self._slide_qadr])
        # Only the vertices near the exit change (_init_channel_window).
        off = self._chan_sorted_off
        i0 = bisect.bisect_left(off, s - self._chan_x_hi - self._chan_margin)
        i1 = bisect.bisect_right(off, s - self._chan_x_lo + self._chan_margin)
        if self._chan_window != (i0, i1):
            xi = s - self._channel_offset
            self._jnt_stiffness[self._channel_yjnt] = np.interp(xi, self._taper_x, self._taper_k)
            self._chan_window = (i0, i1)
        else:
            for i in range(i0, i1):
                x = s - off[i]
                if x <= self._chan_x_lo:
                    k = self._chan_tk[0]
                elif x >= self._chan_x_hi:
                    k = self._chan_tk[-1]
                else:
                    k = self._interp_exit(x)
                self._jnt_stiffness[self._chan_sorted_jnt[i]] = k

    def _update_exit_force(self):
        """The configurational force M_e^2 / (2B) of the exit, and the slide force (see ``_update_channel``)."""
        if self.configurational_force_on and self._eq_active[self._tip_eq]:
            self._exit_moment = self._end_moment()
            f = self._exit_moment * self._exit_moment * self._half_inv_b
        else:
            self._exit_moment = 0.0
            f = 0.0
        self._qfrc_applied[self._slide_dadr] = f if self.apply_configurational_force else 0.0
        self._configurational_force = f

    def _end_moment(self):
        """Moment about the exit (the origin) of the force the tip mass exerts on the rod end."""
        return self._tip_force_moment_about(0.0, 0.0)

    def _tip_force_moment_about(self, x0, y0):
        """Moment about (x0, y0) [m] of the force the tip mass exerts on the rod end.

        F = m (g - a) - c v from the tip's own equation of motion (a: the acceleration of the last
        step, which the discrete integrator stores in qacc; c: the tip dofs' damping).
        """
        ta = self._tip_dadr
        vx, vy = self._qvel[ta : ta + 2].tolist()
        ax, ay = self._qacc[ta : ta + 2].tolist() if self.data.time > 0.0 else (0.0, 0.0)
        c = float(self._dof_damping[ta])
        gx, gy = float(self._gravity[0]), float(self._gravity[1])
        fx = self._tip_mass * (gx - ax) - c * vx
        fy = self._tip_mass * (gy - ay) - c * vy
        px, py = self._xpos[self._rod_last, :2].tolist()
        return (px - x0) * fy - (py - y0) * fx

    def exit_tilt(self):
        """Tilt d [rad] of the rod at the sleeve exit relative to the sleeve axis (sleeve="rollers").

        Positive in the sense of the sleeve inclination a (clockwise about z), so that the rod
        leaves the sleeve in the direction a + d (``rollers.RollerSleeve.exit_point_and_tilt``).
        0 for the other sleeves, which hold the rod on the axis by construction.
        """
        if self._rollers is None:
            return 0.0
        return self._rollers.exit_point_and_tilt()[1]

    def roller_penetration(self):
        """Largest rod-roller penetration [m] at the current state (sleeve="rollers"; else 0)."""
        return 0.0 if self._rollers is None else self._rollers.penetration()

    def carriage_moment(self):
        """Bending moment M_c [N m] at the rod's root on the carriage (sleeve="rollers"; else 0)."""
        return 0.0 if self._rollers is None else self._rollers.carriage_moment()

    def exit_moment(self):
        """Bending moment at the sleeve exit [N m] used for the configurational force (sleeve modes).

        sleeve="rollers": the moment of the tip's force on the rod end about the rod's centreline
        point at the exit plane (exact in statics beyond the exit roller's contact).
        """
        if self._rollers is not None:
            if not self._eq_active[self._tip_eq]:
                return 0.0
            (x0, y0), _ = self._rollers.exit_point_and_tilt()
            return self._tip_force_moment_about(float(x0), float(y0))
        if self._sleeve is not None:
            return self._sleeve.exit_moment
        return self._exit_moment if self._has_channel else self.clamp_moment()

    def configurational_force(self):
        """Outward axial force M_e^2 / (2B) [N] of the sleeve exit in the last step (sleeve modes).

        Applied to the slide when ``apply_configurational_force`` (slide="free"); in slide="feed"
        it is only subtracted in ``feed_force()`` (see ``_update_channel``). With the ideal sleeve
        of the chain rod it is the exit element's force, always applied (``ideal_sleeve``). With
        sleeve="rollers" nothing is applied: it is a measurement, the axial (sleeve-axis) sum of the
        roller contact forces on the rod, outward positive (``rollers``, eq. 1), at the current state.
        """
        if self._rollers is not None:
            return self._rollers.axial_force()
        if self._sleeve is not None:
            return self._sleeve.force
        return self._configurational_force

    def _update_tip_damper(self, ell=None):
        """Tip dofs damping = A m + c(l), c = 2 zeta sqrt(3 m B / l^3) (eq. 12.3), l floored at h."""
        c = 0.0
        if self._tip_ratio > 0.0:
            ell = self.params.length if ell is None else max(float(ell), self.element_length)
            c = self.params.tip_damper(ell)
        self.model.dof_damping[self._tip_dadr : self._tip_dadr + 3] = self._tip_base_damping + c

    def set_tip_damping_ratio(self, zeta):
        """Change the damping ratio zeta of the tip damper of eq. (12.3) (>= 0)."""
        if not (isinstance(zeta, (int, float)) and math.isfinite(zeta) and zeta >= 0):
            raise ValueError(f"zeta must be a finite number >= 0, got {zeta!r}")
        self._tip_ratio = float(zeta)
        self.params = self.params.replace(damping=dataclasses.replace(self.params.damping, tip_ratio=float(zeta)))
        self._update_tip_damper(self.outer_length())

    def set_tip_mass(self, mass, *, legacy=False):
        """Change the tip mass [kg] (> 0) in place, without recompiling (domain randomisation).

        Sets the tip body's mass and its inertia I = I_0 m / m_0 (I_0, m_0: as built; the tip is a
        sphere of fixed radius, so I is proportional to m), and updates everything derived from
        the mass: the params (load, load ratio, p), the mass-proportional tip damping A m, the tip
        damper c of eq. (12.3) and the mass used for the configurational force. The servo gains
        keep the values chosen at build time. The model constants that depend on the masses
        (``mj_setConst``: the bodies' and dofs' invweight0, which set the constraint softness, and
        stat.meaninertia) are recomputed. Every value is computed from the build-time model and
        ``mass`` alone, so the model after a call does not depend on earlier calls.

        ``legacy``: the arithmetic the frozen -v0 environments were recorded with, kept bit for
        bit: the inertia rescaled from its current value (I *= m / m_old, whose rounding
        accumulates over calls) and the constants of the build-time mass (no ``mj_setConst``).
        """
        if not (isinstance(mass, (int, float)) and math.isfinite(mass) and mass > 0):
            raise ValueError(f"mass must be a finite number > 0 [kg], got {mass!r}")
        m = self.model
        if legacy:
            old = float(m.body_mass[self._tip_body])
            m.body_mass[self._tip_body] = float(mass)
            m.body_inertia[self._tip_body] *= float(mass) / old
        else:
            m.body_mass[self._tip_body] = float(mass)
            m.body_inertia[self._tip_body] = self._tip_inertia0 * (float(mass) / self._tip_mass0)
            mujoco.mj_setConst(m, self.data)
        self.params = self.params.replace(tip_mass=float(mass))
        self._tip_mass = float(mass)
        self._tip_base_damping = self.layout["rayleigh_mass"] * float(mass)
        self._update_tip_damper(self.outer_length())

    def save_state(self):
        """Full integration state (qpos, qvel, act, ctrl, eq_active, warm start...)."""
        spec = mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(self.model, spec))
        mujoco.mj_getState(self.model, self.data, state, spec)
        return state

    def restore_state(self, state):
        """Set the integration state saved by :meth:`save_state`, then ``mj_forward``.

        In the sleeve modes the model fields that follow the slide (channel stiffness, tip damper)
        are brought to the restored slide position first: they are not part of MjData's state,
        and ``mj_forward`` (whose qacc the exit force reads) would otherwise see the values of
        the last step before the restore, so that two runs from one restored state could differ.
        """
        mujoco.mj_setState(self.model, self.data, np.asarray(state, float), mujoco.mjtState.mjSTATE_INTEGRATION)
        if self._has_slide:
            if self._tip_ratio > 0.0:
                self._update_tip_damper(self._qpos[self._slide_qadr])
            if self._has_channel:
                self._update_channel_springs()
            if self._sleeve is not None:
                self._sleeve.update()
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self):
        return float(self.data.time)

    # ----------------------------------------------------------------------------------------------
    # Actuation
    def set_clamp_target(self, value):
        """Clamp servo target: angle [rad] (position mode) or angular velocity [rad/s] (velocity mode)."""
        self.data.ctrl[self._clamp_act] = value

    def set_feed_target(self, value):
        """Feed servo target: outer length [m] (position mode) or its rate [m/s] (velocity mode)."""
        if self.slide_mode != "feed":
            raise ValueError(f"set_feed_target needs slide='feed', the model has slide={self.slide_mode!r}")
        self.data.ctrl[self._feed_act] = value

    def release_tip(self):
        """Deactivate the tip weld: the mass flies free (throws)."""
        self.data.eq_active[self._tip_eq] = 0

    def tip_attached(self):
        return bool(self.data.eq_active[self._tip_eq])

    # ----------------------------------------------------------------------------------------------
    # Queries (world frame, SI units)
    def tip_position(self):
        """(x, y) of the tip mass [m]."""
        a = self._s_tip_pos
        return self._sensordata[a : a + 2].copy()

    def tip_velocity(self):
        """(vx, vy) of the tip mass [m/s]."""
        a = self._s_tip_vel
        return self._sensordata[a : a + 2].copy()

    def rod_end_position(self):
        """(x, y) of the rod's last vertex [m] (equals the tip position while the tip is welded)."""
        return self.data.xpos[self._rod_last, :2].copy()

    def clamp_angle(self):
        """alpha [rad], hinge angle from the downward vertical, ccw."""
        return float(self._qpos[self._hinge_qadr])

    def clamp_velocity(self):
        return float(self._qvel[self._hinge_dadr])

    def _servo_force(self, act, qadr, dadr):
        # The discrete integrator applies actuator feedback implicitly, at the end-of-step state,
        # which is the state after mj_step; the "jointactuatorfrc" sensor is evaluated before the
        # step (explicit), and differs by kp h qdot (a bias of kp h omega in steady rotation).
        # (views cached in the constructor: MjModel/MjData attribute access builds a new array each time)
        bias = self._biasprm
        f = self._gainprm[act, 0] * self._ctrl[act] + bias[act, 1] * self._qpos[qadr]
        f += bias[act, 2] * self._qvel[dadr]
        lo, hi = self._forcerange[act]
        return float(min(max(f, lo), hi))

    def clamp_torque(self):
        """Torque of the clamp motor on the hinge [N m], ccw positive, as applied in the last step."""
        return self._servo_force(self._clamp_act, self._hinge_qadr, self._hinge_dadr)

    def clamp_moment(self):
        """M(0) [N m], bending moment at the clamp (ccw positive) = -(clamp motor torque)."""
        return -self.clamp_torque()

    def outer_length(self):
        """l [m], rod length outside the sleeve exit (slide qpos; the constant l when locked)."""
        return float(self._qpos[self._slide_qadr]) if self._has_slide else self.ell0

    def outer_length_rate(self):
        """dl/dt [m/s] (0 when locked)."""
        return float(self._qvel[self._slide_dadr]) if self._has_slide else 0.0

    def feed_force(self):
        """Feed motor force on the rod along the outward sleeve axis [N] (0 unless slide='feed').

        The servo force, minus the configurational force M_e^2/(2B) when it is computed but not
        applied (the feed-mode default, see ``_update_channel``): the force the motor would
        exert to hold the rod against it.
        """
        if self.slide_mode != "feed":
            return 0.0
        f = self._servo_force(self._feed_act, self._slide_qadr, self._slide_dadr)
        if self._sleeve is not None or self._rollers is not None or self.apply_configurational_force:
            return f
        return f - self._configurational_force

    def rod_shape(self):
        """(n, 2) positions [m] of the free rod vertices from the clamp side to the end."""
        return self.data.xpos[self._rod_bodies, :2].copy()

    def out_of_plane(self):
        """Largest |z| [m] of the rod vertices and the tip mass (0 for planar motion)."""
        z = self.data.xpos[self._rod_bodies, 2]
        return float(max(np.abs(z).max(), abs(self.data.xpos[self._tip_body, 2])))

    def refresh_readings(self):
        """Evaluate the readings at the state the last ``mj_step`` left (synchronous observations).

        ``mj_step`` computes positions, sensors and constraint forces at the state before its
        integration and then advances qpos and qvel; this recomputes the kinematics and the position
        and velocity sensors (tip position and velocity) from the final qpos and qvel. The servo
        forces are read from the servo law at the final state already. Legacy (the -v0 flex feed
        channel): its configurational force is a reading, evaluated before the last physics step; it
        is evaluated again here, and ``xpos`` is put back afterwards, because that channel reads
        the rod end from ``xpos`` before the next physics step, so the dynamics stay those of a
        model whose readings are not refreshed.
        """
        m, d = self.model, self.data
        channel = self._has_channel
        if channel:
            xpos = d.xpos.copy()
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_sensorPos(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_sensorVel(m, d)
        if channel:
            if self.slide_mode == "feed":
                self._update_exit_force()
            d.xpos[:] = xpos

    def is_unstable(self):
        """True if MuJoCo flagged a bad qpos, qvel or qacc (it then resets the state) or the state is non-finite.

        Cheap (a few us): MuJoCo checks qpos, qvel and qacc inside every mj_step and counts the
        failures in ``data.warning`` (the counters survive its auto-reset and are cleared by
        ``reset``), so the counters are read first; the finiteness of qpos and qvel is then
        tested through their sums (a NaN or inf anywhere makes the sum non-finite), which also
        catches a state corrupted after the last step.
        """
        w = self._warn
        if w[_BADQPOS] or w[_BADQVEL] or w[_BADQACC]:
            return True
        return not (math.isfinite(self._qpos.sum()) and math.isfinite(self._qvel.sum()))

    def check(self):
        """Raise SimulationDiverged if ``is_unstable()``."""
        if self.is_unstable():
            raise SimulationDiverged(
                f"simulation diverged at t = {self.time:.4g} s (backend {self.backend}, "
                f"{self.n_elements} elements, timestep {self.timestep} s): non-finite state or a MuJoCo "
                "bad qpos/qvel/qacc warning"
            )
