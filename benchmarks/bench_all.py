"""Full ``softarm bench`` run for the README: table on stdout, the accuracy–speed plot, optional JSON.

    .venv/bin/python benchmarks/bench_all.py [--json PATH]   # writes benchmarks/accuracy_speed.png

Takes about 10 minutes on 2 cores (PyElastica at its largest stable time step dominates).
Numbers depend on the machine and on its load: the JSON records the load average before and
after; compare ratios, which are measured in the same run.
"""

from __future__ import annotations

import argparse
import pathlib

from softarm_env.bench import run_bench

HERE = pathlib.Path(__file__).resolve().parent

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    args = ap.parse_args()
    run_bench(args.json, quick=False, plot_path=str(HERE / "accuracy_speed.png"))
