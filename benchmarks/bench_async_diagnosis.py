"""Where the time of an AsyncVectorEnv step goes on this machine (run it on an idle machine).

    .venv/bin/python benchmarks/bench_async_diagnosis.py [ENV_ID] [--seconds 1.5]

Three measurements, each comparing the same work in and out of a worker process:

1. ``env.step`` CPU time in the parent process, and in a child process driven through a pipe
   (the child's CPU time per step, and the round trip beyond it), with the parent blocking in
   ``recv`` as Gymnasium's ``step_wait`` does, and with the parent polling the pipe instead.
2. Interference: the CPU time of a bare ``mj_step`` loop pinned to CPU 0 while CPU 1 is idle,
   runs a busy Python loop, sleeps and wakes every 0.3 ms or 1 ms (what a waiting parent or
   worker does), or runs the same physics.
3. The same pipe round trip with an empty worker (the floor).

If (1) shows the child's step clearly slower than the parent's and (2) shows the sleep-wake or
busy neighbour slowing the loop, the cost is in the machine (virtual CPUs that share a core or
its caches, and halted virtual CPUs that must be woken), not in the environment code.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import time


def _make(env_id):
    import gymnasium as gym

    import softarm_env  # noqa: F401  (registration in a fresh process)

    env = gym.make(env_id)
    env.reset(seed=0)
    return env


def _child_steps(env_id, conn):
    import numpy as np

    env = _make(env_id)
    a = np.zeros(env.action_space.shape, np.float32)
    cpu = 0.0
    n = 0
    while True:
        msg = conn.recv()
        if msg is None:
            break
        t0 = time.thread_time()
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
        cpu += time.thread_time() - t0
        n += 1
        conn.send(1)
    conn.send(cpu / max(n, 1))


def _child_echo(conn):
    while conn.recv() is not None:
        conn.send(1)


def _round_trips(here, n, warmup, polling=False):
    """Wall seconds per send/recv round trip over ``here`` (after ``warmup`` untimed ones)."""
    for _ in range(warmup):
        here.send(1)
        here.recv()
    t0 = time.perf_counter()
    for _ in range(n):
        here.send(1)
        if polling:
            while not here.poll(0):
                pass
        here.recv()
    return (time.perf_counter() - t0) / n


def pipe_costs(env_id, n=300):
    """(parent CPU us per env.step, {mode: (child CPU us per step, extra round-trip us)}, empty round trip us)."""
    import numpy as np

    env = _make(env_id)
    a = np.zeros(env.action_space.shape, np.float32)
    for _ in range(20):
        env.step(a)
    t0 = time.thread_time()
    for _ in range(n):
        _, _, term, trunc, _ = env.step(a)
        if term or trunc:
            env.reset()
    parent = 1e6 * (time.thread_time() - t0) / n
    ctx = mp.get_context("fork")
    out = {}
    for mode in ("blocking", "polling"):
        here, there = ctx.Pipe()
        p = ctx.Process(target=_child_steps, args=(env_id, there))
        p.start()
        wall = _round_trips(here, n, 20, polling=mode == "polling")
        here.send(None)
        child_cpu = here.recv()
        p.join()
        out[mode] = (1e6 * child_cpu, 1e6 * (wall - child_cpu))
    here, there = ctx.Pipe()
    p = ctx.Process(target=_child_echo, args=(there,))
    p.start()
    echo = 1e6 * _round_trips(here, n, 50)
    here.send(None)
    p.join()
    return parent, out, echo


def _physics_loop(env_id, seconds, q):
    import mujoco

    os.sched_setaffinity(0, {0})
    u = _make(env_id).unwrapped
    m, d, fs = u.model, u.data, u.frame_skip
    state = u.arm.save_state()
    for _ in range(20):
        mujoco.mj_step(m, d, nstep=fs)
    n = 0
    c0 = time.thread_time()
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        mujoco.mj_step(m, d, nstep=fs)
        n += 1
        if n % 50 == 0:
            u.arm.restore_state(state)
    q.put(1e6 * (time.thread_time() - c0) / n)


def _neighbour(kind, env_id, seconds):
    os.sched_setaffinity(0, {1})
    end = time.perf_counter() + seconds
    if kind == "busy Python":
        while time.perf_counter() < end:
            pass
    elif kind.startswith("sleep-wake"):
        nap = 3e-4 if "0.3" in kind else 1e-3
        while time.perf_counter() < end:
            time.sleep(nap)
    elif kind == "same physics":
        import mujoco

        u = _make(env_id).unwrapped
        while time.perf_counter() < end:
            mujoco.mj_step(u.model, u.data, nstep=u.frame_skip)
    else:
        time.sleep(seconds)


def interference(env_id, seconds=1.5):
    """{neighbour on CPU 1: CPU us per env step of a bare mj_step loop on CPU 0}."""
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    out = {}
    for kind in ("idle", "busy Python", "sleep-wake 0.3 ms", "sleep-wake 1 ms", "same physics", "idle (again)"):
        b = ctx.Process(target=_neighbour, args=(kind, env_id, seconds + 2.0))
        b.start()
        time.sleep(1.0 if kind == "same physics" else 0.3)
        a = ctx.Process(target=_physics_loop, args=(env_id, seconds, q))
        a.start()
        a.join()
        b.join()
        out[kind] = q.get()
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("env_id", nargs="?", default="SoftArmCatapult-v0")
    ap.add_argument("--seconds", type=float, default=1.5)
    args = ap.parse_args()
    parent, child, echo = pipe_costs(args.env_id)
    print(f"{args.env_id}: env.step in the parent {parent:.0f} CPU us")
    for mode, (cpu, extra) in child.items():
        print(f"  in a child, parent {mode:8s}: {cpu:.0f} CPU us per step, round trip beyond it {extra:.0f} us")
    print(f"  empty pipe round trip: {echo:.0f} us")
    if hasattr(os, "sched_setaffinity") and len(os.sched_getaffinity(0)) >= 2:
        for kind, us in interference(args.env_id, args.seconds).items():
            print(f"  bare mj_step loop on CPU 0, CPU 1 {kind:18s}: {us:.0f} CPU us per env step")


if __name__ == "__main__":
    main()
