"""Figures of the rotating-clamp elastica (thesis Fig. 4.1, 4.2, 4.4, 5.1) from ``softarm_env.elastica``.

``write_figures(out_dir)`` writes the PNGs and returns their paths. Stable equilibria are drawn as
continuous lines, unstable ones dashed (mode n = 1) or dotted (n = 2), as in the thesis; stability is
the Sturm-Liouville index (``clamp.instability_index``) evaluated on each piece of the equilibrium
path between folds and mode changes, where it cannot change.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from scipy import optimize  # noqa: E402

from ..elastica import (
    _elliptic,  # noqa: E402
    reach,  # noqa: E402
)
from ..elastica import clamp as ec  # noqa: E402
from ..elastica._elliptic import TWO_PI  # noqa: E402

PI = math.pi

_UNSTABLE_STYLE = {1: "--", 2: ":"}  # by mode n

# Experimental snap angles read from the clamp-moment sign change (thesis Fig. 7.3 / 4.2).
EXPERIMENTS = ((1.142, 1.013 * PI), (7.795, 1.737 * PI))


def equilibrium_pieces(load_ratio: float, n: int = 4001):
    """The whole equilibrium path psi_l in [0, 2 pi] cut into pieces of constant stability and mode.

    Returns a list of (psi_l array, stable, mode). Every equilibrium at a clamp angle alpha is on
    this path (psi_l -> psi_l + 2 pi j shifts alpha by 2 pi j), so alpha is taken modulo 2 pi.
    """
    w = ec.omega_of(load_ratio)
    # Large loads fold at small psi_l: grade the samples towards psi_l = 0 and 2 pi.
    u = np.linspace(-1.0, 1.0, n)
    psi = PI * (1.0 + np.sign(u) * np.abs(u) ** 1.5)
    psi[0], psi[-1] = 1e-9, TWO_PI - 1e-9
    slope = _elliptic.clamp_angle_slope(w, psi)
    m1 = np.sin(0.5 * psi) ** 2
    K = _elliptic._complete_K(1.0 - m1, m1)
    mode = 1 + np.maximum(0, np.ceil(w / (2.0 * K)) - 1).astype(int)
    cuts = np.flatnonzero((np.sign(slope[1:]) != np.sign(slope[:-1])) | (mode[1:] != mode[:-1])) + 1
    pieces = []
    for seg in np.split(np.arange(n), cuts):
        if seg.size < 2:
            continue
        mid = psi[seg[seg.size // 2]]
        stable = ec.instability_index(w, float(mid)) == 0
        pieces.append((psi[seg], stable, int(mode[seg[0]])))
    return pieces


def _style(stable: bool, mode: int) -> str:
    return "-" if stable else _UNSTABLE_STYLE.get(mode, ":")


def _wrapped_plot(ax, x, y, period_x=None, **kw):
    """Plot with line breaks where a coordinate taken modulo 2 pi wraps around."""
    x = np.asarray(x, float).copy()
    y = np.asarray(y, float).copy()
    if period_x is not None:
        x = np.mod(x, period_x)
        jump = np.flatnonzero(np.abs(np.diff(x)) > 0.5 * period_x)
        x = np.insert(x, jump + 1, np.nan)
        y = np.insert(y, jump + 1, np.nan)
    return ax.plot(x, y, **kw)


def _pi_ticks(ax, axis="x", n=4):
    ticks = np.linspace(0.0, TWO_PI, n + 1)
    labels = ["0", r"$\pi/2$", r"$\pi$", r"$3\pi/2$", r"$2\pi$"] if n == 4 else [f"{t / PI:.2g}π" for t in ticks]
    (ax.set_xticks if axis == "x" else ax.set_yticks)(ticks)
    (ax.set_xticklabels if axis == "x" else ax.set_yticklabels)(labels)


def figure_4_1(path: Path) -> Path:
    """Tip angle theta_l + alpha against alpha for P/Pcr = 0.5, 1, 3 and 5, 8, 9.161."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 5), sharey=True)
    groups = ((0.5, 1.0, 3.0), (5.0, 8.0, 9.161))
    colors = ("tab:blue", "tab:orange", "tab:green")
    for ax, loads in zip(axes, groups):
        for r, color in zip(loads, colors):
            w = ec.omega_of(r)
            for k, (psi, stable, mode) in enumerate(equilibrium_pieces(r)):
                alpha = _elliptic.clamp_angle(w, psi)
                _wrapped_plot(
                    ax,
                    alpha,
                    psi,
                    period_x=TWO_PI,
                    ls=_style(stable, mode),
                    color=color,
                    label=f"P/Pcr = {r:g}" if k == 0 else None,
                )
            if r > 1.0:
                a_s = ec.snap_angle(r)
                ax.plot(
                    [a_s, TWO_PI - a_s], [ec.fold_tip_angle(r), TWO_PI - ec.fold_tip_angle(r)], "o", color=color, ms=4
                )
        ax.set_xlim(0, TWO_PI)
        ax.set_ylim(0, TWO_PI)
        _pi_ticks(ax, "x")
        _pi_ticks(ax, "y")
        ax.set_xlabel(r"clamp angle $\alpha$")
        ax.grid(alpha=0.3)
        ax.legend(loc="upper left", fontsize=8)
    axes[0].set_ylabel(r"$\theta_l + \alpha$")
    fig.suptitle("Fig. 4.1: tip rotation vs clamp angle (solid stable, dashed unstable n=1, dotted n=2; dots: folds)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def figure_4_2(path: Path) -> Path:
    """Snap-back angle alpha_s against P/Pcr, with the prototype's measured snap angles."""
    loads = np.concatenate([1.0 + np.geomspace(1e-4, 0.5, 40), np.linspace(1.6, 16.0, 80)])
    a_s = np.array([ec.snap_angle(r) for r in loads])
    fig, ax = plt.subplots(figsize=(5.5, 6))
    ax.plot(a_s / PI, loads, "-", color="tab:green", label="quasi-static theory")
    for k, (r, a) in enumerate(EXPERIMENTS):
        ax.plot(a / PI, r, "o", mfc="none", color="k", ms=8, label="experiments (Fig. 7.3)" if k == 0 else None)
    p_si = ec.self_intersection_load_ratio()
    ax.axhline(p_si, color="tab:red", lw=0.8, ls="--")
    ax.plot(
        ec.snap_angle(p_si) / PI, p_si, "s", color="tab:red", ms=5, label=f"self-intersection limit P/Pcr = {p_si:.3f}"
    )
    ax.set_xlim(1.0, 2.0)
    ax.set_ylim(1.0, 16.0)
    ax.set_xlabel(r"$\alpha_s / \pi$")
    ax.set_ylabel(r"$P / P_{cr}$")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title("Fig. 4.2: snap-back clamp angle")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def figure_4_4(path: Path) -> Path:
    """'Pencil lead' trajectories of the tip, x/l-y/l, for the compass and the catapult."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 5.5))
    groups = ((0.1, 1.0, 1.5, 3.0, 5.0), (8.0, 9.161))
    for ax, loads in zip(axes, groups):
        colors = plt.cm.viridis(np.linspace(0.0, 0.85, len(loads)))
        for r, color in zip(loads, colors):
            w = ec.omega_of(r)
            for k, (psi, stable, mode) in enumerate(equilibrium_pieces(r)):
                _, x, y, _ = _elliptic.tip_state(w, psi)
                ax.plot(x, y, ls=_style(stable, mode), color=color, label=f"P/Pcr = {r:g}" if k == 0 else None)
            if r > 1.0:
                verge, dest = ec.snap_configuration(r), ec.snap_destination(r)
                ax.annotate(
                    "", xy=dest.tip, xytext=verge.tip, arrowprops=dict(arrowstyle="->", color=color, lw=0.8, ls="-")
                )
        circle = np.linspace(0.0, TWO_PI, 200)
        ax.plot(np.sin(circle), -np.cos(circle), color="0.7", lw=0.6)
        ax.set_aspect("equal")
        ax.set_xlim(-1.1, 1.1)
        ax.set_ylim(-1.1, 1.1)
        ax.set_xlabel("x / l")
        ax.set_ylabel("y / l")
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)
    # deformed shapes at the verge of snap and after it, for P = 3 Pcr (thesis: configurations 3A, 3B)
    for eq, ls in ((ec.snap_configuration(3.0), "-"), (ec.snap_destination(3.0), "-.")):
        pts = eq.shape(101)
        axes[0].plot(pts[:, 0], pts[:, 1], ls, color="k", lw=1.0)
    fig.suptitle("Fig. 4.4: tip trajectories (solid stable, dashed/dotted unstable n=1/2; arrows: snap-back)")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def figure_5_1(path: Path) -> Path:
    """Reach extrema d_x, d_y, r_min, d_h (/l) and their clamp angles against P/Pcr."""
    loads = np.concatenate([np.linspace(0.02, 0.98, 25), [1.0], np.linspace(1.02, 16.0, 90)])
    ex = [reach.reach_extrema(r) for r in loads]

    def get(name):
        return np.array([np.nan if getattr(e, name) is None else getattr(e, name) for e in ex])

    fig, (top, bottom) = plt.subplots(2, 1, figsize=(7, 8), sharex=True)
    for name, label in (("d_x", r"$d_x/l$"), ("d_y", r"$d_y/l$"), ("r_min", r"$r_{min}/l$"), ("d_h", r"$d_h/l$")):
        top.plot(loads, get(name), label=label)
    top.axhline(0.0, color="0.5", lw=0.6)
    best = optimize.minimize_scalar(
        lambda r: -math.sqrt(r) * reach.reach_extrema(r).d_h,
        bounds=(1.5, 4.0),
        method="bounded",
        options={"xatol": 1e-6},
    ).x
    top.plot(
        [best],
        [reach.reach_extrema(best).d_h],
        "k*",
        label=rf"optimum of $\sqrt{{P/P_{{cr}}}}\,d_h/l$ (P/Pcr = {best:.3f})",
    )
    top.set_ylabel("distance / l")
    top.legend(fontsize=8)
    top.grid(alpha=0.3)
    for name, label in (
        ("alpha_x", r"$\alpha_x$"),
        ("alpha_y", r"$\alpha_y$"),
        ("alpha_r", r"$\alpha_r$"),
        ("alpha_h", r"$\alpha_h$"),
    ):
        bottom.plot(loads, get(name) / PI, label=label)
    high = loads[loads > 1.0]
    bottom.plot(high, [ec.snap_angle(r) / PI for r in high], "k--", lw=0.8, label=r"$\alpha_s$")
    bottom.set_ylabel(r"clamp angle / $\pi$")
    bottom.set_xlabel(r"$P / P_{cr}$")
    bottom.legend(fontsize=8, ncol=3)
    bottom.grid(alpha=0.3)
    fig.suptitle("Fig. 5.1: reach of the soft arm on its stable branch")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def write_figures(out_dir: Path) -> list[Path]:
    """Write fig_4_1.png, fig_4_2.png, fig_4_4.png and fig_5_1.png into out_dir; return their paths."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    return [
        figure_4_1(out_dir / "fig_4_1_tip_rotation.png"),
        figure_4_2(out_dir / "fig_4_2_snap_angle.png"),
        figure_4_4(out_dir / "fig_4_4_trajectories.png"),
        figure_5_1(out_dir / "fig_5_1_reach.png"),
    ]
