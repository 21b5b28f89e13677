"""Gymnasium environments of the soft arm and their registration.

``register_envs()`` registers the ids below with Gymnasium through entry-point strings, so it
imports neither mujoco nor the environment modules (``import softarm_env`` stays cheap). It is
idempotent. ``gym.make("softarm_env:SoftArmCatapult-v1")`` works too: Gymnasium imports
``softarm_env`` first, whose ``__init__`` calls ``register_envs()``.

Versions (Gymnasium's convention: a new id for every change of the dynamics or the task):

* ``-v1`` (recommended): the body-chain rod (``backend="chain"`` at its default resolution, the
  one that meets the accuracy bars), the ideal sleeve for Reach (feed) and Sleeve (free), the
  observation read after the last physics step, and the task settings the agents were trained on
  as defaults (``V1_KWARGS``).
* ``-v0`` (frozen): the flex rod (cable on MuJoCo 3) and its spring channel, bit for bit as the
  shipped ``-v0`` agents were trained and their rollout digests recorded.
"""

from __future__ import annotations

__all__ = ["ENV_SPECS", "ENV_IDS", "V1_KWARGS", "V1_TASK_KWARGS", "register_envs"]

_REACH = "softarm_env.envs.reach:SoftArmReachEnv"
_CATAPULT = "softarm_env.envs.catapult:SoftArmCatapultEnv"
_SLEEVE = "softarm_env.envs.sleeve:SoftArmSleeveEnv"
_V1_ROD = dict(backend="chain", n_elements=None)

#: The task keywords of the -v1 ids that differ from the classes' -v0 defaults (each env module
#: exports its own as ``V1_KWARGS``): the settings the agents solved, and the observation read
#: after the last physics step.
V1_TASK_KWARGS = {
    "SoftArmReach-v1": dict(
        # Mixed workspace / optimal-length targets, the precision and l* observations, success
        # only with the arm within 5 % of l*.
        target_mode="mixed",
        precision_observation=True,
        optimal_length_tolerance=0.05,
        optimal_length_observation=True,
        length_weight=1.0,
        # The load length l_P = sqrt(B/P) sampled per episode over 0.08-0.11 m (tip mass 1.1-2.1 kg),
        # so that l* = l_P lambda*(phi) moves over 0.18-0.44 m; the length range holds all of them.
        load_length_range=(0.08, 0.11),
        length_range=(0.18, 0.45),
        synchronous_observation=True,
    ),
    # One agent for the loads a real arm sees: P/Pcr ~ U(1.5, 8) per episode (observed), so the
    # snap angle and the released energy change from throw to throw.
    "SoftArmCatapult-v1": dict(load_ratio_range=(1.5, 8.0), synchronous_observation=True),
    "SoftArmSleeve-v1": dict(synchronous_observation=True),
}

#: The registered keyword arguments of the -v1 ids: the chain rod (the ideal sleeve where the rod
#: slides) and the task keywords.
V1_KWARGS = {
    "SoftArmReach-v1": dict(_V1_ROD, sleeve="ideal", **V1_TASK_KWARGS["SoftArmReach-v1"]),
    "SoftArmCatapult-v1": dict(_V1_ROD, **V1_TASK_KWARGS["SoftArmCatapult-v1"]),
    "SoftArmSleeve-v1": dict(_V1_ROD, sleeve="ideal", **V1_TASK_KWARGS["SoftArmSleeve-v1"]),
}

#: id -> (entry point, max_episode_steps, kwargs). The time limits are the documented episode ends.
#: The kwargs are registered with their tuples as lists (``_json_kwargs``).
ENV_SPECS = {
    "SoftArmReach-v0": (_REACH, 200, {}),
    "SoftArmCatapult-v0": (_CATAPULT, 300, {}),
    "SoftArmSleeve-v0": (_SLEEVE, 200, {}),
    "SoftArmReach-v1": (_REACH, 200, V1_KWARGS["SoftArmReach-v1"]),
    "SoftArmCatapult-v1": (_CATAPULT, 300, V1_KWARGS["SoftArmCatapult-v1"]),
    "SoftArmSleeve-v1": (_SLEEVE, 200, V1_KWARGS["SoftArmSleeve-v1"]),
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
