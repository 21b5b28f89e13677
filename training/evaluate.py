"""Evaluate a trained agent against the scripted elastica and rigid-arm baselines; write JSON + mp4.

    python training/evaluate.py --model training/models/SoftArmReach-v0 --episodes 100 --json OUT.json
    python training/evaluate.py --model training/models/SoftArmCatapult-v0 --env-kwargs load_ratio_range=[4,4]

The agent (deterministic policy) and every baseline run the same seeded episodes, seeds
``--seed + k`` (default base 1000000: apart from the training seeds 0.. and the EvalCallback seeds
10000.., so the targets are held out), on the agent's env with ``--env-kwargs key=value``
overriding its kwargs (values parsed as YAML, as in train.py; the JSON's ``env_kwargs`` are those
evaluated, ``env_kwargs_override`` the overrides). The JSON has the keys ``env_id``, ``episodes``,
``success_rate`` (Reach, Sleeve), ``mean_final_error``, ``mean_length_error_vs_optimal`` (Reach in
the optimal-length mode), ``mean_landing_distance`` (Catapult) and ``baselines`` {name: same
metrics}; distances are in the env's units (landing distance / l; final error in m). The video
(one episode of the agent, seed ``--seed``, rendered offscreen) goes to ``--video`` (default: the
JSON path with ``.mp4``; ``--no-video`` skips it). ``--open-loop`` (Catapult at one load ratio)
adds the baseline ``open_loop``: the best constant-speed throw with a fixed release step
(``softarm_env.baselines.best_open_loop_throw``), searched on the training seeds 0-4, thrown on the
same evaluation episodes; ``--open-loop-table PATH`` keeps the searched throws in a JSON file (keyed
by env id, env kwargs, load ratio and search seeds) and reuses them, so that the agents of several
training seeds are compared with one search per load. ``--load-ratios R ...`` (Catapult) also
evaluates the agent and every baseline at each fixed load ratio P/Pcr = R, on the same episodes
for each, filed under ``per_load`` {"R": metrics}.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

import softarm_env  # noqa: E402,F401  (headless GL backend before mujoco is imported)
from softarm_env.agent import load_agent, record_agent  # noqa: E402
from softarm_env.evaluation import evaluate_agent  # noqa: E402
from training.common import parse_key_values  # noqa: E402

DEFAULT_SEED = 1_000_000
CHECK_EPISODES = 3


def build_parser():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--model", required=True, help="run folder or shipped folder (config.yml + model.zip)")
    p.add_argument("--episodes", type=int, default=100)
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help="first episode seed")
    p.add_argument("--json", default=None, help="metrics JSON path (default: <model>/eval.json)")
    p.add_argument("--video", default=None, help="mp4 path (default: the JSON path with .mp4)")
    p.add_argument("--no-video", action="store_true")
    p.add_argument("--no-baselines", action="store_true")
    p.add_argument("--best", action="store_true", help="use best_model.zip (EvalCallback) instead of model.zip")
    p.add_argument(
        "--open-loop",
        action="store_true",
        help="Catapult: also the best open-loop throw (searched on seeds 0-4, minutes), on the same episodes",
    )
    p.add_argument("--open-loop-table", default=None, help="JSON of the searched open-loop throws (reused, extended)")
    p.add_argument(
        "--load-ratios",
        nargs="*",
        type=float,
        default=[],
        metavar="R",
        help="Catapult: also evaluate at each fixed load ratio P/Pcr = R (under per_load)",
    )
    p.add_argument(
        "--env-kwargs",
        nargs="*",
        default=[],
        metavar="KEY=VALUE",
        help="override the agent's env kwargs for the agent and every baseline, e.g. load_ratio_range=[4,4]",
    )
    return p


def _has_load_ratio(agent):
    from training.common import env_arguments

    return "load_ratio_range" in env_arguments(agent.env_id)


def _searched_throw(table, env_id, load_ratio, search_seeds, env_kwargs, search):
    """``best_open_loop_throw`` without its grid, read from the JSON file ``table`` when it holds
    this search, else run (and added to ``table``); ``table`` None: always run."""
    from softarm_env.baselines import best_open_loop_throw

    key = json.dumps([env_id, load_ratio, list(search_seeds), env_kwargs, search], sort_keys=True, default=float)
    path = Path(table) if table else None
    stored = json.loads(path.read_text()) if path and path.is_file() else {}
    if key not in stored:
        best = best_open_loop_throw(env_id, load_ratio, seeds=search_seeds, **env_kwargs, **search)
        stored[key] = {k: v for k, v in best.items() if k != "grid"}
        if path:  # written whole and renamed: concurrent evaluations never read half a file
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(f".{os.getpid()}.tmp")
            tmp.write_text(json.dumps(stored, indent=1))
            os.replace(tmp, path)
    return stored[key]


def open_loop_metrics(agent, episodes, seed, search_seeds=range(5), table=None, **search):
    """Metrics of the best open-loop throw at the agent's load ratio on the episodes ``seed + k``,
    with its ``speed`` and ``release_step`` and the ``search_mean_landing_distance`` over
    ``search_seeds``; ``search`` goes to ``best_open_loop_throw`` (its grid), ``table`` is the
    JSON file of searched throws (see the module doc). None unless the agent's env is a Catapult
    with one load ratio."""
    from softarm_env.baselines import OpenLoopThrowPolicy, evaluate

    if not _has_load_ratio(agent):
        return None
    env = agent.make_env()
    try:
        kwargs = {k: v for k, v in agent.env_kwargs.items() if k != "load_ratio_range"}
        lo, hi = env.unwrapped.load_ratio_range  # the agent's kwargs, else the registered default
        if lo != hi:
            return None
        best = _searched_throw(table, agent.env_id, float(lo), [int(k) for k in search_seeds], kwargs, search)
        out = evaluate(env, OpenLoopThrowPolicy(best["speed"], best["release_step"]), episodes=episodes, seed=seed)
    finally:
        env.close()
    out.update(
        speed=best["speed"],
        release_step=best["release_step"],
        search_seeds=best["seeds"],
        search_mean_landing_distance=best["mean_landing_distance"],
    )
    return out


def per_load_metrics(agent, args, with_baselines=True):
    """{"R": metrics} of ``agent`` and its baselines (the open-loop throw with ``--open-loop``) at
    each fixed load ratio R of ``args.load_ratios``, on the episodes ``args.seed + k``."""
    if not _has_load_ratio(agent):
        raise SystemExit(f"--load-ratios: {agent.env_id} has no load_ratio_range (only the Catapult)")
    out = {}
    for r in args.load_ratios:
        at_r = dataclasses.replace(agent, env_kwargs={**agent.env_kwargs, "load_ratio_range": [r, r]})
        m = evaluate_agent(at_r, episodes=args.episodes, seed=args.seed, with_baselines=with_baselines)
        m = {k: v for k, v in m.items() if k not in ("env_id", "algo", "seed", "env_kwargs")}
        if args.open_loop and with_baselines:
            m["baselines"]["open_loop"] = open_loop_metrics(at_r, args.episodes, args.seed, table=args.open_loop_table)
        out[f"{r:g}"] = m
    return out


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    if args.episodes < 1:
        raise SystemExit(f"--episodes must be >= 1, got {args.episodes}")
    override = parse_key_values(args.env_kwargs, "--env-kwargs")
    t0 = time.perf_counter()
    agent = load_agent(args.model, best=args.best)
    if override:
        agent = dataclasses.replace(agent, env_kwargs={**agent.env_kwargs, **override})
    metrics = evaluate_agent(agent, episodes=args.episodes, seed=args.seed, with_baselines=not args.no_baselines)
    metrics["model"] = "best_model.zip" if args.best else "model.zip"
    if override:
        metrics["env_kwargs_override"] = override
    if args.open_loop:
        open_loop = open_loop_metrics(agent, args.episodes, args.seed, table=args.open_loop_table)
        if open_loop is None and not args.load_ratios:
            print("--open-loop: only for the Catapult at one load ratio; skipped", file=sys.stderr)
        elif open_loop is not None:
            metrics.setdefault("baselines", {})["open_loop"] = open_loop
    if args.load_ratios:
        metrics["per_load"] = per_load_metrics(agent, args, with_baselines=not args.no_baselines)
    # The first few episodes alone, so that a test can re-run them quickly and compare
    # (tests/test_training_shipped.py).
    n_check = min(CHECK_EPISODES, args.episodes)
    metrics["check"] = evaluate_agent(agent, episodes=n_check, seed=args.seed, with_baselines=False)
    metrics["check"].pop("env_kwargs", None)
    json_path = Path(args.json) if args.json else Path(args.model) / "eval.json"
    if not args.no_video:
        video = Path(args.video) if args.video else json_path.with_suffix(".mp4")
        n, _, _ = record_agent(agent, video, seed=args.seed)
        metrics["video"] = {"file": video.name, "frames": n, "seed": args.seed}
    metrics["command"] = "python training/evaluate.py " + " ".join(argv if argv is not None else sys.argv[1:])
    json_path.parent.mkdir(parents=True, exist_ok=True)
    with open(json_path, "w") as f:
        json.dump(metrics, f, indent=2, default=float)
    print(json.dumps({k: v for k, v in metrics.items() if k != "env_kwargs"}, indent=2, default=float))
    print(f"wrote {json_path} in {time.perf_counter() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
