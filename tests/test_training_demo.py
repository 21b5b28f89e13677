"""Pieces of the demo that need no trained agent: the simulated rod energy against the elastica."""

from __future__ import annotations

import math

import numpy as np
import pytest

import softarm_env  # noqa: F401
from softarm_env.demo import _snap_from_energy, simulated_potential_energy


def test_simulated_potential_energy_follows_the_elastica_branch_while_turning_slowly():
    """Quasi-static rotation (position servo, settled): V of the MuJoCo rod vs total_energy of the elastica."""
    from softarm_env.elastica.clamp import stable_tip_angle, total_energy
    from softarm_env.experiments.clamp import static_equilibrium  # noqa: F401  (the same model family)
    from softarm_env.experiments.clamp import make_clamp_arm

    r = 3.0
    arm = make_clamp_arm(r)
    p = arm.params
    arm.reset(alpha=0.0)
    errs = []
    for alpha in (0.5 * math.pi, 1.0 * math.pi, 1.25 * math.pi):
        # Ramp slowly to alpha and settle (critical tip damping of make_clamp_arm).
        a0 = arm.clamp_angle()
        n = int(4.0 / arm.timestep)
        for i in range(n):
            arm.set_clamp_target(a0 + (alpha - a0) * min(1.0, (i + 1) / (0.5 * n)))
            arm.step()
        v_sim = simulated_potential_energy(arm, p.load, arm.clamp_angle())
        v_ela = float(total_energy(r, stable_tip_angle(r, alpha)))
        errs.append(abs(v_sim - v_ela))
    scale = r * math.pi**2 / 4  # omega_l^2 = P l^2 / B, the energy scale of the load term
    # 12 elements: the static tip error is ~1-2 % l, so V agrees to a few % of the load scale.
    assert max(errs) < 0.05 * scale, errs


def test_snap_from_energy_on_a_synthetic_trace():
    alpha = np.linspace(0.0, 2.0 * math.pi, 101)
    v = np.concatenate([np.linspace(0.0, 10.0, 60), np.linspace(10.0, -4.0, 20)[1:], np.linspace(-4.0, -1.0, 22)])
    released = np.zeros(101, dtype=bool)
    out = _snap_from_energy(alpha, v, released)
    assert out["snap_index"] == 59
    assert out["snap_angle_sim"] == pytest.approx(alpha[59])
    assert out["energy_release_sim"] == pytest.approx(14.0)
    none = _snap_from_energy(alpha, v, np.ones(101, dtype=bool))
    assert none["snap_angle_sim"] is None
