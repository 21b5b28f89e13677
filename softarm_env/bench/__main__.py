"""``python -m softarm_env.bench [options]``: the same as ``softarm bench [options]``."""

import sys

from softarm_env.cli import main

if __name__ == "__main__":
    sys.exit(main(["bench", *sys.argv[1:]]))
