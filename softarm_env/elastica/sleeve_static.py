r"""Sliding sleeve, static side: the configurational force and the quasi-static equilibrium load.

Conventions: sleeve inclination alpha [rad] from the *upward* vertical (alpha = 0: the rod points
straight up), dimensionless load p = m g ell0^2 / B (thesis eq. 12.12).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import special

from ._checks import real, reals

K_HALF = float(special.ellipk(0.5))  # K(m = 1/2) = 1.8540746773013719


def configurational_force(moment, bending_stiffness):
    r"""Configurational force at a frictionless sliding-sleeve exit (thesis eqs. 10.27-10.28).

    F_c = M^2 / (2 B), where M is the bending moment of the rod just outside the exit. It acts along
    the sleeve axis and is always directed *out of* the sleeve, whatever the sign of M; it is the jump
    of the axial force across the exit, [[N_axial]] = M^2/(2B), and holds in dynamics as in statics.

    Parameters
    ----------
    moment : float or array [N m], bending moment at the exit (either sign).
    bending_stiffness : float [N m^2], B > 0.

    Returns
    -------
    float or ndarray [N], the outward force magnitude (>= 0).
    """
    b = real("bending_stiffness", bending_stiffness, 0.0, math.inf, low_open=True)
    m = reals("moment", moment)
    with np.errstate(over="ignore"):  # reported below, naming the arguments
        out = m * m / (2.0 * b)
    if not np.all(np.isfinite(out)):
        raise ValueError(
            f"moment^2 / (2 bending_stiffness) overflows a float for moment up to {np.max(np.abs(m))!r} N m "
            f"and bending_stiffness = {b!r} N m^2"
        )
    return float(out) if out.ndim == 0 else out


def sleeve_equilibrium_load(alpha):
    r"""Quasi-static equilibrium load p_eq(alpha) of a rod with a tip mass in a sliding sleeve (ch. 13).

    Derivation (the printed eq. 13.1 is garbled). At rest the force on the rod's tip is the weight,
    and the sleeve balance N.e = -M0^2/(2B) is equivalent to psi_l = pi/2: the rod's end is orthogonal
    to the load (see :mod:`.sleeve_family`). In the closed form of :mod:`._elliptic` at psi_l = pi/2
    (k = -1/sqrt 2, elliptic parameter m = 1/2) the exit angle from the load direction is
    psi_0 = pi + 2 arcsin(-sn(K - omega | 1/2) / sqrt 2); the sleeve points at psi_0 = pi - alpha, so
    sn(K - omega | 1/2) = sqrt(2) sin(alpha/2), and with omega = ell0 sqrt(m g / B) = sqrt(p):

        p_eq(alpha) = [ K(1/2) - F( arcsin(sqrt(2) sin(alpha/2)) | 1/2 ) ]^2,

    K, F the complete and incomplete elliptic integrals of the first kind (parameter m = 1/2). This is
    the first-mode root (omega <= K); it exists for alpha in [0, pi/2] and falls from
    p_eq(0) = K(1/2)^2 = 3.4377 to p_eq(pi/2) = 0. Asymptotics (eq. 13.2):
    p_eq ~ K(1/2) [K(1/2) - sqrt(2) alpha] for alpha -> 0 and p_eq ~ pi - 2 alpha for alpha -> pi/2.
    The equilibrium is unstable (the rod is then either injected or ejected, ch. 13).

    Parameters
    ----------
    alpha : float [rad], sleeve inclination from the upward vertical, in [0, pi/2].

    Returns
    -------
    float, p_eq = m g ell0^2 / B.
    """
    a = real("alpha", alpha, 0.0, 0.5 * np.pi)
    s = min(math.sqrt(2.0) * math.sin(0.5 * a), 1.0)
    omega = K_HALF - float(special.ellipkinc(math.asin(s), 0.5))
    return max(omega, 0.0) ** 2
