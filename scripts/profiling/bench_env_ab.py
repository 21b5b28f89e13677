"""env.step overhead of a baseline source tree against the working tree, paired in one process.

    git archive HEAD softarm_env assets | tar -x -C /tmp/softarm_base   # the baseline, e.g. HEAD
    .venv/bin/python scripts/profiling/bench_env_ab.py --baseline /tmp/softarm_base [--steps 200] [--reps 2] [ID ...]

On a shared machine, two runs of the bench a minute apart can differ by more than a code change
does. Here both versions live in the same process: the baseline package is copied to a temporary
directory as ``softarm_baseline`` (its absolute ``softarm_env`` imports rewritten), and for every
recorded state each version's ``env.step`` and its ``frame_skip`` bare ``mj_step`` calls are
timed back to back (thread CPU time; which tree goes first alternates from state to state), so
load changes hit both alike. Prints, per env id, the
overhead ratio (env time over raw time, summed and as the median of per-state ratios) of both,
and the elastica share of the step as ``softarm bench`` measures it (each tree's own timer, in a
second pass over the same states).
The envs are built by class with default arguments (no registry), from the same random actions.
"""

from __future__ import annotations

import argparse
import importlib
import pathlib
import shutil
import sys
import tempfile
import time

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
CLASSES = {
    "SoftArmReach-v0": ("reach", "SoftArmReachEnv"),
    "SoftArmCatapult-v0": ("catapult", "SoftArmCatapultEnv"),
    "SoftArmSleeve-v0": ("sleeve", "SoftArmSleeveEnv"),
}


def install_baseline(src: pathlib.Path, dest: pathlib.Path) -> str:
    """Copy ``src/softarm_env`` to ``dest/softarm_baseline`` with its absolute imports renamed.

    Returns the package name.
    """
    pkg = dest / "softarm_baseline"
    shutil.copytree(src / "softarm_env", pkg, ignore=shutil.ignore_patterns("__pycache__"))
    for f in pkg.rglob("*.py"):
        f.write_text(f.read_text().replace("softarm_env", "softarm_baseline"))
    assets = src / "assets" if (src / "assets").is_dir() else ROOT / "assets"
    (dest / "assets").symlink_to(assets.resolve())
    return "softarm_baseline"


def paired(env_id, packages, steps, reps, seed=0):
    import mujoco

    from softarm_env.bench.envs import random_actions, record_states

    mod, cls = CLASSES[env_id]
    envs = {p: getattr(importlib.import_module(f"{p}.envs.{mod}"), cls)() for p in packages}
    ref = envs["softarm_env"]
    acts = random_actions(env_id, ref.action_space, np.random.default_rng(seed), steps)
    states = record_states(ref, acts, seed)
    for e in envs.values():
        e.reset(seed=seed)
    cpu = time.thread_time
    sums = {p: [0.0, 0.0] for p in envs}
    ratios = {p: [] for p in envs}
    order = list(envs.items())
    for _ in range(reps):
        for i, (s, a) in enumerate(zip(states, acts)):
            # alternate which tree goes first, so that neither always runs after the other's step
            for p, e in order if i % 2 == 0 else order[::-1]:
                e.arm.restore_state(s)
                t0 = cpu()
                e.step(a)
                t_env = cpu() - t0
                e.arm.restore_state(s)
                t0 = cpu()
                mujoco.mj_step(e.model, e.data, nstep=e.frame_skip)
                t_raw = cpu() - t0
                sums[p][0] += t_env
                sums[p][1] += t_raw
                ratios[p].append(t_env / t_raw)
    # Elastica share, as ``softarm bench`` measures it (each tree's own timer), states alternating.
    timers = {p: importlib.import_module(f"{p}.bench.envs").elastica_timer for p in envs}
    el = {p: [0.0, 0.0] for p in envs}
    for _ in range(reps):
        for s, a in zip(states, acts):
            for p, e in envs.items():
                with timers[p](e) as timer:
                    e.arm.restore_state(s)
                    t0 = cpu()
                    e.step(a)
                    el[p][1] += cpu() - t0
                    el[p][0] += timer.total
    for e in envs.values():
        e.close()
    n = steps * reps
    return {
        p: dict(
            overhead_ratio=sums[p][0] / sums[p][1],
            overhead_ratio_median=float(np.median(ratios[p])),
            env_step_us=1e6 * sums[p][0] / n,
            raw_step_us=1e6 * sums[p][1] / n,
            elastica_fraction=el[p][0] / el[p][1],
        )
        for p in envs
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("ids", nargs="*", default=list(CLASSES))
    ap.add_argument(
        "--baseline", required=True, type=pathlib.Path, help="directory holding the baseline softarm_env/ (and assets/)"
    )
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--reps", type=int, default=2)
    args = ap.parse_args()
    sys.path.insert(0, str(ROOT))
    with tempfile.TemporaryDirectory() as tmp:
        base = install_baseline(args.baseline, pathlib.Path(tmp))
        sys.path.insert(0, tmp)
        importlib.import_module("softarm_env")
        importlib.import_module(base)
        for env_id in args.ids:
            r = paired(env_id, (base, "softarm_env"), args.steps, args.reps)
            print(
                f"{env_id:20s} "
                + " | ".join(
                    f"{'baseline' if p == base else 'working tree'}: overhead x{d['overhead_ratio']:.3f} "
                    f"(median x{d['overhead_ratio_median']:.3f}), env {d['env_step_us']:.0f} us, "
                    f"raw {d['raw_step_us']:.0f} us, "
                    f"elastica {100 * d['elastica_fraction']:.2f} %"
                    for p, d in r.items()
                ),
                flush=True,
            )


if __name__ == "__main__":
    main()
