"""The success-tolerance curriculum of training/callbacks.py and the Reach env setter it drives."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3 import SAC  # noqa: E402
from stable_baselines3.common.vec_env import DummyVecEnv  # noqa: E402

import softarm_env  # noqa: E402,F401
from training.callbacks import SuccessToleranceCurriculum  # noqa: E402


def test_schedule_is_geometric_and_holds_at_the_end():
    c = SuccessToleranceCurriculum(0.05, 0.01, steps=1000)
    assert c.tolerance(0) == pytest.approx(0.05)
    assert c.tolerance(500) == pytest.approx(np.sqrt(0.05 * 0.01))
    assert c.tolerance(1000) == pytest.approx(0.01) and c.tolerance(10**6) == pytest.approx(0.01)
    bad_schedules = (
        dict(start=0.0, end=0.01, steps=10),
        dict(start=0.05, end=-1.0, steps=10),
        dict(start=0.05, end=0.01, steps=0),
    )
    for bad in bad_schedules:
        with pytest.raises(ValueError, match="success_tolerance_curriculum"):
            SuccessToleranceCurriculum(**bad)


def test_it_sets_the_training_envs_and_the_success_follows():
    venv = DummyVecEnv([lambda: gym.make("SoftArmReach-v0", precision_observation=True)] * 2)
    model = SAC("MlpPolicy", venv, learning_starts=10_000, seed=0, device="cpu")
    curriculum = SuccessToleranceCurriculum(0.5, 0.01, steps=40, every=10)
    model.learn(total_timesteps=60, callback=curriculum)
    # 60 steps: past the end of the schedule, every env holds the end value
    assert venv.get_attr("success_tolerance") == pytest.approx([0.01, 0.01])
    env = gym.make("SoftArmReach-v0", precision_observation=True)
    u = env.unwrapped
    obs, _ = env.reset(seed=1)
    u.set_success_tolerance(10.0)  # a band wider than the workspace: the first slow step succeeds
    _, _, terminated, _, info = env.step(np.zeros(2, np.float32))
    assert info["is_success"] and terminated
    # the precision entries keep the scale the env was built with (1 cm)
    e = info["target"] - info["tip_position"]
    sl = u._obs_slices["precision_error"]
    np.testing.assert_allclose(env.unwrapped._observe()[sl], e / (np.linalg.norm(e) + 0.01), rtol=1e-5)
    with pytest.raises(ValueError, match="tolerance"):
        u.set_success_tolerance(0.0)
    env.close()
    venv.close()
