r"""``softarm verify``: run the scripted MuJoCo experiments and draw them over the analysis.

Writes into ``out_dir``:
* ``fig4_2_snap_angle.png`` — alpha_s / pi against P/Pcr (closed form) with the simulated snaps;
* ``fig4_4_trajectories.png`` — tip trajectories of a slow full clamp turn, simulation over analysis;
* ``fig4_7_clamp_moment.png`` — M(0)/(P l) against alpha, the same runs;
* ``fig13_3_release_map.png`` — injection/ejection map: p_tr(alpha) with simulated releases at
  0.5 and 1.5 p_tr and (full run) the simulated transition loads of the sleeves
  (``experiments.simulated_transition_load``);
* ``throw_length.png`` — the best arm length to throw with: the elastica prediction against the
  simulated best open-loop throws of one device, and SoftArmCatapult-v1 per load
  (``softarm_env.figures.throw``);
* ``errors.csv`` and ``errors.md`` — every compared quantity, its error and tolerance.

``run_verify(out_dir, fast)`` returns a dict with the rows of the error table and the figure paths.
Default settings finish within 10 minutes on 2 cores; ``fast=True`` runs one case of each kind.
"""

from __future__ import annotations

import csv
import math
import pathlib
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from tqdm import tqdm  # noqa: E402

from ..elastica import clamp  # noqa: E402
from ..experiments import (  # noqa: E402
    hold_in_sleeve,
    release_in_sleeve,
    rotate_clamp,
    simulated_transition_load,
    static_equilibrium,
)
from ..models import ArmParams  # noqa: E402
from .throw import write_throw_length_figure  # noqa: E402

__all__ = ["run_verify"]

#: Sleeves whose simulated transition loads mark Fig. 13.3, with their marker and the settings of
#: their search. The ideal sleeve scans the thesis range of p_tr at 15-60 deg; the roller device
#: (80 segments at 0.5 ms, ~10 s a release) scans +-30 % around the ideal sleeve's simulated value.
SIMULATED_SLEEVES = (("ideal", "D"), ("rollers", "s"))
#: Tolerance of each sleeve's simulated p_tr against ``transition_load(alpha)``: the ideal sleeve's
#: bar; the roller device leaves the rod tilted by delta = 2-5 deg at the exit (its clearance), and
#: p_tr falls steeply with the inclination (3.74 at 30 deg, 3.37 at 32 deg), so its rows compare
#: with a bound of 15 % (measured -3 % to -14 % at 15-60 deg).
P_TR_TOLERANCE = {"ideal": 0.05, "rollers": 0.15}
SLEEVE_SETTINGS = {
    "ideal": dict(p_range=(0.5, 20.0), n_scan=12, rel_tol=0.02),
    "rollers": dict(n_scan=3, rel_tol=0.03, n_elements=80, timestep=5e-4),
}
ROLLER_BRACKET = (0.7, 1.3)

# Published transition loads (thesis ch. 13, docs/design.md), used when the analytical module is absent.
P_TR_PUBLISHED = {15: 9.87, 30: 3.74, 45: 1.84, 60: 0.946}
N_DYNAMIC = 20  # elements for the dynamic runs (snap, trajectories, releases)


def _omega(load_ratio, omega_t):
    return omega_t / ArmParams.from_load_ratio(load_ratio).time_scale


def _sleeve_module():
    try:
        from ..elastica import sleeve
    except ImportError:
        return None
    return sleeve


def run_verify(out_dir, fast: bool = False) -> dict:
    """Run the verification experiments, write figures and the error table to ``out_dir``."""
    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.perf_counter()
    rows = []

    def row(quantity, case, sim, ref, err, tol):
        rows.append(
            dict(
                quantity=quantity,
                case=case,
                simulated=sim,
                analytical=ref,
                error=err,
                tolerance=tol,
                passed=bool(err <= tol),
            )
        )

    snap_ratios = [3.0] if fast else [1.5, 3.0, 5.0, 8.0]
    turn_ratios = [0.5] if fast else [0.5, 2.0, 5.0]
    static_cases = [(3.0, 0.9)] if fast else [(0.1, 0.3), (1.0, 0.25), (3.0, 0.9), (5.0, 0.9), (8.0, 0.9)]
    hold_cases = [(2.0, 45.0)] if fast else [(2.0, 45.0), (1.0, 30.0), (3.0, 20.0)]
    release_alphas = [45] if fast else [15, 30, 45, 60]
    sleeve = _sleeve_module()
    n_tasks = len(snap_ratios) + len(turn_ratios) + len(static_cases) + len(hold_cases) + 2 * len(release_alphas)
    n_tasks += 0 if fast else len(SIMULATED_SLEEVES) * len(release_alphas)
    bar = tqdm(total=n_tasks, desc="softarm verify", unit="run")

    # Statics at the default resolution.
    for r, f in static_cases:
        a = f * (clamp.snap_angle(r) if r > 1 else 2 * math.pi)
        sim = static_equilibrium(r, a)
        ref = clamp.stable_equilibrium(r, a)
        row(
            "static tip / l",
            f"P/Pcr={r}, alpha={a / math.pi:.3f}pi",
            f"{sim.tip[0]:.4f},{sim.tip[1]:.4f}",
            f"{ref.tip[0]:.4f},{ref.tip[1]:.4f}",
            float(np.hypot(*(sim.tip - ref.tip))),
            5e-3,
        )
        bar.update()

    # Snap-back angles (Fig. 4.2).
    snaps = {}
    for r in snap_ratios:
        a_s = clamp.snap_angle(r)
        run = rotate_clamp(
            r,
            a_s + 0.1 * math.pi,
            omega=_omega(r, 0.01),
            alpha_start=a_s - 0.12 * math.pi,
            n_elements=N_DYNAMIC,
            sample_every=2,
        )
        snaps[r] = run.snap_angle
        err = abs(run.snap_angle - a_s) / math.pi if run.snap_angle is not None else math.inf
        row(
            "snap angle / pi",
            f"P/Pcr={r}",
            "none" if run.snap_angle is None else f"{run.snap_angle / math.pi:.4f}",
            f"{a_s / math.pi:.4f}",
            err,
            0.02,
        )
        row("out-of-plane drift / l", f"snap P/Pcr={r}", f"{run.out_of_plane:.1e}", "0", run.out_of_plane, 1e-6)
        bar.update()
    fig, ax = plt.subplots(figsize=(5, 4))
    rr = np.linspace(1.02, 12.0, 200)
    ax.plot(rr, [clamp.snap_angle(x) / math.pi for x in rr], "k-", label="elastica (closed form)")
    ax.plot(
        list(snaps),
        [s / math.pi if s is not None else np.nan for s in snaps.values()],
        "o",
        color="C3",
        label="MuJoCo (snap detected)",
    )
    ax.set_xlabel("P / Pcr")
    ax.set_ylabel(r"$\alpha_s / \pi$")
    ax.set_title("Fig. 4.2: snap-back clamp angle")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig4_2_snap_angle.png", dpi=120)
    plt.close(fig)

    # Trajectories and clamp moment over a slow turn (Figs. 4.4 and 4.7).
    fig_t, ax_t = plt.subplots(figsize=(5, 5))
    fig_m, ax_m = plt.subplots(figsize=(6, 4))
    for i, r in enumerate(turn_ratios):
        a_end = 2 * math.pi if r <= 1 else 0.9 * clamp.snap_angle(r)
        run = rotate_clamp(r, a_end, omega=_omega(r, 0.03 if fast else 0.02), n_elements=N_DYNAMIC, sample_every=20)
        traj = clamp.compass_trajectory(r, n=2001)
        curve = np.column_stack([traj.x, traj.y])
        dist = np.sqrt(((run.tip[:, None, :] - curve[None, :, :]) ** 2).sum(-1)).min(axis=1)
        # Dynamic runs use N_DYNAMIC elements, whose static error reaches ~1 % of l at P/Pcr = 5-8.
        row(
            f"tip path distance / l (N={N_DYNAMIC})",
            f"turn P/Pcr={r}",
            f"{dist.max():.2e}",
            "0",
            float(dist.max()),
            1.5e-2,
        )
        c = f"C{i}"
        ax_t.plot(traj.x, traj.y, "-", color=c, lw=1, label=f"P/Pcr={r} elastica")
        ax_t.plot(run.tip[::10, 0], run.tip[::10, 1], ".", color=c, ms=3, label=f"P/Pcr={r} MuJoCo")
        ax_m.plot(traj.alpha / math.pi, traj.clamp_moment, "-", color=c, lw=1, label=f"P/Pcr={r} elastica")
        ax_m.plot(run.alpha[::10] / math.pi, run.clamp_moment[::10], ".", color=c, ms=3, label=f"P/Pcr={r} MuJoCo")
        bar.update()
    ax_t.set_aspect("equal")
    ax_t.set_xlabel("x / l")
    ax_t.set_ylabel("y / l")
    ax_t.set_title("Fig. 4.4: tip trajectories")
    ax_t.legend(fontsize=7)
    fig_t.tight_layout()
    fig_t.savefig(out / "fig4_4_trajectories.png", dpi=120)
    ax_m.set_xlabel(r"$\alpha / \pi$")
    ax_m.set_ylabel("M(0) / (P l)")
    ax_m.set_title("Fig. 4.7: clamp moment")
    ax_m.legend(fontsize=7)
    fig_m.tight_layout()
    fig_m.savefig(out / "fig4_7_clamp_moment.png", dpi=120)
    plt.close(fig_t)
    plt.close(fig_m)

    # Configurational force (feed force of the held rod).
    for p, a_deg in hold_cases:
        h = hold_in_sleeve(p, math.radians(a_deg))
        row(
            "feed force / P",
            f"p={p}, alpha={a_deg} deg",
            f"{h.feed_force:.4f}",
            f"{h.predicted_feed_force:.4f}",
            abs(h.feed_force - h.predicted_feed_force),
            0.03,
        )
        bar.update()

    # Release map (Fig. 13.3).
    figures = ["fig4_2_snap_angle.png", "fig4_4_trajectories.png", "fig4_7_clamp_moment.png"]
    fig, ax = plt.subplots(figsize=(5, 4))
    p_tr_curve = {}
    for a_deg in release_alphas:
        p_tr = P_TR_PUBLISHED[a_deg]
        for factor in (0.5, 1.5):
            p = factor * p_tr
            sim = release_in_sleeve(p, math.radians(a_deg))
            ref = (
                sleeve.simulate_release(p, math.radians(a_deg)).outcome
                if sleeve
                else ("injection" if factor < 1 else "ejection")
            )
            row(
                "release outcome",
                f"alpha={a_deg} deg, p={factor} p_tr",
                sim.outcome,
                ref,
                0.0 if sim.outcome == ref else 1.0,
                0.0,
            )
            marker = "o" if sim.outcome == "injection" else "x"
            ax.plot(a_deg, p, marker, color="C0" if sim.outcome == "injection" else "C3", ms=7)
            bar.update()
    if sleeve is not None and not fast:
        for a_deg in release_alphas:
            p_tr_curve[a_deg] = sleeve.transition_load(math.radians(a_deg), processes=1)
            row(
                "transition load p_tr",
                f"alpha={a_deg} deg",
                f"{p_tr_curve[a_deg]:.4g}",
                f"{P_TR_PUBLISHED[a_deg]}",
                abs(p_tr_curve[a_deg] / P_TR_PUBLISHED[a_deg] - 1.0),
                0.01,
            )
        label = r"$p_{tr}$ (analysis, softarm_env.elastica.sleeve)"
    else:
        p_tr_curve = {a: P_TR_PUBLISHED[a] for a in sorted(P_TR_PUBLISHED)}
        label = r"$p_{tr}$ (thesis values)"
    ax.plot(list(p_tr_curve), list(p_tr_curve.values()), "k-", label=label)
    if not fast:
        simulated = {}  # sleeve -> {alpha_deg: simulated p_tr}
        for sleeve_kind, marker in SIMULATED_SLEEVES:
            sim_tr = simulated[sleeve_kind] = {}
            for a_deg in release_alphas:
                settings = dict(SLEEVE_SETTINGS[sleeve_kind])
                if sleeve_kind == "rollers":
                    settings["p_range"] = tuple(f * simulated["ideal"][a_deg] for f in ROLLER_BRACKET)
                sim_tr[a_deg] = simulated_transition_load(math.radians(a_deg), sleeve=sleeve_kind, **settings)
                row(
                    f"simulated p_tr ({sleeve_kind} sleeve)",
                    f"alpha={a_deg} deg",
                    f"{sim_tr[a_deg]:.4g}",
                    f"{p_tr_curve[a_deg]:.4g}",
                    abs(sim_tr[a_deg] / p_tr_curve[a_deg] - 1.0),
                    P_TR_TOLERANCE[sleeve_kind],
                )
                bar.update()
            ax.plot(
                list(sim_tr),
                list(sim_tr.values()),
                marker,
                color="k",
                mfc="none",
                ms=9,
                label=f"MuJoCo: simulated $p_{{tr}}$, {sleeve_kind} sleeve",
            )
    ax.plot([], [], "o", color="C0", label="MuJoCo: injection")
    ax.plot([], [], "x", color="C3", label="MuJoCo: ejection")
    ax.set_yscale("log")
    ax.set_xlabel(r"sleeve inclination $\alpha$ [deg]")
    ax.set_ylabel(r"$p = m g \ell_0^2 / B$")
    ax.set_title("Fig. 13.3: injection / ejection")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "fig13_3_release_map.png", dpi=120)
    plt.close(fig)
    figures.append("fig13_3_release_map.png")
    # The best arm length to throw with: the elastica prediction, the recorded MuJoCo curve and the
    # SoftArmCatapult-v1 results per load (``figures.throw``).
    figures.append(pathlib.Path(write_throw_length_figure(out)["figure"]).name)
    bar.close()

    with open(out / "errors.csv", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    with open(out / "errors.md", "w") as fh:
        fh.write(
            "| quantity | case | simulated | analytical | error | tolerance | pass |\n|---|---|---|---|---|---|---|\n"
        )
        for r_ in rows:
            fh.write(
                f"| {r_['quantity']} | {r_['case']} | {r_['simulated']} | {r_['analytical']} | "
                f"{r_['error']:.3g} | {r_['tolerance']:.3g} | {'yes' if r_['passed'] else 'NO'} |\n"
            )
    return dict(
        rows=rows,
        figures=[str(out / f) for f in figures],
        all_passed=all(r_["passed"] for r_ in rows),
        elapsed_s=time.perf_counter() - t_start,
    )
