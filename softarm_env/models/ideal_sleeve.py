r"""The ideal frictionless sleeve of the ``chain`` rod: a clamp that moves along the material.

Construction. The whole rod (its inner part too) is a hinge chain on the carriage, and the carriage
rides the slide joint along the sleeve axis; the slide qpos is the outer length l. The sleeve acts
only through the hinge stiffnesses of ``chain.hinge_stiffness``, re-evaluated at the hinges' current
coordinate xi_i = s_i - (L - l) from the exit before every physics step:

    k_i(l) = B / c_i(l),   c_i = h Phi(xi_i / h)      (chain.py, eq. 1),

so hinges inside are stiff (the inner rod stays straight on the axis, its transverse reaction and
moment taken by the slide joint, frictionless along the axis), hinges outside are bending springs
B/h, and the two hinges with |xi| < h (the exit hinges) carry the compliance of the part of their
hat function that lies outside. The bending length is then l at every slide position, and the
stiffness is continuously differentiable in l, so the elastic energy E = sum k_i theta_i^2 / 2 is too.

The exit force. MuJoCo does not know that k_i depends on the slide coordinate, so the generalised
force -dE/dl of that dependence is applied to the slide explicitly. Only the exit hinges have
dk/dl = dk/dxi = -B Phi'(xi/h) / (h Phi^2) with Phi' the hat function w_i = 1 - |xi_i| / h, hence

    Q_slide = -dE/dl = sum_i w_i M_i^2 / (2B),   M_i = k_i theta_i,   w_1 + w_2 = 1,       (1)

the interpolated square of the spring torques at the exit: the configurational force of thesis
eq. (10.27), M_e^2 / (2B), is what makes this sleeve conservative, and it is evaluated from the
rod's own state at the exit, a local constitutive element (never from the analysis or the tip's
equation of motion). In statics each M_i is the bending moment at xi_i, so Q is M_e^2/(2B) to O(h).
It is checked against the roller device, where the force emerges from contact
(tests/test_models_sleeve_ideal.py).

Cost: the update touches the two exit hinges and their neighbours (about 3 us of Python per physics
step).
"""

from __future__ import annotations

import math

import mujoco

from .chain import INNER_STIFFNESS_FACTOR, hinge_compliance_length

__all__ = ["IdealSleeve"]


class IdealSleeve:
    """Exit element of the ideal sleeve on an ``ArmModel``'s compiled chain (see the module docstring)."""

    def __init__(self, model, data, *, n_segments, h, rod_length, bending_stiffness, rayleigh_mass,
                 rayleigh_stiffness, slide_joint):
        def jid(name):
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)

        hinges = [jid(f"rod_hinge_{i}") for i in range(n_segments)]
        self._qadr = [int(model.jnt_qposadr[j]) for j in hinges]
        self._dadr = [int(model.jnt_dofadr[j]) for j in hinges]
        self._jnt = hinges
        self._slide_q = int(model.jnt_qposadr[slide_joint])
        self._slide_d = int(model.jnt_dofadr[slide_joint])
        self._n = n_segments
        self._h = h
        self._total = rod_length
        self._b = bending_stiffness
        self._phi_min = 1.0 / INNER_STIFFNESS_FACTOR
        self._ray_k = rayleigh_stiffness
        # Mass-proportional part of each hinge's damping (chain.add_chain): the same for every segment.
        self._ray_m = float(model.dof_damping[self._dadr[0]]) - rayleigh_stiffness * float(model.jnt_stiffness[hinges[0]])
        self._stiffness, self._damping = model.jnt_stiffness, model.dof_damping
        self._qpos, self._qfrc = data.qpos, data.qfrc_applied
        self._window = ()
        self.exit_moment = 0.0
        self.force = 0.0

    def _set(self, i, outer_length):
        """Stiffness and damping of hinge i; returns its hat weight w_i of eq. (1) (0 where k is capped)."""
        x = (i * self._h - (self._total - outer_length)) / self._h
        phi = hinge_compliance_length(x)
        k = self._b / (self._h * max(phi, self._phi_min))
        self._stiffness[self._jnt[i]] = k
        self._damping[self._dadr[i]] = self._ray_k * k + self._ray_m
        return max(1.0 - abs(x), 0.0) if phi > self._phi_min else 0.0

    def update(self):
        """Hinge stiffnesses at the current slide position, then the exit force of eq. (1) on the slide.

        Called before every physics step. The exit hinges are i0 and i0 + 1 with xi_i0 in (-h, 0];
        when the exit passes a hinge the whole rod is re-evaluated once, otherwise only the exit
        hinges and their neighbours change.
        """
        ell = float(self._qpos[self._slide_q])
        i0 = int(math.floor((self._total - ell) / self._h))
        window = range(max(i0 - 1, 0), min(i0 + 3, self._n))
        if window != self._window:
            for i in range(self._n):
                self._set(i, ell)
            self._window = window
        force = moment = 0.0
        for i in window:
            w = self._set(i, ell)
            if w > 0.0:
                m_i = -float(self._stiffness[self._jnt[i]]) * float(self._qpos[self._qadr[i]])
                force += w * m_i * m_i
                moment += w * m_i
        self.exit_moment = moment
        self.force = force / (2.0 * self._b)
        self._qfrc[self._slide_d] = self.force
