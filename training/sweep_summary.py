"""Summary of a sweep folder of training/sweep.py: per configuration, the IQM and 95 % CI across seeds.

    python training/sweep_summary.py training/logs/sweeps/catapult --metric mean_landing_distance

Trials (Ray Tune's trial folders: ``params.json`` and the checkpoint ``checkpoint_*/``, a run
folder with its ``eval.json``) are grouped by their config without the seed; each group's
evaluations are aggregated by ``training.aggregate`` (rliable). Written into the sweep folder:
``groups/<n>/eval.json`` (the aggregated evaluation of the group), ``summary.json``,
``summary.md`` (the results table: IQM, 95 % CI, seeds, the baselines on the same episodes) and
``curves.png`` (EvalCallback return, IQM over seeds with its 95 % CI band).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

from training.aggregate import METRICS, REPS, aggregate_evaluations  # noqa: E402


def _flatten(d, prefix=""):
    out = {}
    for k, v in d.items():
        if isinstance(v, dict) and v:
            out.update(_flatten(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def completed_trials(folder):
    """[(config, run folder)] of the trials of ``folder`` that left an evaluated checkpoint, by trial name."""
    out = []
    for params in sorted(Path(folder).glob("*/params.json")):
        checkpoints = [c for c in sorted(params.parent.glob("checkpoint_*")) if (c / "eval.json").is_file()]
        if checkpoints:
            out.append((json.loads(params.read_text()), checkpoints[-1]))
    return out


def group_trials(trials):
    """{label: [(seed, run folder)] sorted by seed}: the trials grouped by the config values that vary
    across the sweep apart from the seed (one group, labelled by env and algo, if none do)."""
    flat = [_flatten(c) for c, _ in trials]
    keys = sorted({k for f in flat for k in f})
    varying = [k for k in keys if k != "seed" and len({json.dumps(f.get(k), sort_keys=True) for f in flat}) > 1]
    if "learner" in varying:  # a learner study: the learner's name says it all
        varying = ["learner"] + [k for k in varying if k != "learner" and not k.startswith("learners.")]
    groups = {}
    for f, (config, run) in zip(flat, trials, strict=True):
        name = config.get("learner") or config["algo"]
        label = ", ".join(f"{k}={f.get(k)}" for k in varying) or f"{config['env']} {name}"
        groups.setdefault(label, []).append((int(config.get("seed", 0)), run))
    return {label: sorted(members) for label, members in groups.items()}


def table(rows, metrics_order=METRICS):
    """Markdown table of the summary groups: one line per group and metric."""
    lines = [
        "| configuration | metric | IQM | 95 % CI | seeds | baselines (same episodes) |",
        "|---|---|---|---|---|---|",
    ]
    for g in rows:
        order = [m for m in metrics_order if m in g["aggregate"]] + [
            m for m in g["aggregate"] if m not in metrics_order
        ]
        for m in order:
            a = g["aggregate"][m]
            base = ", ".join(
                f"{name} {b[m]:.4g}" for name, b in g["baselines"].items() if isinstance(b.get(m), (int, float))
            )
            lines.append(
                f"| {g['label']} | {m} | {a['iqm']:.4g} | [{a['ci95'][0]:.4g}, {a['ci95'][1]:.4g}] "
                f"| {len(g['seeds'])} | {base or '-'} |"
            )
    return "\n".join(lines)


def write_summary(folder, metric=None, mode="max", reps=REPS):
    """Aggregate the trials of the sweep folder ``folder`` and write the files of the module doc.

    Returns the summary dict (also ``summary.json``)."""
    from training.plot import plot_seed_bands

    folder = Path(folder)
    groups = group_trials(completed_trials(folder))
    rows = []
    for i, (label, members) in enumerate(groups.items()):
        seeds, runs = zip(*members, strict=True)
        agg = aggregate_evaluations([r / "eval.json" for r in runs], reps=reps)
        out = folder / "groups" / str(i)
        out.mkdir(parents=True, exist_ok=True)
        (out / "eval.json").write_text(json.dumps({"label": label, **agg}, indent=2, default=float))
        rows.append(
            {
                "label": label,
                "seeds": list(seeds),
                "runs": [r.as_posix() for r in runs],
                "aggregate": agg["aggregate"],
                "baselines": agg.get("baselines", {}),
            }
        )
    summary = {"folder": folder.as_posix(), "metric": metric, "mode": mode, "groups": rows}
    if metric is not None:
        ranked = [g for g in rows if metric in g["aggregate"]]
        pick = max if mode == "max" else min
        summary["best"] = pick(ranked, key=lambda g: g["aggregate"][metric]["iqm"])["label"] if ranked else None
    (folder / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    (folder / "summary.md").write_text(table(rows) + "\n")
    with_curves = {
        label: [r for _, r in members if (r / "evaluations.npz").is_file()] for label, members in groups.items()
    }
    with_curves = {k: v for k, v in with_curves.items() if v}
    if with_curves:
        plot_seed_bands(with_curves, folder / "curves.png", title=folder.name)
    return summary


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", help="sweep folder (<storage>/<name>)")
    p.add_argument("--metric", default=None, help="the metric that ranks the configurations")
    p.add_argument("--mode", choices=("max", "min"), default="max", help="whether a higher or a lower metric is better")
    p.add_argument("--reps", type=int, default=REPS, help="bootstrap replications")
    args = p.parse_args(argv)
    write_summary(args.folder, metric=args.metric, mode=args.mode, reps=args.reps)
    print((Path(args.folder) / "summary.md").read_text())
    return 0


if __name__ == "__main__":
    sys.exit(main())
