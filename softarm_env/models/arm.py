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
                                           feed_force_limit, sleeve (None | "ideal" | "rollers"), rollers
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
                                           modes); sleeve="rollers": the measured axial sum of the
                                           roller contact forces on the rod, never applied
``exit_tilt()``                            tilt d [rad] of the rod at the exit, in the sense of the
                                           sleeve inclination (sleeve="rollers"; 0 otherwise)
``carriage_moment()``                      bending moment at the rod's root (sleeve="rollers")
``roller_penetration()``                   deepest rod-roller penetration [m] (sleeve="rollers")
``out_of_plane()``                         max |z| of rod and tip [m]
``is_unstable()`` / ``check()``            divergence test / raise SimulationDiverged
``save_state()`` / ``restore_state(s)``    full integration state (mjSTATE_INTEGRATION)
``time``, ``timestep``, ``model``, ``data``, ``params``, ``backend``, ``n_elements``,
``element_length``, ``slide_mode``, ``sleeve`` (the sleeve object, ``sleeves``)
=========================================  ==========================================================

``arm.model`` / ``arm.data`` are the raw ``MjModel`` / ``MjData``; every id and address used by
the queries is looked up by name once, in the constructor, and the MjModel/MjData arrays the
per-step code reads are cached views.

The sleeve. What holds the rod's root is one object of ``sleeves`` (``arm.sleeve``), chosen by
``build_spec``'s ``slide``, ``backend`` and ``sleeve``: ``FixedClamp`` (slide="locked"),
``IdealSleeve`` (chain rod, sleeve="ideal" or None: hinge stiffnesses that follow the slide and
the exit force sum w M^2/(2B) of the exit hinges), ``RollerSleeve`` (chain rod, sleeve="rollers":
frictionless near-rigid contacts with 33 roller pairs, nothing applied, the exit readings
measured) or ``SpringChannel`` (flex rod, sleeve=None: the transverse-spring channel of the
frozen -v0 environments). ``step``, ``reset``, ``restore_state``, ``refresh_readings`` and the
exit readings call it; the model never asks which kind it holds. In slide="locked" ``step`` is one
``mujoco.mj_step(m, d, nstep=n)`` call; the sliding sleeves update their model fields and the tip
damper before every physics step (~3 us per physics step, against ~150 us for mj_step in the
Reach set-up).
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from .builder import build_spec
from .params import ArmParams

__all__ = ["ArmModel", "SimulationDiverged"]

_BADQPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)
_BADQVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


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

        self._s_tip_pos = sensor_adr("tip_pos")
        self._s_tip_vel = sensor_adr("tip_vel")
        self._rod_bodies = np.array(
            [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, b) for b in self.layout["vertex_bodies"]]
        )
        self._rod_last = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.layout["last_body"])

        # Cached array views (MjModel/MjData attribute access costs ~1 us each per step).
        self._qpos, self._qvel, self._qacc = self.data.qpos, self.data.qvel, self.data.qacc
        self._warn = self.data.warning.number  # live view of MuJoCo's warning counters
        self._xpos, self._eq_active = self.data.xpos, self.data.eq_active
        self._dof_damping = m.dof_damping
        self._ctrl, self._sensordata = self.data.ctrl, self.data.sensordata
        self._gainprm, self._biasprm, self._forcerange = m.actuator_gainprm, m.actuator_biasprm, m.actuator_forcerange
        self._gravity = np.array(m.opt.gravity)
        self._tip_mass = float(m.body_subtreemass[self._tip_body])
        #: What holds the rod's root (``sleeves``): every per-step update and exit reading is its own.
        self.sleeve = self.layout["sleeve_object"]
        self.sleeve.attach(self)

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
        self.sleeve.reset()
        self._update_tip_damper(ell)
        mujoco.mj_forward(m, d)

    def step(self, n=1):
        """Advance ``n`` physics steps: the sleeve's ``advance`` (``sleeves``), which runs ``mj_step``
        with its own per-step updates (none in slide="locked": one ``mj_step(m, d, nstep=n)``)."""
        self.sleeve.advance(n)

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
        return self.sleeve.exit_tilt()

    def roller_penetration(self):
        """Largest rod-roller penetration [m] at the current state (sleeve="rollers"; else 0)."""
        return self.sleeve.penetration()

    def carriage_moment(self):
        """Bending moment M_c [N m] at the rod's root on the carriage (sleeve="rollers"; else 0)."""
        return self.sleeve.carriage_moment()

    def exit_moment(self):
        """Bending moment at the sleeve exit [N m] (ccw positive).

        slide="locked": the clamp moment M(0). Ideal sleeve: the hat-weighted spring torque of the
        exit hinges. Rollers: the moment of the tip's force on the rod end about the rod's
        centreline point at the exit plane (exact in statics beyond the exit roller's contact).
        Flex channel: the moment of the tip's force about the exit.
        """
        return self.sleeve.exit_moment()

    def configurational_force(self):
        """Outward axial force M_e^2 / (2B) [N] of the sleeve exit in the last step (sleeve modes; else 0).

        Ideal sleeve: the exit element's force, always applied to the slide (``ideal_sleeve``).
        Rollers: nothing is applied; a measurement, the axial (sleeve-axis) sum of the roller
        contact forces on the rod, outward positive (``rollers``, eq. 1), at the current state.
        Flex channel: applied to the slide in slide="free" only; in slide="feed" it is subtracted
        in ``feed_force()`` (``spring_channel``).
        """
        return self.sleeve.configurational_force()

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
        self.sleeve.restore()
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
        return self.sleeve.feed_force(self._servo_force(self._feed_act, self._slide_qadr, self._slide_dadr))

    def rod_shape(self):
        """(n, 2) positions [m] of the free rod vertices from the clamp side to the end."""
        return self.data.xpos[self._rod_bodies, :2].copy()

    def out_of_plane(self):
        """Largest |z| [m] of the rod vertices and the tip mass (0 for planar motion)."""
        z = self.data.xpos[self._rod_bodies, 2]
        return float(max(np.abs(z).max(), abs(self.data.xpos[self._tip_body, 2])))

    def refresh_readings(self):
        """Evaluate the readings at the state the last ``mj_step`` left (the envs' observations).

        ``mj_step`` computes positions, sensors and constraint forces at the state before its
        integration and then advances qpos and qvel; this recomputes the kinematics and the position
        and velocity sensors (tip position and velocity) from the final qpos and qvel. The servo
        forces are read from the servo law at the final state already. The sleeve takes part
        (``Sleeve.refresh``: the flex channel re-evaluates its feed-mode exit force).
        """
        self.sleeve.refresh(self._evaluate_positions_and_velocities)

    def _evaluate_positions_and_velocities(self):
        m, d = self.model, self.data
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        mujoco.mj_sensorPos(m, d)
        mujoco.mj_comVel(m, d)
        mujoco.mj_sensorVel(m, d)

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
