r"""The subprocess side of :class:`softarm_env.sb3.BatchedSubprocVecEnv` (no stable-baselines3 import).

Kept apart from ``softarm_env.sb3`` so that a worker process imports only what its envs need
(importing stable-baselines3 imports torch: ~1-2 s and ~200 MB per process). The protocol: each
message is ``(command, data)``; each reply ``(status, payload)``, status ``OK`` or ``ERR`` (payload
``(command, traceback text)``: the worker stays alive after an env raised). ``step`` carries the
actions of the worker's envs and returns, per env, SB3's auto-reset results.
"""

from __future__ import annotations

import time
import traceback

import cloudpickle

__all__ = ["OK", "ERR", "EnvFactories", "handle", "make_envs", "recv_polling", "worker_loop", "is_wrapped"]

OK, ERR = 0, 1


class EnvFactories:
    """The env factories of one worker, pickled with cloudpickle (lambdas and closures travel too)."""

    def __init__(self, fns):
        self.fns = list(fns)

    def __getstate__(self):
        return cloudpickle.dumps(self.fns)

    def __setstate__(self, blob):
        import pickle

        self.fns = pickle.loads(blob)


def recv_polling(conn, poll_s):
    """``conn.recv()``, first polling for up to ``poll_s`` seconds (a busy wait: no wake-up of a halted CPU)."""
    if poll_s > 0.0 and not conn.poll(0):
        end = time.perf_counter() + poll_s
        while not conn.poll(0) and time.perf_counter() < end:
            pass
    return conn.recv()


def is_wrapped(env, wrapper_class):
    """True if ``wrapper_class`` is one of the wrappers around ``env`` (SB3's ``is_wrapped``)."""
    import gymnasium as gym

    while isinstance(env, gym.Wrapper):
        if isinstance(env, wrapper_class):
            return True
        env = env.env
    return False


def _make(fn):
    import gymnasium as gym

    env = fn()
    if not isinstance(env, gym.Env):
        raise TypeError(f"the env factory must return a gymnasium.Env, got {type(env).__name__}")
    return env


def _step_all(envs, actions):
    """Step every env with its action; SB3's auto-reset (terminal_observation, TimeLimit.truncated)."""
    out_obs, out_rew, out_done, out_info, out_reset = [], [], [], [], []
    for env, action in zip(envs, actions):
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
    return out_obs, out_rew, out_done, out_info, out_reset


def _has_attr(env, name):
    try:
        env.get_wrapper_attr(name)
        return True
    except AttributeError:
        return False


def handle(envs, cmd, data):
    """The reply to one command of the main process for the block ``envs`` (raises what an env raised)."""
    if cmd == "step":
        return _step_all(envs, data)
    if cmd == "reset":
        return [
            env.reset(seed=seed, **({"options": options} if options else {}))
            for env, (seed, options) in zip(envs, data)
        ]
    if cmd == "render":
        return [envs[j].render() for j in data[0]]
    if cmd == "get_spaces":
        return (envs[0].observation_space, envs[0].action_space)
    if cmd == "env_method":
        local, name, args, kwargs = data
        return [envs[j].get_wrapper_attr(name)(*args, **kwargs) for j in local]
    if cmd == "get_attr":
        return [envs[j].get_wrapper_attr(data[1]) for j in data[0]]
    if cmd == "has_attr":
        return [_has_attr(envs[j], data[1]) for j in data[0]]
    if cmd == "set_attr":
        local, name, value = data
        for j in local:
            setattr(envs[j], name, value)
        return None
    if cmd == "is_wrapped":
        return [is_wrapped(envs[j], data[1]) for j in data[0]]
    if cmd == "close":
        for env in envs:
            env.close()
        return None
    raise NotImplementedError(f"unknown command {cmd!r}")


def make_envs(fns):
    """The envs of one block, built by their factories."""
    return [_make(fn) for fn in fns]


def worker_loop(remote, parent_remote, factories, poll_s):
    """Serve the commands of the main process for the envs of ``factories`` until "close" or EOF."""
    parent_remote.close()
    try:
        envs = make_envs(factories.fns)
    except Exception:
        remote.send((ERR, ("make", traceback.format_exc())))
        remote.close()
        return
    remote.send((OK, None))
    while True:
        try:
            cmd, data = recv_polling(remote, poll_s)
        except (EOFError, OSError, KeyboardInterrupt):
            break
        try:
            reply = handle(envs, cmd, data)
        except Exception:
            remote.send((ERR, (cmd, traceback.format_exc())))
            continue
        try:
            remote.send((OK, reply))
        except (BrokenPipeError, ConnectionResetError):
            break
        except Exception:  # the reply does not pickle (pickling precedes the write: the pipe is intact)
            remote.send((ERR, (cmd, traceback.format_exc())))
        if cmd == "close":
            break
    remote.close()
