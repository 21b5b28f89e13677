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

from .chain import INNER_STIFFNESS_FACTOR
from .sleeves import SlidingSleeve

__all__ = ["IdealSleeve"]


class IdealSleeve(SlidingSleeve):
    """The ideal sleeve of the chain rod (see the module docstring): ``update`` before every physics step."""

    name = "ideal"

    def attach(self, arm):
        super().attach(arm)
        model = arm.model
        rayleigh_stiffness = arm.params.damping.rayleigh_stiffness

        def jid(name):
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)

        n_segments = arm.layout["n_points"] - 1
        hinges = [jid(f"rod_hinge_{i}") for i in range(n_segments)]
        self._qadr = [int(model.jnt_qposadr[j]) for j in hinges]
        self._dadr = [int(model.jnt_dofadr[j]) for j in hinges]
        self._jnt = hinges
        self._n = n_segments
        self._h = arm.element_length
        self._total = arm.layout["rod_length"]
        self._b = arm.params.bending_stiffness
        self._b_over_h = self._b / self._h
        self._phi_min = 1.0 / INNER_STIFFNESS_FACTOR
        self._ray_k = rayleigh_stiffness
        # Mass-proportional part of each hinge's damping (chain.add_chain): the same for every segment.
        self._ray_m = float(model.dof_damping[self._dadr[0]]) - rayleigh_stiffness * float(
            model.jnt_stiffness[hinges[0]]
        )
        self._stiffness, self._damping = model.jnt_stiffness, model.dof_damping
        self._qfrc = arm.data.qfrc_applied
        self._exit = None  # index i0 of the first exit hinge at the last update
        self._moment = 0.0
        self._force = 0.0

    def _set(self, i, phi):
        k = self._b_over_h / max(phi, self._phi_min)
        self._stiffness[self._jnt[i]] = k
        self._damping[self._dadr[i]] = self._ray_k * k + self._ray_m
        return k

    def update(self):
        """Hinge stiffnesses at the current slide position, then the exit force of eq. (1) on the slide.

        Called before every physics step. The exit hinges are i0 and i0 + 1, with x = xi_i0 / h in
        (-1, 0]: Phi = (1 + x)^2 / 2 and 1 - x^2 / 2, hat weights 1 + x and -x. Hinges below i0 are
        inside (capped), hinges above i0 + 1 are bulk springs; when the exit passes a hinge, the
        ones that left the exit pair are set to those values (the whole rod after a larger jump).
        """
        ell = float(self._qpos[self._slide_q])
        u = (self._total - ell) / self._h
        i0 = math.floor(u)
        x = i0 - u
        n = self._n
        if i0 != self._exit:
            if self._exit is None or abs(i0 - self._exit) > 1:
                lo, hi = 0, n
            else:
                lo, hi = max(min(i0, self._exit) - 1, 0), min(max(i0, self._exit) + 3, n)
            for i in range(lo, hi):
                self._set(i, 0.0 if i < i0 else 1.0)
            self._exit = i0
        force = moment = 0.0
        if 0 <= i0 < n:
            w = 1.0 + x
            m_i = -self._set(i0, 0.5 * w * w) * float(self._qpos[self._qadr[i0]])
            if w * w > 2.0 * self._phi_min:
                force += w * m_i * m_i
                moment += w * m_i
        if 0 <= i0 + 1 < n:
            m_i = -self._set(i0 + 1, 1.0 - 0.5 * x * x) * float(self._qpos[self._qadr[i0 + 1]])
            force -= x * m_i * m_i
            moment -= x * m_i
        self._moment = moment
        self._force = force / (2.0 * self._b)
        self._qfrc[self._slide_d] = self._force

    reset = follow_slide = update

    def advance(self, n):
        m, d, step, update = self._m, self._d, mujoco.mj_step, self.update
        arm = self.arm
        if arm._tip_ratio > 0.0:
            # c(l) = c1 / max(l, h)^(3/2) of eq. (12.3) written into the tip dofs directly: the
            # per-physics-step Python is the cost of this sleeve beside mj_step.
            qpos, ia, h, damping = self._qpos, self._slide_q, self._h, self._damping
            a, base = arm._tip_dadr, arm._tip_base_damping
            c1 = arm.params.tip_damper(1.0)
            for _ in range(n):
                c = base + c1 / max(float(qpos[ia]), h) ** 1.5
                damping[a] = damping[a + 1] = damping[a + 2] = c
                update()
                step(m, d)
        else:
            for _ in range(n):
                update()
                step(m, d)

    def configurational_force(self):
        """The exit force of eq. (1) [N], applied to the slide in the last update."""
        return self._force

    def exit_moment(self):
        """The hat-weighted spring torque of the exit hinges [N m] of the last update."""
        return self._moment
