"""Command line: ``softarm demo | verify``.

* ``demo``   the main job: the analytical figures of the thesis, computed by the elastica module.
* ``verify`` runs the MuJoCo experiments and draws them over the analysis, with an error table.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path


def _demo(args: argparse.Namespace) -> int:
    # Headless machines: matplotlib must never look for a display.
    os.environ.setdefault("MPLBACKEND", "Agg")
    from softarm_env.figures import clamp, sleeve

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    written = []
    for name, module in (("rotating clamp (ch. 4-5)", clamp), ("sliding sleeve (ch. 13)", sleeve)):
        print(f"[demo] {name} ...", flush=True)
        written += module.write_figures(out)
    print(f"[demo] wrote {len(written)} figures in {time.perf_counter() - start:.0f} s:")
    for path in written:
        print(f"  {path}")
    return 0


def _verify(args: argparse.Namespace) -> int:
    os.environ.setdefault("MPLBACKEND", "Agg")
    from softarm_env.figures.verify import run_verify

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    report = run_verify(out, fast=args.fast)
    print(json.dumps(report, indent=2, default=str))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="softarm", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)

    demo = sub.add_parser("demo", help="write the analytical compass/catapult/sleeve figures")
    demo.add_argument("--out", default="out/demo", help="output folder (default: out/demo)")
    demo.set_defaults(func=_demo)

    verify = sub.add_parser("verify", help="MuJoCo experiments against the elastica: figures and errors")
    verify.add_argument("--out", default="out/verify", help="output folder (default: out/verify)")
    verify.add_argument("--fast", action="store_true", help="fewer, coarser experiments")
    verify.set_defaults(func=_verify)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
