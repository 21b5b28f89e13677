"""Where the env.step time goes beyond the physics, without a profiler's inflation.

    .venv/bin/python scripts/profiling/bench_env_breakdown.py [ENV_ID ...] [--steps 300]

Times (thread CPU time, so a shared machine's load does not enter) each stage of
``SoftArmEnv.step`` by wrapping the stage methods of one env instance: the action check, the
action, ``ArmModel.step`` (split into its ``mj_step`` calls and the Python around them), the
divergence check, the task step (with the elastica calls inside it, timed as in
``softarm bench``), the observation. Prints microseconds per env step and the share of the step.
"""

from __future__ import annotations

import argparse
import time

import mujoco
import numpy as np

STAGES = ("_check_action", "_apply_action", "_diverged", "_task_step", "_observe")


def breakdown(env_id, steps=300, seed=0):
    import gymnasium as gym

    from softarm_env.bench.envs import elastica_timer, random_actions

    env = gym.make(env_id).unwrapped
    acts = random_actions(env_id, env.action_space, np.random.default_rng(seed), steps)
    env.reset(seed=seed)
    env.step(acts[0])
    acc = {k: 0.0 for k in STAGES + ("arm.step", "mj_step", "total")}
    clock = time.thread_time

    def timed(name, fn):
        def inner(*a, **k):
            t0 = clock()
            try:
                return fn(*a, **k)
            finally:
                acc[name] += clock() - t0

        return inner

    for name in STAGES:
        setattr(env, name, timed(name, getattr(env, name)))
    arm = env.arm
    arm.step = timed("arm.step", arm.step)
    real_step = mujoco.mj_step

    def counted_step(*a, **k):
        t0 = clock()
        try:
            return real_step(*a, **k)
        finally:
            acc["mj_step"] += clock() - t0

    mujoco.mj_step = counted_step  # ArmModel looks mj_step up on the module at call time
    try:
        with elastica_timer(env) as el:
            for a in acts:
                t0 = clock()
                _, _, term, trunc, _ = env.step(a)
                acc["total"] += clock() - t0
                if term or trunc:
                    env.reset()
            acc["elastica (in _task_step/_observe)"] = el.total
    finally:
        mujoco.mj_step = real_step
        env.close()
    acc["arm.step Python"] = acc["arm.step"] - acc["mj_step"]
    acc["step() body (dicts, bookkeeping)"] = acc["total"] - sum(acc[k] for k in STAGES) - acc["arm.step"]
    return {k: v / steps for k, v in acc.items()}


def main():
    import softarm_env  # noqa: F401
    from softarm_env.envs import ENV_IDS

    ap = argparse.ArgumentParser()
    ap.add_argument("ids", nargs="*", default=list(ENV_IDS))
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args()
    for env_id in args.ids:
        b = breakdown(env_id, args.steps)
        total = b["total"]
        print(
            f"===== {env_id}: {1e3 * total:.3f} ms CPU per env step, mj_step {1e3 * b['mj_step']:.3f} ms "
            f"(overhead x{total / b['mj_step']:.3f})"
        )
        for k in (
            ("mj_step", "arm.step Python")
            + STAGES
            + ("elastica (in _task_step/_observe)", "step() body (dicts, bookkeeping)")
        ):
            print(f"  {k:36s} {1e6 * b[k]:9.1f} us  {100 * b[k] / total:5.1f} %")


if __name__ == "__main__":
    main()
