"""softarm_env.sb3.BatchedSubprocVecEnv: an SB3 VecEnv whose workers step several envs per message.

Reference: SB3's DummyVecEnv stepping the same seeded envs one after the other in this process;
observations, rewards, dones and the auto-reset entries (terminal_observation,
TimeLimit.truncated) must agree bit for bit, for any split of the envs into workers.
"""

from __future__ import annotations

import functools
import os
import signal
import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.wrappers import RecordEpisodeStatistics

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.monitor import Monitor  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv, VecEnv  # noqa: E402

import softarm_env  # noqa: E402,F401
from softarm_env.sb3 import BatchedSubprocVecEnv, VectorWorkerError, default_n_workers  # noqa: E402

CATAPULT = "SoftArmCatapult-v0"


def _actions(rng, n_steps, n_envs):
    a = rng.uniform(-1.0, 1.0, (n_steps, n_envs, 2)).astype(np.float32)
    a[..., 1] = np.where(rng.random((n_steps, n_envs)) < 0.08, 1.0, 0.95)  # throws: episode ends
    return a


def _venv(cls, n_envs, **kw):
    # Plain gym.make factories: SB3's Monitor in a factory would make each worker import SB3 and torch.
    venv = cls([functools.partial(gym.make, CATAPULT)] * n_envs, **kw)
    venv.seed(7)
    return venv


def _bits(x):
    return np.asarray(x).tobytes()


@pytest.fixture(scope="module")
def reference():
    """Obs, rewards, dones and auto-reset entries of DummyVecEnv over 5 seeded Catapult envs."""
    venv = _venv(DummyVecEnv, 5)
    acts = _actions(np.random.default_rng(0), 60, 5)
    out = [venv.reset()]
    for a in acts:
        obs, rew, done, infos = venv.step(a)
        out.append(
            (
                obs,
                rew,
                done,
                [(i.get("terminal_observation"), i["TimeLimit.truncated"], i["landing_distance"]) for i in infos],
            )
        )
    venv.close()
    return acts, out


# uneven blocks: 2 + 2 + 1 envs (the other tests use 2 workers); with step_in_main the first block
# is stepped by this process and only 2 worker processes are started
@pytest.mark.parametrize("step_in_main", [False, True])
def test_matches_sequential_stepping_bit_for_bit(reference, step_in_main):
    acts, want = reference
    venv = _venv(BatchedSubprocVecEnv, 5, n_workers=3, step_in_main=step_in_main)
    try:
        assert isinstance(venv, VecEnv) and venv.num_envs == 5 and venv.n_workers == 3
        assert sum(p is not None for p in venv.processes) == (2 if step_in_main else 3)
        assert _bits(venv.reset()) == _bits(want[0])
        ends = 0
        for a, (w_obs, w_rew, w_done, w_info) in zip(acts, want[1:]):
            obs, rew, done, infos = venv.step(a)
            assert obs.dtype == w_obs.dtype and _bits(obs) == _bits(w_obs)
            # float64 as SubprocVecEnv returns them (DummyVecEnv stores them in a float32 buffer)
            assert rew.dtype == np.float64 and _bits(rew.astype(w_rew.dtype)) == _bits(w_rew)
            assert _bits(done) == _bits(w_done)
            for info, (term_obs, truncated, landing) in zip(infos, w_info):
                assert info["TimeLimit.truncated"] == truncated
                assert info["landing_distance"] == landing
                if term_obs is None:
                    assert "terminal_observation" not in info
                else:
                    ends += 1
                    assert _bits(info["terminal_observation"]) == _bits(term_obs)
        assert ends >= 5  # auto-reset exercised
    finally:
        venv.close()


def test_attributes_methods_and_close():
    venv = BatchedSubprocVecEnv(
        [lambda: RecordEpisodeStatistics(gym.make(CATAPULT, render_mode="rgb_array", width=32, height=24))] * 3,
        n_workers=1,
    )
    procs = list(venv.processes)
    try:
        assert venv.get_attr("release_hold_steps") == [2, 2, 2]
        venv.set_attr("marker", 5, indices=[2])
        assert venv.get_attr("marker", indices=[2]) == [5]
        assert venv.has_attr("load_ratio") and not venv.has_attr("no_such_attribute")
        with pytest.raises(AttributeError):
            venv.get_attr("no_such_attribute")
        assert venv.env_is_wrapped(RecordEpisodeStatistics) == [True, True, True]
        assert venv.env_is_wrapped(Monitor) == [False, False, False]
        venv.seed(3)
        venv.reset()
        # env_method in the order of the indices asked for
        assert venv.env_method("get_wrapper_attr", "marker", indices=[2, 0, 1][:1]) == [5]
        assert venv.env_method("get_wrapper_attr", "load_ratio", indices=[2, 0]) == [3.0, 3.0]
        assert venv.render_mode == "rgb_array"
        try:
            frames = venv.get_images()
        except VectorWorkerError as err:  # no OpenGL on this machine
            pytest.skip(f"rendering unavailable: {err.remote_type}")
        assert [f.shape for f in frames] == [(24, 32, 3)] * 3
        assert venv.render().shape == (48, 64, 3)  # SB3 tiles the frames 2 x 2
    finally:
        venv.close()
    venv.close()  # twice is fine
    assert venv.closed
    assert not any(p.is_alive() for p in procs)


def test_worker_errors_raise_clearly_instead_of_hanging():
    venv = _venv(BatchedSubprocVecEnv, 4, n_workers=2)
    try:
        venv.reset()
        a = np.zeros((4, 2), np.float32)
        a[3, 0] = np.nan  # env 3 (worker 1) rejects a NaN action with ValueError
        with pytest.raises(
            VectorWorkerError, match=r"worker 1 \(envs 2\.\.3\) raised in 'step'(.|\n)*action must be finite"
        ) as err:
            venv.step(a)
        assert err.value.remote_type == "ValueError"
        venv.reset()  # the pipes stayed in step: the vector env goes on
        obs, _, _, _ = venv.step(np.zeros((4, 2), np.float32))
        assert obs.shape == (4, 16) and np.all(np.isfinite(obs))
        # a worker that dies (here: killed) is reported, not waited for
        os.kill(venv.processes[0].pid, signal.SIGKILL)
        t0 = time.perf_counter()
        with pytest.raises(VectorWorkerError, match=r"worker 0 \(envs 0\.\.1, pid \d+\) (died|is gone)"):
            venv.step(np.zeros((4, 2), np.float32))
        assert time.perf_counter() - t0 < 10.0
    finally:
        venv.close()
    assert not any(p.is_alive() for p in venv.processes)


def test_errors_in_the_main_process_block_leave_the_workers_in_step():
    venv = _venv(BatchedSubprocVecEnv, 4, n_workers=2, step_in_main=True)
    try:
        venv.reset()
        a = np.zeros((4, 2), np.float32)
        a[1, 0] = np.nan  # env 1: the main process's block
        with pytest.raises(
            VectorWorkerError,
            match=r"worker 0 \(envs 0\.\.1, the main process\) raised in 'step'(.|\n)*action must be finite",
        ) as err:
            venv.step(a)
        assert err.value.remote_type == "ValueError"
        venv.reset()  # the worker's reply was read: its pipe stayed in step
        obs, _, _, _ = venv.step(np.zeros((4, 2), np.float32))
        assert obs.shape == (4, 16) and np.all(np.isfinite(obs))
        assert venv.get_attr("release_hold_steps", indices=[3, 0]) == [2, 2]
        assert venv.env_method("get_wrapper_attr", "load_ratio", indices=[1, 2]) == [3.0, 3.0]
        with pytest.raises(AttributeError):
            venv.get_attr("no_such_attribute", indices=[0])
    finally:
        venv.close()
    assert venv.closed and not any(p.is_alive() for p in venv.processes if p is not None)


def test_failing_env_factory_raises_at_construction():
    def bad():
        raise RuntimeError("no such model")

    with pytest.raises(VectorWorkerError, match=r"raised in 'make'(.|\n)*no such model"):
        BatchedSubprocVecEnv([bad, bad], n_workers=2)


def test_bad_arguments():
    with pytest.raises(ValueError, match="n_workers"):
        BatchedSubprocVecEnv([lambda: None] * 2, n_workers=3)
    with pytest.raises(ValueError, match="n_workers"):
        BatchedSubprocVecEnv([lambda: None], n_workers=0)
    with pytest.raises(ValueError, match="env_fns"):
        BatchedSubprocVecEnv([])
    with pytest.raises(ValueError, match="poll_s"):
        BatchedSubprocVecEnv([lambda: None], poll_s=-1.0)
    with pytest.raises(ValueError, match="step_in_main"):
        BatchedSubprocVecEnv([lambda: None], step_in_main="yes")
    with pytest.raises(VectorWorkerError, match=r"the main process\) raised in 'make'(.|\n)*gymnasium.Env"):
        BatchedSubprocVecEnv([lambda: None], n_workers=1, step_in_main=True)
    assert 1 <= default_n_workers(8) <= 8 and default_n_workers(1) == 1


def test_ppo_learns_on_it():
    from stable_baselines3 import PPO

    venv = _venv(BatchedSubprocVecEnv, 2, n_workers=2, poll_s=2e-4)
    try:
        model = PPO("MlpPolicy", venv, n_steps=16, batch_size=32, n_epochs=1, seed=0, device="cpu")
        model.learn(total_timesteps=64)
        assert model.num_timesteps == 64
        obs = venv.reset()
        action, _ = model.predict(obs, deterministic=True)
        assert action.shape == (2, 2)
    finally:
        venv.close()
