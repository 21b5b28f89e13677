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
same evaluation episodes.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

import softarm_env  # noqa: E402,F401  (headless GL backend before mujoco is imported)
from softarm_env.demo import evaluate_agent, load_agent, record_agent  # noqa: E402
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
    p.add_argument(
        "--env-kwargs",
        nargs="*",
        default=[],
        metavar="KEY=VALUE",
        help="override the agent's env kwargs for the agent and every baseline, e.g. load_ratio_range=[4,4]",
    )
    return p


def open_loop_metrics(agent, episodes, seed, search_seeds=range(5), **search):
    """Metrics of the best open-loop throw at the agent's load ratio on the episodes ``seed + k``,
    with its ``speed`` and ``release_step`` and the ``search_mean_landing_distance`` over
    ``search_seeds``; ``search`` goes to ``best_open_loop_throw`` (its grid). None unless the
    agent's env is a Catapult with one load ratio."""
    import inspect

    from softarm_env.baselines import OpenLoopThrowPolicy, best_open_loop_throw, evaluate

    env = agent.make_env()
    try:
        params = inspect.signature(type(env.unwrapped)).parameters
        if "load_ratio_range" not in params:
            return None
        kwargs = dict(agent.env_kwargs)
        lo, hi = kwargs.pop("load_ratio_range", params["load_ratio_range"].default)
        if lo != hi:
            return None
        best = best_open_loop_throw(agent.env_id, lo, seeds=search_seeds, **kwargs, **search)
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
        open_loop = open_loop_metrics(agent, args.episodes, args.seed)
        if open_loop is None:
            print("--open-loop: only for the Catapult at one load ratio; skipped", file=sys.stderr)
        else:
            metrics.setdefault("baselines", {})["open_loop"] = open_loop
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
