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
episode). Env ``i`` lives in worker ``i // ceil(n_envs / n_workers)``; each env's results do not
depend on how the envs are split into workers (tests/test_vector.py checks them bit for bit
against SB3's ``DummyVecEnv`` stepping the same seeded envs in one process).

With ``make_vec_env``::

    from softarm_env.vector import BatchedSubprocVecEnv
    venv = make_vec_env(env_id, n_envs=8, vec_env_cls=BatchedSubprocVecEnv, vec_env_kwargs={"n_workers": 2})

An exception in a worker is raised in the main process as :class:`VectorWorkerError` naming the
worker, its envs, the command, and the worker's traceback; the worker stays usable (call
``reset``). A worker that dies (killed, segfault) raises the same error, with its exit code,
instead of hanging.

Requires stable-baselines3 (the ``train`` extra).
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
import traceback
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env.base_vec_env import CloudpickleWrapper, VecEnv, VecEnvIndices
from stable_baselines3.common.vec_env.patch_gym import _patch_env
from stable_baselines3.common.vec_env.subproc_vec_env import _stack_obs

__all__ = ["BatchedSubprocVecEnv", "VectorWorkerError", "default_n_workers"]

_OK, _ERR = 0, 1


class VectorWorkerError(RuntimeError):
    """An env of a :class:`BatchedSubprocVecEnv` worker raised, or the worker process died."""


def default_n_workers(n_envs: int) -> int:
    """One worker per CPU the process may run on, at most one per env."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cpus = os.cpu_count() or 1
    return max(1, min(int(n_envs), cpus))


def _recv(conn, poll_s):
    """``conn.recv()``, first polling for up to ``poll_s`` seconds (a busy wait: no sleep, no wake-up cost)."""
    if poll_s > 0.0 and not conn.poll(0):
        end = time.perf_counter() + poll_s
        while not conn.poll(0) and time.perf_counter() < end:
            pass
    return conn.recv()


def _worker(remote, parent_remote, env_fns_wrapper, poll_s):  # noqa: C901 (one branch per command)
    from stable_baselines3.common.env_util import is_wrapped

    parent_remote.close()
    envs = []
    try:
        envs = [_patch_env(fn()) for fn in env_fns_wrapper.var]
        remote.send((_OK, None))
    except Exception:
        remote.send((_ERR, ("make", traceback.format_exc())))
        remote.close()
        return
    while True:
        try:
            cmd, data = _recv(remote, poll_s)
        except (EOFError, KeyboardInterrupt):
            break
        try:
            if cmd == "step":
                out_obs, out_rew, out_done, out_info, out_reset = [], [], [], [], []
                for env, action in zip(envs, data):
                    obs, reward, terminated, truncated, info = env.step(action)
                    done = terminated or truncated
                    info["TimeLimit.truncated"] = truncated and not terminated
                    reset_info = None
                    if done:
                        info["terminal_observation"] = obs
                        obs, reset_info = env.reset()
                    out_obs.append(obs)
                    out_rew.append(reward)
                    out_done.append(done)
                    out_info.append(info)
                    out_reset.append(reset_info)
                remote.send((_OK, (out_obs, out_rew, out_done, out_info, out_reset)))
            elif cmd == "reset":
                res = []
                for env, (seed, options) in zip(envs, data):
                    kw = {"options": options} if options else {}
                    res.append(env.reset(seed=seed, **kw))
                remote.send((_OK, res))
            elif cmd == "render":
                remote.send((_OK, [envs[j].render() for j in data]))
            elif cmd == "get_spaces":
                remote.send((_OK, (envs[0].observation_space, envs[0].action_space)))
            elif cmd == "env_method":
                local, name, args, kwargs = data
                remote.send((_OK, [envs[j].get_wrapper_attr(name)(*args, **kwargs) for j in local]))
            elif cmd == "get_attr":
                local, name = data
                remote.send((_OK, [envs[j].get_wrapper_attr(name) for j in local]))
            elif cmd == "has_attr":
                local, name = data
                found = []
                for j in local:
                    try:
                        envs[j].get_wrapper_attr(name)
                        found.append(True)
                    except AttributeError:
                        found.append(False)
                remote.send((_OK, found))
            elif cmd == "set_attr":
                local, name, value = data
                for j in local:
                    setattr(envs[j], name, value)
                remote.send((_OK, None))
            elif cmd == "is_wrapped":
                local, cls = data
                remote.send((_OK, [is_wrapped(envs[j], cls) for j in local]))
            elif cmd == "close":
                for env in envs:
                    env.close()
                remote.send((_OK, None))
                break
            else:
                raise NotImplementedError(f"unknown command {cmd!r}")
        except Exception:
            remote.send((_ERR, (cmd, traceback.format_exc())))
    remote.close()


class BatchedSubprocVecEnv(VecEnv):
    """SB3 ``VecEnv`` over ``n_workers`` subprocesses, each stepping a block of the envs per message.

    :param env_fns: env factories, one per env (as for ``SubprocVecEnv``).
    :param n_workers: number of worker processes, 1 <= n_workers <= len(env_fns); default one per
        available CPU (:func:`default_n_workers`). Worker w holds envs
        [w * b, min((w + 1) * b, n_envs)), b = ceil(n_envs / n_workers).
    :param start_method: multiprocessing start method; default "forkserver" where available, else
        "spawn" (SB3's default: safe with threads in the main process).
    :param poll_s: seconds a worker polls its pipe for the next command before blocking, in
        [0, 0.01]. A busy wait saves the wake-up of a blocked process when commands come quickly
        (a bench loop), and burns CPU while the main process computes (a learner): 0 (default)
        always blocks.
    """

    def __init__(
        self,
        env_fns: list[Callable[[], gym.Env]],
        n_workers: int | None = None,
        start_method: str | None = None,
        poll_s: float = 0.0,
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
        if start_method is None:
            start_method = "forkserver" if "forkserver" in mp.get_all_start_methods() else "spawn"
        ctx = mp.get_context(start_method)
        block = -(-n_envs // int(n_workers))
        self._slices = [slice(lo, min(lo + block, n_envs)) for lo in range(0, n_envs, block)]
        # where env i lives: (worker, index inside the worker)
        self._where = [(w, j) for w, s in enumerate(self._slices) for j in range(s.stop - s.start)]
        self.n_workers = len(self._slices)
        self.waiting = False
        self.closed = False
        self.remotes, self.processes = [], []
        try:
            for s in self._slices:
                remote, work_remote = ctx.Pipe()
                proc = ctx.Process(
                    target=_worker, args=(work_remote, remote, CloudpickleWrapper(env_fns[s]), poll_s), daemon=True
                )
                proc.start()
                work_remote.close()
                self.remotes.append(remote)
                self.processes.append(proc)
            for w in range(self.n_workers):
                self._receive(w, "make")
            self.remotes[0].send(("get_spaces", None))
            observation_space, action_space = self._receive(0, "get_spaces")
        except BaseException:
            self._terminate()
            raise
        super().__init__(n_envs, observation_space, action_space)

    # --- plumbing ---------------------------------------------------------------------------------
    def _receive(self, w, cmd):
        """The payload of worker w's reply, or VectorWorkerError if it raised or died."""
        try:
            status, payload = self.remotes[w].recv()
        except (EOFError, ConnectionResetError, BrokenPipeError):
            proc = self.processes[w]
            proc.join(timeout=1.0)
            raise VectorWorkerError(
                f"worker {w} (envs {self._describe(w)}, pid {proc.pid}) died during {cmd!r} "
                f"(exit code {proc.exitcode})"
            ) from None
        if status == _ERR:
            what, tb = payload
            raise VectorWorkerError(f"worker {w} (envs {self._describe(w)}) raised in {what!r}:\n{tb}")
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
        try:
            self.remotes[w].send(msg)
        except (BrokenPipeError, ConnectionResetError, EOFError, OSError):
            proc = self.processes[w]
            proc.join(timeout=1.0)
            raise VectorWorkerError(
                f"worker {w} (envs {self._describe(w)}, pid {proc.pid}) is gone, cannot send {cmd!r} (exit code {proc.exitcode})"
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
        """Send ``(cmd, (local indices, *data))`` to the workers holding ``indices``; their replies, per index in order."""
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
            self._send(w, ("step", actions[s]), "step")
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
                self.remotes[w].send(("close", None))
                self.remotes[w].recv()
            except (EOFError, OSError):
                pass
        self._terminate()

    def _terminate(self):
        for proc in self.processes:
            proc.join(timeout=5.0)
            if proc.is_alive():
                proc.terminate()
                proc.join(timeout=1.0)
        for remote in self.remotes:
            remote.close()
        self.closed = True

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            import warnings

            warnings.warn(f"The render mode is {self.render_mode}, but this method assumes it is `rgb_array` to obtain images.")
            return [None] * self.num_envs
        groups, order = self._by_worker(None)
        for w, local in groups.items():
            self._send(w, ("render", local), "render")
        replies = self._gather(groups, "render")
        return [replies[w][p] for w, p in order]

    def has_attr(self, attr_name: str) -> bool:
        return all(self._call("has_attr", None, attr_name))

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        try:
            return self._call("get_attr", indices, attr_name)
        except VectorWorkerError as err:
            if "AttributeError" in str(err):  # VecEnv.__init__ and has_attr rely on AttributeError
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

