"""Gymnasium exactness of the soft-arm environments: MujocoEnv's keyword arguments, render modes,
headless ``human`` mode, deterministic resets through ``options``, the readings at the final
state, and the versions (the current classes at their defaults are -v1, the frozen -v0 classes
differ only where documented)."""

from __future__ import annotations

import copy
import importlib
import inspect
import math
import os
import subprocess
import sys

import mujoco
import numpy as np
import pytest

import softarm_env  # noqa: F401  (chooses the GL backend, registers the ids)
from softarm_env.elastica.tables import ballistic_landing
from softarm_env.envs import ENV_IDS, register_envs
from softarm_env.envs.base import RENDER_MODES
from softarm_env.models.ideal_sleeve import IdealSleeve
from softarm_env.models.spring_channel import SpringChannel

register_envs()
import gymnasium as gym  # noqa: E402

V0_IDS = tuple(i for i in ENV_IDS if i.endswith("-v0"))
V1_IDS = tuple(i for i in ENV_IDS if i.endswith("-v1"))
MODULES = {
    "SoftArmReach": "softarm_env.envs.reach",
    "SoftArmCatapult": "softarm_env.envs.catapult",
    "SoftArmSleeve": "softarm_env.envs.sleeve",
}
# A start fixed by reset options (with reset_noise_scale=0 where the env has it).
FIXED_START = {
    "SoftArmReach": ({"reset_noise_scale": 0.0}, {"length": 0.3, "target_configuration": (1.2, 0.25)}),
    "SoftArmCatapult": (
        {"reset_noise_scale": 0.0, "load_ratio_range": (2.0, 4.0), "start_wind_up": 0.9},
        {"load_ratio": 3.5, "wind_up_angle": 1.0},
    ),
    "SoftArmSleeve": ({}, {"release_angle": 0.7, "release_load": 2.0}),
}


def _family(env_id):
    return env_id.rsplit("-", 1)[0]


def _klass(env_id):
    mod, name = gym.spec(env_id).entry_point.split(":")
    return getattr(importlib.import_module(mod), name)


@pytest.fixture(params=ENV_IDS)
def env_id(request):
    return request.param


# --- MujocoEnv keyword arguments and render modes ------------------------------------------------
def _frame(env_id, **kw):
    env = gym.make(env_id, render_mode="rgb_array", width=64, height=48, **kw)
    env.reset(seed=0)
    frame = env.render()
    env.close()
    return frame


def test_mujoco_env_keyword_arguments_reach_the_renderer():
    env_id = "SoftArmCatapult-v0"
    side = _frame(env_id)
    assert side.shape == (48, 64, 3)
    # camera_id wins over the default camera_name, with Gymnasium's meaning (-1: the free camera
    # placed by default_camera_config).
    free_far = _frame(env_id, camera_id=-1, default_camera_config={"distance": 6.0, "lookat": np.zeros(3)})
    free_near = _frame(env_id, camera_id=-1, default_camera_config={"distance": 0.4, "lookat": np.zeros(3)})
    assert not np.array_equal(free_far, free_near)
    assert not np.array_equal(side, free_far)
    # camera_id 0 is the model's first camera: the same frame as naming it.
    env = gym.make(env_id)
    first = env.unwrapped.model.camera(0).name
    env.close()
    np.testing.assert_array_equal(_frame(env_id, camera_id=0), _frame(env_id, camera_name=first))
    # visual_options: hiding every geom group leaves a frame without the arm.
    hidden = {int(mujoco.mjtVisFlag.mjVIS_STATIC): False}
    assert _frame(env_id, visual_options=hidden).shape == side.shape
    env = gym.make(env_id, render_mode="rgb_array", width=32, height=32, max_geom=7)
    env.reset(seed=0)
    env.render()
    assert env.unwrapped.mujoco_renderer.viewer.scn.maxgeom == 7
    env.close()


@pytest.mark.parametrize(
    "kw, name",
    [
        ({"camera_id": 99}, "camera_id"),
        ({"camera_id": -2}, "camera_id"),
        ({"default_camera_config": {"nope": 1.0}}, "default_camera_config"),
        ({"default_camera_config": [1, 2]}, "default_camera_config"),
        ({"max_geom": 0}, "max_geom"),
        ({"visual_options": {999: True}}, "visual_options"),
        ({"visual_options": {0: "yes"}}, "visual_options"),
        ({"width": 0}, "width"),
        ({"height": 8193}, "height"),
        ({"n_elements": 1}, "n_elements"),
        ({"backend": "rope"}, "backend"),
    ],
)
def test_invalid_mujoco_keywords_raise(env_id, kw, name):
    with pytest.raises(ValueError, match=name):
        gym.make(env_id, **kw)


def test_sleeve_keyword_is_checked():
    for env_id in ("SoftArmReach-v0", "SoftArmSleeve-v0"):
        with pytest.raises(ValueError, match="sleeve"):
            gym.make(env_id, sleeve="velvet")
    assert "sleeve" not in inspect.signature(_klass("SoftArmCatapult-v0").__init__).parameters  # slide locked


def test_render_size_limits_are_documented(env_id):
    doc = _klass(env_id).__doc__
    for key in ("width", "height"):
        row = next(line for line in doc.splitlines() if f"| `{key}`" in line)
        assert "in [1, 8192]" in row
    for kw in ({"width": 0}, {"height": 0}, {"width": 8193}):
        with pytest.raises(ValueError, match=next(iter(kw))):
            gym.make(env_id, **kw)


def test_smallest_frames_render():
    env = gym.make("SoftArmCatapult-v0", render_mode="rgb_array", width=1, height=1)
    env.reset(seed=0)
    assert env.render().shape == (1, 1, 3)
    env.close()
    env = gym.make("SoftArmCatapult-v0", render_mode="depth_array", width=3, height=2)
    env.reset(seed=0)
    assert env.render().shape == (2, 3)
    env.close()


def test_render_modes_follow_the_installed_gymnasium():
    from gymnasium.envs.mujoco.hopper_v5 import HopperEnv

    assert ("rgbd_tuple" in RENDER_MODES) == ("rgbd_tuple" in HopperEnv.metadata["render_modes"])
    env = gym.make("SoftArmSleeve-v0")
    assert env.unwrapped.metadata["render_modes"] == list(RENDER_MODES)
    env.close()


@pytest.mark.skipif("rgbd_tuple" not in RENDER_MODES, reason="the installed Gymnasium has no rgbd_tuple render mode")
def test_rgbd_tuple_frame():
    env = gym.make("SoftArmReach-v0", render_mode="rgbd_tuple", width=40, height=30)
    env.reset(seed=0)
    rgb, depth = env.render()
    assert rgb.shape == (30, 40, 3) and rgb.dtype == np.uint8
    assert depth.shape == (30, 40) and np.all(np.isfinite(depth))
    env.close()


def _human_in_subprocess(extra_env):
    code = (
        "import gymnasium as gym, softarm_env\n"
        "try:\n"
        "    env = gym.make('SoftArmCatapult-v0', render_mode='human')\n"
        "    env.reset(seed=0)\n"
        "except RuntimeError as err:\n"
        "    print('RUNTIMEERROR', err)\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY")}
    env.update(extra_env)
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("extra_env", [{}, {"DISPLAY": ":97"}], ids=["no-display", "unreachable-display"])
def test_headless_human_mode_raises_instead_of_aborting(extra_env):
    if extra_env and os.environ.get("DISPLAY") == extra_env["DISPLAY"]:
        pytest.skip("that display exists here")
    proc = _human_in_subprocess(extra_env)
    assert proc.returncode == 0, proc.stderr[-2000:]  # GLFW's abort would kill the process (SIGABRT)
    assert "RUNTIMEERROR" in proc.stdout, proc.stdout + proc.stderr[-2000:]
    assert "rgb_array" in proc.stdout and "OSMesa" in proc.stdout


# --- deterministic resets -----------------------------------------------------------------------
def test_reset_options_give_the_same_start_for_every_seed(env_id):
    kw, options = FIXED_START[_family(env_id)]
    env = gym.make(env_id, **kw)
    u = env.unwrapped
    if getattr(u, "load_length_range", None):  # the Reach load, drawn per episode
        options = {**options, "load_length": 0.1}
    starts = []
    for seed in (0, 1, 2):
        obs, info = env.reset(seed=seed, options=options)
        starts.append((obs, u.arm.save_state(), info))
    for obs, state, info in starts[1:]:
        np.testing.assert_array_equal(obs, starts[0][0])
        np.testing.assert_array_equal(state, starts[0][1])
        for k, v in info.items():
            np.testing.assert_array_equal(v, starts[0][2][k], err_msg=k)
    # Without the options the seeds differ: the check above can fail.
    a, _ = env.reset(seed=0)
    b, _ = env.reset(seed=1)
    assert not np.array_equal(a, b)
    # The options are for one reset only.
    env.reset(seed=3, options=options)
    c, _ = env.reset(seed=0)
    np.testing.assert_array_equal(a, c)
    env.close()


def test_reset_options_take_effect():
    env = gym.make("SoftArmReach-v0", reset_noise_scale=0.0)
    _, info = env.reset(seed=0, options={"length": 0.31, "clamp_angle": 0.4, "target_direction": -1.2})
    assert info["outer_length"] == pytest.approx(0.31, abs=1e-9) and info["clamp_angle"] == pytest.approx(0.4, abs=1e-9)
    x, y = info["target"]
    assert x < 0 and math.atan2(abs(x), -y) == pytest.approx(1.2, abs=1e-12)
    _, info = env.reset(seed=0, options={"target_configuration": (-2.0, 0.22)})
    assert info["optimal_alpha"] == -2.0 and info["optimal_length"] == 0.22 and info["target"][0] < 0
    env.close()
    env = gym.make("SoftArmSleeve-v0")
    _, info = env.reset(seed=0, options={"release_angle": 0.6, "release_load": 2.5})
    assert info["sleeve_angle"] == pytest.approx(0.6, abs=1e-9) and info["release_load"] == 2.5
    env.close()
    env = gym.make("SoftArmCatapult-v0", load_ratio_range=(2.0, 4.0))
    _, info = env.reset(seed=0, options={"load_ratio": 2.5, "wind_up_angle": 1.5})
    assert info["load_ratio"] == 2.5 and info["clamp_angle"] == pytest.approx(1.5, abs=0.05)
    env.close()


@pytest.mark.parametrize(
    "env_id_, options, name",
    [
        ("SoftArmReach-v0", {"lenght": 0.3}, "unknown keys"),
        ("SoftArmReach-v0", {"length": 0.1}, "length"),
        ("SoftArmReach-v0", {"target_configuration": (0.0, 0.3)}, "target_configuration"),
        ("SoftArmReach-v0", {"target_configuration": (3.2, 0.4)}, "target_configuration"),
        ("SoftArmReach-v0", {"target_direction": 0.1}, "target_direction"),
        ("SoftArmReach-v0", {"target_direction": 1.0, "target_configuration": (1.0, 0.3)}, "not both"),
        ("SoftArmCatapult-v0", {"load_ratio": 4.0}, "load_ratio"),
        ("SoftArmCatapult-v0", {"wind_up_angle": -0.1}, "wind_up_angle"),
        ("SoftArmSleeve-v0", {"release_angle": 1.5}, "release_angle"),
        ("SoftArmSleeve-v0", {"release_load": math.nan}, "release_load"),
        ("SoftArmSleeve-v0", [("release_load", 2.0)], "options must be a dict"),
    ],
)
def test_invalid_reset_options_raise(env_id_, options, name):
    env = gym.make(env_id_)
    with pytest.raises(ValueError, match=name):
        env.reset(seed=0, options=options)
    env.close()


def test_reset_options_are_documented(env_id):
    klass = _klass(env_id)
    starting = klass.__doc__.split("## Starting State", 1)[1].split("## Episode End", 1)[0]
    for key in klass._reset_option_keys:
        assert f'"{key}"' in starting, key


# --- readings at the final state -----------------------------------------------------------------
def _final_state_readings(u):
    """What the observation and info should read at the final state, recomputed on a copy of MjData."""
    m, d = u.model, u.data
    fresh = copy.copy(d)
    mujoco.mj_forward(m, fresh)
    arm = u.arm

    def sensor(name):
        adr = m.sensor_adr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, name)]
        return fresh.sensordata[adr : adr + 2].copy()

    hinge = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "clamp_hinge")
    clamp = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "clamp_motor")
    out = {
        "tip_position": sensor("tip_pos"),
        "tip_velocity": sensor("tip_vel"),
        "clamp_angle": float(d.qpos[m.jnt_qposadr[hinge]]),
        "clamp_velocity": float(d.qvel[m.jnt_dofadr[hinge]]),
        "clamp_moment": -float(fresh.actuator_force[clamp]),
    }
    slide = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "sleeve_slide")
    if slide >= 0:
        out["outer_length"] = float(d.qpos[m.jnt_qposadr[slide]])
    if arm.slide_mode == "feed":
        feed = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, "feed_motor")
        f = float(fresh.actuator_force[feed])
        if isinstance(arm.sleeve, SpringChannel) and not arm.sleeve.apply_configurational_force:
            # M_e of the tip force F = m (g - a) - c v about the exit, at the final rod end (a: the
            # acceleration of the last step, which the final MjData holds).
            ta = m.jnt_dofadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "tip_free")]
            mass = arm.params.tip_mass
            c = float(m.dof_damping[ta])
            g = m.opt.gravity
            fx = mass * (g[0] - d.qacc[ta]) - c * d.qvel[ta]
            fy = mass * (g[1] - d.qacc[ta + 1]) - c * d.qvel[ta + 1]
            end = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, arm.layout["last_body"])
            px, py = fresh.xpos[end, :2]
            f -= (px * fy - py * fx) ** 2 / (2.0 * arm.params.bending_stiffness)
        out["feed_force"] = f
    return out


def _check_final_readings(env_id, n_steps=25, **kw):
    """Steps at which the info differs from the readings at the final state (raises for a current id)."""
    synchronous = env_id.endswith("-v1")
    env = gym.make(env_id, **kw)
    u = env.unwrapped
    rng = np.random.default_rng(0)
    obs, info = env.reset(seed=0)
    mismatches = 0
    for _ in range(n_steps):
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        if env_id.startswith("SoftArmCatapult"):
            a[1] = -1.0
        obs, _, term, trunc, info = env.step(a)
        want = _final_state_readings(u)
        for key, value in want.items():
            got = info[key]
            if not np.allclose(got, value, rtol=1e-12, atol=1e-12):
                mismatches += 1
                if synchronous:
                    raise AssertionError(f"{key}: {got!r} != {value!r}")
        if synchronous:
            tip = want["tip_position"]
            np.testing.assert_array_equal(info["verification_tip_sim"], info["tip_position"])
            s = u._obs_slices["tip_position"]
            scale = (
                u._ell_ref
                if env_id.startswith("SoftArmReach")
                else (u._ell if env_id.startswith("SoftArmCatapult") else u._ell0)
            )
            np.testing.assert_array_equal(obs[s], np.float32(tip / scale))
            if env_id.startswith("SoftArmCatapult"):
                v = want["tip_velocity"]
                pred = ballistic_landing(tip[0], tip[1], v[0], v[1], u.ground_y, u._g)
                assert info["landing_prediction"] == pytest.approx(pred / u.arm_length, rel=1e-12, abs=1e-12)
        if term or trunc:
            env.reset()
    env.close()
    return mismatches


@pytest.mark.parametrize("env_id", V1_IDS)
def test_current_envs_read_the_final_state(env_id):
    assert _check_final_readings(env_id) == 0


@pytest.mark.parametrize("rod", [{}, {"backend": "auto", "n_elements": None}], ids=["v0-rod", "chain"])
@pytest.mark.parametrize("env_id", V0_IDS)
def test_frozen_envs_read_the_state_before_the_last_physics_step(env_id, rod):
    # -v0 reads the tip one physics step early: the same check finds it.
    assert _check_final_readings(env_id, **rod) > 0


def test_final_state_readings_after_wind_up_and_fast_flight():
    env = gym.make("SoftArmCatapult-v1", fast_flight=True, start_wind_up=0.9)
    u = env.unwrapped
    _, info = env.reset(seed=1)
    np.testing.assert_array_equal(info["tip_position"], _final_state_readings(u)["tip_position"])
    for _ in range(3):
        env.step(np.array([1.0, 1.0], np.float32))  # released: the flight is simulated in the step
    _, _, term, _, info = env.step(np.array([1.0, 1.0], np.float32))
    want = _final_state_readings(u)
    np.testing.assert_array_equal(info["tip_position"], want["tip_position"])
    env.close()


def _defaults(klass):
    return {k: p.default for k, p in inspect.signature(klass.__init__).parameters.items() if k != "self"}


@pytest.mark.parametrize("env_id", V0_IDS)
def test_frozen_class_changes_only_readings_and_features(env_id):
    """The -v0 class with the current rod and task defaults steps the same physics as the current
    class: what it does differently is what it reads and computes from the state."""
    legacy = _klass(env_id)
    current = _klass(env_id.replace("-v0", "-v1"))
    assert legacy.__name__ == current.__name__ and issubclass(legacy, current)
    states = []
    for env in (legacy(**_defaults(current)), current()):
        env.reset(seed=4)
        rng = np.random.default_rng(1)
        run = []
        for _ in range(20):
            env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
            run.append(env.arm.save_state())
        states.append(run)
        env.close()
    for a, b in zip(*states):
        np.testing.assert_array_equal(a, b)


# --- the versions ---------------------------------------------------------------------------------
EXPERIMENTAL = {
    "SoftArmReach": {"action_mode", "reaching_arm_observation"},
    "SoftArmCatapult": {
        "landing_shaping_weight",
        "snap_shaping_weight",
        "energy_shaping_weight",
        "start_wind_up",
        "fast_flight",
    },
    "SoftArmSleeve": set(),
}
# What -v1 changed from -v0: the rod (and sleeve) and these task settings.
V1_TASK = {
    "SoftArmReach": dict(
        target_mode="mixed",
        precision_observation=True,
        optimal_length_tolerance=0.05,
        optimal_length_observation=True,
        length_weight=1.0,
        load_length_range=(0.08, 0.11),
        length_range=(0.18, 0.45),
    ),
    "SoftArmCatapult": {"load_ratio_range": (1.5, 8.0)},
    "SoftArmSleeve": {},
}
V1_ROD = {"backend": "chain", "n_elements": None}


@pytest.mark.parametrize("env_id", V1_IDS)
def test_the_current_class_at_its_defaults_is_v1(env_id):
    family = _family(env_id)
    assert gym.spec(env_id).kwargs == {}  # no task overlay: the class's defaults are the task
    current = _defaults(_klass(env_id))
    frozen = _defaults(_klass(f"{family}-v0"))
    assert set(current) == set(frozen)
    assert "synchronous_observation" not in current  # no flag means "the new version"
    changed = {k: v for k, v in current.items() if frozen[k] != v}
    rod = dict(V1_ROD, **({"sleeve": "ideal"} if "sleeve" in current else {}))
    assert changed == {**V1_TASK[family], **rod}
    assert not set(changed) & EXPERIMENTAL[family]
    history = _klass(env_id).__doc__.split("## Version History", 1)[1]
    assert "* v1" in history and "backend chain" in history and "legacy_v0" in history
    assert _klass(f"{family}-v0").__doc__.lstrip().startswith("LEGACY")


@pytest.mark.parametrize("env_id", V1_IDS)
def test_v1_ids_run_the_body_chain_and_read_the_final_state(env_id):
    env = gym.make(env_id)
    u = env.unwrapped
    assert u.arm.backend == "chain"
    if "sleeve" in _defaults(_klass(env_id)):
        assert isinstance(u.arm.sleeve, IdealSleeve)
    env.close()
    assert _check_final_readings(env_id) == 0


@pytest.mark.parametrize("env_id", V0_IDS)
def test_backend_and_elements_defaults_are_the_v0_rod(env_id):
    from softarm_env.models.backends import resolve_backend

    params = inspect.signature(_klass(env_id).__init__).parameters
    assert params["backend"].default is None
    env = gym.make(env_id)
    assert env.unwrapped.arm.backend == resolve_backend(None)
    env.close()
    env = gym.make("SoftArmCatapult-v0", n_elements=None)
    from softarm_env.models.backends import resolve_elements

    assert env.unwrapped.arm.n_elements == resolve_elements(None, resolve_backend(None))
    env.close()
