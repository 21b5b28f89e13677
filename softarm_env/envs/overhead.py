r"""Cost of ``env.step`` against the bare physics it runs (for the benchmark of issue 7).

``step_overhead(env_id)`` records a short random-action trajectory, then, for every recorded
state, times (i) ``env.step(action)`` and (ii) ``frame_skip`` bare ``mujoco.mj_step`` calls from
the same state, interleaved so that machine load affects both alike; medians are reported. The
ratio env/raw is the overhead figure of issue 7 (target <= 1.1). The elastica feature cost is the
median time of the environment's analytical prediction (``branch_prediction``) per step.
"""

from __future__ import annotations

import time

import mujoco
import numpy as np

__all__ = ["step_overhead"]


def step_overhead(env_id, n=200, seed=0, **env_kwargs):
    """Dict: env_steps_per_s, raw_step_ms, env_step_ms, overhead_ratio (of medians),
    overhead_ratio_paired (median of per-state ratios), overhead_ratio_min (of minima), elastica_us,
    elastica_fraction."""
    import gymnasium as gym

    from .base import branch_prediction, branch_table

    env = gym.make(env_id, **env_kwargs).unwrapped
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    states, actions = [], []
    for _ in range(n):
        a = rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32)
        if a.size > 1 and env_id.startswith("SoftArmCatapult"):
            a[1] = -1.0  # keep the mass attached: the throw is timed in its loaded phase
        states.append(env.arm.save_state())
        actions.append(a)
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    m, d = env.model, env.data
    t_env, t_raw, t_el = [], [], []
    perf = time.perf_counter
    for s, a in zip(states, actions):
        env.arm.restore_state(s)
        t0 = perf()
        env.step(a)
        t_env.append(perf() - t0)
        env.arm.restore_state(s)
        t0 = perf()
        mujoco.mj_step(m, d, nstep=env.frame_skip)
        t_raw.append(perf() - t0)
        # The elastica feature of the step: one prediction on the branch the rod is on.
        tip = env.arm.tip_position() / env.arm.outer_length()
        r = min(max(getattr(env, "_r", getattr(env, "_load_ratio", 3.0)), 1e-6), 25.0)
        table = branch_table(r) if hasattr(env, "_table") else None
        alpha = env.arm.clamp_angle()
        t0 = perf()
        if table is not None:
            table.predict(alpha, (tip[0], tip[1]), prefer=0)
        else:
            branch_prediction(r, alpha, (tip[0], tip[1]), prefer=0)
        t_el.append(perf() - t0)
    env.close()
    env_ms = float(np.median(t_env)) * 1e3
    raw_ms = float(np.median(t_raw)) * 1e3
    el_us = float(np.median(t_el)) * 1e6
    return {
        "env_id": env_id,
        "env_steps_per_s": 1e3 / env_ms,
        "raw_step_ms": raw_ms,
        "env_step_ms": env_ms,
        "overhead_ratio": env_ms / raw_ms,
        "elastica_us": el_us,
        "elastica_fraction": el_us * 1e-3 / env_ms,
        # Per-state ratios (each pair timed back to back) and minima are the least sensitive to
        # other processes on a shared machine.
        "overhead_ratio_paired": float(np.median(np.asarray(t_env) / np.asarray(t_raw))),
        "overhead_ratio_min": float(np.min(t_env)) / float(np.min(t_raw)),
        "env_step_ms_min": float(np.min(t_env)) * 1e3,
        "raw_step_ms_min": float(np.min(t_raw)) * 1e3,
    }


if __name__ == "__main__":  # python -m softarm_env.envs.overhead
    import softarm_env  # noqa: F401

    from . import ENV_IDS, register_envs

    register_envs()
    for env_id in ENV_IDS:
        r = step_overhead(env_id)
        print(
            f"{env_id}: {r['env_steps_per_s']:.0f} env steps/s, env {r['env_step_ms']:.3f} ms, raw {r['raw_step_ms']:.3f} ms, "
            f"overhead ratio {r['overhead_ratio']:.3f} (paired {r['overhead_ratio_paired']:.3f}; of minima: {r['overhead_ratio_min']:.3f}, env {r['env_step_ms_min']:.3f} ms, "
            f"raw {r['raw_step_ms_min']:.3f} ms), elastica {r['elastica_us']:.0f} us ({100 * r['elastica_fraction']:.1f} %)"
        )
