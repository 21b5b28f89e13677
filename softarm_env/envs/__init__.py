"""Gymnasium environments of the soft arm and their registration.

``register_envs()`` registers the ids below with Gymnasium through entry-point strings, so it
imports neither mujoco nor the environment modules (``import softarm_env`` stays cheap). It is
idempotent. ``gym.make("softarm_env:SoftArmCatapult-v1")`` works too: Gymnasium imports
``softarm_env`` first, whose ``__init__`` calls ``register_envs()``.

Versions (Gymnasium's convention: a new id for every change of the dynamics or the task; the
current version is the plain class at its defaults, the frozen one lives in its own module):

* ``-v1`` (recommended): the classes of ``reach``, ``catapult`` and ``sleeve`` at their defaults:
  the body-chain rod at its default resolution (the one that meets the accuracy bars), the
  ideal sleeve for Reach (feed) and Sleeve (free), the sampled loads, the readings at the final
  state, and the task settings the agents were trained on. Registered with no keyword arguments.
* ``-v0`` (frozen): ``legacy_v0``, the flex rod (cable on MuJoCo 3) and its spring channel, bit
  for bit as the shipped ``-v0`` agents were trained and their rollout digests recorded.
"""

from __future__ import annotations

__all__ = ["ENV_SPECS", "ENV_IDS", "register_envs"]

_LEGACY = "softarm_env.envs.legacy_v0"

#: id -> (entry point, max_episode_steps, kwargs). The time limits are the documented episode ends.
ENV_SPECS = {
    "SoftArmReach-v0": (f"{_LEGACY}:SoftArmReachEnv", 200, {}),
    "SoftArmCatapult-v0": (f"{_LEGACY}:SoftArmCatapultEnv", 300, {}),
    "SoftArmSleeve-v0": (f"{_LEGACY}:SoftArmSleeveEnv", 200, {}),
    "SoftArmReach-v1": ("softarm_env.envs.reach:SoftArmReachEnv", 200, {}),
    "SoftArmCatapult-v1": ("softarm_env.envs.catapult:SoftArmCatapultEnv", 300, {}),
    "SoftArmSleeve-v1": ("softarm_env.envs.sleeve:SoftArmSleeveEnv", 200, {}),
}
ENV_IDS = tuple(ENV_SPECS)


def register_envs() -> None:
    """Register the -v0 and -v1 ids of Reach, Catapult and Sleeve (no-op for ids already registered)."""
    from gymnasium.envs.registration import register, registry

    for env_id, (entry_point, steps, kwargs) in ENV_SPECS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point, max_episode_steps=steps, kwargs=_json_kwargs(kwargs))


def _json_kwargs(kwargs):
    """The keyword arguments with JSON's types: tuples (the ranges) as lists.

    ``EnvSpec.to_json`` writes a tuple as a JSON array, which ``EnvSpec.from_json`` reads back as a
    list; registered as lists, the ranges come back as they went in, so that the spec survives its
    round trip (tools that cache or compare specs see one env). The envs take tuples and lists
    alike.
    """
    return {k: list(v) if isinstance(v, tuple) else v for k, v in kwargs.items()}
