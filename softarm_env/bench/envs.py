r"""Environment costs: env steps/s, env.step overhead over its raw physics, elastica cost, vector scaling.

For each recommended id (the ``-v1`` ids of ``softarm_env.envs.ENV_IDS``):

* ``env_steps_per_s``: a random-action rollout of ``gym.make(id)`` (the full wrapper stack a user
  gets, resets included), steps per wall second; ``env_steps_per_s_flex`` the same for the id's
  ``-v0`` twin (the same task on the flex rod), in the same run, and ``env_speedup_over_flex``
  their ratio.
* ``env_overhead_ratio``: a random-action trajectory is recorded first; then, for every recorded
  state, ``env.unwrapped.step(action)`` and the ``frame_skip`` bare ``mujoco.mj_step`` calls it
  makes (``mj_step(model, data, nstep=frame_skip)``) are both timed from that same state,
  back to back. Times are the thread's CPU time (``time.thread_time``), because on a shared
  machine wall times are inflated at random by descheduling; the figure is total env time over
  total raw time (1.0 = no overhead). The median of the per-state wall-time ratios is reported
  beside it.
* ``elastica_fraction``: the same steps, with every analytical call of the environment wrapped
  by a timer (functions of ``softarm_env.elastica`` bound in the env modules, ``branch_prediction``,
  interpolants and ``*Table`` lookup objects the env holds; nested calls counted once): total
  elastica CPU time over total step CPU time of the same (instrumented) steps.
* vector scaling: ``gym.make_vec(id, num_envs=k, vectorization_mode=mode)`` for (sync, 1),
  (sync, 2), (async, 1), (async, 2), and the project's vector env
  :class:`softarm_env.sb3.BatchedSubprocVecEnv` (an SB3 ``VecEnv``) with 1 and 2 worker
  processes of ``ENVS_PER_WORKER`` = 8 envs each ("batched_1x8", "batched_2x8"; also
  "batched_2x4", and "batched_2x8_poll": workers polling 0.5 ms before blocking), throughput in
  env steps/s summed over the sub-envs.
  **``async_scaling_2``** (binding) = env steps/s of the project's async vector env on 2 cores,
  as ``training/train.py`` runs it ("batched_main_2x8": 2 blocks of 8 envs, one stepped by a
  worker process, the other by the main process meanwhile, one message per vector step) over
  env steps/s of one plain env stepped in the main process ("sync_1": ``gym.make_vec`` with one
  env), geometric mean over the ids; ``async_scaling_2_config`` names the configuration.
  ``batched_subprocess_scaling_2`` is the same with both blocks in worker processes and the main
  process waiting ("batched_2x8").
  Without stable-baselines3 it falls back to Gymnasium's AsyncVectorEnv figure (said in a note).
  ``gym_async_scaling_2`` = Gymnasium's AsyncVectorEnv with 2 workers of one env each ("async_2")
  over "sync_1", and
  ``batched_scaling_1x8`` = "batched_1x8" over "sync_1" (what batching alone costs in one
  worker). ``machine_parallelism_2`` puts it in context: what 2 busy processes get over 1 at
  that moment on this machine (2 when idle; other users' processes lower it), and
  ``physics_parallelism_2`` {id: float} what 2 processes of the env's raw physics get over 1
  (MuJoCo shares the memory system, and on a virtual machine two virtual cores can be one
  physical core: this is the real ceiling). The configurations are timed in interleaved rounds
  (median), and each reports ``worker_step_ms`` / ``worker_step_cpu_ms`` (``env.step`` inside
  its process) and ``ipc_ms`` (the rest of a vector step). ``async_spin_2`` and
  ``async_spin_scaling_2`` are the same with a worker that polls its pipe before blocking
  (:mod:`softarm_env.bench.vector_worker`), an experiment on what waking a halted virtual CPU costs.
"""

from __future__ import annotations

import contextlib
import functools
import math
import sys
import time

import numpy as np

from .timing import load_average

# "batched": BatchedSubprocVecEnv with every block in a worker process; "batched_main": the main
# process steps the first block itself (step_in_main=True)
BATCHED_MODES = ("batched", "batched_main")

__all__ = [
    "ENVS_PER_WORKER",
    "machine_parallelism",
    "physics_parallelism",
    "env_ids",
    "random_actions",
    "env_throughput",
    "record_states",
    "step_overhead",
    "elastica_timer",
    "vector_scaling",
    "measure_envs",
]


#: Envs per worker process of the project's vector env in the binding ``async_scaling_2``.
ENVS_PER_WORKER = 8
#: Vector steps before the timing: fresh worker processes build their lazy tables and warm up.
WARM_UP_STEPS = 20


def _spin(seconds):
    """Busy loop for ``seconds`` of wall time; returns the iterations done (CPU the process got)."""
    end = time.perf_counter() + seconds
    n = 0
    while time.perf_counter() < end:
        for _ in range(1000):
            n += 1
    return n


def machine_parallelism(seconds=1.0):
    """Work done by 2 concurrent busy processes over 1, now: the scaling the machine can offer.

    On an idle 2-core machine this is ~2; when other processes keep the cores busy it falls
    towards 1 (or below), and no vector env can scale better than it does.
    """
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        pool.map(_spin, [0.05, 0.05])  # start-up out of the measurement
        one = pool.apply(_spin, (seconds,))
        two = sum(pool.map(_spin, [seconds, seconds]))
    return two / one


def env_ids():
    """The recommended ids (-v1), each with the frozen id of the same task on the -v0 physics."""
    from ..envs import ENV_IDS, register_envs

    register_envs()
    return {env_id: env_id[:-1] + "0" for env_id in ENV_IDS if env_id.endswith("-v1")}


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
            t0 = time.thread_time()
            try:
                return fn(*args, **kwargs)
            finally:
                self.total += time.thread_time() - t0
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
    tables = []  # (object, method name): elastica lookup tables the env holds (class name *Table)
    for name, obj in list(vars(env).items()):
        if inspect.isclass(obj):
            continue
        if _is_analytical(obj):
            patched.append((env, name, obj, False))
            setattr(env, name, timer.wrap(obj))
        elif type(obj).__name__.endswith("Table") or type(obj).__module__.startswith("softarm_env.elastica"):
            for meth in dir(type(obj)):
                if meth.startswith("_") or not callable(getattr(obj, meth, None)):
                    continue
                try:
                    object.__setattr__(obj, meth, timer.wrap(getattr(obj, meth)))
                    tables.append((obj, meth))
                except (AttributeError, TypeError):
                    pass  # slots or frozen: not instrumentable, counted as env time
    try:
        yield timer
    finally:
        for owner, name, obj, _ in reversed(patched):
            setattr(owner, name, obj)
        for obj, meth in tables:
            object.__delattr__(obj, meth)


def record_states(env, actions, seed):
    """The arm state before each of ``actions`` in a seeded rollout of the unwrapped ``env``
    (reset at episode ends), so that single steps can be replayed and timed from them."""
    env.reset(seed=seed)
    states = []
    for a in actions:
        states.append(env.arm.save_state())
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    return states


def step_overhead(env_id, n_steps=200, seed=0):
    """Dict: overhead_ratio, env_step_ms, raw_step_ms (medians), elastica_fraction, elastica_us, frame_skip."""
    import gymnasium as gym
    import mujoco

    env = gym.make(env_id).unwrapped
    rng = np.random.default_rng(seed)
    actions = random_actions(env_id, env.action_space, rng, n_steps)
    states = record_states(env, actions, seed)
    m, d, fs = env.model, env.data, env.frame_skip
    # CPU time of this thread, not wall time: on a shared machine the process is descheduled at
    # random, which inflates wall times by up to 3x at random; CPU time counts only the work.
    cpu, wall = time.thread_time, time.perf_counter
    t_env, t_raw = np.empty(n_steps), np.empty(n_steps)
    w_env, w_raw = np.empty(n_steps), np.empty(n_steps)
    for i, (s, a) in enumerate(zip(states, actions)):
        env.arm.restore_state(s)
        w0, t0 = wall(), cpu()
        env.step(a)
        t_env[i], w_env[i] = cpu() - t0, wall() - w0
        env.arm.restore_state(s)
        w0, t0 = wall(), cpu()
        mujoco.mj_step(m, d, nstep=fs)
        t_raw[i], w_raw[i] = cpu() - t0, wall() - w0
    t_el = np.empty(n_steps)
    t_env_timed = np.empty(n_steps)
    with elastica_timer(env) as timer:
        for i, (s, a) in enumerate(zip(states, actions)):
            env.arm.restore_state(s)
            before = timer.total
            t0 = cpu()
            env.step(a)
            t_env_timed[i] = cpu() - t0
            t_el[i] = timer.total - before
        calls = timer.calls
    env.close()
    return dict(
        overhead_ratio=float(np.sum(t_env) / np.sum(t_raw)),
        overhead_ratio_wall_median=float(np.median(w_env / w_raw)),
        env_step_ms=1e3 * float(np.mean(t_env)),
        raw_step_ms=1e3 * float(np.mean(t_raw)),
        env_step_ms_wall=1e3 * float(np.median(w_env)),
        elastica_us=1e6 * float(np.mean(t_el)),
        elastica_calls_per_step=calls / n_steps,
        elastica_fraction=float(np.sum(t_el) / np.sum(t_env_timed)),
        frame_skip=int(fs),
        physics_dt=float(m.opt.timestep),
    )


def _step_clock(env):
    """Wrap ``env`` so that ``step`` accumulates its wall and thread-CPU time.

    ``step_clock()`` returns (n, wall, cpu).
    """
    import gymnasium as gym

    class StepClock(gym.Wrapper):
        def __init__(self, inner):
            super().__init__(inner)
            self._clock = [0, 0.0, 0.0]

        def step(self, action):
            w0, c0 = time.perf_counter(), time.thread_time()
            out = self.env.step(action)
            c = self._clock
            c[0] += 1
            c[1] += time.perf_counter() - w0
            c[2] += time.thread_time() - c0
            return out

        def step_clock(self, reset=False):
            out = tuple(self._clock)
            if reset:
                self._clock = [0, 0.0, 0.0]
            return out

    return StepClock(env)


def _physics_loop(args):
    """Raw ``mj_step(nstep=frame_skip)`` calls of ``env_id``'s model for ``seconds`` of wall time.

    Returns the env steps done.
    """
    env_id, seconds, start = args
    import gymnasium as gym
    import mujoco

    import softarm_env  # noqa: F401  (registration in a spawned process)

    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    m, d, fs = env.model, env.data, env.frame_skip
    state = env.arm.save_state()
    while time.time() < start:  # both processes start together
        pass
    end = time.perf_counter() + seconds
    n = 0
    while time.perf_counter() < end:
        mujoco.mj_step(m, d, nstep=fs)
        n += 1
        if n % 50 == 0:
            env.arm.restore_state(state)  # stay near a typical state
    env.close()
    return n


def physics_parallelism(env_id, seconds=1.0):
    """Raw-physics work of ``env_id`` done by 2 concurrent processes over 1: the ceiling of its async scaling.

    :func:`machine_parallelism` spins a Python loop, which fits in the core's private caches;
    MuJoCo steps share the memory system (and, on a virtual machine, possibly one physical core
    between two virtual ones), so 2 processes of physics can get less than 2x even on an idle
    machine. No vectorised env of ``env_id`` can scale better than this figure.
    """
    import multiprocessing as mp

    ctx = mp.get_context("spawn")
    with ctx.Pool(2) as pool:
        pool.map(_physics_loop, [(env_id, 0.05, 0.0)] * 2)  # imports and model build out of the measurement
        one = pool.map(_physics_loop, [(env_id, seconds, time.time() + 0.2)])[0]
        two = sum(pool.map(_physics_loop, [(env_id, seconds, time.time() + 0.2)] * 2))
    return two / one


def _clocked_env(env_id):
    """``gym.make(env_id)`` wrapped by the step clock (a module-level factory: it pickles to workers)."""
    import gymnasium as gym

    import softarm_env  # noqa: F401  (registration in a fresh worker process)

    return _step_clock(gym.make(env_id))


def _config_key(cfg):
    if cfg[0] in BATCHED_MODES:
        return f"{cfg[0]}_{cfg[1]}x{cfg[2]}" + ("_poll" if len(cfg) > 3 and cfg[3] > 0 else "")
    return f"{cfg[0]}_{cfg[1]}"


def vector_scaling(
    env_id, n_steps=200, seed=0, configs=(("sync", 1), ("sync", 2), ("async", 1), ("async", 2)), rounds=3
):
    """Env steps/s (summed over sub-envs) of each vector env configuration.

    A configuration is (mode, num_envs) for ``gym.make_vec``, ``mode`` "sync", "async", or
    "async_spin": async with :func:`softarm_env.bench.vector_worker.spinning_async_worker`
    (Gymnasium's worker polling its pipe for 0.5 ms before blocking); or ("batched", n_workers,
    envs_per_worker[, poll_s]): the project's :class:`softarm_env.sb3.BatchedSubprocVecEnv`
    (needs stable-baselines3) with ``n_workers`` processes stepping ``envs_per_worker`` envs per
    message (workers polling their pipe ``poll_s`` seconds before blocking: key suffix "_poll");
    mode "batched_main" is the same with ``step_in_main=True`` (the main process steps the first
    block, ``n_workers - 1`` worker processes the others). Every configuration is timed over
    ``n_steps / rounds`` vector steps per round, so each sub-env steps as often as in the others.
    Keys: "{mode}_{num_envs}" and
    "{mode}_{n_workers}x{envs_per_worker}".

    All the vector envs are built first (process start-up excluded), then timed in ``rounds``
    interleaved blocks of ``n_steps / rounds`` steps each, so that a change of machine load hits
    every configuration alike; ``steps_per_s`` is the median over the rounds. Each sub-env is
    wrapped by a clock, so the result also says where the time goes: ``worker_step_ms`` (wall)
    and ``worker_step_cpu_ms`` (thread CPU) of one ``env.step`` inside its process, and
    ``ipc_ms``, the rest of a vector step (pipes, pickling, waking the processes, batching).
    """
    import gymnasium as gym

    venvs = {}
    acts = {}
    n_total = {}  # envs per vector step
    serial = {}  # env steps one process does per vector step
    calls = {}  # venv -> its "call a method of every sub-env" function
    try:
        for cfg in configs:
            key = _config_key(cfg)
            mode = cfg[0]
            if mode in BATCHED_MODES:
                from ..sb3 import BatchedSubprocVecEnv

                w, k = cfg[1], cfg[2]
                poll = cfg[3] if len(cfg) > 3 else 0.0
                venv = BatchedSubprocVecEnv(
                    [functools.partial(_clocked_env, env_id)] * (w * k),
                    n_workers=w,
                    poll_s=poll,
                    step_in_main=mode == "batched_main",
                )
                n, serial[key], per_round = w * k, k, max(1, n_steps // rounds)
                space = venv.action_space
                calls[key] = venv.env_method
            else:
                kwargs = {}
                if mode == "async_spin":
                    from .vector_worker import spinning_async_worker

                    kwargs = dict(vector_kwargs={"worker": spinning_async_worker})
                n = cfg[1]
                venv = gym.make_vec(
                    env_id,
                    num_envs=n,
                    vectorization_mode="sync" if mode == "sync" else "async",
                    wrappers=[_step_clock],
                    **kwargs,
                )
                serial[key], per_round = (n if mode == "sync" else 1), max(1, n_steps // rounds)
                space = venv.single_action_space
                calls[key] = venv.call
            n_total[key] = n
            rng = np.random.default_rng(seed)
            acts[key] = random_actions(env_id, space, rng, per_round * rounds * n).reshape(
                (rounds, per_round, n) + space.shape
            )
            if mode in BATCHED_MODES:
                venv.seed(seed)
                venv.reset()
            else:
                venv.reset(seed=seed)
            for a in acts[key][0, :WARM_UP_STEPS]:  # warm-up: first steps, lazy tables in the fresh worker processes
                venv.step(a)
            venvs[key] = venv
        load0 = load_average()
        rates = {key: [] for key in venvs}
        clocks = {key: np.zeros(3) for key in venvs}
        for r in range(rounds):
            for key, venv in venvs.items():
                calls[key]("step_clock", True)
                t0 = time.perf_counter()
                for a in acts[key][r]:
                    venv.step(a)
                dt = time.perf_counter() - t0
                rates[key].append(acts[key].shape[1] * n_total[key] / dt)
                clocks[key] += np.sum(np.array(calls[key]("step_clock")), axis=0)
        load1 = load_average()
    finally:
        for venv in venvs.values():
            venv.close()
    out = {}
    for key, r in rates.items():
        n_env_steps, wall, cpu = (float(x) for x in clocks[key])
        vec_step = float(np.median([n_total[key] / x for x in r]))  # seconds per vector step
        worker = wall / max(n_env_steps, 1)
        out[key] = dict(
            steps_per_s=float(np.median(r)),
            steps_per_s_rounds=[float(x) for x in r],
            n_envs=n_total[key],
            worker_step_ms=1e3 * worker,
            worker_step_cpu_ms=1e3 * cpu / max(n_env_steps, 1),
            # sync: the sub-envs step one after the other; async: side by side; batched: each
            # worker steps its envs one after the other, the workers side by side
            ipc_ms=1e3 * (vec_step - serial[key] * worker),
            load_average=max(load0, load1),
        )
    return out


def measure_envs(quick=False, progress=print):
    """All env figures; returns dict with the binding keys and per-env details."""
    v0_of = env_ids()
    ids = tuple(v0_of)
    n = 40 if quick else 300
    steps_per_s, steps_per_s_flex, overhead, fraction, details, vector = {}, {}, {}, {}, {}, {}
    for env_id in ids:
        steps_per_s[env_id] = env_throughput(env_id, n_steps=n)
        steps_per_s_flex[env_id] = env_throughput(v0_of[env_id], n_steps=n)
        ov = step_overhead(env_id, n_steps=n)
        overhead[env_id] = ov["overhead_ratio"]
        fraction[env_id] = ov["elastica_fraction"]
        details[env_id] = dict(ov, env_steps_per_s=steps_per_s[env_id], env_steps_per_cpu_s=1e3 / ov["env_step_ms"])
        if progress:
            progress(
                f"  {env_id}: {steps_per_s[env_id]:.0f} steps/s ({v0_of[env_id]}: {steps_per_s_flex[env_id]:.0f}), "
                f"overhead x{ov['overhead_ratio']:.3f}, "
                f"elastica {ov['elastica_us']:.0f} us ({100 * ov['elastica_fraction']:.2f} %)"
            )
    scaling_ids = ids[:1] if quick else ids
    physics_par = {}
    notes = []
    k = 2 if quick else ENVS_PER_WORKER
    batched = (("batched", 1, k), ("batched", 2, k), ("batched_main", 2, k))
    if not quick:
        batched += (("batched", 2, 4), ("batched", 2, k, 5e-4))
    try:
        import stable_baselines3  # noqa: F401  (BatchedSubprocVecEnv is an SB3 VecEnv)
    except ImportError:
        batched = ()
        notes.append(
            "stable-baselines3 not installed: the batched vector env (softarm_env.sb3) is not measured; "
            "async_scaling_2 is Gymnasium's AsyncVectorEnv figure"
        )
    for env_id in scaling_ids:
        configs = (("sync", 1), ("sync", 2), ("async", 1), ("async", 2), ("async_spin", 2)) + batched
        vector[env_id] = vector_scaling(env_id, n_steps=15 if quick else 300, rounds=1 if quick else 3, configs=configs)
        physics_par[env_id] = physics_parallelism(env_id, 0.3 if quick else 1.5)
        if progress:
            progress(
                "  "
                + env_id
                + " vector: "
                + ", ".join(
                    f"{k} {v['steps_per_s']:.0f}/s (ipc {v['ipc_ms']:.2f} ms)" for k, v in vector[env_id].items()
                )
                + f"; 2 processes of its raw physics: {physics_par[env_id]:.2f}x"
            )

    def scaling(key):
        """Geometric mean over the ids of (configuration ``key``) / (sync, 1), and the per-id ratios."""
        ratios = {e: v[key]["steps_per_s"] / v["sync_1"]["steps_per_s"] for e, v in vector.items()}
        return float(math.exp(np.mean(np.log(list(ratios.values()))))), ratios

    gym_async, gym_async_per_env = scaling("async_2")
    headline = f"batched_main_2x{k}" if batched else "async_2"
    async_2, async_2_per_env = scaling(headline)
    parallelism = machine_parallelism(0.5 if quick else 2.0)
    if progress:
        progress(f"  machine parallelism now (2 busy processes over 1): {parallelism:.2f}x")
    out = dict(
        env_steps_per_s=steps_per_s,
        env_steps_per_s_flex=steps_per_s_flex,
        env_speedup_over_flex={e: steps_per_s[e] / steps_per_s_flex[e] for e in ids},
        env_overhead_ratio=overhead,
        elastica_fraction=fraction,
        env_details=details,
        vector=vector,
        # binding figure: the project's async vector env with 2 workers over one plain env (see the module docstring)
        async_scaling_2=async_2,
        async_scaling_2_config=headline,
        async_scaling_2_per_env=async_2_per_env,
        # Gymnasium's AsyncVectorEnv, one env per worker, 2 workers
        gym_async_scaling_2=gym_async,
        gym_async_scaling_2_per_env=gym_async_per_env,
        # the same with the worker that polls before blocking (softarm_env.bench.vector_worker)
        async_spin_scaling_2=scaling("async_spin_2")[0],
        machine_parallelism_2=parallelism,
        physics_parallelism_2=physics_par,
    )
    if batched:
        out[f"batched_scaling_1x{k}"] = scaling(f"batched_1x{k}")[0]  # batching alone, in 1 worker
        # both blocks in worker processes, the main process waiting
        out["batched_subprocess_scaling_2"] = scaling(f"batched_2x{k}")[0]
    if notes:
        out["env_notes"] = notes
    return out
