"""Tests of the three registered soft-arm environments.

Default run: ~2-3 min on one core (the first SoftArmSleeve construction computes and caches the
p_tr table, ~40 s on a fresh machine). The 10,000-step soak is marked slow; a 1,000-step variant
runs by default.
"""

from __future__ import annotations

import inspect
import math
import os
import pickle
import re
import subprocess
import sys
import tracemalloc

import numpy as np
import pytest

import softarm_env  # noqa: F401  (chooses the GL backend)
from softarm_env.envs import ENV_IDS, register_envs

register_envs()
import gymnasium as gym  # noqa: E402

FAST_KW = {}  # the defaults are what is tested


def make(env_id, **kw):
    return gym.make(env_id, **kw)


def rollout(env, seed, n, action_seed=123):
    rng = np.random.default_rng(action_seed)
    obs, info = env.reset(seed=seed)
    out = [(obs.copy(), None, info)]
    for _ in range(n):
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        obs, r, term, trunc, info = env.step(a)
        out.append((obs.copy(), r, info))
        if term or trunc:
            obs, info = env.reset()
            out.append((obs.copy(), None, info))
    return out


def info_equal(a, b):
    assert a.keys() == b.keys()
    for k in a:
        va, vb = a[k], b[k]
        if isinstance(va, np.ndarray):
            np.testing.assert_array_equal(va, vb, err_msg=k)
        else:
            assert va == vb, k


@pytest.fixture(scope="module", params=ENV_IDS)
def env_id(request):
    return request.param


def test_register_does_not_import_mujoco():
    code = (
        "import sys; import softarm_env.envs as e; e.register_envs(); import gymnasium as gym; "
        "assert 'SoftArmCatapult-v0' in gym.registry; assert 'mujoco' not in sys.modules, 'mujoco imported'"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=".")


def test_make_with_module_prefix_fresh_process():
    """gym.make("softarm_env:...") imports softarm_env, whose __init__ must call register_envs()."""
    code = (
        "import gymnasium as gym; e = gym.make('softarm_env:SoftArmCatapult-v0'); "
        "e.reset(seed=0); e.step(e.action_space.sample())"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=".")


def test_make_with_module_prefix():
    env = gym.make("softarm_env:SoftArmCatapult-v0")
    obs, _ = env.reset(seed=0)
    assert obs.shape == env.observation_space.shape
    assert env.spec.max_episode_steps == 300
    env.close()


def test_gymnasium_check_env(env_id):
    from gymnasium.utils.env_checker import check_env

    # With the render check: rgb_array renders offscreen (OSMesa headless, EGL with a GPU). check_env
    # also makes the env from its spec in every render mode of the metadata; "human" needs a display,
    # so without one the spec is detached and only the offscreen mode is checked.
    env = make(env_id, render_mode="rgb_array", width=64, height=64).unwrapped
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        env.spec = None
    check_env(env)
    env.close()


def test_sb3_check_env(env_id):
    # Allowlist: SB3 may warn (not fail) about the unbounded observation Box; that is intended.
    sb3 = pytest.importorskip("stable_baselines3.common.env_checker")
    env = make(env_id)
    sb3.check_env(env.unwrapped, warn=True)
    env.close()


def test_spaces_and_structure(env_id):
    env = make(env_id)
    u = env.unwrapped
    assert (
        env.action_space.dtype == np.float32
        and np.all(env.action_space.low == -1)
        and np.all(env.action_space.high == 1)
    )
    assert env.observation_space.dtype == np.float32
    assert sum(u.observation_structure.values()) == env.observation_space.shape[0]
    assert u.model.ncam >= 2
    # The control step is an integer multiple of the physics step.
    assert u.dt == pytest.approx(u.frame_skip * u.model.opt.timestep, rel=0, abs=1e-15)
    env.close()


def test_same_seed_reproducible(env_id):
    a = rollout(make(env_id), seed=7, n=40)
    b = rollout(make(env_id), seed=7, n=40)
    assert len(a) == len(b)
    for (oa, ra, ia), (ob, rb, ib) in zip(a, b):
        np.testing.assert_array_equal(oa, ob)
        assert ra == rb
        info_equal(ia, ib)


def test_reset_step_reset_same_state(env_id):
    env = make(env_id)
    o1, i1 = env.reset(seed=3)
    s1 = env.unwrapped.arm.save_state()
    for _ in range(5):
        env.step(env.action_space.sample())
    o2, i2 = env.reset(seed=3)
    np.testing.assert_array_equal(o1, o2)
    np.testing.assert_array_equal(s1, env.unwrapped.arm.save_state())
    info_equal(i1, i2)
    env.close()


def test_pickle_round_trip(env_id):
    env = make(env_id)
    env.reset(seed=1)
    clone = pickle.loads(pickle.dumps(env))
    o1, _ = env.reset(seed=5)
    o2, _ = clone.reset(seed=5)
    np.testing.assert_array_equal(o1, o2)
    a = np.full(env.action_space.shape, 0.3, np.float32)
    np.testing.assert_array_equal(env.step(a)[0], clone.step(a)[0])
    env.close()
    clone.close()


def test_reward_is_sum_of_terms(env_id):
    for _, r, info in rollout(make(env_id), seed=2, n=60):
        if r is None:
            continue
        terms = [v for k, v in info.items() if k.startswith("reward_")]
        assert len(terms) >= 2
        total = 0.0
        for v in terms:
            total += v
        assert r == total


def test_nan_action_raises(env_id):
    env = make(env_id)
    env.reset(seed=0)
    bad = np.zeros(env.action_space.shape, np.float32)
    bad[0] = np.nan
    with pytest.raises(ValueError, match="finite"):
        env.step(bad)
    bad[0] = np.inf
    with pytest.raises(ValueError, match="finite"):
        env.step(bad)
    env.close()


@pytest.mark.parametrize(
    "env_id_, kw, name",
    [
        ("SoftArmCatapult-v0", {"max_clamp_speed": -1.0}, "max_clamp_speed"),
        ("SoftArmCatapult-v0", {"load_ratio_range": (3.0, 2.0)}, "load_ratio_range"),
        ("SoftArmCatapult-v0", {"frame_skip": 0}, "frame_skip"),
        ("SoftArmCatapult-v0", {"camera_name": "nope"}, "camera_name"),
        ("SoftArmCatapult-v0", {"preset": "nope"}, "preset"),
        ("SoftArmReach-v0", {"target_mode": "far"}, "target_mode"),
        ("SoftArmReach-v0", {"length_range": (0.3, 0.2)}, "length_range"),
        ("SoftArmReach-v0", {"render_mode": "video"}, "render_mode"),
        ("SoftArmSleeve-v0", {"alpha_range": (0.0, 0.5)}, "alpha_range"),
        ("SoftArmSleeve-v0", {"timestep": float("nan")}, "timestep"),
    ],
)
def test_invalid_kwargs_raise(env_id_, kw, name):
    with pytest.raises(ValueError, match=name):
        gym.make(env_id_, **kw)


def _arguments_table(doc):
    section = doc.split("## Arguments", 1)[1].split("## Version History", 1)[0]
    rows = {}
    for line in section.splitlines():
        m = re.match(r"\s*\|\s*`(\w+)`\s*\|\s*[^|]*\|\s*`([^`]*)`\s*\|", line)
        if m:
            rows[m.group(1)] = m.group(2)
    return rows


def test_docstring_arguments_match_signature(env_id):
    cls = gym.spec(env_id).entry_point
    mod, name = cls.split(":")
    klass = getattr(__import__(mod, fromlist=[name]), name)
    doc = klass.__doc__
    for section in (
        "Description",
        "Action Space",
        "Observation Space",
        "Rewards",
        "Starting State",
        "Episode End",
        "Arguments",
        "Version History",
    ):
        assert f"## {section}" in doc, section
    table = _arguments_table(doc)
    params = {k: v.default for k, v in inspect.signature(klass.__init__).parameters.items() if k != "self"}
    assert set(table) == set(params)
    for k, default in params.items():
        assert eval(table[k]) == default, k  # noqa: S307 (literal from our own docstring)


def test_observation_rows_documented(env_id):
    env = make(env_id)
    n = env.observation_space.shape[0]
    doc = type(env.unwrapped).__doc__
    assert f"({n},), float32" in doc
    for key in env.unwrapped.observation_structure:
        assert f"| {key}" in doc, key
    env.close()


def test_divergence_terminates_and_reset_recovers(env_id):
    env = make(env_id)
    env.reset(seed=0)
    env.unwrapped.data.qvel[:] = np.nan  # a diverged state
    obs, r, term, trunc, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert term and info["unstable"] and r == 0.0
    assert np.all(np.isfinite(obs))
    obs, info = env.reset(seed=0)
    assert np.all(np.isfinite(obs)) and not info["unstable"]
    obs, r, term, trunc, info = env.step(np.zeros(env.action_space.shape, np.float32))
    assert not info["unstable"] and math.isfinite(r)
    env.close()


def _soak(env_id, n_steps):
    env = make(env_id)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    tracemalloc.start()
    base = None
    for i in range(n_steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        assert np.all(np.isfinite(obs)) and math.isfinite(r)
        if term or trunc:
            env.reset()
        if i == n_steps // 5:
            base = tracemalloc.get_traced_memory()[0]
    grown = tracemalloc.get_traced_memory()[0] - base
    tracemalloc.stop()
    env.close()
    assert grown < 2_000_000, f"Python heap grew by {grown} bytes"


def test_soak_1000(env_id):
    _soak(env_id, 1000)


@pytest.mark.slow
def test_soak_10000(env_id):
    _soak(env_id, 10_000)


def test_rgb_array_frame(env_id):
    env = make(env_id, render_mode="rgb_array", width=96, height=64)
    env.reset(seed=0)
    env.step(np.zeros(env.action_space.shape, np.float32))
    frame = env.render()
    assert frame.shape == (64, 96, 3) and frame.dtype == np.uint8
    # Not blank: a visible share of the pixels differs from the background colour.
    flat = frame.reshape(-1, 3)
    background = np.median(flat, axis=0)
    assert (np.abs(flat - background).sum(axis=1) > 30).mean() > 0.005
    env.close()


def test_async_vector_env(env_id):
    envs = gym.make_vec(env_id, num_envs=2, vectorization_mode="async")
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2,) + envs.single_observation_space.shape
    for _ in range(5):
        obs, r, term, trunc, info = envs.step(envs.action_space.sample())
    assert np.all(np.isfinite(obs)) and r.shape == (2,)
    envs.close()


def test_catapult_prediction_tracks_simulation_in_slow_rotation():
    """Verification pair: at a slow clamp speed the simulated tip stays near the quasi-static elastica."""
    env = make("SoftArmCatapult-v0", reset_noise_scale=0.0)
    env.reset(seed=0)
    errs = []
    for _ in range(150):  # 3 s at 0.1 rad/s: alpha reaches 0.3 rad, far from the snap
        obs, r, term, trunc, info = env.step(np.array([0.05, -1.0], np.float32))
        errs.append(info["verification_error"])
    assert max(errs[50:]) < 0.02  # 12 elements: static tip error < 1 % l at small alpha, plus dynamics
    env.close()
