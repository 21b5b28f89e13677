"""CPU-time ceiling of the project's vector env on n cores, measurable on a busy machine.

    .venv/bin/python scripts/profiling/bench_vector_cpu.py [ENV_ID ...]

Throughput scaling needs an idle machine; what a vector env costs in CPU does not. For
``BatchedSubprocVecEnv`` with w workers of k envs, this measures the CPU time per env step of the
workers (from /proc, user + system: env steps, pickling, pipe wake-ups) and of the main process,
and the CPU time per step of one plain ``gym.make`` env in this process. With w free cores the
throughput can be at most w x (plain) / (workers + main) times that of the plain env: the
ceiling of ``async_scaling_2`` when nothing else runs, before the wake-up latency (which is only
seen in wall time) and the virtual CPUs' interference with each other. Linux only (/proc).
"""

from __future__ import annotations

import functools
import os
import sys
import time

import gymnasium as gym
import numpy as np

from softarm_env.bench.envs import env_ids, random_actions
from softarm_env.sb3 import BatchedSubprocVecEnv


def proc_cpu(pid):
    """User + system CPU seconds of process ``pid`` (from /proc/PID/stat)."""
    with open(f"/proc/{pid}/stat") as f:
        parts = f.read().rsplit(")", 1)[1].split()
    return (int(parts[11]) + int(parts[12])) / os.sysconf("SC_CLK_TCK")


def plain_cpu_per_step(eid, acts):
    """CPU seconds per step of one plain ``gym.make`` env in this process (resets included)."""
    env = gym.make(eid)
    env.reset(seed=0)
    for a in acts[:10]:
        env.step(a)
    c0 = time.process_time()
    for a in acts:
        _, _, te, tr, _ = env.step(a)
        if te or tr:
            env.reset()
    out = (time.process_time() - c0) / len(acts)
    env.close()
    return out


if __name__ == "__main__":
    ids = sys.argv[1:] or list(env_ids())
    env_ids()
    for eid in ids:
        acts = random_actions(eid, gym.make(eid).action_space, np.random.default_rng(0), 600)
        plain_before = plain_cpu_per_step(eid, acts)
        rows = []
        for w, k in ((2, 8), (2, 4), (1, 8)):
            v = BatchedSubprocVecEnv([functools.partial(gym.make, eid)] * (w * k), n_workers=w)
            v.seed(0)
            v.reset()
            A = random_actions(eid, v.action_space, np.random.default_rng(1), 105 * w * k).reshape(105, w * k, -1)
            for a in A[:5]:
                v.step(a)
            pids = [p.pid for p in v.processes]
            wc0, m0 = sum(proc_cpu(p) for p in pids), time.process_time()
            for a in A[5:]:
                v.step(a)
            n = (len(A) - 5) * w * k
            wcpu = (sum(proc_cpu(p) for p in pids) - wc0) / n
            mcpu = (time.process_time() - m0) / n
            v.close()
            rows.append((w, k, wcpu, mcpu))
        # the plain env before and after the vector envs: the machine's state drifts
        plain = 0.5 * (plain_before + plain_cpu_per_step(eid, acts))
        for w, k, wcpu, mcpu in rows:
            print(
                f"{eid} batched_{w}x{k}: CPU per env step: workers {1e3 * wcpu:.3f} ms + main {1e3 * mcpu:.3f} ms; "
                f"plain env {1e3 * plain:.3f} ms; ceiling on {w} core(s) {w * plain / (wcpu + mcpu):.2f}x",
                flush=True,
            )
