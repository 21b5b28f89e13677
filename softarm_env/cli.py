"""Command line: ``softarm demo | verify | bench``.

* ``demo``   the main job: the shipped agents in MuJoCo (videos, throw against the elastica) and
  the analytical figures of the thesis.
* ``verify`` runs the MuJoCo experiments and draws them over the analysis, with an error table.
* ``bench``  physics, environment and elastica speed, against PyElastica (table + JSON).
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


def _bench(args: argparse.Namespace) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    from softarm_env.bench import run_bench
    from softarm_env.bench.suite import PARTS

    run_bench(args.json, quick=args.quick, plot_path=args.plot, parts=tuple(args.only or PARTS))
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
    bench = sub.add_parser("bench", help="speed and accuracy benchmark (table + JSON)")
    bench.add_argument("--json", default=None, help="write the results as JSON to this path")
    bench.add_argument("--quick", action="store_true", help="tiny sizes: checks that the bench runs")
    bench.add_argument("--plot", default=None, help="write the accuracy-speed plot (PNG) to this path")
    bench.add_argument(
        "--only",
        nargs="+",
        choices=("physics", "batch", "pyelastica", "envs"),
        help="run only these parts (default: all)",
    )
    bench.set_defaults(func=_bench)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
