"""Ship the median of several training seeds, with every seed's evaluation and their aggregate.

    python training/ship_seeds.py RUN0 RUN1 RUN2 --out training/models/SoftArmCatapult-v1 \
        [--episodes 100] [--eval-args "--load-ratios 1.5 2 3 5 8 --open-loop"]

Each RUN is a shipped folder of one training seed (``train.py --ship DIR --ship-best``). The
shipped agent is the median seed by its validation score, the best EvalCallback return on the
evaluation env's own seeds (10000..), never on the held-out evaluation seeds. Every seed is then
evaluated with ``training/evaluate.py`` on the same held-out episodes (``OUT/seeds/seed<N>.json``;
an existing one is reused): the first one (the median, unless one exists) with the baselines,
the others without, and its baseline metrics are copied into theirs (the baselines do not depend
on the agent, and the episodes are the same, so they would be computed again bit for bit). The median's model,
statistics and config are copied into OUT with its video, and OUT/eval.json holds the median's
own evaluation plus ``seeds`` and ``aggregate`` (``training/aggregate.py``).
"""

from __future__ import annotations

import argparse
import json
import shlex
import shutil
import sys
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

from training.aggregate import aggregate_evaluations  # noqa: E402
from training.evaluate import main as evaluate_main  # noqa: E402

SHIPPED_FILES = ("model.zip", "vecnormalize.pkl", "config.yml", "evaluations.npz")


def validation_score(run: Path) -> float:
    """The best mean return of the run's EvalCallback evaluations (its own seeds 10000..)."""
    log = np.load(run / "evaluations.npz")
    return float(np.max(log["results"].mean(axis=1)))


def median_run(runs):
    """The run whose validation score is the median (the lower middle one for an even count)."""
    ranked = sorted(runs, key=validation_score)
    return ranked[(len(ranked) - 1) // 2]


def _copy_baselines(reference, ev, source):
    """Give ``ev`` the baseline blocks of ``reference`` (an evaluation on the same episodes)."""
    if reference.get("seed") != ev.get("seed") or reference.get("episodes") != ev.get("episodes"):
        raise ValueError("the baselines can only be shared between evaluations of the same episodes")
    ev["baselines"] = reference["baselines"]
    for r, block in (ev.get("per_load") or {}).items():
        block["baselines"] = reference["per_load"][r]["baselines"]
    ev["baselines_from"] = f"{source} (the same episodes)"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("runs", nargs="+", type=Path, help="shipped folders of the training seeds")
    p.add_argument("--out", required=True, type=Path, help="folder of the shipped agent (training/models/<env id>)")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--eval-args", default="", help="more training/evaluate.py arguments, one string")
    args = p.parse_args(argv)
    runs = [r.resolve() for r in args.runs]
    env_ids = {yaml.safe_load((r / "config.yml").read_text())["env_id"] for r in runs}
    if len(env_ids) != 1:
        raise SystemExit(f"the runs are of different envs: {sorted(env_ids)}")
    seeds_dir = args.out / "seeds"
    seeds_dir.mkdir(parents=True, exist_ok=True)
    chosen = median_run(runs)
    evals = {run: seeds_dir / f"seed{yaml.safe_load((run / 'config.yml').read_text())['seed']}.json" for run in runs}
    # an evaluation with the baselines serves every seed: an existing one, else the median's
    with_baselines = [f for f in evals.values() if f.is_file() and "baselines" in json.loads(f.read_text())]
    reference = with_baselines[0] if with_baselines else None
    for run in sorted(runs, key=lambda r: r != chosen):
        path = evals[run]
        if not path.is_file():
            evaluate_main(
                ["--model", str(run), "--episodes", str(args.episodes), "--json", str(path), "--no-video"]
                + shlex.split(args.eval_args)
                + ([] if reference is None else ["--no-baselines"])
            )
        if reference is None and "baselines" in json.loads(path.read_text()):
            reference = path
    for path in evals.values():
        ev = json.loads(path.read_text())
        if "baselines" not in ev:
            _copy_baselines(json.loads(reference.read_text()), ev, reference.name)
            path.write_text(json.dumps(ev, indent=2, default=float))
    for name in SHIPPED_FILES:
        if (chosen / name).is_file():
            shutil.copy2(chosen / name, args.out / name)
    from softarm_env.agent import load_agent, record_agent

    shipped = json.loads(evals[chosen].read_text())
    n, _, _ = record_agent(load_agent(args.out), args.out / "eval.mp4", seed=shipped["seed"])
    shipped["video"] = {"file": "eval.mp4", "frames": n, "seed": shipped["seed"]}
    shipped["selection"] = {
        "rule": "median seed by validation score (best EvalCallback return, seeds 10000..)",
        "validation_scores": {str(evals[r].stem): validation_score(r) for r in runs},
        "shipped": evals[chosen].stem,
    }
    evals[chosen].write_text(json.dumps(shipped, indent=2, default=float))
    out = aggregate_evaluations([evals[r] for r in runs], shipped=evals[chosen])
    root = Path(__file__).resolve().parents[1]
    for ev in out["seeds"]:  # relative to the repository, not this machine
        source = Path(ev["source"]).resolve()
        ev["source"] = source.relative_to(root).as_posix() if source.is_relative_to(root) else source.name
    (args.out / "eval.json").write_text(json.dumps(out, indent=2, default=float))
    print(f"shipped {chosen} ({evals[chosen].stem}) into {args.out}")
    for k, v in out["aggregate"].items():
        print(f"{k}: IQM {v['iqm']:.4g}  95 % CI [{v['ci95'][0]:.4g}, {v['ci95'][1]:.4g}]  ({len(runs)} seeds)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
