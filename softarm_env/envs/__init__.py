"""Gymnasium environments of the soft arm and their registration.

``register_envs()`` registers the ids below with Gymnasium through entry-point strings, so it
imports neither mujoco nor the environment modules (``import softarm_env`` stays cheap). It is
idempotent. ``gym.make("softarm_env:SoftArmCatapult-v0")`` works too: Gymnasium imports
``softarm_env`` first, whose ``__init__`` calls ``register_envs()``.
"""

from __future__ import annotations

__all__ = ["ENV_SPECS", "ENV_IDS", "register_envs"]

#: id -> (entry point, max_episode_steps). The time limits are the documented episode ends.
ENV_SPECS = {
    "SoftArmReach-v0": ("softarm_env.envs.reach:SoftArmReachEnv", 200),
    "SoftArmCatapult-v0": ("softarm_env.envs.catapult:SoftArmCatapultEnv", 300),
    "SoftArmSleeve-v0": ("softarm_env.envs.sleeve:SoftArmSleeveEnv", 200),
}
ENV_IDS = tuple(ENV_SPECS)


def register_envs() -> None:
    """Register SoftArmReach-v0, SoftArmCatapult-v0 and SoftArmSleeve-v0 (no-op if already done)."""
    from gymnasium.envs.registration import register, registry

    for env_id, (entry_point, steps) in ENV_SPECS.items():
        if env_id not in registry:
            register(id=env_id, entry_point=entry_point, max_episode_steps=steps)
