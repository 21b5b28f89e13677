r"""A stable-baselines3 vector env whose subprocess workers each step several envs per message.

Why: on the project's 2-core virtual machines a pipe round trip to a subprocess costs 0.2-2 ms
(waking a halted virtual CPU), as much as one env step (benchmarks/PERFORMANCE.md). SB3's
``SubprocVecEnv`` (one process per env) and Gymnasium's ``AsyncVectorEnv`` pay it on every env
step, so with 2 processes they hardly beat one env stepped in the main process.
:class:`BatchedSubprocVecEnv` gives each of ``n_workers`` processes a contiguous block of the envs
and steps the whole block per message (what envpool and sample-factory do): the wake-up is paid
once per block, and the per-env cost is that of the env itself.

Drop-in for ``SubprocVecEnv``: the same constructor argument (a list of env factories), the same
``VecEnv`` API (``step_async``/``step_wait``/``reset``/``close``/``env_method``/``get_attr``/
``set_attr``/``has_attr``/``env_is_wrapped``/``seed``/``render``/``get_images``) and the same
auto-reset convention as SB3's worker (``done = terminated or truncated``;
``info["TimeLimit.truncated"] = truncated and not terminated``; at ``done`` the final observation
is ``info["terminal_observation"]`` and the returned observation is the first of the next
episode); rewards come back as float64, dones as bool, as from ``SubprocVecEnv``. The envs are
split into contiguous blocks, one per worker; each env's results do not depend on that split
(tests/test_vector.py checks them bit for bit against SB3's ``DummyVecEnv`` stepping the same
seeded envs in one process).

How many envs per worker: the wake-up cost is paid once per worker and vector step, so the more
envs a worker holds, the closer the throughput gets to n_workers env steps at a time (8 per
worker in ``softarm bench``'s ``async_scaling_2``). For off-policy learners (SAC) more envs also
mean more transitions per gradient step: adjust ``train_freq``/``gradient_steps``.

With ``step_in_main=True`` the main process steps the first block itself while the worker
processes step theirs (``n_workers`` still counts the blocks): on a machine with as many cores as
blocks it would otherwise wait idle through every vector step (``softarm bench``'s
``async_scaling_2`` and ``training/train.py`` use it).

With ``make_vec_env``::

    from softarm_env.sb3 import BatchedSubprocVecEnv
    venv = make_vec_env(
        env_id,
        n_envs=16,
        vec_env_cls=BatchedSubprocVecEnv,
        vec_env_kwargs={"n_workers": 2, "step_in_main": True},
    )

An exception in a worker is raised in the main process as :class:`VectorWorkerError` naming the
worker, its envs, the command, and the worker's traceback; the worker stays usable (call
``reset``). A worker that dies (killed, segfault) raises the same error, with its exit code,
instead of hanging. (An env step that never returns still blocks: there is no timeout.)

Requires stable-baselines3 (the ``train`` extra); the worker processes never import it
(``softarm_env._vector_worker``).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import traceback
import warnings
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices
from stable_baselines3.common.vec_env.subproc_vec_env import _stack_obs

from .._vector_worker import ERR, EnvFactories, handle, make_envs, worker_loop

__all__ = ["BatchedSubprocVecEnv", "VectorWorkerError", "default_n_workers"]


class VectorWorkerError(RuntimeError):
    """An env of a :class:`BatchedSubprocVecEnv` worker raised, or the worker process died.

    ``remote_type`` is the name of the exception raised in the worker (absent if it died).
    """


def default_n_workers(n_envs: int) -> int:
    """One worker per CPU the process may run on, at most one per env."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cpus = os.cpu_count() or 1
    return max(1, min(int(n_envs), cpus))


class BatchedSubprocVecEnv(VecEnv):
    """SB3 ``VecEnv`` over ``n_workers`` subprocesses, each stepping a block of the envs per message.

    :param env_fns: env factories, one per env (as for ``SubprocVecEnv``).
    :param n_workers: number of worker processes, 1 <= n_workers <= len(env_fns); default one per
        available CPU (:func:`default_n_workers`). The envs are split into ``n_workers``
        contiguous blocks in order, whose sizes differ by at most one (larger blocks first).
    :param start_method: multiprocessing start method; default "forkserver" where available, else
        "spawn" (SB3's default: safe with threads in the main process).
    :param poll_s: seconds a worker polls its pipe for the next command before blocking, in
        [0, 0.01]. A busy wait saves the wake-up of a blocked process when commands come quickly
        (a bench loop), and burns CPU while the main process computes (a learner): 0 (default)
        always blocks.
    :param step_in_main: the main process steps the first block itself, while the other
        ``n_workers - 1`` worker processes step theirs (``n_workers`` still counts the blocks).
        On a machine with as many cores as blocks, the main process would otherwise sit idle
        during every vector step and pay a wake-up for each reply; here it works through its
        own block meanwhile. The price: an env that crashes the process (a segfault) takes the
        main process with it, and its block shares the main process's interpreter.
    """

    def __init__(
        self,
        env_fns: list[Callable[[], gym.Env]],
        n_workers: int | None = None,
        start_method: str | None = None,
        poll_s: float = 0.0,
        step_in_main: bool = False,
    ):
        n_envs = len(env_fns)
        if n_envs < 1:
            raise ValueError("env_fns must hold at least one env factory, got none")
        if n_workers is None:
            n_workers = default_n_workers(n_envs)
        if isinstance(n_workers, bool) or not isinstance(n_workers, (int, np.integer)) or not 1 <= n_workers <= n_envs:
            raise ValueError(f"n_workers must be an integer in [1, {n_envs}] (the number of envs), got {n_workers!r}")
        poll_s = float(poll_s)
        if not 0.0 <= poll_s <= 0.01:
            raise ValueError(f"poll_s must be in [0, 0.01] s, got {poll_s!r}")
        if not isinstance(step_in_main, (bool, np.bool_)):
            raise ValueError(f"step_in_main must be True or False, got {step_in_main!r}")
        if start_method is None:
            start_method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        ctx = mp.get_context(start_method)
        # contiguous blocks whose sizes differ by at most one, the larger ones first
        size, extra = divmod(n_envs, int(n_workers))
        bounds = [0]
        for w in range(int(n_workers)):
            bounds.append(bounds[-1] + size + (w < extra))
        self._slices = [slice(lo, hi) for lo, hi in zip(bounds[:-1], bounds[1:])]
        # where env i lives: (worker, index inside the worker)
        self._where = [(w, j) for w, s in enumerate(self._slices) for j in range(s.stop - s.start)]
        self.n_workers = len(self._slices)
        self.waiting = False
        self.closed = False
        self.remotes, self.processes = [], []  # None for the block of the main process
        self._local_envs, self._pending = [], None
        try:
            for w, s in enumerate(self._slices):
                if w == 0 and step_in_main:
                    self.remotes.append(None)
                    self.processes.append(None)
                    continue
                remote, work_remote = ctx.Pipe()
                proc = ctx.Process(
                    target=worker_loop, args=(work_remote, remote, EnvFactories(env_fns[s]), poll_s), daemon=True
                )
                proc.start()
                work_remote.close()
                self.remotes.append(remote)
                self.processes.append(proc)
            if step_in_main:  # built while the workers build theirs
                try:
                    self._local_envs = make_envs(env_fns[self._slices[0]])
                except Exception as err:
                    raise self._local_error("make", err) from err
            for w in range(self.n_workers):
                if self.remotes[w] is not None:
                    self._receive(w, "make")
            self._send(0, ("get_spaces", None), "get_spaces")
            observation_space, action_space = self._receive(0, "get_spaces")
        except BaseException:
            self._terminate()
            raise
        super().__init__(n_envs, observation_space, action_space)

    # --- plumbing ---------------------------------------------------------------------------------
    def _local_error(self, cmd, err):
        out = VectorWorkerError(
            f"worker 0 (envs {self._describe(0)}, the main process) raised in {cmd!r}:\n"
            + "".join(traceback.format_exception(err))
        )
        out.remote_type = type(err).__name__
        return out

    def _receive(self, w, cmd):
        """The payload of worker w's reply, or VectorWorkerError if it raised or died.

        The main process's own block runs its pending command here: after the commands to the
        worker processes are sent, and before their replies are read.
        """
        if self.remotes[w] is None:
            msg, self._pending = self._pending, None
            try:
                return handle(self._local_envs, *msg)
            except Exception as err:
                raise self._local_error(cmd, err) from err
        try:
            status, payload = self.remotes[w].recv()
        except (EOFError, ConnectionResetError, BrokenPipeError):
            proc = self.processes[w]
            proc.join(timeout=1.0)
            raise VectorWorkerError(
                f"worker {w} (envs {self._describe(w)}, pid {proc.pid}) died during {cmd!r} (exit code {proc.exitcode})"
            ) from None
        if status == ERR:
            what, tb = payload
            err = VectorWorkerError(f"worker {w} (envs {self._describe(w)}) raised in {what!r}:\n{tb}")
            err.remote_type = tb.strip().splitlines()[-1].split(":")[0]  # e.g. "AttributeError"
            raise err
        return payload

    def _describe(self, w):
        s = self._slices[w]
        return f"{s.start}..{s.stop - 1}"

    def _gather(self, workers, cmd):
        """Replies of ``workers`` (all of them read, so the pipes stay in step), the first error raised after."""
        out, error = {}, None
        for w in workers:
            try:
                out[w] = self._receive(w, cmd)
            except VectorWorkerError as err:
                error = error or err
        if error is not None:
            raise error
        return out

    def _send(self, w, msg, cmd):
        if self.remotes[w] is None:
            self._pending = msg
            return
        try:
            self.remotes[w].send(msg)
        except (BrokenPipeError, ConnectionResetError, EOFError, OSError):
            proc = self.processes[w]
            proc.join(timeout=1.0)
            raise VectorWorkerError(
                f"worker {w} (envs {self._describe(w)}, pid {proc.pid}) is gone, "
                f"cannot send {cmd!r} (exit code {proc.exitcode})"
            ) from None

    def _by_worker(self, indices):
        """{worker: [local index, ...]} for the env indices, and the (worker, position) of each index in order."""
        groups, order = {}, []
        for i in self._get_indices(indices):
            w, j = self._where[i]
            local = groups.setdefault(w, [])
            order.append((w, len(local)))
            local.append(j)
        return groups, order

    def _call(self, cmd, indices, *data):
        """Send ``(cmd, (local indices, *data))`` to the workers holding ``indices``.

        Returns their replies, per index in order.
        """
        groups, order = self._by_worker(indices)
        for w, local in groups.items():
            self._send(w, (cmd, (local, *data)), cmd)
        replies = self._gather(groups, cmd)
        if cmd == "set_attr":
            return None
        return [replies[w][p] for w, p in order]

    # --- VecEnv API -------------------------------------------------------------------------------
    def step_async(self, actions: np.ndarray) -> None:
        for w, s in enumerate(self._slices):
            try:
                self._send(w, ("step", actions[s]), "step")
            except VectorWorkerError:
                try:  # read the replies of the workers already stepping, so the pipes stay in step
                    self._gather(range(w), "step")
                except VectorWorkerError:
                    pass
                raise
        self.waiting = True

    def step_wait(self):
        try:
            replies = self._gather(range(self.n_workers), "step")
        finally:
            self.waiting = False
        obs, rews, dones, infos, resets = [], [], [], [], []
        for w in range(self.n_workers):
            o, r, d, i, ri = replies[w]
            obs += o
            rews += r
            dones += d
            infos += i
            resets += ri
        for k, ri in enumerate(resets):
            if ri is not None:
                self.reset_infos[k] = ri
        return _stack_obs(obs, self.observation_space), np.stack(rews), np.stack(dones), infos

    def reset(self):
        for w, s in enumerate(self._slices):
            self._send(w, ("reset", list(zip(self._seeds[s], self._options[s]))), "reset")
        replies = self._gather(range(self.n_workers), "reset")
        results = [r for w in range(self.n_workers) for r in replies[w]]
        obs, self.reset_infos = zip(*results)
        self.reset_infos = list(self.reset_infos)
        self._reset_seeds()
        self._reset_options()
        return _stack_obs(obs, self.observation_space)

    def close(self) -> None:
        if self.closed:
            return
        self.closed = True
        if self.waiting:
            try:
                self._gather(range(self.n_workers), "step")
            except VectorWorkerError:
                pass
            self.waiting = False
        for w in range(len(self.remotes)):
            try:
                self._send(w, ("close", None), "close")
                self._receive(w, "close")
            except (VectorWorkerError, OSError):
                pass
        self._terminate()

    def _terminate(self):
        # Closing our ends first ends any worker still waiting for a command (EOF), then join.
        for remote in self.remotes:
            if remote is not None:
                remote.close()
        for proc in self.processes:
            if proc is None:
                continue
            proc.join(timeout=5.0)
            if proc.is_alive():
                proc.terminate()
                proc.join(timeout=1.0)
        self.closed = True

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            warnings.warn(
                f"The render mode is {self.render_mode}, but this method assumes it is `rgb_array` to obtain images.",
                stacklevel=2,
            )
            return [None] * self.num_envs
        groups, order = self._by_worker(None)
        for w, local in groups.items():
            self._send(w, ("render", (local,)), "render")
        replies = self._gather(groups, "render")
        return [replies[w][p] for w, p in order]

    def has_attr(self, attr_name: str) -> bool:
        return all(self._call("has_attr", None, attr_name))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        try:
            return self._call("get_attr", indices, attr_name)
        except VectorWorkerError as err:
            if getattr(err, "remote_type", "") == "AttributeError":  # VecEnv.__init__ and has_attr rely on it
                raise AttributeError(str(err)) from err
            raise

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        self._call("set_attr", indices, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        return self._call("env_method", indices, method_name, method_args, method_kwargs)

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices: VecEnvIndices = None) -> list[bool]:
        return self._call("is_wrapped", indices, wrapper_class)

    def __del__(self):
        if not getattr(self, "closed", True):
            try:
                self.close()
            except Exception:
                pass
