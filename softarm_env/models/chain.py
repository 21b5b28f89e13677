r"""The ``chain`` rod: rigid segments joined by bending hinges, built with MjSpec (MuJoCo 3 and 4).

Discretisation. The rod of length L (sleeve modes: the whole rod, inner part included) is cut into
segments of length h. Hinge i joins segment i to its parent at the material coordinate s_i = i h
from the rod root (hinge 0 joins segment 0 to the carriage); its axis is the plane normal z, and its
spring of stiffness k_i stands for the bending compliance of the rod around it:

    k_i = B / c_i,   c_i = h Phi(xi_i / h)   [N m/rad],                                   (1)
    Phi(x) = 0 (x <= -1),  (1 + x)^2 / 2 (-1 <= x <= 0),  1 - (1 - x)^2 / 2 (0 <= x <= 1),  1 (x >= 1),

with xi_i = s_i - (L - l) the coordinate of hinge i from the clamp point (the sleeve exit), l the
outer length and B = E w t^3 / 12. c_i is the part outside the clamp of the hat function of width
2h centred on hinge i (Phi' is the hat): h in the bulk, h/2 for a hinge at the clamp point
(k = 2B/h), 0 inside (there k is capped at ``INNER_STIFFNESS_FACTOR`` B/h, which holds the inner rod
straight). Why second order: in statics hinge i carries the bending moment M(xi_i) exactly, so the
rotations sum to the integral over [0, l] of the piecewise-linear interpolant of the curvature M/B
through the hinges, O(h^2) from the integral of M/B, at any position of the clamp between hinges;
the free end has no hinge, and M(l) = 0 there. The bending length is exactly l (N h for N segments
outside a fixed clamp; tests/test_models_chain.py proves the order). Why the hat and not the
cell [xi - h/2, xi + h/2]: when the clamp moves along the rod (the sleeve), c_i of a hinge that
enters the clamp falls to 0 quadratically, so its quasi-static angle M c_i / B and the rate of that
angle both vanish at entry; with the cell rule the rate stays finite, the hinge enters bent, and the
stiffness cap strikes the rod (measured: energy jumps of several P l in a free release). A clamp at
the midpoint of a rigid root segment (h = l/(N + 1/2), as for the flex rod) is not used: it did
worse at high loads.

Mass and damping. Each segment carries its own mass rho w t h and the rotational inertia of a
w x t x h box about its centre; its weight is compensated (gravcomp) unless ``rod_weight``, as the
analysis neglects it. The Rayleigh damping C = A M + B_R K of the thesis FE model (sec. 6.3): the
stiffness part B_R k_i is exact on each hinge (K is diagonal in hinge coordinates). The mass part
A M is not diagonal in hinge coordinates; it is applied exactly on the tip mass (translational dofs,
``ArmModel``) and lumped on each hinge as A J_i, with J_i the segment's inertia about its own hinge
(the diagonal, local part of M). The rod is a few per cent of the tip mass in every preset and A =
1e-2 1/s gives the first mode a mass-proportional damping ratio A / (2 omega) below 2e-3, so the
dropped coupling terms are negligible.

Numerics. With ``integrator="discrete"`` (the scene's) the hinge springs and dampers are implicit,
so the chain needs no armature at any env time step.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = ["INNER_STIFFNESS_FACTOR", "hinge_compliance_length", "hinge_stiffness", "add_chain"]

#: Stiffness cap inside the clamp, in units of B/h: the inner rod bends by M_e h / (1e4 B), 1e-4 of
#: one segment's turning angle (the implicit integrator keeps the stiff hinges stable).
INNER_STIFFNESS_FACTOR = 1e4


def hinge_compliance_length(x):
    """Phi(x) of eq. (1): the compliance c / h of a hinge at xi = x h from the clamp point (scalar)."""
    if x <= -1.0:
        return 0.0
    if x <= 0.0:
        return 0.5 * (1.0 + x) ** 2
    if x < 1.0:
        return 1.0 - 0.5 * (1.0 - x) ** 2
    return 1.0


def hinge_stiffness(xi, h, bending_stiffness):
    r"""Hinge stiffness k = B / (h Phi(xi / h)) of eq. (1) [N m/rad], capped inside the clamp.

    xi : coordinate of the hinge from the clamp point [m] (< 0 inside the sleeve);
    h : segment length [m]; bending_stiffness : B [N m^2].
    """
    phi = max(hinge_compliance_length(xi / h), 1.0 / INNER_STIFFNESS_FACTOR)
    return bending_stiffness / (h * phi)


def add_chain(
    parent,
    *,
    n_segments,
    h,
    outer_length,
    bending_stiffness,
    lin_density,
    width,
    thickness,
    rayleigh_mass,
    rayleigh_stiffness,
    gravcomp,
):
    """Add the chain of ``n_segments`` segments of length ``h`` [m] to body ``parent`` along its +x.

    ``outer_length`` l [m] places the clamp point at the material coordinate n_segments h - l,
    which sets the hinge stiffnesses of eq. (1). Returns the names (segment bodies root first,
    end body): the end body ``rod_end`` is a massless frame at the free end.
    """
    total = n_segments * h
    k = [hinge_stiffness(i * h - (total - outer_length), h, bending_stiffness) for i in range(n_segments)]
    mass = lin_density * h
    # Box w x t x h about its centre (x along the rod, y in the plane, z out of it).
    inertia = mass / 12.0 * np.array([width**2 + thickness**2, h**2 + width**2, h**2 + thickness**2])
    own_hinge_inertia = inertia[2] + mass * (h / 2) ** 2
    names = []
    body = parent
    for i in range(n_segments):
        body = body.add_body(name=f"rod_seg_{i}", pos=[0.0 if i == 0 else h, 0.0, 0.0])
        body.mass = mass
        body.ipos = [h / 2, 0.0, 0.0]
        body.inertia = inertia.tolist()
        body.explicitinertial = True
        body.gravcomp = gravcomp
        body.add_joint(
            name=f"rod_hinge_{i}",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0.0, 0.0, 1.0],
            stiffness=float(k[i]),
            damping=float(rayleigh_stiffness * k[i] + rayleigh_mass * own_hinge_inertia),
        )
        body.add_geom(
            name=f"rod_geom_{i}",
            type=mujoco.mjtGeom.mjGEOM_CAPSULE,
            fromto=[0.0, 0.0, 0.0, h, 0.0, 0.0],
            size=[thickness / 2, 0.0, 0.0],
            mass=0.0,
            contype=0,
            conaffinity=0,
            material="rod_material",
        )
        names.append(body.name)
    body.add_body(name="rod_end", pos=[h, 0.0, 0.0])
    return names, "rod_end"
