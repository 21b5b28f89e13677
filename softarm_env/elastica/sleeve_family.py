r"""The one-parameter family of massless-rod shapes admissible at a frictionless sliding sleeve.

Thesis ch. 11 (eqs. 11.4-11.12) and the sleeve condition (eqs. 10.27, 12.1_3). A massless rod of
outer length ell leaves the sleeve exit (origin) along the sleeve axis e and carries at its tip the
force N that the lumped mass exerts on it (thesis N(l, t)); N is constant along the rod because the
rod has no inertia. The sleeve adds the configurational force M0^2/(2B) along +e (eq. 10.28, M0 the
bending moment at the exit), so the axial equilibrium of the outer rod reads (eq. 12.1_3)

    N . e = - M0^2 / (2 B).

Why the admissible shapes form a single universal curve
--------------------------------------------------------
With psi the tangent angle from the direction of N (the convention of :mod:`._elliptic`), the first
integral of B psi'' = |N| sin psi with psi'(ell) = 0 is B psi'(s)^2 / 2 = |N| (cos psi_l - cos psi).
At the exit psi = psi_0 and N . e = |N| cos psi_0, so the sleeve condition becomes cos psi_l = 0:

    psi_l = +- pi/2:  the rod's end is always orthogonal to the resultant R = |N|

(the dynamic version of the orthogonality that eq. 13.1 states for the quasi-static equilibrium; in
the notation of eq. 11.9 it is k = sin(pi/4), i.e. the elliptic parameter is fixed at 1/2).
The closed form of :func:`._elliptic.tip_state` at psi_l = pi/2 then leaves one free number,
omega = ell sqrt(R/B): it fixes the clamp angle psi_0(omega), hence the direction of N relative to
the sleeve, and the tip position relative to ell. Rotating the force frame so that the exit tangent
becomes the sleeve axis gives the tip in the sleeve frame (x_bar along e, y_bar = e turned by +90
degrees; thesis eq. 10.6) in polar form rho = |r|, phi = atan2(y_bar, x_bar). phi(omega) grows
monotonically from 0 (straight rod) to the fold phi_f = 0.5532 pi at omega_f = 3.1455; beyond
the fold no admissible shape exists (the sleeve would push the rod out: see ``sleeve_release``).
psi_l = -pi/2 is the mirror image (y_bar -> -y_bar).

Reduced potential. The elastic energy is U = int B psi'^2/2 ds = |N| int (-cos psi) ds = -N . r, and
since the family is self-similar in ell, U at a tip position r is homogeneous of degree -1:

    W(r) = (B / rho) w(phi),      N = grad W,      (Euler: r . grad W = -W).

The mass then moves in the potential m g y + W(r); ell = rho L(phi) follows kinematically.

This module builds, once and lazily, cubic-spline tables of the dimensionless functions
w(phi) = rho W / B, G(phi) = dw/dphi = rho^2 N.e_phi / B and L(phi) = ell / rho from the closed
form (nothing elliptic is re-derived here), on a grid uniform in q = sqrt(phi_f - |phi|): every
tabulated function is analytic in q on the whole first branch, including the fold (where they
have square-root behaviour in phi). :func:`shape_at_angle` is the exact inverse (tip angle ->
omega) by bisection on the closed form; the tests check the tables against it and against shooting.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy import interpolate, optimize

from . import _elliptic

HALF_PI = 0.5 * np.pi
# Grid size of the tables; interpolation error ~1e-13 (checked in the tests).
_N_TABLE = 3001
# Below this omega the closed form loses digits (cancellation ~1e-16/omega^3) and the small-load
# expansion is exact to double precision.
_OMEGA_SMALL = 2e-3


def family_state(omega):
    """Closed-form admissible shape with tip angle psi_l = pi/2, as seen from the sleeve.

    Parameters
    ----------
    omega : array, ell sqrt(R/B) > 0 on the first branch (0, omega_f].

    Returns
    -------
    dict of arrays (mirrored so that y_bar >= 0, i.e. the tip is deflected towards +y_bar):
        ``x``, ``y``: tip position / ell in the sleeve frame;
        ``rho``: |tip| / ell;  ``phi``: polar angle of the tip from the sleeve axis [rad];
        ``nx``, ``ny``: unit vector of N, the force of the mass on the rod, in the sleeve frame;
        ``w``: rho W / B;  ``G``: dw/dphi = rho^2 N.e_phi / B;  ``psi0``: exit angle from N [rad].
    """
    omega = np.asarray(omega, dtype=float)
    psi0, X, Y, _ = _elliptic.tip_state(omega, HALF_PI)
    # Force frame -> sleeve frame: turn the exit tangent (sin psi0, -cos psi0) onto +x_bar, i.e.
    # rotate by -(psi0 - pi/2); then mirror y_bar -> -y_bar so that the tabulated branch has phi > 0.
    g = psi0 - HALF_PI
    cg, sg = np.cos(g), np.sin(g)
    x = X * cg + Y * sg
    y = X * sg - Y * cg
    nx, ny = -sg, cg  # N is along -Y in the force frame; rotated and mirrored like the tip
    rho = np.hypot(x, y)
    phi = np.arctan2(y, x)
    w = omega**2 * Y * rho  # U = (B/ell) omega^2 Y/ell * ell, times rho/B
    G = omega**2 * rho**2 * (-np.sin(phi) * nx + np.cos(phi) * ny)
    return {"x": x, "y": y, "rho": rho, "phi": phi, "nx": nx, "ny": ny, "w": w, "G": G, "psi0": psi0}


@functools.cache
def fold():
    """(omega_f, phi_f): the end of the first branch, where phi(omega) is maximal."""
    res = optimize.minimize_scalar(
        lambda om: -float(family_state(np.array([om]))["phi"][0]),
        bounds=(2.8, 3.5),
        method="bounded",
        options={"xatol": 1e-11},
    )
    return float(res.x), float(-res.fun)


def _omega_of_phi(phi):
    """Exact inverse of phi(omega) on the first branch, vectorised bisection (phi in [0, phi_f])."""
    phi = np.asarray(phi, dtype=float)
    omega_f, _ = fold()
    lo = np.zeros_like(phi)
    hi = np.full_like(phi, omega_f)
    for _ in range(56):  # 2^-56 * omega_f ~ 4e-17: full double precision
        mid = 0.5 * (lo + hi)
        below = family_state(np.maximum(mid, 1e-300))["phi"] < phi
        lo = np.where(below, mid, lo)
        hi = np.where(below, hi, mid)
    return 0.5 * (lo + hi)


def shape_at_angle(phi):
    """Exact admissible shape whose tip lies at polar angle ``phi`` from the sleeve axis.

    Parameters
    ----------
    phi : array [rad], |phi| <= phi_f (see :func:`fold`); the sign selects the mirror branch.

    Returns
    -------
    dict as :func:`family_state` plus ``omega`` (= ell sqrt(R/B)), for the branch deflected to the
    side of ``phi`` (``y``, ``ny``, ``G`` carry the sign of phi).
    """
    phi = np.asarray(phi, dtype=float)
    _, phi_f = fold()
    if np.any(~np.isfinite(phi)) or np.any(np.abs(phi) > phi_f):
        raise ValueError(f"phi must be finite with |phi| <= phi_f = {phi_f:.6f} rad")
    omega = _omega_of_phi(np.abs(phi))
    st = family_state(np.maximum(omega, 1e-300))
    sgn = np.where(phi < 0, -1.0, 1.0)
    for key in ("y", "phi", "ny", "G"):
        st[key] = sgn * st[key]
    st["omega"] = omega
    return st


class FamilyTable:
    """Cubic-spline tables of w, G and L as functions of q = sqrt(phi_f - |phi|).

    Uniform grid q_j = j h; on interval j each function is ((c0 dq + c1) dq + c2) dq + c3 with
    dq = q - q_j (scipy's CubicSpline coefficients, not-a-knot ends).
    """

    def __init__(self, n=_N_TABLE):
        self.omega_f, self.phi_f = fold()
        self.q_max = np.sqrt(self.phi_f)
        q = np.linspace(0.0, self.q_max, n)
        phi = self.phi_f - q * q
        phi[-1] = 0.0
        omega = _omega_of_phi(phi)
        st = family_state(np.maximum(omega, _OMEGA_SMALL))
        w, G, L = st["w"], st["G"], 1.0 / st["rho"]
        # Small-load expansion (exact to O(phi^4) ~ 1e-22 here): w = 3/2 phi^2, G = 3 phi, L = 1.
        small = omega < _OMEGA_SMALL
        w = np.where(small, 1.5 * phi**2, w)
        G = np.where(small, 3.0 * phi, G)
        L = np.where(small, 1.0 + 0.6 * phi**2, L)
        self.h = q[1] - q[0]
        self.inv_h = 1.0 / self.h
        self.n = n
        coefs = np.stack([interpolate.CubicSpline(q, f).c for f in (w, G, L)])  # (3, 4, n-1)
        # Row j holds the 12 coefficients of interval j: one gather per evaluation.
        self.rows = np.ascontiguousarray(coefs.transpose(2, 0, 1).reshape(n - 1, 12))

    def _gather(self, abs_phi):
        q = np.sqrt(np.maximum(self.phi_f - abs_phi, 0.0))
        # NaN (a trial stage that left the admissible states, rejected by the step control) must not
        # become a wild index.
        j = np.clip(np.nan_to_num(q * self.inv_h), 0, self.n - 2).astype(np.intp)
        return q, q - j * self.h, self.rows[j]

    def __call__(self, abs_phi):
        """(w, G, L) at |phi| (array; |phi| > phi_f is clamped to the fold)."""
        _, dq, r = self._gather(abs_phi)
        w = ((r[:, 0] * dq + r[:, 1]) * dq + r[:, 2]) * dq + r[:, 3]
        G = ((r[:, 4] * dq + r[:, 5]) * dq + r[:, 6]) * dq + r[:, 7]
        L = ((r[:, 8] * dq + r[:, 9]) * dq + r[:, 10]) * dq + r[:, 11]
        return w, G, L

    def length(self, abs_phi):
        """L = ell / rho alone (cheap, for event functions)."""
        _, dq, r = self._gather(abs_phi)
        return ((r[:, 8] * dq + r[:, 9]) * dq + r[:, 10]) * dq + r[:, 11]

    def length_slope(self, abs_phi):
        """dL/d|phi| at |phi| < phi_f (diverges like (phi_f - |phi|)^(-1/2) at the fold)."""
        q, dq, r = self._gather(abs_phi)
        dL_dq = (3.0 * r[:, 8] * dq + 2.0 * r[:, 9]) * dq + r[:, 10]
        with np.errstate(divide="ignore"):
            return dL_dq / (-2.0 * q)  # dq/dphi = -1/(2q)


@functools.cache
def table():
    """The shared :class:`FamilyTable` (built on first use, ~0.2 s)."""
    return FamilyTable()
