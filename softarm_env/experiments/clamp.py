r"""Scripted rotating-clamp experiments (thesis ch. 4, 6, 7): statics, slow rotation, snap-back.

Angles in radians; ``alpha`` is the clamp angle from the downward vertical, counterclockwise.
Results are reported in the analysis' scales: tip positions / l, clamp moment M(0) / (P l).

By default the model matches the assumptions of the analysis: the rod's own weight is off and the
rod is light (``rod_mass_ratio`` = 0.02 of the tip mass). ``rod_weight=True`` and
``rod_mass_ratio=None`` (the preset's real strip) show how far reality departs from the analysis.

Time scale: T = sqrt(m l^3 / (3 B)) [s], the inverse natural frequency of the tip mass on the
cantilever. Clamp speeds are given as ``omega`` [rad/s]; the default is 0.01 / T, i.e. slower than
the thesis' 0.014 rad/s relative to the arm's dynamics (omega T = 0.0066 at P/Pcr = 7.8 there).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ..models import ArmModel, ArmParams, Damping

__all__ = ["StaticResult", "RotationResult", "static_equilibrium", "rotate_clamp", "detect_snap", "make_clamp_arm"]


def make_clamp_arm(
    load_ratio,
    *,
    backend="auto",
    preset="catapult_short",
    rod_weight=False,
    rod_mass_ratio=0.02,
    damping=None,
    **model_kwargs,
):
    """ArmModel of Part I (slide locked, clamp position servo) at the given P/Pcr.

    rod_mass_ratio : rod mass / tip mass (None: the preset's strip, rho w t l).
    damping : a Damping (default: the FE Rayleigh damping plus a critical tip damper, zeta = 1,
        which only speeds up settling and does not change equilibria).
    """
    if not (isinstance(load_ratio, (int, float)) and math.isfinite(load_ratio) and load_ratio > 0):
        raise ValueError(f"load_ratio must be a finite number > 0, got {load_ratio!r}")
    damping = Damping(1e-2, 5e-3, 1.0) if damping is None else damping
    params = ArmParams.from_load_ratio(float(load_ratio), preset=preset, damping=damping)
    if rod_mass_ratio is not None:
        if not (rod_mass_ratio > 0 and math.isfinite(rod_mass_ratio)):
            raise ValueError(f"rod_mass_ratio must be > 0 or None, got {rod_mass_ratio!r}")
        model_kwargs.setdefault("rod_mass", rod_mass_ratio * params.tip_mass)
    return ArmModel(
        params, backend=backend, slide="locked", clamp_control="position", rod_weight=rod_weight, **model_kwargs
    )


@dataclasses.dataclass(frozen=True)
class StaticResult:
    """Settled configuration at clamp angle ``alpha``.

    tip : (x/l, y/l); clamp_moment : M(0)/(P l); shape : (n, 2) rod vertices / l;
    residual_speed : largest tip speed at the end of settling / (l / T); out_of_plane : max |z| / l.
    """

    load_ratio: float
    alpha: float
    tip: np.ndarray
    clamp_moment: float
    shape: np.ndarray
    residual_speed: float
    out_of_plane: float
    backend: str
    n_elements: int


def _ramp(arm, alpha_from, alpha_to, duration, record=None):
    """Drive the clamp servo smoothly (cosine ramp) from alpha_from to alpha_to in ``duration`` s."""
    n = max(1, int(round(duration / arm.timestep)))
    for i in range(1, n + 1):
        s = i / n
        arm.set_clamp_target(alpha_from + (alpha_to - alpha_from) * 0.5 * (1.0 - math.cos(math.pi * s)))
        arm.step()
        if record is not None:
            record()
    arm.check()


def static_equilibrium(load_ratio, alpha, backend="auto", *, rotate_periods=6.0, settle_periods=6.0, **model_kwargs):
    """Settled configuration reached by rotating slowly from alpha = 0 to ``alpha`` [rad].

    The clamp turns with a cosine ramp over ``rotate_periods`` 2 pi T, then holds for
    ``settle_periods`` 2 pi T (T = sqrt(m l^3 / 3B)). Other keywords go to ``make_clamp_arm``.
    """
    if not (isinstance(alpha, (int, float)) and math.isfinite(alpha)):
        raise ValueError(f"alpha must be a finite angle [rad], got {alpha!r}")
    arm = make_clamp_arm(load_ratio, backend=backend, **model_kwargs)
    p = arm.params
    period = 2.0 * math.pi * p.time_scale
    arm.reset(alpha=0.0)
    _ramp(arm, 0.0, float(alpha), rotate_periods * period)
    n_settle = max(1, int(round(settle_periods * period / arm.timestep)))
    arm.step(n_settle)
    arm.check()
    ell = p.length
    return StaticResult(
        load_ratio=float(load_ratio),
        alpha=arm.clamp_angle(),
        tip=arm.tip_position() / ell,
        clamp_moment=arm.clamp_moment() / (p.load * ell),
        shape=arm.rod_shape() / ell,
        residual_speed=float(np.linalg.norm(arm.tip_velocity())) * p.time_scale / ell,
        out_of_plane=arm.out_of_plane() / ell,
        backend=arm.backend,
        n_elements=arm.n_elements,
    )


@dataclasses.dataclass(frozen=True)
class RotationResult:
    """Time series of a constant-speed clamp rotation (arrays of shape (n,)).

    t [s]; alpha [rad] (measured hinge angle); tip (n, 2) / l; clamp_moment M(0)/(P l);
    tip_acceleration |a_tip| / g; snap_angle [rad] or None; snap_index (sample) or None;
    out_of_plane : max |z| / l over the run.
    """

    load_ratio: float
    omega: float
    t: np.ndarray
    alpha: np.ndarray
    tip: np.ndarray
    clamp_moment: np.ndarray
    tip_acceleration: np.ndarray
    snap_angle: float | None
    snap_index: int | None
    out_of_plane: float


def detect_snap(alpha, clamp_moment, tip_acceleration, threshold=0.2, quiet=0.005):
    """Snap-back as in the thesis (ch. 7): a sign change of M(0) that comes with an acceleration peak.

    Scans the sign changes of M(0) in order; the first one with max |a_tip| / g > ``threshold``
    within the dynamic event around it is the snap. The snap angle is the clamp angle at the onset
    of that event: the last sample before the acceleration peak at which |a_tip| / g is still below
    ``quiet`` (the rod leaves the quasi-static branch there; the clamp turns by only omega
    times the jump duration meanwhile). Returns (snap_angle, index) or (None, None).
    """
    m = np.asarray(clamp_moment)
    a = np.asarray(tip_acceleration)
    changes = np.flatnonzero(np.sign(m[:-1]) * np.sign(m[1:]) < 0)
    for i in changes:
        lo = max(0, i - 2000)
        hi = min(len(a), i + 2000)
        window = a[lo:hi]
        if window.size and window.max() > threshold:
            peak = lo + int(np.argmax(window))
            calm = np.flatnonzero(a[:peak] < quiet)
            onset = int(calm[-1]) if calm.size else peak
            return float(alpha[onset]), onset
    return None, None


def rotate_clamp(
    load_ratio,
    alpha_end,
    omega=None,
    backend="auto",
    *,
    alpha_start=0.0,
    approach_periods=6.0,
    sample_every=1,
    damping=None,
    **model_kwargs,
):
    """Slow constant-speed rotation of the clamp from ``alpha_start`` to ``alpha_end`` [rad].

    The rod is first brought quasi-statically (cosine ramp, critical tip damping) from alpha = 0 to
    ``alpha_start`` on the stable branch, then the clamp turns at ``omega`` [rad/s] (default
    0.01 / T) with the FE Rayleigh damping plus a tip damper of ratio ``damping`` (default 0.2). The
    snap is detected by ``detect_snap``. Tip acceleration is the finite difference of the tip
    velocity over one step.
    """
    if not (isinstance(alpha_end, (int, float)) and math.isfinite(alpha_end) and alpha_end > alpha_start):
        raise ValueError(f"alpha_end must be a finite angle > alpha_start = {alpha_start} [rad], got {alpha_end!r}")
    arm = make_clamp_arm(load_ratio, backend=backend, damping=Damping(1e-2, 5e-3, 1.0), **model_kwargs)
    p = arm.params
    T = p.time_scale
    omega = 0.01 / T if omega is None else float(omega)
    if not (math.isfinite(omega) and omega > 0):
        raise ValueError(f"omega must be > 0 [rad/s], got {omega!r}")
    arm.reset(alpha=0.0)
    if alpha_start != 0.0:
        _ramp(arm, 0.0, float(alpha_start), approach_periods * 2.0 * math.pi * T)
        arm.step(int(round(approach_periods * 2.0 * math.pi * T / arm.timestep)))
    # Switch to the experiment's damping for the rotation itself.
    arm.set_tip_damping_ratio(0.2 if damping is None else damping)

    dt = arm.timestep
    # The clamp speed rises to omega with time constant T/2, so that the start does not kick the rod:
    # target(t) = alpha_start + omega (t - tau (1 - exp(-t / tau))), which lags the ramp by tau.
    tau = 0.5 * T
    n = int(math.ceil((alpha_end - alpha_start) / (omega * dt))) + int(math.ceil(tau / dt))
    k = max(1, int(sample_every))
    n_rec = n // k + 1
    t = np.empty(n_rec)
    alpha = np.empty(n_rec)
    tip = np.empty((n_rec, 2))
    moment = np.empty(n_rec)
    accel = np.empty(n_rec)
    oop = 0.0
    scale_m = 1.0 / (p.load * p.length)
    v_prev = arm.tip_velocity()
    j = 0
    t0 = arm.time
    for i in range(n + 1):
        s = arm.time - t0 + dt
        arm.set_clamp_target(alpha_start + omega * (s - tau * (1.0 - math.exp(-s / tau))))
        arm.step()
        v = arm.tip_velocity()
        if i % k == 0 and j < n_rec:
            t[j] = arm.time - t0
            alpha[j] = arm.clamp_angle()
            tip[j] = arm.tip_position() / p.length
            moment[j] = arm.clamp_moment() * scale_m
            accel[j] = np.linalg.norm(v - v_prev) / dt / p.gravity
            j += 1
            if j % 256 == 0:
                arm.check()
                oop = max(oop, arm.out_of_plane())
        v_prev = v
    arm.check()
    oop = max(oop, arm.out_of_plane())
    t, alpha, tip, moment, accel = t[:j], alpha[:j], tip[:j], moment[:j], accel[:j]
    snap, idx = detect_snap(alpha, moment, accel)
    return RotationResult(
        load_ratio=float(load_ratio),
        omega=omega,
        t=t,
        alpha=alpha,
        tip=tip,
        clamp_moment=moment,
        tip_acceleration=accel,
        snap_angle=snap,
        snap_index=idx,
        out_of_plane=oop / p.length,
    )
