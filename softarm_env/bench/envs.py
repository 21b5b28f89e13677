r"""Environment costs: env steps/s, env.step overhead over its raw physics, elastica cost, vector scaling.

For each registered id (``softarm_env.envs.ENV_IDS``):

* ``env_steps_per_s``: a random-action rollout of ``gym.make(id)`` (the full wrapper stack a user
  gets, resets included), steps per wall second.
* ``env_overhead_ratio``: a random-action trajectory is recorded first; then, for every recorded
  state, ``env.unwrapped.step(action)`` and the ``frame_skip`` bare ``mujoco.mj_step`` calls it
  makes (``mj_step(model, data, nstep=frame_skip)``) are both timed from that same state,
  back to back, so that the load of a shared machine hits both alike. The figure is the median
  of the per-state ratios env / raw (1.0 = no overhead).
* ``elastica_fraction``: the same steps, with every analytical call of the environment wrapped
  by a timer (functions of ``softarm_env.elastica`` bound in the env modules, ``branch_prediction``,
  and interpolants the env holds): median elastica time per step over median step time.
* vector scaling: ``gym.make_vec(id, num_envs=k, vectorization_mode=mode)`` for (sync, 1),
  (sync, 2), (async, 1), (async, 2), throughput in env steps/s summed over the sub-envs;
  ``async_scaling_2`` = async with 2 workers over one plain env (sync, 1).
"""

from __future__ import annotations

import contextlib
import functools
import math
import sys
import time

import numpy as np

from .timing import load_average

__all__ = ["env_ids", "random_actions", "env_throughput", "step_overhead", "elastica_timer", "vector_scaling", "measure_envs"]


def env_ids():
    from ..envs import ENV_IDS, register_envs

    register_envs()
    return tuple(ENV_IDS)


def random_actions(env_id, space, rng, n):
    """``n`` uniform actions; the catapult keeps its mass attached (release trigger < 0) most of
    the time so that the timed steps are mostly the loaded phase an agent trains in."""
    a = rng.uniform(-1.0, 1.0, (n,) + space.shape).astype(np.float32)
    if env_id.startswith("SoftArmCatapult") and a.shape[1] > 1:
        a[:, 1] = np.where(rng.random(n) < 0.02, 1.0, -1.0)
    return a


def env_throughput(env_id, n_steps=400, seed=0):
    """Env steps per wall second of ``gym.make(env_id)`` under random actions, resets included."""
    import gymnasium as gym

    env = gym.make(env_id)
    rng = np.random.default_rng(seed)
    actions = random_actions(env_id, env.action_space, rng, n_steps)
    env.reset(seed=seed)
    env.step(actions[0])  # first call: the passive checker's one-off checks
    t0 = time.perf_counter()
    for a in actions:
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    dt = time.perf_counter() - t0
    env.close()
    return n_steps / dt


class _ElasticaTimer:
    """Accumulates wall time of the outermost analytical call (nested calls are not double counted)."""

    def __init__(self):
        self.total = 0.0
        self.calls = 0
        self._depth = 0

    def wrap(self, fn):
        if getattr(fn, "_bench_wrapped", False):
            return fn

        @functools.wraps(fn)
        def timed(*args, **kwargs):
            if self._depth:
                return fn(*args, **kwargs)
            self._depth += 1
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                self.total += time.perf_counter() - t0
                self.calls += 1
                self._depth -= 1

        timed._bench_wrapped = True
        return timed


def _is_analytical(obj):
    mod = getattr(obj, "__module__", "") or ""
    if mod.startswith("softarm_env.elastica"):
        return callable(obj)
    # Interpolants of elastica tables held by envs (scipy.interpolate objects are callables).
    return mod.startswith("scipy.interpolate") and callable(obj) and not isinstance(obj, type)


@contextlib.contextmanager
def elastica_timer(env):
    """Patch the analytical calls of ``env`` (unwrapped) and its modules with one timer; restore on exit."""
    import inspect

    timer = _ElasticaTimer()
    patched = []  # (owner, name, original, is_module)
    modules = {m for name, m in sys.modules.items() if name.startswith("softarm_env.envs") and m is not None}
    for mod in modules:
        for name, obj in list(vars(mod).items()):
            if inspect.isclass(obj):
                continue
            if _is_analytical(obj) or name == "branch_prediction":
                patched.append((mod, name, obj, True))
                setattr(mod, name, timer.wrap(obj))
    for name, obj in list(vars(env).items()):
        if _is_analytical(obj) and not inspect.isclass(obj):
            patched.append((env, name, obj, False))
            setattr(env, name, timer.wrap(obj))
    try:
        yield timer
    finally:
        for owner, name, obj, _ in reversed(patched):
            setattr(owner, name, obj)


def step_overhead(env_id, n_steps=200, seed=0):
    """Dict: overhead_ratio, env_step_ms, raw_step_ms (medians), elastica_fraction, elastica_us, frame_skip."""
    import gymnasium as gym
    import mujoco

    env = gym.make(env_id).unwrapped
    rng = np.random.default_rng(seed)
    actions = random_actions(env_id, env.action_space, rng, n_steps)
    env.reset(seed=seed)
    states = []
    for a in actions:
        states.append(env.arm.save_state())
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    m, d, fs = env.model, env.data, env.frame_skip
    perf = time.perf_counter
    t_env, t_raw = np.empty(n_steps), np.empty(n_steps)
    for i, (s, a) in enumerate(zip(states, actions)):
        env.arm.restore_state(s)
        t0 = perf()
        env.step(a)
        t_env[i] = perf() - t0
        env.arm.restore_state(s)
        t0 = perf()
        mujoco.mj_step(m, d, nstep=fs)
        t_raw[i] = perf() - t0
    t_el = np.empty(n_steps)
    with elastica_timer(env) as timer:
        for i, (s, a) in enumerate(zip(states, actions)):
            env.arm.restore_state(s)
            before = timer.total
            env.step(a)
            t_el[i] = timer.total - before
        calls = timer.calls
    env.close()
    env_med = float(np.median(t_env))
    return dict(
        overhead_ratio=float(np.median(t_env / t_raw)),
        env_step_ms=1e3 * env_med,
        raw_step_ms=1e3 * float(np.median(t_raw)),
        elastica_us=1e6 * float(np.median(t_el)),
        elastica_calls_per_step=calls / n_steps,
        elastica_fraction=float(np.median(t_el)) / env_med,
        frame_skip=int(fs),
        physics_dt=float(m.opt.timestep),
    )


def vector_scaling(env_id, n_steps=200, seed=0, configs=(("sync", 1), ("sync", 2), ("async", 1), ("async", 2))):
    """Env steps/s (summed over sub-envs) of gym.make_vec for each (mode, num_envs); process start-up excluded."""
    import gymnasium as gym

    out = {}
    for mode, k in configs:
        venv = gym.make_vec(env_id, num_envs=k, vectorization_mode=mode)
        rng = np.random.default_rng(seed)
        acts = random_actions(env_id, venv.single_action_space, rng, n_steps * k).reshape((n_steps, k) + venv.single_action_space.shape)
        venv.reset(seed=seed)
        for a in acts[:5]:  # warm-up: first steps, lazy tables in the workers
            venv.step(a)
        load0 = load_average()
        t0 = time.perf_counter()
        for a in acts:
            venv.step(a)
        dt = time.perf_counter() - t0
        venv.close()
        out[f"{mode}_{k}"] = dict(steps_per_s=n_steps * k / dt, load_average=max(load0, load_average()))
    return out


def measure_envs(quick=False, progress=print):
    """All env figures; returns dict with the binding keys and per-env details."""
    ids = env_ids()
    n = 40 if quick else 300
    steps_per_s, overhead, fraction, details, vector = {}, {}, {}, {}, {}
    for env_id in ids:
        steps_per_s[env_id] = env_throughput(env_id, n_steps=n)
        ov = step_overhead(env_id, n_steps=n)
        overhead[env_id] = ov["overhead_ratio"]
        fraction[env_id] = ov["elastica_fraction"]
        details[env_id] = dict(ov, env_steps_per_s=steps_per_s[env_id])
        if progress:
            progress(
                f"  {env_id}: {steps_per_s[env_id]:.0f} steps/s, overhead x{ov['overhead_ratio']:.3f}, "
                f"elastica {ov['elastica_us']:.0f} us ({100 * ov['elastica_fraction']:.2f} %)"
            )
    scaling_ids = ids[:1] if quick else ids
    for env_id in scaling_ids:
        vector[env_id] = vector_scaling(env_id, n_steps=15 if quick else 150)
        if progress:
            progress("  " + env_id + " vector: " + ", ".join(f"{k} {v['steps_per_s']:.0f}/s" for k, v in vector[env_id].items()))
    ratios = [v["async_2"]["steps_per_s"] / v["sync_1"]["steps_per_s"] for v in vector.values()]
    scaling = float(math.exp(np.mean(np.log(ratios))))
    return dict(
        env_steps_per_s=steps_per_s,
        env_overhead_ratio=overhead,
        elastica_fraction=fraction,
        env_details=details,
        vector=vector,
        async_scaling_2=scaling,
        async_scaling_2_per_env={k: r for k, r in zip(vector, ratios)},
    )
