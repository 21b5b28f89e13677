"""Learning curves (PNG) from run folders: training episodes (Monitor CSVs) and EvalCallback logs.

    python training/plot.py training/logs/sac/SoftArmReach-v0_1 --out curve.png

Panels: the training episode return (moving average over ``--window`` episodes), the evaluation
return of the EvalCallback (mean and spread over its episodes), and the task metric of the
training episodes (success rate for Reach/Sleeve, landing distance / l for Catapult), each
against env steps. Several run folders are overlaid (labelled by algo and run name).

    python training/plot.py RUN_SEED0 RUN_SEED1 ... --band --out curves.png

``--band`` treats the runs as training seeds of one configuration instead: the evaluation return
of the EvalCallback across them, as its interquartile mean with a shaded 95 % bootstrap CI
(``training.aggregate.iqm_curve``, rliable). :func:`plot_seed_bands` draws several such groups.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

_METRICS = (("is_success", "success rate (training episodes)"), ("landing_distance", "landing distance / l (training)"))


def read_monitor(run: Path):
    """All Monitor CSVs of ``run``: dict of arrays sorted by wall time, with cumulative env steps."""
    rows = []
    for path in sorted((run / "monitor").glob("*.monitor.csv")):
        with open(path) as f:
            first = f.readline()
            if not first.startswith("#"):
                f.seek(0)
            else:
                json.loads(first[1:])  # header line of SB3's Monitor
            rows += list(csv.DictReader(f))
    if not rows:
        return None
    rows.sort(key=lambda r: float(r["t"]))
    out = {k: np.array([_num(r[k]) for r in rows]) for k in rows[0]}
    out["timesteps"] = np.cumsum(out["l"])
    return out


def _num(text):
    if text in ("True", "False"):
        return 1.0 if text == "True" else 0.0
    try:
        return float(text)
    except ValueError:
        return np.nan


def moving_average(x, window):
    x = np.asarray(x, dtype=float)
    if x.size == 0:
        return x
    w = max(1, min(int(window), x.size))
    c = np.cumsum(np.insert(x, 0, 0.0))
    head = c[1:w] / np.arange(1, w)
    return np.concatenate([head, (c[w:] - c[:-w]) / w])


def plot_runs(runs, out, window=50, title=None):
    """Draw the learning curves of ``runs`` (folders) into the PNG ``out``; returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import yaml

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for i, run in enumerate(map(Path, runs)):
        cfg_path = run / "config.yml"
        cfg = yaml.safe_load(open(cfg_path)) if cfg_path.is_file() else {}
        label = f"{cfg.get('algo', '?')} {run.name}"
        color = f"C{i}"
        mon = read_monitor(run) if (run / "monitor").is_dir() else None
        if mon is not None:
            axes[0].plot(mon["timesteps"], moving_average(mon["r"], window), color=color, label=label)
            for key, name in _METRICS:
                if key in mon:
                    axes[2].plot(mon["timesteps"], moving_average(mon[key], window), color=color, label=label)
                    axes[2].set_ylabel(name)
        ev = run / "evaluations.npz"
        if ev.is_file():
            d = np.load(ev)
            mean, std = d["results"].mean(axis=1), d["results"].std(axis=1)
            axes[1].plot(d["timesteps"], mean, "o-", ms=3, color=color, label=label)
            axes[1].fill_between(d["timesteps"], mean - std, mean + std, color=color, alpha=0.2)
    axes[0].set_ylabel(f"episode return (moving avg, {window} episodes)")
    axes[1].set_ylabel("evaluation return (deterministic, separate env)")
    from matplotlib.ticker import FuncFormatter

    for ax in axes:
        ax.xaxis.set_major_formatter(FuncFormatter(lambda x, _: f"{x / 1000:.0f}k"))
        ax.set_xlabel("env steps")
        ax.grid(alpha=0.3)
    axes[1].legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return _save(fig, out)


def _save(fig, out):
    """Write ``fig`` to the PNG ``out`` (folders created) and close it; returns the path."""
    import matplotlib.pyplot as plt

    fig.tight_layout()
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


X_AXES = {"timesteps": "env steps", "wall_time_s": "wall time [min]"}


def eval_curves(runs, x="timesteps"):
    """(x values, returns (runs, points)): the EvalCallback mean return of each run against ``x``,
    env steps (on the evaluation steps of the shortest run) or the run's wall time in s (on 40
    points over the span every run covers); the other runs are interpolated onto them."""
    logs = [np.load(Path(run) / "evaluations.npz") for run in runs]
    if x == "timesteps":
        t = min((d["timesteps"] for d in logs), key=len)
    elif x == "wall_time_s":
        missing = [str(run) for run, d in zip(runs, logs) if "wall_time_s" not in d]
        if missing:
            raise ValueError(f"no wall_time_s in the evaluations.npz of {missing} (logged by train.py's evaluations)")
        t = np.linspace(max(d[x][0] for d in logs), min(d[x][-1] for d in logs), 40)
    else:
        raise ValueError(f"x must be one of {tuple(X_AXES)}, got {x!r}")
    return t, np.array([np.interp(t, d[x], d["results"].mean(axis=1)) for d in logs])


def plot_seed_bands(groups, out, reps=2_000, title=None, xs=("timesteps",)):
    """One curve per group ({label: [run folders, one per seed]}): the IQM across seeds of the
    evaluation return with its 95 % CI shaded, one panel per x axis of ``xs`` (``X_AXES``: env
    steps, wall-clock time); written to the PNG ``out``, returns the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from training.aggregate import iqm_curve

    fig, axes = plt.subplots(1, len(xs), figsize=(7 * len(xs), 4.2), squeeze=False)
    for ax, x in zip(axes[0], xs):
        for i, (label, runs) in enumerate(groups.items()):
            t, curves = eval_curves(runs, x)
            iqm, ci = iqm_curve(curves, reps=reps)
            t = t / 60.0 if x == "wall_time_s" else t
            ax.plot(t, iqm, color=f"C{i}", label=f"{label} ({len(runs)} seeds)")
            ax.fill_between(t, ci[0], ci[1], color=f"C{i}", alpha=0.25, linewidth=0)
        ax.set_xlabel(X_AXES[x])
        ax.set_ylabel("evaluation return: IQM over seeds, 95 % CI")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    if title:
        fig.suptitle(title)
    return _save(fig, out)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", help="run folders (training/logs/<algo>/<env id>_<n>)")
    p.add_argument("--out", required=True, help="PNG path")
    p.add_argument("--window", type=int, default=50, help="moving-average window [episodes]")
    p.add_argument("--title", default=None)
    p.add_argument("--band", action="store_true", help="the runs are seeds of one configuration: IQM and 95 %% CI band")
    p.add_argument(
        "--x", nargs="+", choices=tuple(X_AXES), default=["timesteps"], help="with --band: the x axes, one panel each"
    )
    args = p.parse_args(argv)
    if args.band:
        print(plot_seed_bands({Path(args.runs[0]).parent.name: args.runs}, args.out, title=args.title, xs=args.x))
    else:
        print(plot_runs(args.runs, args.out, args.window, args.title))
    return 0


if __name__ == "__main__":
    sys.exit(main())
