"""Rotating-clamp experiments on the -v0 rod against the analysis: compass (P < Pcr) and snap-back (P > Pcr).

The chain rod, the default, has the same bars in tests/test_models_chain.py."""

import math

import numpy as np
import pytest

from softarm_env.elastica import clamp
from softarm_env.experiments import detect_snap, rotate_clamp
from softarm_env.models import ArmParams

SNAP_TOL = 0.02 * math.pi
N_SNAP = 20  # the 0.02 pi bar is met with margin at this resolution (see README of the report)


def _omega(load_ratio, omega_t):
    """Clamp speed [rad/s] with omega T = omega_t, T = sqrt(m l^3 / 3B)."""
    return omega_t / ArmParams.from_load_ratio(load_ratio).time_scale


def test_compass_closed_curve_without_snap():
    r = 0.5
    run = rotate_clamp(r, 2 * math.pi, omega=_omega(r, 0.03), backend=None, n_elements=N_SNAP, sample_every=20)
    assert run.snap_angle is None
    # The path: distance of every simulated tip sample to the analytical closed curve (dense).
    traj = clamp.compass_trajectory(r, n=4001)
    curve = np.column_stack([traj.x, traj.y])
    dist = np.sqrt(((run.tip[:, None, :] - curve[None, :, :]) ** 2).sum(-1)).min(axis=1)
    assert dist.max() < 5e-3, f"max distance to the compass curve {dist.max():.2e} l"
    # Closed: after a full turn the tip is back where it started (straight down).
    assert run.alpha[-1] == pytest.approx(2 * math.pi, abs=1e-2)
    assert run.tip[-1] == pytest.approx(run.tip[0], abs=1e-2)  # lag of ~omega T at the slow turn
    # Radius: drops at most about 6 % below l for P < Pcr (docs/design.md).
    radius = np.hypot(run.tip[:, 0], run.tip[:, 1])
    assert 0.9 < radius.min() < 1.0
    assert run.tip_acceleration.max() < 0.1
    assert run.out_of_plane < 1e-6


def _snap(r, omega_t, n=N_SNAP):
    a_s = clamp.snap_angle(r)
    run = rotate_clamp(
        r, a_s + 0.1 * math.pi, omega=_omega(r, omega_t), alpha_start=a_s - 0.12 * math.pi, backend=None, n_elements=n
    )
    assert run.snap_angle is not None, f"no snap detected at P/Pcr = {r}"
    assert run.out_of_plane < 1e-6
    return run.snap_angle, a_s


def test_snap_angle_and_speed_independence():
    """P/Pcr = 3: alpha_s within 0.02 pi; halving a slow speed changes it by < 0.005 pi."""
    s1, a_s = _snap(3.0, 0.02)
    s2, _ = _snap(3.0, 0.01)
    assert abs(s1 - a_s) < SNAP_TOL, f"{s1 / math.pi:.4f} pi vs {a_s / math.pi:.4f} pi"
    assert abs(s2 - a_s) < SNAP_TOL
    assert abs(s1 - s2) < 0.005 * math.pi


@pytest.mark.slow
@pytest.mark.parametrize("load_ratio, omega_t", [(1.5, 0.002), (5.0, 0.01), (8.0, 0.01)])
def test_snap_angle_sweep(load_ratio, omega_t):
    # Near P = Pcr the fold is weak: the rod leaves the branch slowly, so the delay of the snap
    # behind alpha_s at a given omega T is larger; quasi-static there needs omega T = 0.002.
    s, a_s = _snap(load_ratio, omega_t)
    assert abs(s - a_s) < SNAP_TOL, f"{s / math.pi:.4f} pi vs {a_s / math.pi:.4f} pi"


@pytest.mark.slow
def test_snap_speed_independence_at_8():
    s1, a_s = _snap(8.0, 0.01)
    s2, _ = _snap(8.0, 0.005)
    assert abs(s1 - s2) < 0.005 * math.pi


def test_detect_snap_logic():
    alpha = np.linspace(0, 1, 101)
    # A quasi-static sign change without an acceleration peak is not a snap (the compass at alpha = pi).
    m = np.linspace(-1, 1, 101)
    assert detect_snap(alpha, m, np.zeros(101)) == (None, None)
    # A jump of M(0) with an acceleration peak is; the onset is the last quiet sample before it.
    m = np.where(alpha < 0.6, -1.0, 1.0)
    acc = np.zeros(101)
    acc[58:63] = [0.2, 1.0, 3.0, 1.0, 0.2]
    s, i = detect_snap(alpha, m, acc)
    assert i == 57 and s == pytest.approx(alpha[57])
