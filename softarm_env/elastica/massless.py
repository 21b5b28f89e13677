r"""The massless-rod model of the snap-back dynamics (thesis ch. 6.1, eqs. 6.1-6.6).

The rod carries no inertia: at every instant it is a static elastica, clamped at the inclination
alpha(t) and loaded at its free end only by the force the lumped mass m exerts on it. The mass
moves under that force, its weight and a viscous drag c (Newton's law, eq. 6.3). In the thesis'
scales (l, B, T0 = sqrt(m l^3 / B); eq. 6.4), with q = Q l^2 / B the load the mass puts on the
rod's tip, zeta = m g l^2 / B = (pi^2 / 4) P/Pcr and upsilon = c sqrt(l^3 / (m B)):

    xi'' + upsilon xi' = -q_x,     eta'' + upsilon eta' + zeta = -q_y          (eq. 6.5)
    theta''(s) = q_x sin theta - q_y cos theta,  s in [0, 1]                   (eq. 6.6)
    theta(0) = alpha - pi/2,  theta'(1) = 0,  (xi, eta) = int_0^1 (cos theta, sin theta) ds

(x right, y up, origin at the clamp; alpha from the downward vertical, counterclockwise; theta
the tangent angle from +x). The thesis writes eq. 6.6 with the resultant's magnitude mu and
inclination beta and solves it with elliptic integrals on the first mode (eqs. 6.7-6.9); here the
elastica is solved numerically instead, by shooting (fourth-order Runge-Kutta, Newton on
(q_x, q_y, theta'(0)) for the tip at the mass' position, warm-started from the last solution),
which follows whatever mode shape the motion passes through and needs no branch bookkeeping.
The rod is inextensible; as in the thesis, the clamp yields along the rod's axis with the
stiffness kappa_c = k_c l^3 / B (default the thesis' 310), which keeps the load finite when the
whipping mass pulls the rod straight. The state is the mass' position and velocity, so the
system is an explicit ODE, integrated with scipy's DOP853.

The model holds while the rod's own inertia and its higher modes stay negligible: the thesis
reports it for zeta < 5 (P/Pcr < 2) and a stiff, failing integration above.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ._checks import real

__all__ = ["MasslessRotation", "massless_rod_rotation", "tip_load"]

_N_SHOOT = 64  # RK4 steps along the rod: tip error ~1e-8 l on the shapes met here
_NEWTON_TOL = 1e-10


def _shoot(theta0, kappa0, qx, qy, n=_N_SHOOT):
    """Integrate eq. 6.6 from the clamp (RK4, plain floats): (xi(1), eta(1), theta'(1))."""
    h = 1.0 / n
    h2, h6 = 0.5 * h, h / 6.0
    sin, cos = math.sin, math.cos
    th, k, x, y = theta0, kappa0, 0.0, 0.0
    for _ in range(n):
        s1, c1 = sin(th), cos(th)
        b1 = qx * s1 - qy * c1
        t2, k2 = th + h2 * k, k + h2 * b1
        s2, c2 = sin(t2), cos(t2)
        b2 = qx * s2 - qy * c2
        t3, k3 = th + h2 * k2, k + h2 * b2
        s3, c3 = sin(t3), cos(t3)
        b3 = qx * s3 - qy * c3
        t4, k4 = th + h * k3, k + h * b3
        s4, c4 = sin(t4), cos(t4)
        b4 = qx * s4 - qy * c4
        th += h6 * (k + 2.0 * (k2 + k3) + k4)
        k += h6 * (b1 + 2.0 * (b2 + b3) + b4)
        x += h6 * (c1 + 2.0 * (c2 + c3) + c4)
        y += h6 * (s1 + 2.0 * (s2 + s3) + s4)
    return x, y, k


def tip_load(alpha, tip, guess, kappa_c=math.inf, jacobian=None, max_iter=30):
    """(q_x, q_y, theta'(0)) of the elastica clamped at ``alpha`` whose free end is at ``tip`` (/ l).

    The clamp yields along the rod's axis t0 = (sin alpha, -cos alpha) by (q . t0) / kappa_c (eq.
    6.9). Newton's method on the shooting residual (tip position, theta'(1) = 0) from ``guess``
    (the solution nearby), with a forward-difference Jacobian that is reused while it converges
    (the chord method; pass the ``jacobian`` of the last call). Returns (solution, jacobian);
    raises RuntimeError when it does not converge.
    """
    theta0 = alpha - 0.5 * math.pi
    t0x, t0y = math.sin(alpha), -math.cos(alpha)
    compliance = 1.0 / kappa_c

    def residual(z):
        x, y, k1 = _shoot(theta0, z[2], z[0], z[1])
        axial = (z[0] * t0x + z[1] * t0y) * compliance
        return np.array([x + axial * t0x - tip[0], y + axial * t0y - tip[1], k1])

    def fd_jacobian(z, r):
        eps = 1e-7
        return np.stack([(residual(z + eps * e) - r) / eps for e in np.eye(3)], axis=1)

    z = np.array(guess, dtype=float)
    r = residual(z)
    fresh = jacobian is None
    jac = fd_jacobian(z, r) if fresh else jacobian
    for _ in range(max_iter):
        norm = np.max(np.abs(r))
        if norm < _NEWTON_TOL:
            return z, jac
        try:
            z_new = z - np.linalg.solve(jac, r)
        except np.linalg.LinAlgError:
            break
        r_new = residual(z_new)
        new_norm = np.max(np.abs(r_new)) if np.all(np.isfinite(r_new)) else math.inf
        # a reused Jacobian must converge fast; a fresh one only has to make progress
        if new_norm < (norm if fresh else 0.2 * norm):
            z, r, fresh = z_new, r_new, False
        elif fresh:
            break
        else:
            jac, fresh = fd_jacobian(z, r), True
    raise RuntimeError(f"the elastica with its tip at {tuple(tip)} (alpha = {alpha}) did not converge")


def _static_state(zeta, alpha, steps=200):
    """theta'(0) and the tip of the static elastica under the dead load zeta, followed from alpha = 0."""
    k0 = 0.0
    for a in np.linspace(0.0, alpha, steps + 1)[1:]:
        theta0 = a - 0.5 * math.pi
        for _ in range(50):
            k1 = _shoot(theta0, k0, 0.0, -zeta)[2]
            if abs(k1) < _NEWTON_TOL:
                break
            k0 -= k1 * 1e-7 / (_shoot(theta0, k0 + 1e-7, 0.0, -zeta)[2] - k1)
        else:
            raise RuntimeError(f"no static equilibrium at alpha = {a} (beyond the snap angle?)")
    x, y, _ = _shoot(alpha - 0.5 * math.pi, k0, 0.0, -zeta)
    return k0, (x, y)


@dataclasses.dataclass(frozen=True)
class MasslessRotation:
    """Time series of a clamp rotation of the massless-rod model (arrays of shape (n,)).

    t : time / T0, T0 = sqrt(m l^3 / B); alpha [rad]; tip (n, 2) / l; clamp_moment M(0) / (P l);
    tip_acceleration |a_tip| / g (the mass' acceleration, eq. 6.5), at every step of the
    integrator; t_lost : None, or the time / T0 at which the elastica through the mass' position
    could no longer be followed and the run stopped (the model's limit: the thesis' integration
    failed soon after the snap above P/Pcr ~ 2).
    """

    load_ratio: float
    omega_t0: float
    t: np.ndarray
    alpha: np.ndarray
    tip: np.ndarray
    clamp_moment: np.ndarray
    tip_acceleration: np.ndarray
    t_lost: float | None


def massless_rod_rotation(
    load_ratio,
    alpha_start,
    alpha_end,
    omega_t0,
    damping=0.2,
    kappa_c=310.0,
    ramp_t0=None,
    rtol=1e-8,
    max_step=0.05,
):
    r"""Rotate the clamp of the massless-rod model from rest on the stable branch at ``alpha_start``.

    load_ratio : P/Pcr (zeta = pi^2/4 P/Pcr).
    alpha_start, alpha_end : clamp angles [rad], 0 <= alpha_start < the snap angle.
    omega_t0 : the clamp speed in the thesis' time unit, Omega = omega T0 (eq. 6.12).
    damping : the drag as the ratio of eq. 12.3, c = 2 damping sqrt(3 m B / l^3), i.e. upsilon =
        2 sqrt(3) damping (the MuJoCo models' tip damper).
    kappa_c : the axial clamp stiffness k_c l^3 / B (eq. 6.4).
    ramp_t0 : the clamp law alpha(t) = alpha_start + Omega (t - r (1 - exp(-t/r))), the speed
        rising to Omega with time constant r (default T0 / (2 sqrt 3), the models' T/2), as in
        ``softarm_env.experiments.rotate_clamp``; 0: the thesis' linear law (eq. 6.11).
    rtol, max_step : DOP853's tolerance and its largest step (/ T0).
    Returns a :class:`MasslessRotation`.
    """
    from scipy.integrate import DOP853

    r = real("load_ratio", load_ratio, 0.0, 25.0, low_open=True)
    omega_t0 = real("omega_t0", omega_t0, 0.0, low_open=True)
    alpha_start = real("alpha_start", alpha_start, 0.0, 2.0 * math.pi)
    alpha_end = real("alpha_end", alpha_end, alpha_start, 2.0 * math.pi, low_open=True)
    damping = real("damping", damping, 0.0)
    kappa_c = real("kappa_c", kappa_c, 0.0, low_open=True)
    zeta = 0.25 * math.pi**2 * r
    upsilon = 2.0 * math.sqrt(3.0) * damping
    tau = 0.5 / math.sqrt(3.0) if ramp_t0 is None else real("ramp_t0", ramp_t0, 0.0)

    def clamp_angle(t):
        lag = tau * (1.0 - math.exp(-t / tau)) if tau > 0 else 0.0
        return alpha_start + omega_t0 * (t - lag)

    k0, (x0, y0) = _static_state(zeta, alpha_start)
    axial = zeta * math.cos(alpha_start) / kappa_c  # the weight's pull (0, -zeta) along t0
    tip0 = (x0 + axial * math.sin(alpha_start), y0 - axial * math.cos(alpha_start))
    guess, jac = [0.0, -zeta, k0], None

    def rhs(t, state):
        nonlocal guess, jac
        guess, jac = tip_load(clamp_angle(t), state[:2], guess, kappa_c, jac)
        qx, qy = guess[0], guess[1]
        return [state[2], state[3], -qx - upsilon * state[2], -qy - zeta - upsilon * state[3]]

    t_end = tau + (alpha_end - alpha_start) / omega_t0
    # max_step: the trial states of a long step may leave the reach of the rod (no elastica there)
    solver = DOP853(rhs, 0.0, [tip0[0], tip0[1], 0.0, 0.0], t_end, rtol=rtol, atol=rtol, max_step=max_step)
    rows = []  # (t, xi, eta, M(0) / (P l), |a| / g) at every accepted step
    t_lost = None
    while solver.status == "running":
        try:
            solver.step()
            d = rhs(solver.t, solver.y)  # the load at the accepted state, warm-started nearby
        except RuntimeError:
            t_lost = float(solver.t)  # the elastica through the mass' position was lost
            break
        # M(0) / (P l) = B theta'(0) / l / (m g l) = theta'(0) / zeta; |a| / g with g = zeta l / T0^2
        rows.append((solver.t, solver.y[0], solver.y[1], guess[2] / zeta, math.hypot(d[2], d[3]) / zeta))
    if solver.status == "failed":
        raise RuntimeError(f"the massless-rod integration failed: {solver.message}")
    t, xi, eta, moment, accel = (np.array(c) for c in zip(*rows, strict=True)) if rows else (np.empty(0),) * 5
    return MasslessRotation(
        load_ratio=r,
        omega_t0=float(omega_t0),
        t=t,
        alpha=np.array([clamp_angle(v) for v in t]),
        tip=np.stack([xi, eta], axis=-1),
        clamp_moment=moment,
        tip_acceleration=accel,
        t_lost=t_lost,
    )
