r"""An AsyncVectorEnv worker that polls its pipe briefly before blocking (an experiment of the bench).

Gymnasium's ``_async_worker`` blocks in ``pipe.recv()`` between steps. On a virtual machine a
blocked process lets its virtual CPU halt, and waking it costs 100-300 us per message; while it
is halted the host may run other work on that core, and MuJoCo's step, which needs its caches,
then runs 30-60 % slower in the worker than in the parent process (benchmarks/PERFORMANCE.md).
``spinning_async_worker`` is Gymnasium's own worker with one change: ``recv`` first polls the
pipe for up to ``SPIN_SECONDS`` (a busy wait) and only then blocks. It is the same worker, so it
is used as ``gym.make_vec(id, n, vectorization_mode="async", vector_kwargs={"worker":
spinning_async_worker})``. The bench reports it beside the default worker; it costs CPU time
while waiting, so it helps only when the cores are not oversubscribed.
"""

from __future__ import annotations

import time

from gymnasium.vector.async_vector_env import _async_worker

__all__ = ["SPIN_SECONDS", "SpinningPipe", "spinning_async_worker"]

#: Longest busy wait for the next command before blocking [s].
SPIN_SECONDS = 5e-4


class SpinningPipe:
    """A ``multiprocessing`` Connection whose ``recv`` polls for up to ``spin`` seconds before blocking."""

    def __init__(self, conn, spin=SPIN_SECONDS):
        self._conn = conn
        self._spin = float(spin)

    def recv(self):
        conn = self._conn
        if not conn.poll(0):
            end = time.perf_counter() + self._spin
            while not conn.poll(0) and time.perf_counter() < end:
                pass
        return conn.recv()

    def send(self, obj):
        return self._conn.send(obj)

    def close(self):
        return self._conn.close()

    def __getattr__(self, name):
        return getattr(self._conn, name)


def spinning_async_worker(index, env_fn, pipe, parent_pipe, shared_memory, error_queue, autoreset_mode, semaphore=None):
    """Gymnasium's ``_async_worker`` reading its commands through a :class:`SpinningPipe`."""
    return _async_worker(
        index, env_fn, SpinningPipe(pipe), parent_pipe, shared_memory, error_queue, autoreset_mode, semaphore
    )
