r"""What holds the rod's root: the sleeve interface of ``ArmModel`` and the choice of a sleeve.

``ArmModel`` holds one sleeve object and calls it; it never asks which kind it holds. A sleeve is
one class with three jobs (the style of PyElastica's dampers and constraints):

* **build**: ``build(spec, ...)`` adds what the sleeve needs to the ``MjSpec`` while the builder
  assembles the arm (contacts, geoms, joint names) and records its facts in the layout;
* **step**: ``attach(arm)`` looks up the compiled model's addresses once; ``reset()``,
  ``advance(n)`` (``n`` physics steps with the sleeve's own per-step updates) and ``restore()``
  (after ``mj_setState``) keep the model fields that follow the slide in step with it;
* **readings**: ``configurational_force()``, ``exit_moment()``, ``exit_tilt()``,
  ``carriage_moment()``, ``penetration()`` and ``feed_force(servo_force)``, in the units and signs
  of ``ArmModel``'s queries of the same names.

The sleeves:

=================  ===========================  ====================================================
class              module                       what it is
=================  ===========================  ====================================================
``FixedClamp``     ``sleeves``                  slide="locked": the rod clamped at the exit (Part I)
``IdealSleeve``    ``ideal_sleeve``             frictionless ideal sleeve of the chain rod: hinge
                                                stiffnesses that follow the slide, exit force
                                                sum w M^2/(2B) of the exit hinges
``RollerSleeve``   ``rollers``                  the roller device of thesis ch. 14, contacts only
``SpringChannel``  ``spring_channel``           the transverse-spring channel of the flex rod, frozen
                                                as the -v0 environments were recorded
=================  ===========================  ====================================================

``builder.make_sleeve`` is where the ``sleeve`` argument of ``build_spec`` is checked (once) and
turned into one of these objects.
"""

from __future__ import annotations

import mujoco

__all__ = ["SLEEVES", "Sleeve", "SlidingSleeve", "FixedClamp", "check_sleeve_name"]

#: The names of ``build_spec``'s ``sleeve`` argument: None is the backend's own sleeve (the ideal
#: sleeve of the chain rod, the spring channel of the flex rod).
SLEEVES = (None, "ideal", "rollers")


class Sleeve:
    """Base of the sleeves: the calls ``ArmModel`` makes, with the defaults of a sleeve that adds nothing.

    ``name`` is the ``layout["sleeve"]`` entry (None where the sleeve has no name of ``SLEEVES``).
    """

    name: str | None = None

    def build(self, spec, *, params, h, n_points, vertex_bodies, layout):
        """Add the sleeve's parts to ``spec`` (not compiled) and its facts to ``layout`` (a dict)."""

    def attach(self, arm):
        """Look up what the per-step code needs in ``arm``'s compiled model (called once, before ``reset``)."""
        self.arm = arm

    def reset(self):
        """At ``ArmModel.reset``, after the state is set and before the tip damper and ``mj_forward``."""

    def advance(self, n):
        """``n`` physics steps with the sleeve's per-step updates."""
        raise NotImplementedError

    def restore(self):
        """After ``mj_setState`` and before ``mj_forward``: the model fields that follow the slide."""

    def refresh(self, evaluate):
        """Around ``ArmModel.refresh_readings``: ``evaluate()`` computes the kinematics and the sensors
        at the final state; a sleeve whose readings depend on them re-evaluates them here."""
        evaluate()

    # --- readings (ArmModel's queries of the same names) ------------------------------------------
    def configurational_force(self):
        """Outward axial force of the exit [N]."""
        return 0.0

    def exit_moment(self):
        """Bending moment at the exit [N m] (ccw positive)."""
        return 0.0

    def exit_tilt(self):
        """Tilt of the rod at the exit [rad], in the sense of the sleeve inclination."""
        return 0.0

    def carriage_moment(self):
        """Bending moment at the rod's root [N m]."""
        return 0.0

    def penetration(self):
        """Deepest rod-sleeve penetration [m]."""
        return 0.0

    def feed_force(self, servo_force):
        """The feed force reading [N] from the feed servo's force ``servo_force`` [N] (slide="feed")."""
        return servo_force


class FixedClamp(Sleeve):
    """slide="locked": the rod's root is rigidly part of the clamp, the exit is the clamp point.

    One ``mj_step(m, d, nstep=n)`` call per ``advance`` (the loop runs in C); the exit moment is the
    clamp moment M(0).
    """

    def attach(self, arm):
        self.arm = arm
        self._m, self._d = arm.model, arm.data

    def advance(self, n):
        mujoco.mj_step(self._m, self._d, nstep=n)

    def exit_moment(self):
        return self.arm.clamp_moment()


class SlidingSleeve(Sleeve):
    """Common part of the sleeves of slide="feed" / "free": the slide's addresses and the tip damper.

    The tip damper c(l) of eq. (12.3) follows the outer length l, so it is updated before every
    physics step (``ArmModel._update_tip_damper``) and after a restore; ``follow_slide()`` is the
    sleeve's own update of the model fields that depend on the slide position.
    """

    def attach(self, arm):
        self.arm = arm
        self._m, self._d = arm.model, arm.data
        self._qpos = arm.data.qpos
        self._slide_q = arm._slide_qadr
        self._slide_d = arm._slide_dadr

    def follow_slide(self):
        """Bring the model fields that follow the slide to its current position."""

    def restore(self):
        if self.arm._tip_ratio > 0.0:
            self.arm._update_tip_damper(self._qpos[self._slide_q])
        self.follow_slide()


def check_sleeve_name(name, value):
    """``value`` if it is one of ``SLEEVES``, else ValueError naming ``name`` (an env argument or ``sleeve``)."""
    if value not in SLEEVES:
        raise ValueError(f"{name} must be one of {SLEEVES}, got {value!r}")
    return value
