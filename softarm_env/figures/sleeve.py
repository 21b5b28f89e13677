"""Figures of the sliding sleeve (thesis Figs. 13.3 and 13.4), from the analytical model.

``write_figures(out_dir)`` writes

* ``sleeve_release_map.png`` (Fig. 13.3): injection / ejection of the suddenly released straight rod
  over (alpha, p) on a coarse grid, the computed transition loads p_tr at 15, 30, 45 and 60 degrees,
  the thesis's published p_tr and the quasi-static equilibrium load p_eq(alpha);
* ``sleeve_release_dynamics.png`` (Fig. 13.4): lambda(tau) and the phase portrait
  (lambda, d lambda / d tau) at p = 0.5, 0.999, 1.001 and 1.5 p_tr for the same four angles.

Runs in about a minute on two cores (the map is coarse: 17 x 30 releases).
"""

from __future__ import annotations

import pathlib

import numpy as np

from ..elastica import sleeve

PUBLISHED_P_TR = {15: 9.87, 30: 3.74, 45: 1.84, 60: 0.946}  # thesis ch. 13, Figs. 13.1-13.2
LOAD_FACTORS = (0.5, 0.999, 1.001, 1.5)


def _map_figure(path, release_map, p_tr):
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.0, 4.8))
    a_deg = np.degrees(release_map.alphas)
    A, P = np.meshgrid(a_deg, release_map.ps, indexing="ij")
    ej = release_map.ejected
    ax.scatter(A[~ej], P[~ej], s=14, c="#2e8b57", marker="s", label="injection")
    ax.scatter(A[ej], P[ej], s=14, c="#e0b000", marker="s", label="ejection")
    alphas = np.linspace(0.0, np.pi / 2, 200)
    ax.plot(
        np.degrees(alphas),
        [sleeve.sleeve_equilibrium_load(a) for a in alphas],
        "k--",
        lw=1.2,
        label=r"quasi-static $p_{eq}(\alpha)$",
    )
    degs = sorted(p_tr)
    ax.plot(degs, [p_tr[d] for d in degs], "o-", color="#b22222", ms=6, label=r"$p_{tr}$ (this model, $\zeta$=0.04)")
    ax.plot(degs, [PUBLISHED_P_TR[d] for d in degs], "x", color="k", ms=9, mew=2, label=r"$p_{tr}$ (thesis)")
    ax.set_yscale("log")
    ax.set_xlim(0, 90)
    ax.set_xlabel(r"sleeve inclination $\alpha$ [deg] (from the upward vertical)")
    ax.set_ylabel(r"$p = m g \ell_0^2 / B$")
    ax.set_title("Sudden release from a sliding sleeve: injection / ejection map (cf. Fig. 13.3)")
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=130)
    plt.close(fig)


def _dynamics_figure(path, runs):
    import matplotlib.pyplot as plt

    degs = sorted(runs)
    fig, axes = plt.subplots(len(degs), 2, figsize=(9.0, 2.6 * len(degs)))
    colors = ["#1f77b4", "#2ca02c", "#d62728", "#9467bd"]
    for row, d in zip(np.atleast_2d(axes), degs):
        for (f, r), c in zip(runs[d], colors):
            keep = r.tau <= 10.0
            row[0].plot(r.tau[keep], r.lam[keep], color=c, lw=1.0, label=f"{f} $p_{{tr}}$ ({r.outcome})")
            row[1].plot(r.lam[keep], r.lam_dot[keep], color=c, lw=0.8)
        row[0].set_ylim(0, 2.0)
        row[0].set_xlim(0, 10)
        row[0].set_ylabel(r"$\lambda = \ell/\ell_0$")
        row[0].set_title(rf"$\alpha$ = {d}$^\circ$", fontsize=9)
        row[0].legend(fontsize=6, loc="upper left")
        row[1].set_xlim(0, 2.0)
        row[1].set_ylim(-1.0, 2.5)
        row[1].set_ylabel(r"$d\lambda/d\tau$")
    np.atleast_2d(axes)[-1, 0].set_xlabel(r"$\tau = t/\sqrt{\ell_0/g}$")
    np.atleast_2d(axes)[-1, 1].set_xlabel(r"$\lambda$")
    fig.suptitle("Outer length after the release and its phase portrait (cf. Fig. 13.4)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_figures(out_dir: pathlib.Path, processes=None) -> list[pathlib.Path]:
    """Compute and write the two sleeve figures into ``out_dir``; return their paths."""
    import matplotlib

    matplotlib.use("Agg")
    out_dir = pathlib.Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    degs = list(PUBLISHED_P_TR)
    p_tr = {d: r.p_tr for d, r in zip(degs, sleeve.transition_loads(np.radians(degs), processes=processes))}
    rmap = sleeve.release_map(
        np.radians(np.arange(5.0, 90.0, 5.0)), np.geomspace(0.1, 30.0, 30), processes=processes, progress=False
    )
    runs = {d: [(f, sleeve.simulate_release(f * p_tr[d], np.radians(d))) for f in LOAD_FACTORS] for d in PUBLISHED_P_TR}
    map_path = out_dir / "sleeve_release_map.png"
    dyn_path = out_dir / "sleeve_release_dynamics.png"
    _map_figure(map_path, rmap, p_tr)
    _dynamics_figure(dyn_path, runs)
    return [map_path, dyn_path]
