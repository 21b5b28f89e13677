"""The bench's polling AsyncVectorEnv worker is Gymnasium's worker: same results as the default."""

import gymnasium as gym
import numpy as np

import softarm_env  # noqa: F401  (registers the ids)
from softarm_env.bench.vector_worker import SpinningPipe, spinning_async_worker


def _rollout(vector_kwargs):
    venv = gym.make_vec("SoftArmCatapult-v0", num_envs=2, vectorization_mode="async", vector_kwargs=vector_kwargs)
    rng = np.random.default_rng(0)
    obs, _ = venv.reset(seed=3)
    out = [obs]
    for _ in range(15):
        a = rng.uniform(-1, 1, venv.action_space.shape).astype(np.float32)
        obs, rew, term, trunc, info = venv.step(a)
        out += [obs, rew, term, trunc, info["clamp_angle"]]
    venv.close()
    return out


def test_spinning_worker_gives_the_default_workers_results():
    default = _rollout({})
    spinning = _rollout({"worker": spinning_async_worker})
    assert len(default) == len(spinning)
    for a, b in zip(default, spinning):
        assert np.array_equal(a, b)
    assert not np.array_equal(default[0], default[-5])  # the arm moved


def test_spinning_pipe_blocks_after_polling():
    import multiprocessing as mp
    import threading
    import time

    a, b = mp.Pipe()
    pipe = SpinningPipe(b, spin=1e-3)
    threading.Timer(0.05, lambda: a.send("late")).start()
    t0 = time.perf_counter()
    assert pipe.recv() == "late"  # waited past the polling time, then blocked until the message
    assert time.perf_counter() - t0 >= 0.04
    a.send(7)
    assert pipe.recv() == 7
    pipe.send("back")
    assert a.recv() == "back"
    pipe.close()
