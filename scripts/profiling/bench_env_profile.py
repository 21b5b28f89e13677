"""Where an env.step spends its time beyond mj_step: a pyinstrument profile per environment.

    .venv/bin/pip install pyinstrument      # profiling only, not a dependency
    .venv/bin/python scripts/profiling/bench_env_profile.py [ENV_ID ...] [--steps 300]

Prints, for each id, the call tree of ``env.unwrapped.step`` under random actions (the catapult
keeps its mass attached, as in ``softarm bench``), and the time split into mj_step and the rest:
where the env overhead goes.
"""

from __future__ import annotations

import argparse

import numpy as np


def profile_env(env_id, steps=300, seed=0):
    import gymnasium as gym
    from pyinstrument import Profiler

    from softarm_env.bench.envs import random_actions

    env = gym.make(env_id).unwrapped
    acts = random_actions(env_id, env.action_space, np.random.default_rng(seed), steps)
    env.reset(seed=seed)
    env.step(acts[0])
    prof = Profiler(interval=0.0002)
    prof.start()
    for a in acts:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    prof.stop()
    env.close()
    return prof


def mj_step_seconds(frame):
    """Total time of the mj_step frames under ``frame`` (a pyinstrument frame)."""
    if frame is None:
        return 0.0
    if "mj_step" in frame.function:
        return frame.time
    return sum(mj_step_seconds(c) for c in frame.children)


def main():
    import softarm_env  # noqa: F401  (registers the ids)
    from softarm_env.envs import ENV_IDS

    ap = argparse.ArgumentParser()
    ap.add_argument("ids", nargs="*", default=list(ENV_IDS))
    ap.add_argument("--steps", type=int, default=300)
    args = ap.parse_args()
    for env_id in args.ids:
        prof = profile_env(env_id, args.steps)
        print(f"===== {env_id}: {args.steps} steps")
        print(prof.output_text(unicode=False, color=False))
        root = prof.last_session.root_frame()
        phys = mj_step_seconds(root)
        print(
            f"mj_step {1e3 * phys / args.steps:.3f} ms, everything else {1e3 * (root.time - phys) / args.steps:.3f} ms "
            "per env step (profiled, so Python is inflated)"
        )


if __name__ == "__main__":
    main()
