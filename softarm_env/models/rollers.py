r"""The roller sleeve of the ``chain`` rod: the physical device of thesis ch. 14, made of contacts.

Device (thesis sec. 14.1). The sleeve is a channel of ``n_pairs`` pairs of steel rollers of
diameter D = 2R, spread evenly over ``span`` behind the exit, the last pair at the exit itself;
each roller's surface stands ``clearance`` off the rod's surface (rod thickness t in the motion
plane). In the sleeve frame (rod axis +x outward, exit at x = 0, y the in-plane normal) the
roller axes are parallel to z at

    x_k = -k span / (n_pairs - 1),  k = 0 .. n_pairs - 1,   y = +-(t/2 + clearance + R)   [m],

thesis default: 33 pairs, D = 20 mm, span = 825 mm, clearance 0.5 mm.

What holds the rod. Nothing but frictionless (condim 1) contacts between the rod's capsule
segments and the rollers: every hinge of the chain is the bulk bending spring B/h (no stiffness
profile, no applied force), the rod's geoms collide only with rollers (contact bits below), and
the carriage at the rod's root only pushes it along the axis. The configurational force of the
exit (thesis eq. 10.27) therefore is not modelled: it emerges as the axial resultant of the
roller reactions, which are normal to the rod's surface and so have an axial part where the rod
is tilted or curved between rollers.

Identity checked by the tests. For a continuous inextensible rod loaded only by frictionless
point contacts (forces normal to its tangent) and an end force F, the quantity

    H(s) = M(s)^2 / (2B) + N(s) . t(s)

(M the bending moment, N the internal force, t the tangent) is constant along the rod: with
B theta'' = -N . n and N' . t = 0 at every contact, dH/ds = 0. Equating H at the carriage
(M_c, t = e_x, N = F + sum f_k) with H just outside the exit contact (M_e, tangent tilted by the
exit tilt d, N = F) gives the axial sum of the roller forces on the rod [N], outward positive:

    F_rollers = sum_k f_k . e_x = M_e^2/(2B) + P [cos a - cos(a + d)] - M_c^2/(2B),      (1)

with F = P (-g_hat) the tip load in statics, a the sleeve inclination from the upward vertical
and d the tilt in the sense of a. With d = 0 and M_c = 0 this is the configurational force
M_e^2/(2B) of the ideal sleeve (thesis eq. 10.27). The clearance is what tilts the rod at the
exit: leaning on the exit roller on one side and on the next roller in (pitch L = span /
(n_pairs - 1)) on the other, the rod crosses the play 2 c over L and bends under the exit moment as
a simply supported span, d ~ 2 c / L + M_e L / (3B); at the thesis geometry (c = 0.5 mm, L = 25.8
mm) that is 3.9 deg at p = 2, a = 45 deg, measured 4.2 deg (tests/test_models_rollers.py).

Discretisation at the exit. A roller pressing on a hinge's kink of the chain meets the rod's
surface on the capsules' rounded joint, where the normal has an axial part the smooth rod lacks, so
the held force cogs with the hinges' position relative to the exit roller: a sawtooth of period h
and amplitude ~ 0.4 (h / L) M_e^2/(2B) (measured at p = 2, a = 45 deg: +-45 % at h = l/20, +-23 % at
l/40). Eq. (1) holds for the mean over one segment of travel (measured: 0.03-0.1 %), so the
tests average over a slow feed sweep of one segment.

Contacts. Near-rigid rows: solimp (0.9999, 0.9999, 0.001) and solref (1 ms, damping ratio 1),
which needs the discrete integrator at a physics step of at most 1 ms; MuJoCo's default contact
parameters let the rod sink millimetres into the rollers and the forces lose the precision that
eq. (1) needs (the transverse reactions are ~M_e / L, tens of times the axial resultant).
Measured (p = 2, a = 45 deg, h = l/40): penetration 3 um at dt = 1 ms (7 um with a 2 ms time
constant). The time constant also sets what the impacts of the chain's kinks on the rollers
dissipate in a free release (p = 4.5, a = 30 deg, zeta = 0.04, h = l/40, dt = 0.5 ms; energy lost
beyond the tip damper's work, in units of that work): 10.0 at 2 ms, 5.1 at 1 ms, 5.2 at 0.5 ms,
against 2.5 for the ideal sleeve; a damping ratio below 1 dissipates less (3.3 at 0.2) but lets
the held rod chatter on the rollers (0.6-2 mm penetration, eq. (1) off by 17-43 %), so it stays 1
(scripts/roller_dissipation.py).
"""

from __future__ import annotations

import dataclasses
import math

import mujoco
import numpy as np

from .sleeves import SlidingSleeve

__all__ = [
    "ROD_CONTACT_BIT",
    "MIN_PAIRS",
    "MAX_TIMESTEP",
    "RollerGeometry",
    "add_rollers",
    "set_rod_contacts",
    "uniform_hinges",
    "RollerSleeve",
]

#: Contact bit shared by the rod's geoms (conaffinity) and the rollers (contype) only: a pair
#: collides when contype of one and conaffinity of the other share a bit, so rod-roller pairs
#: collide while rod-rod, roller-roller and everything else do not.
ROD_CONTACT_BIT = 2
#: Fewer pairs leave the inner rod spans long enough to buckle and the exit support too sparse.
MIN_PAIRS = 8
#: The near-rigid contact rows are resolved only at physics steps up to 1 ms.
MAX_TIMESTEP = 1e-3


@dataclasses.dataclass(frozen=True)
class RollerGeometry:
    """Geometry and contact parameters of the roller sleeve (thesis ch. 14 defaults).

    n_pairs : roller pairs (>= MIN_PAIRS), the last at the exit. diameter D [m]. span [m]: from
    the exit to the innermost pair (None: ``ArmParams.sleeve_length``, 825 mm in every preset).
    clearance [m]: gap between the rod's surface and each roller (the rod centred on the axis).
    length [m]: roller length along z (drawing only; the rod's axis lies at z = 0).
    solref, solimp : MuJoCo contact parameters of the rod-roller rows (see the module docstring).
    """

    n_pairs: int = 33
    diameter: float = 0.020
    span: float | None = None
    clearance: float = 5e-4
    length: float = 0.025
    solref: tuple = (0.001, 1.0)
    solimp: tuple = (0.9999, 0.9999, 0.001, 0.5, 2.0)

    def __post_init__(self):
        if not (isinstance(self.n_pairs, (int, np.integer)) and self.n_pairs >= MIN_PAIRS):
            raise ValueError(f"rollers.n_pairs must be an integer >= {MIN_PAIRS}, got {self.n_pairs!r}")
        for name in ("diameter", "clearance", "length") + (() if self.span is None else ("span",)):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and (v > 0 or (name == "clearance" and v >= 0))):
                raise ValueError(f"rollers.{name} must be a finite number > 0 [m], got {v!r}")
        if len(self.solref) != 2 or len(self.solimp) not in (3, 5):
            raise ValueError(f"rollers.solref needs 2 and solimp 3 or 5 entries, got {self.solref!r}, {self.solimp!r}")

    @classmethod
    def coerce(cls, value):
        """A RollerGeometry from None (defaults), a RollerGeometry or a dict of its fields."""
        if value is None:
            return cls()
        if isinstance(value, cls):
            return value
        if isinstance(value, dict):
            return cls(**value)
        raise ValueError(f"rollers must be a RollerGeometry, a dict of its fields or None, got {value!r}")

    def positions(self, thickness, span):
        """(x_k, y) of eq. of the module docstring [m]: axial stations (exit first) and |y| of the axes."""
        x = -np.linspace(0.0, span, self.n_pairs)
        return x, thickness / 2 + self.clearance + self.diameter / 2


def add_rollers(sleeve_body, geometry, *, thickness, span):
    """Add the roller geoms (capsules along z, both sides of the axis) to the MjSpec body ``sleeve_body``.

    Names ``roller_{k}_upper`` / ``roller_{k}_lower`` (k = 0 at the exit). Returns the names.
    """
    xs, y = geometry.positions(thickness, span)
    r, half = geometry.diameter / 2, geometry.length / 2
    names = []
    for k, x in enumerate(xs):
        for side, sign in (("upper", 1.0), ("lower", -1.0)):
            g = sleeve_body.add_geom(
                name=f"roller_{k}_{side}",
                type=mujoco.mjtGeom.mjGEOM_CAPSULE,
                fromto=[float(x), sign * y, -half, float(x), sign * y, half],
                size=[r, 0.0, 0.0],
                mass=0.0,
                contype=ROD_CONTACT_BIT,
                conaffinity=0,
                condim=1,
                solref=list(map(float, geometry.solref)),
                solimp=list(map(float, geometry.solimp)) + ([0.5, 2.0] if len(geometry.solimp) == 3 else []),
                material="sleeve_material",
            )
            names.append(g.name)
    return names


def set_rod_contacts(spec, n_segments, geometry):
    """Make the rod's capsule geoms collide with the rollers only, with the same contact parameters."""
    for i in range(n_segments):
        g = spec.geom(f"rod_geom_{i}")
        g.contype = 0
        g.conaffinity = ROD_CONTACT_BIT
        g.condim = 1
        g.solref = list(map(float, geometry.solref))
        g.solimp = list(map(float, geometry.solimp)) + ([0.5, 2.0] if len(geometry.solimp) == 3 else [])


def uniform_hinges(spec, n_segments, k, rayleigh_stiffness):
    """Every hinge the bulk bending spring k = B/h [N m/rad] (roller sleeve: no clamp profile).

    The damping keeps its mass-proportional part from ``add_chain`` and takes the
    stiffness-proportional part B_R k of the new stiffness.
    """
    for i in range(n_segments):
        j = spec.joint(f"rod_hinge_{i}")
        # MuJoCo 4 stores stiffness and damping as coefficient arrays (first entry linear), 3 as scalars.
        stiff, damp = np.array(j.stiffness, float), np.array(j.damping, float)
        mass_part = float(np.ravel(damp)[0]) - rayleigh_stiffness * float(np.ravel(stiff)[0])
        if stiff.ndim:
            stiff[0], damp[0] = k, rayleigh_stiffness * k + mass_part
            j.stiffness, j.damping = stiff, damp
        else:
            j.stiffness, j.damping = float(k), float(rayleigh_stiffness * k + mass_part)


class RollerSleeve(SlidingSleeve):
    """The roller sleeve on an ``ArmModel``'s chain: its contacts hold the rod, it applies no force of its own.

    ``geometry``: a ``RollerGeometry``. Every reading is a measurement of the current MjData (after a
    step or ``mj_forward``), computed on demand.
    """

    name = "rollers"

    def __init__(self, geometry):
        self.geometry = geometry

    def build(self, spec, *, params, h, n_points, vertex_bodies, layout):
        """Bulk hinges, rod contacts with the rollers only, and the roller geoms on the body ``sleeve``."""
        g = self.geometry
        uniform_hinges(spec, n_points - 1, params.bending_stiffness / h, params.damping.rayleigh_stiffness)
        set_rod_contacts(spec, n_points - 1, g)
        span = params.sleeve_length if g.span is None else float(g.span)
        add_rollers(spec.body("sleeve"), g, thickness=params.thickness, span=span)
        layout["rollers"] = dataclasses.replace(g, span=span)

    def attach(self, arm):
        super().attach(arm)
        model = arm.model
        n_segments = arm.layout["n_points"] - 1

        def gid(name):
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)

        def bid(name):
            return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)

        self._rod_geoms = {gid(f"rod_geom_{i}") for i in range(n_segments)}
        self._roller_geoms = {
            g
            for g in range(model.ngeom)
            if (mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or "").startswith("roller_")
        }
        self._seg_bodies = np.array([bid(f"rod_seg_{i}") for i in range(n_segments)] + [bid(arm.layout["last_body"])])
        jid = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"rod_hinge_{i}") for i in range(n_segments)]
        self._hinge_qadr = np.array([model.jnt_qposadr[j] for j in jid])
        self._hinge_k = np.array([model.jnt_stiffness[j] for j in jid])
        self._sleeve = bid("sleeve")
        self._force6 = np.zeros(6)

    def advance(self, n):
        """``mj_step``, with the tip damper updated before every physics step where it is on."""
        arm, m, d = self.arm, self._m, self._d
        if arm._tip_ratio > 0.0:
            for _ in range(n):
                arm._update_tip_damper(self._qpos[self._slide_q])
                mujoco.mj_step(m, d)
        else:
            mujoco.mj_step(m, d, nstep=n)

    def configurational_force(self):
        """The measured axial sum of the roller forces on the rod [N] (``axial_force``), never applied."""
        return self.axial_force()

    def exit_moment(self):
        """Moment [N m] of the tip's force on the rod end about the rod's centreline point at the exit plane.

        Exact in statics beyond the exit roller's contact; 0 after the tip's release.
        """
        arm = self.arm
        if not arm.tip_attached():
            return 0.0
        (x0, y0), _ = self.exit_point_and_tilt()
        return arm._tip_force_moment_about(float(x0), float(y0))

    def exit_tilt(self):
        return self.exit_point_and_tilt()[1]

    def penetration(self):
        """Largest penetration depth [m] of the rod-roller contacts (0 when none overlaps)."""
        d = self._d
        deepest = 0.0
        for i, _ in self._rod_contacts():
            deepest = max(deepest, -float(d.contact[i].dist))
        return deepest

    def _rod_contacts(self):
        """(contact index, +1 if the rod is geom2 else -1) of every rod-roller contact."""
        d = self._d
        out = []
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g2 in self._rod_geoms and g1 in self._roller_geoms:
                out.append((i, 1.0))
            elif g1 in self._rod_geoms and g2 in self._roller_geoms:
                out.append((i, -1.0))
        return out

    def axial_force(self):
        r"""Axial (sleeve-axis) sum of the roller forces on the rod [N], outward positive: eq. (1), measured.

        MuJoCo's contact normal (first row of the contact frame) points from geom1 to geom2 and a
        positive normal force pushes the two apart, so the force on geom2 is +f_n n (on geom1 -f_n n);
        the world force is rotated into the sleeve frame (R^T f, R the sleeve body's xmat) and its
        x component summed.
        """
        m, d = self._m, self._d
        axis = d.xmat[self._sleeve].reshape(3, 3)[:, 0]
        total = 0.0
        for i, sign in self._rod_contacts():
            if d.contact[i].efc_address < 0:
                continue
            mujoco.mj_contactForce(m, d, i, self._force6)
            frame = d.contact[i].frame.reshape(3, 3)
            f_world = frame.T @ self._force6[:3]
            total += sign * float(f_world @ axis)
        return total

    def n_contacts(self):
        return len(self._rod_contacts())

    def _sleeve_frame_chain(self):
        """Hinge and end points (x, y) in the sleeve frame [m], and the segments' ccw tilts [rad]."""
        d = self._d
        rot = d.xmat[self._sleeve].reshape(3, 3)
        pts = (d.xpos[self._seg_bodies] - d.xpos[self._sleeve]) @ rot  # rows: R^T (p - o)
        tilt = np.cumsum(d.qpos[self._hinge_qadr])  # carriage frame = sleeve frame (slide only)
        return pts[:, :2], tilt

    def exit_point_and_tilt(self):
        r"""Rod centreline point at the exit plane x = 0 (world (x, y) [m]) and the exit tilt d [rad].

        A segment's direction approximates the tangent of the continuous rod at its midpoint (each
        hinge turns by M_i h / B, so segment i has the tilt of the integral of M/B up to its
        middle, to O(h^2)); d is that tilt interpolated linearly in x between the midpoints around
        x = 0. Sign: d is positive in the sense of the sleeve inclination a (clockwise about z), so
        that a + d is the direction in which the rod leaves the sleeve (the rod leaning under its
        tip load has d > 0 for 0 < a < pi).
        """
        pts, tilt = self._sleeve_frame_chain()
        mid = 0.5 * (pts[:-1, 0] + pts[1:, 0])
        if mid[-1] <= 0.0:
            t_ccw = tilt[-1]
        elif mid[0] > 0.0:
            t_ccw = tilt[0]
        else:
            j = int(np.searchsorted(mid, 0.0, side="right")) - 1  # mid[j] <= 0 < mid[j + 1]
            w = -mid[j] / (mid[j + 1] - mid[j])
            t_ccw = (1.0 - w) * tilt[j] + w * tilt[j + 1]
        # Centreline point at x = 0: on the segment whose ends straddle it.
        x = pts[:, 0]
        if x[-1] <= 0.0 or x[0] > 0.0:
            p_local = pts[-1] if x[-1] <= 0.0 else pts[0]
        else:
            i = int(np.searchsorted(x, 0.0, side="right")) - 1
            w = -x[i] / (x[i + 1] - x[i])
            p_local = (1.0 - w) * pts[i] + w * pts[i + 1]
        d = self._d
        rot = d.xmat[self._sleeve].reshape(3, 3)
        p_world = d.xpos[self._sleeve][:2] + rot[:2, :2] @ p_local
        return p_world, -float(t_ccw)

    def carriage_moment(self):
        """Bending moment M_c [N m] at the rod's root: the spring torque -k_0 q_0 of hinge 0 (ccw positive)."""
        return -float(self._hinge_k[0] * self._d.qpos[self._hinge_qadr[0]])
