r"""The transverse-spring channel of the flex rod: the sleeve of the frozen -v0 environments.

Frozen: kept bit for bit as the ``-v0`` rollouts were recorded and their agents trained (the
``-v0`` environments of ``softarm_env.envs.legacy_v0`` are its only users among the envs); the
current sleeves are ``ideal_sleeve`` and ``rollers``. It is the sleeve of ``backend="flex"`` in
slide="feed" / "free" (``build_spec(..., sleeve=None)``).

The channel acts on the vertices' material coordinate xi from the exit: each vertex's transverse
slide (normal to the sleeve axis) feels a spring k(xi), stiff inside the sleeve and zero outside,
with the compliant exit profile of :func:`exit_profile` (a profile tuned in Python, not derived
from the rod's own discretisation), so the bending length is l (to the resolution of the rod) at
every slide position. A discrete channel does no work on sliding between vertex crossings, so the
configurational force M_e^2/(2B) of the exit is computed separately, with M_e the moment about the
exit of the force that the tip mass exerts on the rod end, taken from the tip's equation of motion
(``ArmModel._tip_force_moment_about``; the rod itself is light, as in the massless-rod model of
ch. 12). In slide="free" it acts on the slide. In slide="feed" the motor imposes l, so the force
only changes the motor's effort: it is not applied, and ``feed_force`` reports the servo force
minus M_e^2/(2B) (exact in statics; see ``_update_channel``). ``apply_configurational_force``
changes this, and ``configurational_force_on = False`` drops the force altogether.

Cost: only the exit vertex's spring changes between vertex crossings (``_init_channel_window``),
about 3 us of Python per physics step.
"""

from __future__ import annotations

import bisect

import mujoco
import numpy as np

from .sleeves import SlidingSleeve

__all__ = ["SpringChannel", "exit_profile"]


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


class SpringChannel(SlidingSleeve):
    """The -v0 flex rod's channel of transverse springs and its exit force (see the module docstring).

    ``slide``: "feed" or "free"; the configurational force is applied to the slide only in "free".
    """

    name = None

    def __init__(self, slide):
        # Whether the configurational force acts on the slide (free sleeve) or is only subtracted
        # from the feed force reading (feed mode, where the motor imposes l; see _update_channel).
        self.apply_configurational_force = slide == "free"
        self.configurational_force_on = True
        self._feed = slide == "feed"

    def build(self, spec, *, params, h, n_points, vertex_bodies, layout):
        """Name the vertices' slides ``<body>_x/_y/_z`` so that ``attach`` finds the transverse ones."""
        for bname in vertex_bodies:
            for j, axis_name in zip(list(spec.body(bname).joints), "xyz"):
                j.name = f"{bname}_{axis_name}"
        layout["channel_bodies"] = list(vertex_bodies)

    def attach(self, arm):
        # Vertex i has the material coordinate xi_i = l - offset_i along the rod, measured from the
        # exit (xi < 0: inside the sleeve), and its transverse slide q_y,i feels the potential
        # k(xi) q_y^2 / 2 of the exit profile.
        super().attach(arm)
        m = arm.model
        chan = arm.layout["channel_bodies"]

        def jid(name):
            return mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)

        self._h = h = arm.element_length
        self._channel_yjnt = np.array([jid(f"{b}_y") for b in chan], dtype=int)
        n_pts = arm.layout["n_points"]
        idx = np.array([int(b.rsplit("_", 1)[1]) for b in chan], dtype=int)
        self._channel_offset = (n_pts - 1 - idx) * h
        b = arm.params.bending_stiffness
        # Stiffness inside: 1e3 bending-element stiffnesses B/h^3, so the inner rod stays straight
        # to ~1e-3 of the transverse load scale.
        self.channel_stiffness = 1e3 * b / h**3
        self._taper_x, self._taper_k = exit_profile(b, h, self.channel_stiffness)
        self._half_inv_b = 0.5 / b
        self._jnt_stiffness = m.jnt_stiffness
        self._qfrc_applied, self._eq_active = arm.data.qfrc_applied, arm.data.eq_active
        self._tip_eq = arm._tip_eq
        self._exit_moment = 0.0
        self._configurational_force = 0.0
        self._init_channel_window()

    def reset(self):
        self._update_channel()

    def follow_slide(self):
        self._update_channel_springs()

    def advance(self, n):
        """Channel springs and exit force before every physics step, then ``mj_step``.

        Where the configurational force is not applied (feed mode) it only feeds the readings
        (feed_force, configurational_force, exit_moment) of the last physics step, so it is
        evaluated before that step only; the slide force is held at 0.
        """
        arm, m, d, step = self.arm, self._m, self._d, mujoco.mj_step
        every = self.apply_configurational_force
        damper = arm._tip_ratio > 0.0
        last = n - 1
        for i in range(n):
            if damper:
                arm._update_tip_damper(self._qpos[self._slide_q])
            self._update_channel_springs()
            if every or i == last:
                self._update_exit_force()
            else:
                self._qfrc_applied[self._slide_d] = 0.0
            step(m, d)

    def refresh(self, evaluate):
        """The feed-mode exit force is a reading, evaluated again at the final state; ``xpos`` is put
        back afterwards, because the channel reads the rod end from ``xpos`` before the next physics
        step, so the dynamics stay those of a model whose readings are not refreshed."""
        xpos = self._d.xpos.copy()
        evaluate()
        if self._feed:
            self._update_exit_force()
        self._d.xpos[:] = xpos

    def configurational_force(self):
        """M_e^2 / (2B) [N] of the exit in the last step (applied in slide="free" only)."""
        return self._configurational_force

    def exit_moment(self):
        """M_e [N m]: the moment about the exit of the tip's force on the rod end, in the last step."""
        return self._exit_moment

    def feed_force(self, servo_force):
        """The servo force minus M_e^2/(2B) where that is computed but not applied (the feed default)."""
        return servo_force if self.apply_configurational_force else servo_force - self._configurational_force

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
        self._chan_margin = 1e-9 * self._h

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
        only changes the motor's effort: it is not applied but subtracted in ``feed_force``,
        which is exact in statics (hold_in_sleeve) and whenever the servo holds its target.
        Applied explicitly at the Reach loads (P = 13 N, p up to 18), it drove the feed servo
        into its force limit and the model diverged within 0.5 s of random feed and clamp
        commands; the cause was the servo's chatter between its force limits on the light slide,
        which the servo armature of the builder (``builder._servo_armature``) removed: applied, the same
        run now stays finite (tests/test_models_feed.py). Applying it in feed mode would cost the
        exit-moment evaluation at every physics step (against one per control step for the
        readings) and change the Reach dynamics; it stays off by default.
        """
        self._update_channel_springs()
        self._update_exit_force()

    def _update_channel_springs(self):
        """k(xi) of the exit profile on the channel springs (see ``_update_channel``)."""
        s = float(self._qpos[self._slide_q])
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
            self._exit_moment = self.arm._tip_force_moment_about(0.0, 0.0)
            f = self._exit_moment * self._exit_moment * self._half_inv_b
        else:
            self._exit_moment = 0.0
            f = 0.0
        self._qfrc_applied[self._slide_d] = f if self.apply_configurational_force else 0.0
        self._configurational_force = f
