"""The chain rod (hinge chain, models/chain.py) against the closed-form elastica, at its default resolution.

Bars (README, MuJoCo models): static tip within 0.5 % of l for P/Pcr 0.1-8 on the stable branch;
alpha_s within 0.02 pi at P/Pcr 1.5, 3, 5 and 8; the compass closed; out-of-plane drift below
1e-6 l; convergence order about 2. The sweeps are ``-m slow``; the default suite runs a short
version of each.
"""

import math

import mujoco
import numpy as np
import pytest

from softarm_env.elastica import clamp
from softarm_env.elastica.massless import massless_rod_rotation
from softarm_env.experiments import rotate_clamp, static_equilibrium
from softarm_env.models import DEFAULT_ELEMENTS, ArmModel, ArmParams, build_spec
from softarm_env.models.backends import v0_backend
from softarm_env.models.chain import hinge_compliance_length, hinge_stiffness

TIP_TOL = 5e-3  # of l
SNAP_TOL = 0.02 * math.pi
OUT_OF_PLANE_TOL = 1e-6  # of l
N = DEFAULT_ELEMENTS["chain"]


def _alpha(load_ratio, fraction):
    return fraction * (clamp.snap_angle(load_ratio) if load_ratio > 1.0 else 2 * math.pi)


def _tip_error(load_ratio, alpha, **kw):
    sim = static_equilibrium(load_ratio, alpha, backend="chain", **kw)
    ref = clamp.stable_equilibrium(load_ratio, alpha)
    assert sim.out_of_plane < OUT_OF_PLANE_TOL
    assert sim.clamp_moment == pytest.approx(ref.clamp_moment, abs=1e-2)
    return float(np.hypot(*(sim.tip - ref.tip)))


def test_auto_picks_chain_and_bending_length_is_l():
    prm = ArmParams.from_load_ratio(3.0)
    arm = ArmModel(prm)
    assert arm.backend == "chain" and arm.n_elements == N
    h = arm.element_length
    assert N * h == pytest.approx(prm.length, rel=1e-12)
    m = arm.model
    k = [m.jnt_stiffness[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"rod_hinge_{i}")] for i in range(N)]
    b = prm.bending_stiffness
    assert k[0] == pytest.approx(2 * b / h) and k[1:] == pytest.approx([b / h] * (N - 1))
    arm.reset(alpha=0.7)
    assert np.hypot(*arm.tip_position()) == pytest.approx(prm.length, rel=1e-9)
    # Every segment carries its own mass; the rod's weight is compensated as the analysis assumes.
    seg = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "rod_seg_3")
    assert m.body_mass[seg] == pytest.approx(prm.density * prm.width * prm.thickness * h)
    assert m.body_gravcomp[seg] == 1.0


def test_hinge_compliance_is_a_partition_of_the_outer_length():
    """Sum of the compliance lengths c_i = h Phi(xi_i/h) is l - h/2 at every clamp position (eq. 1)."""
    h, total = 0.01, 0.3
    for ell in np.linspace(0.1, 0.2, 37):
        xi = h * np.arange(30) - (total - ell)
        c = h * np.array([hinge_compliance_length(x / h) for x in xi])
        assert c.sum() == pytest.approx(ell - h / 2, abs=1e-12)
    assert hinge_stiffness(0.0, h, 2.0) == pytest.approx(2 * 2.0 / h)
    assert hinge_stiffness(-5 * h, h, 2.0) > 1e3 * 2.0 / h


def test_backend_and_sleeve_errors_are_clear():
    prm = ArmParams.from_load_ratio(1.0)
    with pytest.raises(ValueError, match="sleeve"):
        build_spec(prm, backend="chain", slide="feed", sleeve="glass")
    # The -v0 rods: the flex slides in its own spring channel, the cable cannot slide at all.
    with pytest.raises(ValueError, match="sleeve" if v0_backend() == "flex" else "slide"):
        build_spec(prm, backend=v0_backend(), slide="feed", sleeve="ideal")


@pytest.mark.parametrize("load_ratio, fraction", [(0.1, 0.3), (3.0, 0.9), (8.0, 0.25), (8.0, 0.9)])
def test_static_tip_default_resolution(load_ratio, fraction):
    err = _tip_error(load_ratio, _alpha(load_ratio, fraction))
    assert err < TIP_TOL, f"tip error {err:.2e} l"


@pytest.mark.slow
@pytest.mark.parametrize("load_ratio", [0.1, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0])
@pytest.mark.parametrize("fraction", [0.25, 0.5, 0.75, 0.9])
def test_static_tip_sweep(load_ratio, fraction):
    if load_ratio == 1.0 and fraction == 0.5:
        fraction = 0.45  # alpha = pi at P = Pcr is the bifurcation point of the straight rod
    err = _tip_error(load_ratio, _alpha(load_ratio, fraction))
    assert err < TIP_TOL, f"tip error {err:.2e} l"


def test_convergence_order_is_two():
    """P/Pcr = 1, alpha = pi/2: the tip error falls as N^-2 (measured 1.95 from N = 10 to 20)."""
    errs = [_tip_error(1.0, math.pi / 2, n_elements=n) for n in (10, 20)]
    order = math.log(errs[0] / errs[1]) / math.log(2.0)
    assert 1.8 < order < 2.3, f"errors {errs}, observed order {order:.2f}"


@pytest.mark.slow
@pytest.mark.parametrize("load_ratio", [3.0, 5.0])
def test_convergence_order_near_the_fold(load_ratio):
    alpha = 0.9 * clamp.snap_angle(load_ratio)
    errs = [_tip_error(load_ratio, alpha, n_elements=n) for n in (10, 20, 40)]
    orders = [math.log(errs[i] / errs[i + 1]) / math.log(2.0) for i in range(2)]
    assert min(orders) > 1.6, f"errors {errs}, orders {orders}"


def _omega(load_ratio, omega_t):
    return omega_t / ArmParams.from_load_ratio(load_ratio).time_scale


def _snap_error(load_ratio, omega_t):
    a_s = clamp.snap_angle(load_ratio)
    run = rotate_clamp(
        load_ratio,
        a_s + 0.1 * math.pi,
        omega=_omega(load_ratio, omega_t),
        alpha_start=a_s - 0.12 * math.pi,
        backend="chain",
    )
    assert run.snap_angle is not None, f"no snap detected at P/Pcr = {load_ratio}"
    assert run.out_of_plane < OUT_OF_PLANE_TOL
    return abs(run.snap_angle - a_s)


def test_snap_angle_default_resolution():
    err = _snap_error(3.0, 0.02)
    assert err < SNAP_TOL, f"alpha_s off by {err / math.pi:.4f} pi"


@pytest.mark.slow
@pytest.mark.parametrize("load_ratio, omega_t", [(1.5, 0.002), (5.0, 0.01), (8.0, 0.01)])
def test_snap_angle_sweep(load_ratio, omega_t):
    err = _snap_error(load_ratio, omega_t)
    assert err < SNAP_TOL, f"alpha_s off by {err / math.pi:.4f} pi"


def test_compass_stays_closed():
    r = 0.5
    run = rotate_clamp(r, 2 * math.pi, omega=_omega(r, 0.03), backend="chain", sample_every=20)
    assert run.snap_angle is None
    traj = clamp.compass_trajectory(r, n=4001)
    curve = np.column_stack([traj.x, traj.y])
    dist = np.sqrt(((run.tip[:, None, :] - curve[None, :, :]) ** 2).sum(-1)).min(axis=1)
    assert dist.max() < TIP_TOL, f"max distance to the compass curve {dist.max():.2e} l"
    assert run.tip[-1] == pytest.approx(run.tip[0], abs=1e-2)
    assert run.out_of_plane < OUT_OF_PLANE_TOL


@pytest.mark.slow
@pytest.mark.parametrize("load_ratio", [1.5, 3.0, 5.0])
def test_dynamic_snap_at_the_experiment_clamp_speed_agrees_with_the_flex_rod_and_the_massless_model(load_ratio):
    """omega = 0.014 rad/s (thesis ch. 7), the preset's real strip: the chain and flex rods snap at
    the same clamp angle (measured within 0.001 pi of each other), within 0.02 pi of alpha_s; the
    massless-rod model of thesis ch. 6.1 leaves the quasi-static branch at the same angle
    (measured within 0.0006 pi), and at P/Pcr = 1.5, inside its range, it follows the whole snap
    with a peak tip acceleration within 15 % of the chain's (measured 0.61 g against 0.57 g; the
    flex rod's 0.40 g)."""
    a_s = clamp.snap_angle(load_ratio)
    snaps, peaks = {}, {}
    for backend in ("chain", None):
        run = rotate_clamp(
            load_ratio,
            a_s + 0.15 * math.pi,
            omega=0.014,
            alpha_start=a_s - 0.05 * math.pi,
            backend=backend,
            rod_mass_ratio=None,
            sample_every=2,
        )
        assert run.snap_angle is not None
        snaps[backend] = run.snap_angle
        peaks[backend] = run.tip_acceleration[run.snap_index :].max()
    assert abs(snaps["chain"] - a_s) < SNAP_TOL
    assert abs(snaps["chain"] - snaps[None]) < 0.005 * math.pi
    p = ArmParams.from_load_ratio(load_ratio, preset="catapult_short")
    t0 = math.sqrt(p.tip_mass * p.length**3 / p.bending_stiffness)  # T0 of eq. 6.4 [s]
    massless = massless_rod_rotation(load_ratio, a_s - 0.01 * math.pi, a_s + 0.04 * math.pi, omega_t0=0.014 * t0)
    onset = massless.alpha[np.flatnonzero(massless.tip_acceleration > 0.005)[0]]  # detect_snap's quiet level
    assert abs(onset - snaps["chain"]) < 0.002 * math.pi
    if load_ratio < 2.0:  # the model's range (thesis: zeta < 5)
        assert massless.t_lost is None
        assert massless.tip_acceleration.max() == pytest.approx(peaks["chain"], rel=0.15)
