r"""The throw against the elastica: the simulated rod's snap angle and released energy.

:func:`throw_trace` runs one catapult episode and records the clamp angle and the potential energy
of the simulated rod (:func:`simulated_potential_energy`); :func:`write_throw_figure` draws it
against the elastica's two stable branches, whose drop at alpha_s is E_R
(``elastica.energy_release``), and the snap angle against alpha_s(P/Pcr) (``elastica.snap_angle``).
"""

from __future__ import annotations

import math

import numpy as np

from ..agent import Agent

__all__ = ["simulated_potential_energy", "throw_trace", "write_throw_figure"]


def simulated_potential_energy(arm, load, alpha):
    r"""V l / B of the simulated rod: (1/2) sum_i dtheta_i^2 / (h_i / l) + (P l^2 / B) y_tip / l.

    The discrete counterpart of ``elastica.clamp.total_energy`` (thesis eq. 2.7 without the rod
    weight): dtheta_i are the turning angles between consecutive edges, starting with the clamp
    tangent (sin alpha, -cos alpha), h_i the Voronoi length of vertex i; y from the clamp.
    """
    p = arm.params
    ell, B = p.length, p.bending_stiffness
    pts = arm.rod_shape()
    if np.hypot(*pts[0]) > 1e-9 * ell:  # the clamp point itself is not a free vertex
        pts = np.vstack([[0.0, 0.0], pts])
    edges = np.diff(pts, axis=0)
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    theta = np.unwrap(
        np.concatenate([[math.atan2(-math.cos(alpha), math.sin(alpha))], np.arctan2(edges[:, 1], edges[:, 0])])
    )
    dtheta = np.diff(theta)
    h = np.concatenate([[0.5 * lengths[0]], 0.5 * (lengths[:-1] + lengths[1:])])
    bending = 0.5 * float(np.sum(dtheta**2 / (h / ell)))
    return bending + load * ell * ell / B * float(arm.tip_position()[1]) / ell


def throw_trace(agent: Agent, seed=1_000_000, policy_factory=None):
    """One seeded catapult episode of ``agent`` with the per-step quantities of the comparison.

    ``policy_factory(env) -> policy`` runs another policy in the agent's env instead (the demo
    uses it for the scripted elastica throw when the agent does not throw).

    Returns a dict of arrays (t [s], alpha [rad], tip / l, moment M(0)/(P l), acceleration / g,
    V l / B while attached, released flag) and scalars (load_ratio, landing_distance / l,
    snap_angle_sim [rad] and energy_release_sim [B/l] from :func:`_snap_from_energy`, or None if
    the rod did not snap while attached).
    """
    env = agent.make_env()
    try:
        u = env.unwrapped
        policy = agent if policy_factory is None else policy_factory(env)
        obs, info = env.reset(seed=int(seed))
        if hasattr(policy, "reset"):
            policy.reset()
        arm = u.arm
        p = arm.params
        ell, g = p.length, p.gravity
        load = u.load_ratio * p.critical_load
        rec = {k: [] for k in ("t", "alpha", "tip", "moment", "accel", "energy", "released")}
        v_prev = np.asarray(info["tip_velocity"])
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy(obs))
            done = term or trunc
            v = np.asarray(info["tip_velocity"])
            rec["t"].append(arm.time)
            rec["alpha"].append(info["clamp_angle"])
            rec["tip"].append(np.asarray(info["tip_position"]) / ell)
            rec["moment"].append(info["clamp_moment"] / (load * ell))
            rec["accel"].append(float(np.hypot(*(v - v_prev))) / u.dt / g)
            rec["released"].append(bool(info["released"]))
            rec["energy"].append(
                np.nan if info["released"] else simulated_potential_energy(arm, load, info["clamp_angle"])
            )
            v_prev = v
        out = {k: np.asarray(v) for k, v in rec.items()}
        out.update(load_ratio=float(u.load_ratio), landing_distance=float(info["landing_distance"]))
        out.update(_snap_from_energy(out["alpha"], out["energy"], out["released"]))
        return out
    finally:
        env.close()


def _snap_from_energy(alpha, energy, released):
    """Snap seen in the simulated potential energy V(t) while the mass is attached.

    The rod leaves its branch where V stops growing: the snap angle is the clamp angle at the
    maximum of V, and the energy released is that maximum minus the first minimum of V after it
    (the rod then swings about the destination branch). At the agent's clamp speed the snap lags
    the quasi-static fold alpha_s (dynamic delay), and the motor keeps working during the jump, so
    both numbers are the dynamic counterparts of alpha_s and E_R, not equal to them. (The
    quasi-static detector ``experiments.clamp.detect_snap`` assumes a slow clamp and does not
    apply here.)
    """
    att = np.flatnonzero(~released)
    if att.size < 3:
        return {"snap_angle_sim": None, "energy_release_sim": None, "snap_index": None}
    v = energy[att]
    i = int(np.argmax(v))
    rest = np.flatnonzero(np.diff(v[i:]) > 0)
    j = i + int(rest[0]) if rest.size else v.size - 1
    if j <= i:
        return {"snap_angle_sim": None, "energy_release_sim": None, "snap_index": None}
    return {"snap_angle_sim": float(alpha[att[i]]), "energy_release_sim": float(v[i] - v[j]), "snap_index": int(att[i])}


def _branch_energies(load_ratio, n=241):
    """Elastica V l / B on the stable branch from alpha = 0 (to alpha_s) and on the mirrored branch."""
    from ..elastica.clamp import snap_angle, stable_tip_angle, total_energy

    a_s = snap_angle(load_ratio)
    a1 = np.linspace(0.0, a_s, n)
    v1 = np.array([float(total_energy(load_ratio, stable_tip_angle(load_ratio, a))) for a in a1])
    a2 = np.linspace(2.0 * math.pi - a_s, a_s + 0.6, n)
    # Mirrored branch: psi -> 2 pi - psi(2 pi - alpha) (the configuration reflected about the vertical).
    v2 = np.array(
        [float(total_energy(load_ratio, 2.0 * math.pi - stable_tip_angle(load_ratio, 2.0 * math.pi - a))) for a in a2]
    )
    return a1, v1, a2, v2


def write_throw_figure(trace, path, who="agent"):
    """Figure: the simulated throw against the elastica (snap angle, energy released). Returns a summary dict."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from ..elastica import energy_release, snap_angle

    r = trace["load_ratio"]
    a_s = snap_angle(r)
    e_r = energy_release(r)
    a1, v1, a2, v2 = _branch_energies(r)
    alpha, energy = trace["alpha"], trace["energy"]
    attached = ~trace["released"]
    a_sim = trace["snap_angle_sim"]
    e_sim = trace["energy_release_sim"]

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    ax = axes[0]
    tip = trace["tip"]
    ax.plot(tip[attached, 0], tip[attached, 1], "C0-", label="tip, attached (MuJoCo)")
    ax.plot(tip[~attached, 0], tip[~attached, 1], "C3--", label="mass in flight (MuJoCo)")
    from ..elastica import compass_trajectory

    tr = compass_trajectory(r, n=181)
    ax.plot(tr.x, tr.y, "k:", label="quasi-static elastica to $\\alpha_s$")
    ax.axhline(tip[:, 1].min(), color="0.5", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x / l")
    ax.set_ylabel("y / l")
    ax.set_title(f"{who} throw, P/Pcr = {r:.3g}: lands at {trace['landing_distance']:.2f} l")
    ax.legend(fontsize=8, loc="upper left")

    ax = axes[1]
    ax.plot(trace["t"], alpha / math.pi, "C0-", label=f"clamp angle ({who} policy)")
    ax.axhline(a_s / math.pi, color="k", ls=":", label=f"elastica $\\alpha_s/\\pi$ = {a_s / math.pi:.4f}")
    if a_sim is not None:
        ax.axhline(a_sim / math.pi, color="C1", ls="--", label=f"MuJoCo snap (max of V) {a_sim / math.pi:.4f}")
    rel = np.flatnonzero(trace["released"])
    if rel.size:
        ax.axvline(trace["t"][rel[0]], color="C3", lw=0.8, label="release")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$\\alpha / \\pi$")
    ax.set_title("snap angle")
    ax.legend(fontsize=8)

    ax = axes[2]
    ax.plot(a1 / math.pi, v1, "k-", lw=1, label="elastica, branch from $\\alpha$ = 0")
    ax.plot(a2 / math.pi, v2, "k--", lw=1, label="elastica, mirrored branch")
    ax.plot(alpha[attached] / math.pi, energy[attached], "C0.", ms=3, label="MuJoCo rod (attached)")
    ax.annotate(
        "",
        xy=(a_s / math.pi, v1[-1] - e_r),
        xytext=(a_s / math.pi, v1[-1]),
        arrowprops=dict(arrowstyle="->", color="C2"),
    )
    ax.text(
        a_s / math.pi, v1[-1] - 0.5 * e_r, f"$E_R$ = {e_r:.2f} B/l  ", color="C2", fontsize=8, va="center", ha="right"
    )
    if e_sim is not None:
        i = trace["snap_index"]
        ax.annotate(
            "",
            xy=(alpha[i] / math.pi, energy[i] - e_sim),
            xytext=(alpha[i] / math.pi, energy[i]),
            arrowprops=dict(arrowstyle="->", color="C1"),
        )
        ax.text(
            alpha[i] / math.pi,
            energy[i] - 0.5 * e_sim,
            f"  MuJoCo drop {e_sim:.2f} B/l",
            color="C1",
            fontsize=8,
            va="center",
            ha="left",
        )
    ax.set_xlabel("$\\alpha / \\pi$")
    ax.set_ylabel("V l / B")
    ax.set_title("potential energy: snap-back releases $E_R$")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return {
        "load_ratio": r,
        "snap_angle_elastica_over_pi": a_s / math.pi,
        "snap_angle_sim_over_pi": None if a_sim is None else a_sim / math.pi,
        "energy_release_elastica": e_r,
        "energy_release_sim": e_sim,
        "landing_distance": trace["landing_distance"],
    }
