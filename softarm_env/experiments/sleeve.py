r"""Scripted sliding-sleeve experiments (thesis Part II, ch. 10-14): hold by the feed motor, release.

Here ``alpha`` is the sleeve inclination from the *upward* vertical (alpha = 0: the rod points up);
the clamp hinge angle is pi - alpha. ``p`` = m g l0^2 / B with l0 the outer length held (or at
release). By default the rod is light (2 % of the tip mass) and its weight is off, as in the
massless-rod analysis.

How the sleeve is modelled (softarm_env.models): the rod's root rides a slide joint. On the chain
rod (the default) the ideal sleeve holds the inner part straight through hinge stiffnesses that
follow the slide, and its exit element applies M_e^2 / (2B) (eq. 10.27) with M_e the spring torque
of the exit hinges (models.ideal_sleeve); ``sleeve="rollers"`` is the roller device of ch. 14,
where the force emerges from frictionless contacts. On the -v0 flex rod a channel of transverse
springs holds the inner part and M_e is the moment about the exit of the tip mass's force.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..elastica import _elliptic
from ..models import ArmModel, ArmParams, Damping

__all__ = [
    "HoldResult",
    "ReleaseResult",
    "hold_in_sleeve",
    "release_in_sleeve",
    "predicted_feed_force",
    "simulated_transition_load",
]


def _check(name, value, lo=None, hi=None):
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        raise ValueError(f"{name} must be a finite number, got {value!r}")
    if (lo is not None and value < lo) or (hi is not None and value > hi):
        raise ValueError(f"{name} must be in [{lo}, {hi}], got {value!r}")
    return float(value)


def predicted_feed_force(p, alpha):
    r"""Feed force / P that holds the rod at rest: cos(alpha) - M^2 / (2 B P) (eqs. 10.27, 11.3).

    Outward axial balance of the straight inner part: F_feed - P cos(alpha) + M^2/(2B) = 0, with
    M the exit moment of the elastica of length l0 clamped at the exit at clamp angle pi - alpha,
    on the branch bent to the side the sleeve leans to (tip angle in (0, pi - alpha)) and stable.
    In units of P: M^2/(2 B P) = p m^2 / 2 with m = M/(P l0) from the closed form.
    Returns (force / P, tip (x/l0, y/l0), M/(P l0)).
    """
    omega = math.sqrt(p)
    a_clamp = math.pi - alpha
    roots = [r for r in _elliptic.tip_angles_at(omega, a_clamp) if 0.0 <= r <= a_clamp + 1e-12]
    stable = [r for r in roots if _elliptic.instability_index(omega, r) == 0]
    if not stable:
        raise ValueError(f"no stable held equilibrium for p = {p}, alpha = {alpha}")
    psi = stable[-1] if alpha < 1e-12 else stable[0]
    _, x, y, m = _elliptic.tip_state(omega, psi)
    return math.cos(alpha) - 0.5 * p * float(m) ** 2, np.array([float(x), float(y)]), float(m)


@dataclasses.dataclass(frozen=True)
class HoldResult:
    """Rod held at outer length l0 in a sleeve inclined by alpha.

    feed_force, predicted_feed_force : in units of P (measured / analytical, see predicted_feed_force).
    tip, tip_predicted : (x/l0, y/l0). outer_length : l / l0 measured. out_of_plane : max |z| / l0.
    """

    p: float
    alpha: float
    feed_force: float
    predicted_feed_force: float
    tip: np.ndarray
    tip_predicted: np.ndarray
    outer_length: float
    out_of_plane: float


def _sleeve_arm(p, slide, *, backend, preset, rod_weight, rod_mass_ratio, damping, **kw):
    params = ArmParams.from_p(p, preset=preset, damping=damping)
    if rod_mass_ratio is not None:
        kw.setdefault("rod_mass", rod_mass_ratio * params.tip_mass)
    return ArmModel(params, backend=backend, slide=slide, rod_weight=rod_weight, **kw)


def hold_in_sleeve(
    p,
    alpha,
    backend="auto",
    *,
    preset="sleeve_pc_550",
    settle_periods=12.0,
    rod_weight=False,
    rod_mass_ratio=0.02,
    **model_kwargs,
):
    """Rod held at l0 by the feed motor (position servo) in a sleeve inclined by ``alpha`` [rad].

    Starts straight, settles with a critical tip damper (zeta = 1) for ``settle_periods`` 2 pi T.
    """
    p = _check("p", p, 1e-6, None)
    alpha = _check("alpha", alpha, 0.0, math.pi)
    model_kwargs.setdefault("n_elements", 20)
    arm = _sleeve_arm(
        p,
        "feed",
        backend=backend,
        preset=preset,
        rod_weight=rod_weight,
        rod_mass_ratio=rod_mass_ratio,
        damping=Damping(1e-2, 5e-3, 1.0),
        **model_kwargs,
    )
    prm = arm.params
    arm.reset(alpha=math.pi - alpha)
    arm.step(int(round(settle_periods * 2 * math.pi * prm.time_scale / arm.timestep)))
    arm.check()
    pred, tip_pred, _ = predicted_feed_force(p, alpha)
    ell0 = prm.length
    return HoldResult(
        p=p,
        alpha=alpha,
        feed_force=arm.feed_force() / prm.load,
        predicted_feed_force=pred,
        tip=arm.tip_position() / ell0,
        tip_predicted=tip_pred,
        outer_length=arm.outer_length() / ell0,
        out_of_plane=arm.out_of_plane() / ell0,
    )


@dataclasses.dataclass(frozen=True)
class ReleaseResult:
    """Sudden release from the straight configuration at rest.

    t [s], tau = t / sqrt(l0/g); ell = l / l0; tip (n, 2) / l0; outcome "injection" | "ejection"
    | "undecided"; out_of_plane max |z| / l0.
    """

    p: float
    alpha: float
    damping_ratio: float
    t: np.ndarray
    tau: np.ndarray
    ell: np.ndarray
    tip: np.ndarray
    outcome: str
    out_of_plane: float


def release_in_sleeve(
    p,
    alpha,
    damping_ratio=0.04,
    backend="auto",
    *,
    preset="sleeve_pc_550",
    injection_ratio=0.1,
    ejection_ratio=2.0,
    tau_max=60.0,
    rod_weight=False,
    rod_mass_ratio=0.02,
    sample_every=5,
    **model_kwargs,
):
    """Release the straight rod at rest at l0 in a free (frictionless) sleeve inclined by ``alpha``.

    The only damping is the tip damper c(t) = 2 zeta sqrt(3 m B / l(t)^3) of eq. (12.3), as in the
    analysis. Outcome: "injection" when l <= injection_ratio l0, "ejection" when l >= ejection_ratio
    l0, "undecided" if neither happens by tau_max.
    """
    p = _check("p", p, 1e-6, None)
    alpha = _check("alpha", alpha, 0.0, math.pi)
    zeta = _check("damping_ratio", damping_ratio, 0.0, None)
    _check("injection_ratio", injection_ratio, 1e-3, 0.9)
    _check("ejection_ratio", ejection_ratio, 1.1, None)
    model_kwargs.setdefault("n_elements", 20)
    model_kwargs.setdefault("rod_length", None)
    params = ArmParams.from_p(p, preset=preset)
    if model_kwargs["rod_length"] is None:
        model_kwargs["rod_length"] = (ejection_ratio + 0.25) * params.length
    arm = _sleeve_arm(
        p,
        "free",
        backend=backend,
        preset=preset,
        rod_weight=rod_weight,
        rod_mass_ratio=rod_mass_ratio,
        damping=Damping(0.0, 0.0, zeta),
        **model_kwargs,
    )
    prm = arm.params
    ell0 = prm.length
    t_scale = math.sqrt(ell0 / prm.gravity)
    arm.reset(alpha=math.pi - alpha)
    n_max = int(math.ceil(tau_max * t_scale / arm.timestep))
    k = max(1, int(sample_every))
    t, ell, tip = [0.0], [1.0], [arm.tip_position() / ell0]
    outcome = "undecided"
    oop = 0.0
    for i in range(1, n_max + 1):
        arm.step()
        lam = arm.outer_length() / ell0
        if i % k == 0:
            t.append(arm.time)
            ell.append(lam)
            tip.append(arm.tip_position() / ell0)
        if i % 200 == 0:
            arm.check()
            oop = max(oop, arm.out_of_plane())
        if lam <= injection_ratio or lam >= ejection_ratio:
            outcome = "injection" if lam <= injection_ratio else "ejection"
            if i % k:
                t.append(arm.time)
                ell.append(lam)
                tip.append(arm.tip_position() / ell0)
            break
    arm.check()
    oop = max(oop, arm.out_of_plane())
    t = np.asarray(t)
    return ReleaseResult(
        p=p,
        alpha=alpha,
        damping_ratio=zeta,
        t=t,
        tau=t / t_scale,
        ell=np.asarray(ell),
        tip=np.asarray(tip),
        outcome=outcome,
        out_of_plane=oop / ell0,
    )


def simulated_transition_load(
    alpha, damping_ratio=0.04, rel_tol=0.01, sleeve="ideal", *, p_range=(0.2, 40.0), n_scan=24, **model_kwargs
):
    r"""The load p above which every simulated release from straight at rest ejects (thesis sec. 13.2).

    The MuJoCo counterpart of ``softarm_env.elastica.transition_load``: alpha [rad] is the sleeve
    inclination from the upward vertical (Part II convention), p = m g l0^2 / B, and the only
    damping is the tip damper of eq. (12.3) with ratio ``damping_ratio``. At small inclinations
    (alpha <= 20 deg) the release map has ejection windows below p_tr, so the search is bracketed
    as the analytical one: ``release_in_sleeve`` is run on ``n_scan`` loads spaced geometrically
    over ``p_range``, then the highest change from a non-ejecting to an ejecting load is bisected
    until the bracket is narrower than ``rel_tol`` of its upper end, which is returned. No result
    of the analysis enters the search. ``sleeve`` and ``model_kwargs`` go to the model
    (``backend="chain"`` by default). Raises ValueError if the scan finds no such change.
    """
    _check("alpha", alpha, 0.0, math.pi / 2)
    _check("rel_tol", rel_tol, 1e-6, 0.5)
    lo_p, hi_p = (_check("p_range", float(v), 1e-6, None) for v in p_range)
    if not lo_p < hi_p:
        raise ValueError(f"p_range must be increasing, got {p_range!r}")
    if not (isinstance(n_scan, int) and n_scan >= 2):
        raise ValueError(f"n_scan must be an integer >= 2, got {n_scan!r}")
    model_kwargs.setdefault("backend", "chain")

    def ejects(p):
        return release_in_sleeve(p, alpha, damping_ratio, sleeve=sleeve, **model_kwargs).outcome == "ejection"

    loads = np.geomspace(lo_p, hi_p, n_scan)
    outcomes = [ejects(float(p)) for p in loads]
    changes = [i for i in range(n_scan - 1) if not outcomes[i] and outcomes[i + 1]]
    if not changes or not all(outcomes[changes[-1] + 1 :]):
        raise ValueError(f"no injection-to-ejection change above which all releases eject in p_range {p_range!r}")
    lo, hi = float(loads[changes[-1]]), float(loads[changes[-1] + 1])
    while hi - lo > rel_tol * hi:
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if ejects(mid) else (mid, hi)
    return hi
