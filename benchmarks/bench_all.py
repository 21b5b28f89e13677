"""Full ``softarm bench`` run for the README: table on stdout, JSON and the accuracy–speed plot.

    .venv/bin/python benchmarks/bench_all.py            # writes benchmarks/bench_results.json
                                                        # and benchmarks/accuracy_speed.png

Takes about 10 minutes on 2 cores (PyElastica at its largest stable time step dominates).
Numbers depend on the machine and on its load: the JSON records the load average before and
after; compare ratios, which are measured in the same run.
"""

from __future__ import annotations

import pathlib

from softarm_env.bench import run_bench

HERE = pathlib.Path(__file__).resolve().parent

if __name__ == "__main__":
    run_bench(str(HERE / "bench_results.json"), quick=False, plot_path=str(HERE / "accuracy_speed.png"))
