"""Results with error bars: the interquartile mean over training seeds and its 95 % bootstrap CI (rliable).

    python training/aggregate.py SEED0.json SEED1.json ... --out eval.json [--shipped SEED0.json]

Each input is an evaluation JSON of ``training/evaluate.py`` for one training seed (100 held-out
episodes). Every task metric of an input (``mean_landing_distance``, ``success_rate``,
``mean_final_error``, ..., those of an evaluation mode's block as ``"<mode>_mode.<metric>"`` and
those at a fixed load ratio as ``"per_load.R.<metric>"``, see :func:`seed_metrics`) is one score
per seed; across seeds the interquartile mean (``rliable.metrics.aggregate_iqm``) and
its 95 % stratified-bootstrap confidence interval (``rliable.library.get_interval_estimates``)
are reported. The output JSON holds the top-level keys of the shipped agent's own evaluation
(``--shipped``, default the first input: ``training/results_table.py`` reads them as before), plus
``seeds`` (the per-seed metric dicts, with their ``source`` file) and ``aggregate`` ({metric:
{"iqm": float, "ci95": [low, high]}}).
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from pathlib import Path

import numpy as np

# Top-level numeric keys of an evaluation JSON that are task metrics (not bookkeeping).
METRICS = (
    "mean_return",
    "mean_landing_distance",
    "success_rate",
    "mean_final_error",
    "mean_length_error_vs_optimal",
    "length_within_5_percent",
)
REPS = 10_000  # bootstrap replications (rliable's default, 50 000, is slow: arch resamples in a Python loop)


def _block_metrics(prefix, block):
    return {f"{prefix}{k}": float(block[k]) for k in METRICS if isinstance(block.get(k), (int, float))}


def seed_metrics(ev: dict) -> dict:
    """{metric: value} of one evaluation JSON: the METRICS at the top level, in each ``*_mode``
    block (``"<mode>_mode.<metric>"``) and at each load ratio R of ``per_load``
    (``"per_load.R.<metric>"``, with ``"per_load.R.fraction_of_<baseline>"``: the agent's landing
    distance over that baseline's on the same episodes)."""
    out = _block_metrics("", ev)
    for block, sub in ev.items():
        if block.endswith("_mode") and isinstance(sub, dict):
            out.update(_block_metrics(f"{block}.", sub))
    for r, sub in (ev.get("per_load") or {}).items():
        out.update(_block_metrics(f"per_load.{r}.", sub))
        for name, base in (sub.get("baselines") or {}).items():
            if name != "rigid_arm" and base.get("mean_landing_distance") and "mean_landing_distance" in sub:
                out[f"per_load.{r}.fraction_of_{name}"] = sub["mean_landing_distance"] / base["mean_landing_distance"]
    return out


def _interval_estimates(scores, func, reps, seed):
    """rliable's stratified-bootstrap point estimate and 95 % CI of ``func`` on the (runs, tasks, ...) ``scores``."""
    from rliable import library as rly

    with warnings.catch_warnings():  # arch warns about the RandomState that rliable hands it
        warnings.simplefilter("ignore", FutureWarning)
        point, ci = rly.get_interval_estimates(
            {"x": scores}, func, reps=int(reps), random_state=np.random.RandomState(seed)
        )
    return point["x"], ci["x"]


def iqm_interval(scores, reps=REPS, seed=0):
    """(IQM, [low, high]) of ``scores``: one array (runs,) or (runs, tasks); the 95 % CI by
    stratified bootstrap over runs (rliable's percentile method)."""
    from rliable import metrics

    x = np.asarray(scores, dtype=float)
    point, ci = _interval_estimates(x.reshape(len(x), -1), lambda s: np.array([metrics.aggregate_iqm(s)]), reps, seed)
    return float(point[0]), [float(ci[0, 0]), float(ci[1, 0])]


def iqm_curve(curves, reps=2_000, seed=0):
    """IQM and 95 % CI across runs at each point of ``curves`` (runs, points): arrays (points,), (2, points)."""
    from rliable import metrics

    x = np.asarray(curves, dtype=float)[:, None, :]  # (runs, 1 task, points)
    return _interval_estimates(
        x, lambda s: np.array([metrics.aggregate_iqm(s[..., j]) for j in range(s.shape[-1])]), reps, seed
    )


def aggregate(per_seed, reps=REPS, seed=0) -> dict:
    """{metric: {"iqm", "ci95"}} over the per-seed metric dicts (the metrics every seed has)."""
    keys = [k for k in per_seed[0] if all(k in m for m in per_seed)]
    out = {}
    for k in keys:
        iqm, ci = iqm_interval([m[k] for m in per_seed], reps=reps, seed=seed)
        out[k] = {"iqm": iqm, "ci95": ci}
    return out


def aggregate_evaluations(paths, shipped=None, reps=REPS, seed=0) -> dict:
    """The aggregated evaluation dict of the per-seed evaluation JSONs ``paths`` (see the module doc)."""
    paths = [Path(p) for p in paths]
    if not paths:
        raise ValueError("no evaluation JSONs given")
    evals = [json.loads(p.read_text()) for p in paths]
    env_ids = {ev.get("env_id") for ev in evals}
    if len(env_ids) != 1:
        raise ValueError(f"the evaluation JSONs are of different envs: {sorted(map(str, env_ids))}")
    per_seed = [{"source": p.as_posix(), **seed_metrics(ev)} for p, ev in zip(paths, evals, strict=True)]
    base = json.loads(Path(shipped).read_text()) if shipped else evals[0]
    out = {k: v for k, v in base.items() if k not in ("seeds", "aggregate")}
    out["seeds"] = per_seed
    metrics_only = [{k: v for k, v in m.items() if k != "source"} for m in per_seed]
    out["aggregate"] = aggregate(metrics_only, reps=reps, seed=seed)
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("evals", nargs="+", help="per-seed evaluation JSONs of training/evaluate.py")
    p.add_argument("--out", required=True, help="aggregated JSON path (e.g. training/models/<env id>/eval.json)")
    p.add_argument("--shipped", default=None, help="evaluation JSON of the shipped agent (default: the first input)")
    p.add_argument("--reps", type=int, default=REPS, help="bootstrap replications")
    args = p.parse_args(argv)
    out = aggregate_evaluations(args.evals, shipped=args.shipped, reps=args.reps)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=2, default=float))
    for k, v in out["aggregate"].items():
        print(f"{k}: IQM {v['iqm']:.4g}  95 % CI [{v['ci95'][0]:.4g}, {v['ci95'][1]:.4g}]  ({len(out['seeds'])} seeds)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
