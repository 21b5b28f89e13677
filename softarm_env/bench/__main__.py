"""``python -m softarm_env.bench [options]``: the same as ``softarm bench [options]``."""

import argparse
import sys

from softarm_env.bench.command import add_arguments, run

if __name__ == "__main__":
    parser = add_arguments(argparse.ArgumentParser(prog="python -m softarm_env.bench", description=__doc__))
    sys.exit(run(parser.parse_args()))
