"""Command line: ``softarm demo | verify | bench | model``.

* ``demo``   the main job: the shipped agents in MuJoCo (videos, throw against the elastica) and
  the analytical figures of the thesis.
* ``verify`` runs the MuJoCo experiments and draws them over the analysis, with an error table.
* ``bench``  physics, environment and elastica speed, against PyElastica (table + JSON).
* ``model``  writes the MuJoCo model of an env id as one MJCF file, for MuJoCo's own tools.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path


def _demo(args: argparse.Namespace) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")  # headless: matplotlib must never look for a display
    from softarm_env.demo import run_demo

    return run_demo(args.out, agents_dir=args.agents)


def _verify(args: argparse.Namespace) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    from softarm_env.figures.verify import run_verify

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report = run_verify(out, fast=args.fast)
    print(json.dumps(report, indent=2, default=str))
    return 0


def parse_value(text: str):
    """A command-line value: YAML scalars, lists and maps ("3", "[0.2, 0.4]", "true", "{a: 1}"), else
    a Python literal, else the text itself."""
    import ast

    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        try:
            return ast.literal_eval(text)
        except (ValueError, SyntaxError):
            return text


def parse_key_values(items, name: str) -> dict:
    """["key=value", ...] -> {key: parsed value}; ValueError naming ``name`` on an item without "="."""
    out = {}
    for item in items or []:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ValueError(f"{name} items must look like key=value, got {item!r}")
        out[key.strip()] = parse_value(value)
    return out


def _model(args: argparse.Namespace) -> int:
    import gymnasium as gym

    import softarm_env  # noqa: F401  (registers the ids)

    try:
        kwargs = parse_key_values(args.env_kwargs, "--env-kwargs")
    except ValueError as err:
        print(f"softarm model: {err}", file=sys.stderr)
        return 2
    try:
        env = gym.make(args.env_id, **kwargs)
    except (TypeError, ValueError) as err:  # an unknown keyword or a value out of its range
        print(f"softarm model: {err}", file=sys.stderr)
        return 2
    try:
        env.reset(seed=args.seed)
        out = Path(args.xml)
        out.parent.mkdir(parents=True, exist_ok=True)
        env.unwrapped.to_xml(out)
    finally:
        env.close()
    print(f"wrote {out} (open it with: python -m mujoco.viewer --mjcf={out})")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="softarm", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="run the shipped agents, write videos and figures")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    demo.add_argument(
        "--agents",
        default=None,
        metavar="DIR",
        help="folder of the shipped agents, <env id>/model.zip (default: training/models of the checkout, "
        "else of the current directory, else the agents packaged with softarm_env)",
    )
    demo.set_defaults(func=_demo)

    verify = sub.add_parser("verify", help="MuJoCo experiments against the elastica: figures and errors")
    verify.add_argument("--out", default="out/verify", help="output folder (default: out/verify)")
    verify.add_argument("--fast", action="store_true", help="fewer, coarser experiments")
    verify.set_defaults(func=_verify)
    from softarm_env.bench.command import add_arguments, run

    bench = sub.add_parser("bench", help="speed and accuracy benchmark (table + JSON)")
    add_arguments(bench)
    bench.set_defaults(func=run)

    from softarm_env.envs import ENV_IDS

    model = sub.add_parser(
        "model",
        help="write the MuJoCo model of an env as MJCF (for python -m mujoco.viewer, simulate)",
        description="Write the assembled MuJoCo model of an env id, after reset(seed), as one MJCF file. "
        "Its top comment lists what the env's stepping adds to the model (docs/models.md).",
    )
    model.add_argument("env_id", choices=ENV_IDS, metavar="ID", help=f"env id, one of {', '.join(ENV_IDS)}")
    model.add_argument(
        "--env-kwargs",
        nargs="+",
        default=None,
        metavar="K=V",
        help="keyword arguments of the env (values parsed as YAML, as in training/train.py)",
    )
    model.add_argument("--xml", required=True, metavar="PATH", help="the MJCF file to write")
    model.add_argument("--seed", type=int, default=0, help="seed of the reset before the export (default 0)")
    model.set_defaults(func=_model)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
