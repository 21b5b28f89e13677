"""The ``bench`` command's options and entry, shared by ``softarm bench`` and ``python -m softarm_env.bench``."""

from __future__ import annotations

import argparse
import os

from .suite import PARTS


def add_arguments(parser: argparse.ArgumentParser) -> argparse.ArgumentParser:
    parser.add_argument("--json", default=None, help="write the results as JSON to this path")
    parser.add_argument("--quick", action="store_true", help="tiny sizes: checks that the bench runs")
    parser.add_argument("--plot", default=None, help="write the accuracy-speed plot (PNG) to this path")
    parser.add_argument("--only", nargs="+", choices=PARTS, help="run only these parts (default: all)")
    return parser


def run(args: argparse.Namespace) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    from .suite import run_bench

    run_bench(args.json, quick=args.quick, plot_path=args.plot, parts=tuple(args.only or PARTS))
    return 0
