"""``reset(seed)`` means one episode whatever came before, the documented deterministic starts, and
registered specs that survive their JSON round trip.

* History: an env that has run a few hundred episodes (other seeds, other sampled loads, throws)
  and a fresh env are reset with the same seed. Every numeric array of their ``MjModel`` (the tip
  mass, inertia and damping that the load draw sets, the model constants ``mj_setConst``
  recomputes, the servo gains, ...) must then be bit-equal, and so must the ``MjData`` state, the
  observations, rewards and infos over 300 steps of the same actions.
* Deterministic start: each env's Starting State names the reset options that fix every draw;
  followed literally, they give the same start for every seed.
* Specs: ``EnvSpec.from_json(spec.to_json()) == spec`` for every registered id, and the envs still
  take the tuples users pass.
"""

from __future__ import annotations

import importlib
import inspect
import re

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from gymnasium.envs.registration import EnvSpec

import softarm_env  # noqa: F401  (registers the ids)
from softarm_env.envs import ENV_IDS

V1_IDS = tuple(i for i in ENV_IDS if i.endswith("-v1"))
# MjData arrays that are not the simulation's state: wall-clock timers.
_NOT_STATE = {"timer"}
# The sparse structure of the constraint Jacobian: with the dense Jacobian (mj_isSparse false, as
# in these small models) MuJoCo never writes it, so it holds whatever the arena held before.
_SPARSE_STRUCTURE = {f"efc_{j}_{k}" for j in ("J", "JT") for k in ("rownnz", "rowadr", "rowsuper", "colind")}
# Lists of the effective metric (discrete integrator) whose valid length is a count of the step.
_COUNTED = {f"efm_{k}": "nefmT" for k in ("tid", "ts", "tk")} | {f"efm_{k}": "nefmA" for k in ("aid", "as", "ak")}


def _model_arrays(m):
    """Every numeric array of an MjModel, and of its opt and stat structs, by name."""
    out = {}
    for owner, prefix in ((m, ""), (m.opt, "opt."), (m.stat, "stat.")):
        for name in dir(owner):
            if name.startswith("_"):
                continue
            value = getattr(owner, name)
            if isinstance(value, np.ndarray) and value.dtype.kind in "fiub":
                out[prefix + name] = value.copy()
            elif isinstance(value, float):
                out[prefix + name] = np.array(value)
    return out


def _data_arrays(env):
    """The integration state (``mjSTATE_INTEGRATION``) and every numeric array of an MjData, by
    name, except the timers and memory that MuJoCo did not write in the last step (an unused
    sparse structure; the entries of the effective-metric lists beyond their counts)."""
    m, d = env.model, env.data
    spec = mujoco.mjtState.mjSTATE_INTEGRATION
    state = np.empty(mujoco.mj_stateSize(m, spec))
    mujoco.mj_getState(m, d, state, spec)
    out = {"state": state}
    skip = _NOT_STATE if mujoco.mj_isSparse(m) else _NOT_STATE | _SPARSE_STRUCTURE
    for name in dir(d):
        if name.startswith("_") or name in skip:
            continue
        value = getattr(d, name)
        if isinstance(value, np.ndarray) and value.dtype.kind in "fiub":
            out[name] = value[: getattr(d, _COUNTED[name])].copy() if name in _COUNTED else value.copy()
    return out


def _assert_bit_equal(got, want, what):
    assert got.keys() == want.keys()
    differ = [k for k in want if got[k].shape != want[k].shape or got[k].tobytes() != want[k].tobytes()]
    assert not differ, f"{what} arrays differ in their bits: {differ}"


def _actions(env_id, n, seed):
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, (n, 2 if not env_id.startswith("SoftArmSleeve") else 1)).astype(np.float32)
    if env_id.startswith("SoftArmCatapult"):
        a[:, 0] = np.where(rng.random(n) < 0.7, 1.0, a[:, 0])  # wind up for long stretches
        a[:, 1] = np.where(rng.random(n) < 0.2, 1.0, -1.0)  # sustained release commands: throws
    return a


def _same_step(out_a, out_b):
    (oa, ra, ta, xa, ia), (ob, rb, tb, xb, ib) = out_a, out_b
    assert oa.tobytes() == ob.tobytes()
    assert (float(ra).hex(), ta, xa) == (float(rb).hex(), tb, xb)
    assert ia.keys() == ib.keys()
    for k in ia:
        assert np.asarray(ia[k]).tobytes() == np.asarray(ib[k]).tobytes(), k


@pytest.mark.parametrize("env_id", V1_IDS)
def test_reset_with_a_seed_does_not_depend_on_earlier_episodes(env_id):
    used = gym.make(env_id).unwrapped
    build = _model_arrays(used.model)
    for key in ("body_mass", "body_inertia", "dof_damping", "actuator_gainprm", "dof_invweight0", "stat.meaninertia"):
        assert key in build, key  # what reset sets, and the constants mj_setConst derives from it
    # A few hundred short episodes with varied seeds: other loads each time, and (Catapult) a
    # throw in every episode of 3 steps or more (the release command held for two steps).
    history = _actions(env_id, 4, 99)
    if env_id.startswith("SoftArmCatapult"):
        history[1:3, 1] = 1.0
    for seed in range(200):
        used.reset(seed=1000 + 7 * seed)
        for a in history[: 1 + seed % 4]:
            used.step(a)
    # The history did change what reset sets (the tip mass of the last episode), so the checks
    # below compare models that went different ways.
    assert _model_arrays(used.model)["body_mass"].tobytes() != build["body_mass"].tobytes()

    # Several seeds: a rounding error of the history can vanish at one load by chance.
    for seed in (11, 12, 13, 14):
        fresh = gym.make(env_id).unwrapped
        obs_u, _ = used.reset(seed=seed)
        obs_f, _ = fresh.reset(seed=seed)
        assert obs_u.tobytes() == obs_f.tobytes()
        _assert_bit_equal(_model_arrays(used.model), _model_arrays(fresh.model), f"MjModel (seed {seed})")
        _assert_bit_equal(_data_arrays(used), _data_arrays(fresh), f"MjData (seed {seed})")
        if seed != 14:
            fresh.close()

    for k, a in enumerate(_actions(env_id, 300, 5)):
        out_u, out_f = used.step(a), fresh.step(a)
        _same_step(out_u, out_f)
        if out_u[2]:  # terminated (landing, injection, ejection, success): the next episode, same seed
            used.reset(seed=20 + k)
            fresh.reset(seed=20 + k)
    _assert_bit_equal(_data_arrays(used), _data_arrays(fresh), "MjData (300 steps)")
    _assert_bit_equal(_model_arrays(used.model), _model_arrays(fresh.model), "MjModel (300 steps)")
    used.close()
    fresh.close()


# --- the documented deterministic starts -------------------------------------------------------
def _recipe(env_id):
    """The sentence of the Starting State that says which options give the same start for every seed."""
    doc = gym.make(env_id).unwrapped.__class__.__doc__
    starting = doc.split("## Starting State", 1)[1].split("## Episode End", 1)[0]
    sentences = re.split(r"(?<=\.)\s+", " ".join(starting.split()))
    (recipe,) = [s for s in sentences if "same for every seed" in s]
    return recipe


# What each recipe names, for the registered settings of each id (Catapult: also with wind-up starts).
RECIPES = {
    "SoftArmReach-v0": ({"reset_noise_scale": 0.0}, {"length": 0.3, "target_configuration": (1.0, 0.3)}),
    "SoftArmReach-v1": (
        {"reset_noise_scale": 0.0},
        {"length": 0.3, "target_configuration": (1.0, 0.3), "load_length": 0.095},
    ),
    "SoftArmCatapult-v1": (
        {"reset_noise_scale": 0.0, "start_wind_up": 0.8},
        {"load_ratio": 4.0, "wind_up_angle": 2.0},
    ),
    "SoftArmSleeve-v1": ({}, {"release_angle": 0.7, "release_load": 2.0}),
}


@pytest.mark.parametrize("env_id", sorted(RECIPES))
def test_the_documented_recipe_gives_the_same_start_for_every_seed(env_id):
    kwargs, options = RECIPES[env_id]
    recipe = _recipe(env_id)
    for key in list(kwargs) + list(options):
        assert key in recipe, (key, recipe)
    env = gym.make(env_id, **kwargs)
    u = env.unwrapped
    starts = []
    for seed in (1, 2, 3):
        obs, info = env.reset(seed=seed, options=options)
        starts.append((obs, u.arm.save_state(), u.model.body_mass.copy(), info))
    for obs, state, mass, info in starts[1:]:
        assert obs.tobytes() == starts[0][0].tobytes()
        assert state.tobytes() == starts[0][1].tobytes()
        assert mass.tobytes() == starts[0][2].tobytes()
        for k, v in info.items():
            np.testing.assert_array_equal(v, starts[0][3][k], err_msg=k)
    # Each option of the recipe is needed where its draw exists: leaving one out changes the start.
    for key in options:
        partial = {k: v for k, v in options.items() if k != key}
        a, _ = env.reset(seed=1, options=partial)
        b, _ = env.reset(seed=2, options=partial)
        assert a.tobytes() != b.tobytes(), key
    env.close()


def test_reach_v1_recipe_needs_the_load():
    """Reach-v1 draws the load per episode: "length" and a target alone leave the tip mass to the seed."""
    env = gym.make("SoftArmReach-v1", reset_noise_scale=0.0)
    options = {"length": 0.3, "target_configuration": (1.0, 0.3)}
    masses = set()
    for seed in (1, 2):
        env.reset(seed=seed, options=options)
        masses.add(float(env.unwrapped.model.body_mass[env.unwrapped.arm._tip_body]))
    assert len(masses) == 2
    assert "load_length" in _recipe("SoftArmReach-v1")
    env.close()


# --- registered specs --------------------------------------------------------------------------
@pytest.mark.parametrize("env_id", ENV_IDS)
def test_registered_spec_survives_its_json_round_trip(env_id):
    spec = gym.spec(env_id)
    again = EnvSpec.from_json(spec.to_json())
    assert again == spec
    assert again.to_json() == spec.to_json()


@pytest.mark.parametrize("env_id", V1_IDS)
def test_the_env_takes_tuples_and_lists_alike(env_id):
    """The ranges default to tuples; a user's lists (JSON's type, what a spec read back holds)
    build the same env."""
    klass = gym.spec(env_id).entry_point
    mod, name = klass.split(":")
    params = inspect.signature(getattr(importlib.import_module(mod), name).__init__).parameters
    tuples = {k: p.default for k, p in params.items() if isinstance(p.default, tuple)}
    assert tuples
    ref = gym.make(env_id)
    user = gym.make(env_id, **{k: list(v) for k, v in tuples.items()})
    a, _ = ref.reset(seed=4)
    b, _ = user.reset(seed=4)
    assert a.tobytes() == b.tobytes()
    for key, value in tuples.items():
        if hasattr(ref.unwrapped, key):
            assert getattr(ref.unwrapped, key) == getattr(user.unwrapped, key) == value, key
    step = np.zeros(ref.action_space.shape, np.float32)
    assert ref.step(step)[0].tobytes() == user.step(step)[0].tobytes()
    ref.close()
    user.close()
