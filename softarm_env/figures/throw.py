r"""The best arm length to throw with: the analytical prediction beside the simulated throws.

``write_throw_length_figure(out_dir)`` writes ``throw_length.png``, two panels:

* (a) one device, a fixed rod B, tip load P, motor limit and ground (SoftArmCatapult-v1's at its
  reference length): the landing distance [m] against the arm length [m], as predicted by
  ``softarm_env.elastica.predicted_throw`` (with the best length ``optimal_throw_length``) and as
  thrown in MuJoCo by the best open-loop throw at each length
  (``softarm_env.baselines.best_fixed_length_throw``, recorded in :data:`FIXED_LENGTH_FILE`);
* (b) SoftArmCatapult-v1 itself (l = 0.345 m, the ground at 2 l, 2 rad/s) per load ratio: the
  shipped agent (IQM and 95 % CI over its seeds), the searched open-loop throw, the scripted
  elastica throw and the rigid arm over 100 held-out episodes each (``eval.json``), beside the
  prediction for that env at each load, all in units of l.

``simulate_fixed_length(path)`` reruns the simulated curve of (a) and records it
(``python -m softarm_env.figures.throw --simulate``; eight lengths, an open-loop search at each).
"""

from __future__ import annotations

import json
import pathlib
import time

import numpy as np

from ..elastica import optimal_throw_length, predicted_throw

__all__ = ["FIXED_LENGTH_FILE", "simulate_fixed_length", "write_throw_length_figure"]

ENV_ID = "SoftArmCatapult-v1"
_MODELS = ("training", "models", ENV_ID)
#: The recorded simulated curve, beside the Catapult-v1 agent's evaluation.
FIXED_LENGTH_FILE = pathlib.Path(__file__).resolve().parents[2].joinpath(*_MODELS, "fixed_length.json")


def _find(name, folder=None):
    """``name`` in ``folder``, else in the checkout's training/models/<id>, the current directory's,
    or the agents a wheel packages (``softarm_env/agents/<id>``)."""
    for base in ([pathlib.Path(folder)] if folder else []) + [
        FIXED_LENGTH_FILE.parent,
        pathlib.Path.cwd().joinpath(*_MODELS),
        pathlib.Path(__file__).resolve().parents[1] / "agents" / ENV_ID,
    ]:
        if (base / name).is_file():
            return base / name
    return None


#: The search behind the recorded curve: three seeds (they differ only in the initial clamp angle,
#: +-0.05 rad), the clamp speeds that reach the snap within the episode, and the release steps
#: from just before the earliest snap (step ~100 on the shortest arm) on.
RECORDED_SEARCH = dict(seeds=(0, 1, 2), speeds=(0.5, 0.75, 1.0), release_steps=tuple(range(80, 300, 5)))


def simulate_fixed_length(path=FIXED_LENGTH_FILE, **search):
    """Run ``best_fixed_length_throw(ENV_ID, **search)`` (default :data:`RECORDED_SEARCH`: 3684
    episodes, 23 minutes on a shared core) and write it, with the search, as JSON to ``path``."""
    from ..baselines import best_fixed_length_throw

    search = dict(RECORDED_SEARCH, **search)
    t0 = time.perf_counter()
    result = best_fixed_length_throw(ENV_ID, **search)
    result["wall_time_s"] = time.perf_counter() - t0
    result["search"] = {k: list(v) if isinstance(v, (tuple, range)) else v for k, v in search.items()}
    pathlib.Path(path).write_text(json.dumps(result, indent=1) + "\n")
    return result


def _device(sim):
    return dict(
        bending_stiffness=sim["bending_stiffness"],
        tip_load=sim["tip_load"],
        ground_depth=sim["ground_depth"],
        max_clamp_speed=sim["max_clamp_speed"],
        gravity=sim["gravity"],
    )


def write_throw_length_figure(out_dir, folder=None) -> dict:
    """Draw ``throw_length.png`` into ``out_dir``; return its path and the compared numbers.

    ``folder`` holds ``fixed_length.json`` and ``eval.json`` (default: the checkout's
    training/models/SoftArmCatapult-v1). Returns a dict: ``figure``, ``predicted`` (best length
    [m], its distance [m]), ``simulated`` (the same, or None without the recorded curve) and
    ``ratios`` (simulated / predicted distance at each simulated length).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = pathlib.Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sim_path, eval_path = _find("fixed_length.json", folder), _find("eval.json", folder)
    sim = json.loads(sim_path.read_text()) if sim_path else None
    if sim is None:  # the device of SoftArmCatapult-v1 at its defaults, without the simulated curve
        from ..models import ArmParams

        prm = ArmParams.from_load_ratio(3.0, preset="catapult_short")
        sim = dict(
            bending_stiffness=prm.bending_stiffness,
            tip_load=prm.load,
            ground_depth=2.0 * prm.length,
            max_clamp_speed=2.0,
            gravity=prm.gravity,
            reference_length=prm.length,
            reference_load_ratio=3.0,
        )
    dev = _device(sim)
    l0 = sim["reference_length"]
    best = optimal_throw_length(**dev)
    lo, hi = best.length_range
    ells = np.linspace(lo, hi, 160)
    curve = [predicted_throw(v, **dev).distance for v in ells]

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.4))
    ax.plot(ells, curve, "k-", label="elastica prediction (predicted_throw)")
    ax.plot(best.length, best.distance, "k*", ms=12, label=f"predicted best l* = {best.length:.3f} m")
    result = dict(predicted=(best.length, best.distance), simulated=None, ratios=None)
    if "lengths" in sim:
        ls, ds = np.array(sim["lengths"]), np.array(sim["distances"])
        ax.plot(ls, ds, "o-", color="C3", label=f"MuJoCo: best open-loop throw ({len(sim['seeds'])} seeds)")
        ax.plot(
            sim["best_length"],
            sim["best_distance"],
            "*",
            color="C3",
            ms=14,
            mec="k",
            label=f"simulated best l = {sim['best_length']:.3f} m",
        )
        result["simulated"] = (sim["best_length"], sim["best_distance"])
        result["ratios"] = [float(d / predicted_throw(v, **dev).distance) for v, d in zip(ls, ds)]
    else:
        ax.text(0.03, 0.03, "no recorded fixed_length.json: prediction only", transform=ax.transAxes, fontsize=8)
    ax.axvline(l0, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("arm length l [m]")
    ax.set_ylabel("landing distance x [m]")
    ax.set_title(
        f"(a) one device: B = {dev['bending_stiffness']:.3g} N m$^2$, P = {dev['tip_load']:.3g} N,\n"
        f"ground {dev['ground_depth']:.3g} m below the clamp, motor {dev['max_clamp_speed']:.3g} rad/s",
        fontsize=9,
    )
    top = ax.secondary_xaxis(
        "top",
        functions=(
            lambda v: sim["reference_load_ratio"] * (np.asarray(v) / l0) ** 2,
            lambda r: l0 * np.sqrt(np.maximum(np.asarray(r), 0.0) / sim["reference_load_ratio"]),
        ),
    )
    top.set_xlabel("P / Pcr", fontsize=8)
    lo_y, hi_y = ax.get_ylim()
    ax.set_ylim(lo_y, hi_y + 0.3 * (hi_y - lo_y))  # headroom for the legend
    ax.legend(fontsize=7, loc="upper center", ncol=2)

    # (b) SoftArmCatapult-v1 per load, in units of its l.
    ratios = np.linspace(1.2, 9.0, 60)
    env_pred = [
        predicted_throw(
            l0,
            dev["bending_stiffness"],
            r * dev["tip_load"] / sim["reference_load_ratio"],
            dev["ground_depth"],
            dev["max_clamp_speed"],
            dev["gravity"],
        ).distance
        / l0
        for r in ratios
    ]
    bx.plot(ratios, env_pred, "k-", label="elastica prediction at l = l0")
    if eval_path:
        ev = json.loads(eval_path.read_text())
        loads = sorted(ev["per_load"], key=float)
        rs = [float(k) for k in loads]
        agg = ev.get("aggregate", {})
        iqm = [agg.get(f"per_load.{k}.mean_landing_distance", {}).get("iqm", np.nan) for k in loads]
        ci = np.array([agg.get(f"per_load.{k}.mean_landing_distance", {}).get("ci95", [np.nan, np.nan]) for k in loads])
        bx.errorbar(
            rs,
            iqm,
            yerr=[np.subtract(iqm, ci[:, 0]), np.subtract(ci[:, 1], iqm)],
            fmt="s",
            color="C0",
            capsize=3,
            label=f"SAC agent (IQM, 95 % CI, {len(ev.get('seeds', []))} seeds)",
        )
        styles = (
            ("open_loop", "o", "C3", "open-loop search"),
            ("elastica_scripted", "^", "C2", "scripted elastica"),
            ("rigid_arm", "x", "0.4", "rigid arm"),
        )
        for key, marker, color, label in styles:
            bx.plot(
                rs,
                [ev["per_load"][k]["baselines"][key]["mean_landing_distance"] for k in loads],
                marker,
                color=color,
                label=label,
            )
    else:
        bx.text(0.03, 0.03, "no eval.json found", transform=bx.transAxes, fontsize=8)
    bx.set_xlabel("P / Pcr")
    bx.set_ylabel("landing distance x / l")
    bx.set_title(f"(b) {ENV_ID} per load (l = {l0:.3g} m, 100 held-out episodes)", fontsize=9)
    bx.legend(fontsize=7)
    fig.tight_layout()
    path = out / "throw_length.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    result["figure"] = str(path)
    return result


if __name__ == "__main__":
    import argparse

    parser = argparse.ArgumentParser(description="Record the simulated best-length curve, then draw the figure.")
    parser.add_argument("--simulate", action="store_true", help=f"rerun the simulated curve into {FIXED_LENGTH_FILE}")
    parser.add_argument("--out", default="out/verify", help="folder of the figure (default: out/verify)")
    args = parser.parse_args()
    if args.simulate:
        simulate_fixed_length()
    print(write_throw_length_figure(args.out))
