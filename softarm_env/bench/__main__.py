"""``python -m softarm_env.bench [--quick] [--json PATH] [--plot PATH]`` (the same as ``softarm bench``)."""

import argparse
import sys

from .suite import run_bench


def main(argv=None):
    ap = argparse.ArgumentParser(prog="softarm bench", description="Performance benchmark of softarm-env")
    ap.add_argument("--quick", action="store_true", help="reduced smoke-test run (numbers are not measurements)")
    ap.add_argument("--json", metavar="PATH", help="write the results as JSON")
    ap.add_argument("--plot", metavar="PATH", help="write the accuracy–speed plot (PNG)")
    args = ap.parse_args(argv)
    run_bench(args.json, args.quick, plot_path=args.plot)
    return 0


if __name__ == "__main__":
    sys.exit(main())
