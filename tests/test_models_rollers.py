"""The roller sleeve (thesis ch. 14): the rod held by frictionless near-rigid contacts only.

Checks, each against a quantity the simulation does not contain:
* the contact identity of ``models.rollers`` eq. (1), F = M_e^2/(2B) + P [cos a - cos(a + d)]
  - M_c^2/(2B), for the axial sum of the roller forces (the configurational force, measured);
* the feed force against the held elastica of ``experiments.sleeve.predicted_feed_force`` at the
  measured exit direction a + d;
* the penetration of the contacts;
* nothing is applied: qfrc_applied and xfrc_applied stay zero;
* free release outcomes against the analytical transition load p_tr(a) (slow).

The chain's hinges make the held force cog with the hinges' position relative to the exit roller
(a roller pressing on a kink of the chain has an axial reaction the smooth rod lacks; amplitude
~ 0.4 (h / pitch) M_e^2/(2B), a sawtooth of period h; see models.rollers), so forces are averaged over a slow feed sweep
of one segment, back and forth.
"""

import math

import mujoco
import numpy as np
import pytest

from softarm_env.models import ArmModel, ArmParams, Damping, build_spec
from softarm_env.models.rollers import RollerGeometry
from softarm_env.models.sleeves import SLEEVES


def _hold_arm(p, n_elements, timestep, **kw):
    prm = ArmParams.from_p(p, damping=Damping(1e-2, 5e-3, 1.0))
    return ArmModel(
        prm,
        backend="chain",
        slide="feed",
        sleeve="rollers",
        timestep=timestep,
        n_elements=n_elements,
        rod_mass=0.02 * prm.tip_mass,
        **kw,
    )


def _sweep(p, alpha_deg, *, n_elements, timestep, settle_s=2.5, sweep_s=2.0, sample_every=5, **kw):
    """Hold, then sweep the feed target over one segment [l0 - h/2, l0 + h/2] and back; sample the readings.

    Returns a dict of arrays (per sample): l, F (contact sum), identity (right side of eq. 1),
    feed (feed force / P), tilt d, penetration, applied (max |qfrc_applied|, |xfrc_applied|).
    """
    arm = _hold_arm(p, n_elements, timestep, **kw)
    prm = arm.params
    a = math.radians(alpha_deg)
    h, ell0, b, load = arm.element_length, prm.length, prm.bending_stiffness, prm.load
    arm.reset(alpha=math.pi - a, length=ell0 - h / 2)
    arm.step(int(round(settle_s / timestep)))
    n = int(round(sweep_s / timestep))
    out = {k: [] for k in ("l", "F", "identity", "feed", "tilt", "penetration", "applied")}
    for i in range(2 * n):
        s = (i + 1) / n if i < n else 2.0 - (i + 1) / n  # triangle 0 -> 1 -> 0
        arm.set_feed_target(ell0 - h / 2 + h * s)
        arm.step()
        if i % sample_every:
            continue
        f = arm.configurational_force()
        me, d, mc = arm.exit_moment(), arm.exit_tilt(), arm.carriage_moment()
        out["l"].append(arm.outer_length())
        out["F"].append(f)
        out["identity"].append(me * me / (2 * b) + load * (math.cos(a) - math.cos(a + d)) - mc * mc / (2 * b))
        out["feed"].append(arm.feed_force() / load)
        out["tilt"].append(d)
        out["penetration"].append(arm.roller_penetration())
        out["applied"].append(max(np.abs(arm.data.qfrc_applied).max(), np.abs(arm.data.xfrc_applied).max()))
    arm.check()
    res = {k: np.asarray(v) for k, v in out.items()}
    res["arm"] = arm
    return res


def _predicted_feed(res, p, alpha_deg):
    """(predicted, measured) feed force / P over the sweep.

    Measured: the mean over every sample. Predicted: predicted_feed_force at the sweep's mean load
    p (l/l0)^2 and mean exit direction a + d; the prediction is smooth in both, and the sweep is
    symmetric, so the mean of the prediction differs from this by O((h/l)^2) and the variance of d.
    """
    from softarm_env.experiments.sleeve import predicted_feed_force

    ell0 = res["arm"].params.length
    p_mean = float(np.mean(p * (res["l"] / ell0) ** 2))
    pred = predicted_feed_force(p_mean, math.radians(alpha_deg) + float(res["tilt"].mean()))[0]
    return float(pred), float(res["feed"].mean())


# --------------------------------------------------------------------------------------------------
# Construction and validation


def test_rollers_option_validation():
    prm = ArmParams.from_p(2.0)
    assert "rollers" in SLEEVES
    with pytest.raises(ValueError, match="timestep"):
        build_spec(prm, slide="feed", sleeve="rollers", timestep=2e-3)
    with pytest.raises(ValueError, match="chain"):
        build_spec(prm, backend="flex", slide="feed", sleeve="rollers", timestep=5e-4)
    with pytest.raises(ValueError, match="slide"):
        build_spec(prm, slide="locked", sleeve="rollers", timestep=5e-4)
    with pytest.raises(ValueError, match="n_pairs"):
        build_spec(prm, slide="free", sleeve="rollers", timestep=5e-4, rollers=dict(n_pairs=7))
    with pytest.raises(ValueError, match="rollers"):
        build_spec(prm, slide="free", sleeve="ideal", rollers=dict(n_pairs=12))


def test_rollers_geometry_and_contact_filter():
    prm = ArmParams.from_p(2.0)
    arm = ArmModel(prm, backend="chain", slide="free", sleeve="rollers", timestep=1e-3, n_elements=10)
    m = arm.model
    names = [mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, g) or "" for g in range(m.ngeom)]
    rollers = [g for g, n in enumerate(names) if n.startswith("roller_")]
    assert len(rollers) == 66
    sleeve = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "sleeve")
    assert all(m.geom_bodyid[g] == sleeve for g in rollers)
    # Axial stations: the exit pair at x = 0, the innermost at -825 mm; axes at +-(t/2 + 0.5 mm + 10 mm).
    x = sorted({round(float(m.geom_pos[g][0]), 9) for g in rollers})
    assert x[0] == pytest.approx(-0.825) and x[-1] == pytest.approx(0.0) and len(x) == 33
    y = {round(abs(float(m.geom_pos[g][1])), 9) for g in rollers}
    assert y == {round(prm.thickness / 2 + 5e-4 + 0.01, 9)}
    assert all(m.geom_size[g][0] == pytest.approx(0.01) for g in rollers)
    rod = [g for g, n in enumerate(names) if n.startswith("rod_geom_")]
    # Rod geoms collide with rollers only: no rod-rod pair and no other colliding geom.
    for g in range(m.ngeom):
        for r in rod:
            collide = (m.geom_contype[g] & m.geom_conaffinity[r]) or (m.geom_contype[r] & m.geom_conaffinity[g])
            assert bool(collide) == (g in rollers), names[g]
    assert all(m.geom_condim[g] == 1 for g in rollers + rod)
    # Every hinge is the bulk spring B/h: no profile at the exit.
    k = [m.jnt_stiffness[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"rod_hinge_{i}")] for i in range(len(rod))]
    assert np.allclose(k, prm.bending_stiffness / arm.element_length, rtol=1e-12)
    assert arm.layout["rollers"] == RollerGeometry(span=0.825)


def test_feed_force_is_the_force_applied_by_the_discrete_integrator():
    """Under integrator="discrete" the servo acts at the end-of-step state; actuator_force is the start-of-step law."""
    xml = """<mujoco><option timestep="0.01" integrator="discrete" gravity="0 0 0"/><worldbody><body>
      <joint name="s" type="slide" axis="1 0 0"/><geom type="sphere" size="0.1" mass="2"/></body></worldbody>
      <actuator><general joint="s" gainprm="50" biasprm="0 -50 -8" biastype="affine"/></actuator></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.ctrl[0], d.qvel[0] = 1.0, 0.3
    mujoco.mj_forward(m, d)
    v0 = float(d.qvel[0])
    mujoco.mj_step(m, d)
    applied = 2.0 * (float(d.qvel[0]) - v0) / m.opt.timestep
    end_law = 50.0 * (1.0 - float(d.qpos[0])) - 8.0 * float(d.qvel[0])
    assert applied == pytest.approx(end_law, rel=1e-9)
    assert abs(float(d.actuator_force[0]) - applied) > 1.0  # the start-of-step value is not what acted
    # ArmModel's reading follows the same law on the slide of the roller sleeve.
    arm = _hold_arm(2.0, 10, 1e-3)
    arm.reset(alpha=math.pi - math.radians(45))
    arm.set_feed_target(arm.outer_length() + 1e-3)
    arm.step(3)
    kp, kv, lim = arm.layout["servo"]["feed"]
    law = kp * (arm.data.ctrl[arm._feed_act] - arm.outer_length()) - kv * arm.outer_length_rate()
    assert arm.feed_force() == pytest.approx(min(max(law, -lim), lim), rel=1e-12)


# --------------------------------------------------------------------------------------------------
# Held rod: identity, feed force, penetration, nothing applied


def _check_hold(res, p, alpha_deg, identity_tol, feed_tol):
    f_mean, id_mean = float(res["F"].mean()), float(res["identity"].mean())
    assert abs(f_mean - id_mean) <= identity_tol * id_mean, (f_mean, id_mean)
    pred, meas = _predicted_feed(res, p, alpha_deg)
    assert abs(meas - pred) <= feed_tol, (meas, pred)
    assert res["penetration"].max() < 10e-6
    assert res["penetration"].max() > 0.0  # the rod does lean on the rollers
    assert res["applied"].max() == 0.0
    return f_mean, id_mean, meas, pred


def test_hold_sweep_short():
    """p = 2, a = 45 deg, 40 segments over l0: bars 1-3 and zero applied forces (default suite)."""
    res = _sweep(2.0, 45.0, n_elements=40, timestep=1e-3, settle_s=2.5, sweep_s=1.5)
    _check_hold(res, 2.0, 45.0, identity_tol=0.01, feed_tol=0.01)
    # The tilt is the clearance's: clearance / pitch + M_e pitch / (3B) is 3-5 deg here.
    assert 0.03 < res["tilt"].mean() < 0.1


@pytest.mark.slow
@pytest.mark.parametrize("p, alpha_deg", [(2.0, 45.0), (1.0, 30.0), (3.0, 20.0)])
def test_hold_sweep(p, alpha_deg):
    res = _sweep(p, alpha_deg, n_elements=80, timestep=1e-3, settle_s=2.5, sweep_s=2.0)
    _check_hold(res, p, alpha_deg, identity_tol=0.01, feed_tol=0.01)


# --------------------------------------------------------------------------------------------------
# Free release


@pytest.mark.slow
@pytest.mark.parametrize("alpha_deg", [15.0, 30.0, 45.0, 60.0])
@pytest.mark.parametrize("factor, expected", [(0.5, "injection"), (1.5, "ejection")])
def test_release_outcome(alpha_deg, factor, expected):
    from softarm_env.experiments.sleeve import release_in_sleeve

    # p_tr(alpha) of softarm_env.elastica.transition_load at zeta = 0.04 (its docstring values).
    p_tr = {15.0: 9.865, 30.0: 3.739, 45.0: 1.840, 60.0: 0.9458}[alpha_deg]
    r = release_in_sleeve(
        factor * p_tr, math.radians(alpha_deg), 0.04, backend="chain", sleeve="rollers", timestep=5e-4, n_elements=80
    )
    assert r.outcome == expected


@pytest.mark.slow
def test_release_impact_dissipation():
    """Energy lost in an ejection beyond the tip damper's work (scripts/roller_dissipation.py).

    p = 4.5, a = 30 deg, zeta = 0.04, 40 segments over l0, dt = 0.5 ms. Measured: the rollers lose
    5.1 times the damper's work (the kinks of the chain striking the rollers), the ideal sleeve 2.5
    (time discretisation at its exit); with a 2 ms contact time constant the rollers lose 10.
    """
    import importlib.util
    import pathlib

    path = pathlib.Path(__file__).resolve().parents[1] / "scripts" / "roller_dissipation.py"
    spec = importlib.util.spec_from_file_location("roller_dissipation", path)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    kw = dict(n_elements=40, timestep=5e-4, zeta=0.04)
    rollers = mod.release_energy(4.5, 30.0, sleeve="rollers", **kw)
    ideal = mod.release_energy(4.5, 30.0, sleeve="ideal", **kw)
    assert rollers["outcome"] == ideal["outcome"] == "ejection"
    assert 0.0 < ideal["extra_over_damper"] < rollers["extra_over_damper"] < 7.0


# --------------------------------------------------------------------------------------------------
# The ideal sleeve against the device (the ideal sleeve's exit force is a constitutive law; the
# rollers are the mechanics it stands for)


def _ideal_feed_at(p, alpha):
    from softarm_env.experiments.sleeve import hold_in_sleeve

    return hold_in_sleeve(p, alpha, backend="chain", sleeve="ideal", n_elements=40).feed_force


def _check_ideal_against_rollers(res, p, alpha_deg):
    """The ideal sleeve held at the rollers' exit direction a + d gives the rollers' feed force, 1 % of P."""
    ell0 = res["arm"].params.length
    p_mean = float(np.mean(p * (res["l"] / ell0) ** 2))
    ideal = _ideal_feed_at(p_mean, math.radians(alpha_deg) + float(res["tilt"].mean()))
    assert float(res["feed"].mean()) == pytest.approx(ideal, abs=0.01)


def test_ideal_sleeve_feed_force_matches_the_rollers_short():
    res = _sweep(2.0, 45.0, n_elements=40, timestep=1e-3, settle_s=2.5, sweep_s=1.5)
    _check_ideal_against_rollers(res, 2.0, 45.0)


@pytest.mark.slow
@pytest.mark.parametrize("p, alpha_deg", [(2.0, 45.0), (1.0, 30.0), (3.0, 20.0)])
def test_ideal_sleeve_feed_force_matches_the_rollers(p, alpha_deg):
    res = _sweep(p, alpha_deg, n_elements=80, timestep=1e-3, settle_s=2.5, sweep_s=2.0)
    _check_ideal_against_rollers(res, p, alpha_deg)


def _first_turn(ell):
    """Index of the first turning point of ell(t) (the last sample if it never turns)."""
    s = np.sign(np.diff(ell))
    turns = np.nonzero(s[1:] != s[:-1])[0]
    return int(turns[0] + 1) if len(turns) else len(ell) - 1


def _release_pair(p, alpha, tau_max=60.0):
    from softarm_env.experiments.sleeve import release_in_sleeve

    kw = dict(backend="chain", n_elements=80, timestep=5e-4, sample_every=4, tau_max=tau_max)
    return (
        release_in_sleeve(p, alpha, 0.04, sleeve="rollers", **kw),
        release_in_sleeve(p, alpha, 0.04, sleeve="ideal", **kw),
    )


def _check_release_curves(rollers, ideal):
    """lambda(tau) of the ideal sleeve within 5 % of l0 of the rollers' up to their first turning point."""
    k = _first_turn(rollers.ell)
    lam = np.interp(rollers.tau[: k + 1], ideal.tau, ideal.ell)
    assert np.abs(lam - rollers.ell[: k + 1]).max() < 0.05


def test_ideal_sleeve_release_follows_the_rollers_short():
    """alpha = 30 deg, p = 1.5 p_tr, up to the first turning point (tau ~ 1.3; measured 0.006 l0)."""
    rollers, ideal = _release_pair(1.5 * 3.739, math.radians(30.0), tau_max=2.0)
    _check_release_curves(rollers, ideal)


@pytest.mark.slow
@pytest.mark.parametrize("alpha_deg", [15.0, 30.0, 45.0, 60.0])
@pytest.mark.parametrize("factor", [0.5, 1.5])
def test_ideal_sleeve_release_matches_the_rollers(alpha_deg, factor):
    """Same outcome, and lambda(tau) within 5 % of l0 up to the first turning point (80 segments;
    measured 0.040, 0.036 l0 for the injections at 30, 45 deg; 40 segments give 0.11 at 30 deg)."""
    p_tr = {15.0: 9.865, 30.0: 3.739, 45.0: 1.840, 60.0: 0.9458}[alpha_deg]
    rollers, ideal = _release_pair(factor * p_tr, math.radians(alpha_deg))
    assert rollers.outcome == ideal.outcome
    _check_release_curves(rollers, ideal)
