"""The environment part of ``softarm bench`` alone (env.step overhead, elastica share, vector scaling).

    .venv/bin/python benchmarks/bench_envs.py [--json PATH]   # ~3 min on 2 cores

The same code and keys as the "environments" part of ``softarm bench`` (env_steps_per_s,
env_overhead_ratio, elastica_fraction, vector, async_scaling_2, gym_async_scaling_2, ...), for a
rerun of these figures in a short idle window of a shared machine. Records the load average
before and after; run it with nothing else busy.
"""

from __future__ import annotations

import argparse
import json
import time

from softarm_env.bench import envs
from softarm_env.bench.timing import cpu_count, load_average

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    args = ap.parse_args()
    meta = dict(started=time.strftime("%Y-%m-%d %H:%M:%S"), cpus=cpu_count(), load_average_start=load_average())
    result = envs.measure_envs(quick=False, progress=print)
    meta["load_average_end"] = load_average()
    result["meta"] = meta
    for env_id, v in result["vector"].items():
        s1 = v["sync_1"]["steps_per_s"]
        print(f"{env_id}: " + ", ".join(f"{k} {d['steps_per_s']:.0f}/s (x{d['steps_per_s'] / s1:.2f})" for k, d in v.items()))
    print(f"async_scaling_2 ({result['async_scaling_2_config']}) = {result['async_scaling_2']:.3f}, "
          f"batched_subprocess_scaling_2 = {result.get('batched_subprocess_scaling_2', float('nan')):.3f}, "
          f"gym_async_scaling_2 = {result['gym_async_scaling_2']:.3f}, async_spin_scaling_2 = {result['async_spin_scaling_2']:.3f}")
    print(f"load average {meta['load_average_start']:.2f} -> {meta['load_average_end']:.2f}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(result, f, indent=1, default=float)
