r"""The farthest throw of the elastica catapult, and the arm length that throws farthest (thesis ch. 4-5).

**The device.** A rod of bending stiffness B [N m^2] and length l [m] in a rotating clamp (motor
speed limit omega [rad/s]), a tip load P = m g [N] released at will, and the ground at the depth
H [m] below the clamp; x horizontal (the throw goes to +x), y up, origin at the clamp. B, P,
omega, H and g are fixed; the length l sets the load ratio P/Pcr = 4 P l^2 / (pi^2 B) (eq. 3.5).

**The model** (the undamped massless-rod throw, assumptions numbered; it is an upper bound for a
clamp that stops at the snap):

1. The clamp winds the rod up quasi-statically along its stable branch to the snap angle
   alpha_s (thesis ch. 4); the configuration at the verge of the snap, the fold, is the
   closed-form elastica at (P/Pcr, alpha_s) (``clamp.snap_configuration``), with total potential
   energy V_f = bending energy + P y_f (eq. 2.7 without the rod weight, eq. 5.13) and its tip at
   q_f. The snap-back then releases E_R = V_f - V_d (eq. 5.16) towards the destination d.
2. The motor carries that configuration round at its speed limit: the tip mass enters the snap
   with the kinetic energy m (omega |q_f|)^2 / 2. After the snap the motor does no more work
   (a motor that keeps turning does: see below).
3. The rod is massless and undamped (the mass carries all the inertia; thesis ch. 6.1), so the
   mechanical energy E = V_f + m (omega |q_f|)^2 / 2 is conserved up to the release. At a
   release point q, |q| <= l, the rod's bending energy is >= 0, hence

       m v^2 / 2 <= E - P y_q,    i.e.  v^2 / (2 g) <= e - y_q,   e = E / P  [m]

   (e is the energy head: the height above the clamp to which E would lift the load). Equality
   holds for a straight rod at release, which the whip approaches as the mass swings round on
   the pulled rod.
4. The mass is released at the best point of the disc |q| <= l and in the best direction, and
   flies ballistically (no drag) to the ground y = -H, H > l.

**The range.** From height h = H + y_q at speed v the longest ballistic range is
(v / g) sqrt(v^2 + 2 g h), at the elevation arctan(v / sqrt(v^2 + 2 g h)). With the speed of
assumption 3, v^2 + 2 g h = 2 g (e + H) is the same at every release point, so

    R(q) = x_q + 2 sqrt((e - y_q) (e + H)).

Both terms grow towards the edge of the disc, so q = l (sin phi, -cos phi) (polar angle phi from
the downward vertical, ccw) and R(phi) = l sin phi + 2 sqrt((e + l cos phi)(e + H)), whose
maximum, phi in [0, pi/2], satisfies cos phi sqrt(e + l cos phi) = sqrt(e + H) sin phi: with
c = cos phi,

    l c^3 + (2 e + H) c^2 - (e + H) = 0,

a cubic that is negative at c = 0 and positive (l + e, since e > -l) at c = 1. The predicted
throw of length l is the best of its roots in [0, 1] and the ends phi = 0, pi/2.

**The best length** maximises R(l) over the lengths that snap (P/Pcr > 1) and stand above the
ground (l < H). Short arms snap little energy (E_R -> 0 as P -> Pcr+) but start high; long arms
store more but fold below the clamp and leave less drop to the ground: R(l) has a maximum.

Units: SI (m, N, N m^2, rad/s, m/s^2). The result depends on the device only through the load
length l_P = sqrt(B / P), the ground depth H / l_P and omega^2 l_P / g (the tests check it).

What the model leaves out, and the MuJoCo throws contain, is measured in docs/validation.md: the
motor's work after the snap (a clamp that keeps turning at its limit through the whip adds
0.3-0.5 P l), the damping (it grows with the load ratio), the rod's own kinetic energy, the
bending energy left at the release, and the release timing (the best throws last 2-3 control
steps). The energy at the snap itself, V_f plus the tip's kinetic energy, is what the MuJoCo
rod carries there to within 1.5 %.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy import optimize

from ._checks import real
from ._elliptic import LOAD_RATIO_RANGE
from .clamp import energy_release, snap_configuration

__all__ = ["ThrowPrediction", "ThrowOptimum", "predicted_throw", "optimal_throw_length"]

#: The lightest load ratio searched by ``optimal_throw_length`` (just above Pcr, where the fold is
#: still resolved) and the heaviest (the end of the closed form's range).
THROW_LOAD_RATIO_RANGE = (1.001, LOAD_RATIO_RANGE[1])
_SCAN_POINTS = 61


@dataclass(frozen=True)
class ThrowPrediction:
    """The predicted farthest throw of an arm of one length (SI units, x to the throw, y up).

    Fields
    ------
    length : arm length l [m].
    load_ratio : P/Pcr = 4 P l^2 / (pi^2 B) [-].
    distance : landing abscissa x of the farthest throw [m].
    release_point : ndarray (2,), the release point q = l (sin phi, -cos phi) [m].
    release_polar_angle : phi, polar angle of q from the downward vertical, ccw [rad].
    release_speed : v [m/s].
    release_elevation : launch angle above the horizontal [rad].
    energy_head : e = E / P [m], E the energy of the fold moving at the motor speed (assumption 2).
    energy_release : E_R / P [m], the energy the snap-back releases (eq. 5.16) over the load.
    """

    length: float
    load_ratio: float
    distance: float
    release_point: np.ndarray
    release_polar_angle: float
    release_speed: float
    release_elevation: float
    energy_head: float
    energy_release: float


@dataclass(frozen=True)
class ThrowOptimum:
    """The arm length predicted to throw farthest, with its throw.

    Fields
    ------
    length : l* [m].
    load_ratio : P/Pcr at l* [-].
    distance : the landing abscissa of its throw [m].
    throw : ThrowPrediction at l*.
    length_range : (low, high), the lengths searched [m].
    at_bound : True when l* is at an end of length_range (the curve still rose there).
    """

    length: float
    load_ratio: float
    distance: float
    throw: ThrowPrediction
    length_range: tuple
    at_bound: bool


def _device(bending_stiffness, tip_load, ground_depth, max_clamp_speed, gravity):
    return (
        real("bending_stiffness", bending_stiffness, 0.0, low_open=True),
        real("tip_load", tip_load, 0.0, low_open=True),
        real("ground_depth", ground_depth, 0.0, low_open=True),
        real("max_clamp_speed", max_clamp_speed, 0.0),
        real("gravity", gravity, 0.0, low_open=True),
    )


def _length_of(load_ratio, B, P):
    """l = (pi/2) sqrt(B/P) sqrt(P/Pcr), the inverse of P/Pcr = 4 P l^2 / (pi^2 B)."""
    return 0.5 * math.pi * math.sqrt(B / P * load_ratio)


def _length_bounds(B, P, H):
    """The lengths that snap (P/Pcr in THROW_LOAD_RATIO_RANGE) and stand above the ground (l < H);
    ValueError naming ground_depth where there are none."""
    lo = _length_of(THROW_LOAD_RATIO_RANGE[0], B, P)
    hi = min(_length_of(THROW_LOAD_RATIO_RANGE[1], B, P), H)
    if not lo < hi:
        raise ValueError(
            f"ground_depth must exceed the shortest arm that snaps, {lo!r} m, for bending_stiffness = {B!r} "
            f"and tip_load = {P!r}; got {H!r}"
        )
    return lo, hi


def _best_release(ell, e, H):
    """phi in [0, pi/2] maximising l sin phi + 2 sqrt((e + l cos phi)(e + H)): the roots of the cubic
    l c^3 + (2 e + H) c^2 - (e + H) = 0 in [c_min, 1] (c = cos phi) and the two ends. With e < 0
    the points above y = e (c < c_min = -e / l) are out of the mass' reach."""

    def reach(c):
        return ell * math.sqrt(max(1.0 - c * c, 0.0)) + 2.0 * math.sqrt(max(e + ell * c, 0.0) * (e + H))

    c_min = max(0.0, -e / ell)
    candidates = [c_min, 1.0]
    for root in np.roots([ell, 2.0 * e + H, 0.0, -(e + H)]):
        if abs(root.imag) < 1e-12 and c_min <= root.real <= 1.0:
            candidates.append(float(root.real))
    c = max(candidates, key=reach)
    return math.acos(c), reach(c)


def _throw(ell, B, P, H, omega, g):
    r = 4.0 * P * ell * ell / (math.pi**2 * B)
    fold = snap_configuration(r)
    scale = B / (P * ell)  # (energy in B / l) -> (energy / P in m)
    q_f = math.hypot(*fold.tip) * ell
    e = fold.potential_energy * scale + (omega * q_f) ** 2 / (2.0 * g)
    phi, distance = _best_release(ell, e, H)
    q = ell * np.array([math.sin(phi), -math.cos(phi)])
    v = math.sqrt(2.0 * g * max(e - q[1], 0.0))
    h = H + q[1]
    elevation = math.atan2(v, math.sqrt(v * v + 2.0 * g * h))
    return ThrowPrediction(
        length=ell,
        load_ratio=r,
        distance=distance,
        release_point=q,
        release_polar_angle=phi,
        release_speed=v,
        release_elevation=elevation,
        energy_head=e,
        energy_release=energy_release(r) * scale,
    )


def predicted_throw(length, bending_stiffness, tip_load, ground_depth, max_clamp_speed=0.0, gravity=9.81):
    r"""The farthest throw of an arm of the given length, under the model of this module.

    Parameters
    ----------
    length : l [m]; P/Pcr = 4 P l^2 / (pi^2 B) must lie in THROW_LOAD_RATIO_RANGE = [1.001, 200]
        (the arm snaps back) and l < ground_depth (the clamp stands above the ground by more than
        the arm).
    bending_stiffness : B [N m^2], > 0.
    tip_load : P = m g [N], > 0.
    ground_depth : H [m], the ground plane y = -H, > 0.
    max_clamp_speed : omega [rad/s], >= 0, the speed at which the clamp carries the fold into the
        snap (assumption 2; 0 for a quasi-static wind-up).
    gravity : g [m/s^2], > 0.

    Returns
    -------
    ThrowPrediction: R = l sin phi* + 2 sqrt((e + l cos phi*)(e + H)), with
    e = V_f / P + (omega |q_f|)^2 / (2 g) and phi* the best root of the cubic of the module
    docstring.
    """
    B, P, H, omega, g = _device(bending_stiffness, tip_load, ground_depth, max_clamp_speed, gravity)
    lo, hi = _length_bounds(B, P, H)
    ell = real("length", length, lo, hi, high_open=hi == H)
    return _throw(ell, B, P, H, omega, g)


def optimal_throw_length(
    bending_stiffness, tip_load, ground_depth, max_clamp_speed=0.0, gravity=9.81, length_range=None
):
    r"""The arm length predicted to throw farthest, for a fixed rod, load, motor and ground.

    Maximises the distance of ``predicted_throw`` over l: a scan of 61 lengths, uniform in P/Pcr
    over ``length_range``, then Brent's method (bounded) between the neighbours of the best one.

    Parameters
    ----------
    bending_stiffness, tip_load, ground_depth, max_clamp_speed, gravity : as in ``predicted_throw``.
    length_range : (low, high) [m], the lengths searched; default, and never beyond, the lengths
        that snap and stand above the ground: P/Pcr in [1.001, 200] and l < ground_depth.

    Returns
    -------
    ThrowOptimum. Assumptions and derivation: the module docstring.
    """
    B, P, H, omega, g = _device(bending_stiffness, tip_load, ground_depth, max_clamp_speed, gravity)
    lo, hi = _length_bounds(B, P, H)
    if length_range is not None:
        try:
            a, b = length_range
        except (TypeError, ValueError):
            raise ValueError(f"length_range must be a pair (low, high) in metres, got {length_range!r}") from None
        a = real("length_range[0]", a, lo, hi, high_open=True)
        b = real("length_range[1]", b, a, hi, low_open=True, high_open=hi == H)
        lo, hi = a, b
    if hi == H:  # the ground itself is not a length: stop just above it
        hi = H * (1.0 - 1e-9)

    def distance(ell):
        return _throw(ell, B, P, H, omega, g).distance

    # Uniform in the load ratio, which is what the fold depends on.
    r_lo, r_hi = (4.0 * P * v * v / (math.pi**2 * B) for v in (lo, hi))
    grid = np.array([_length_of(r, B, P) for r in np.linspace(r_lo, r_hi, _SCAN_POINTS)])
    grid[0], grid[-1] = lo, hi
    values = np.array([distance(v) for v in grid])
    i = int(np.argmax(values))
    if 0 < i < grid.size - 1:
        res = optimize.minimize_scalar(
            lambda v: -distance(v), bounds=(grid[i - 1], grid[i + 1]), method="bounded", options={"xatol": 1e-9 * hi}
        )
        best = float(res.x) if -res.fun >= values[i] else float(grid[i])
    else:
        best = float(grid[i])
    throw = _throw(best, B, P, H, omega, g)
    return ThrowOptimum(
        length=best,
        load_ratio=throw.load_ratio,
        distance=throw.distance,
        throw=throw,
        length_range=(float(lo), float(hi)),
        at_bound=i in (0, grid.size - 1),
    )
