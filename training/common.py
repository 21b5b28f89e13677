"""Shared helpers of the training scripts: env ids, the run-folder layout, YAML config I/O.

A *run folder* (written by ``train.py``, read by ``evaluate.py``, ``plot.py`` and
``softarm_env.agent``) holds:

* ``config.yml``       the resolved command line, hyperparameters and env kwargs, library versions;
* ``model.zip``        the final model (``best_model.zip``: the best EvalCallback checkpoint);
* ``vecnormalize.pkl`` the VecNormalize statistics, when the hyperparameters ask for them;
* ``evaluations.npz``  the EvalCallback log (separate evaluation env, deterministic policy);
* ``monitor/``         the Monitor CSVs of the training envs (episode returns and task metrics);
* ``progress.csv``     SB3's logger output (losses, fps).

A shipped agent (``training/models/<env id>/``) is a run folder reduced to what loading needs,
plus its ``eval.json``.
"""

from __future__ import annotations

from pathlib import Path

import yaml

# One parser of key=value options for the package and the training scripts.
from softarm_env.cli import parse_key_values  # noqa: F401

TRAINING_DIR = Path(__file__).resolve().parent
HYPERPARAMS_DIR = TRAINING_DIR / "hyperparams"
MODELS_DIR = TRAINING_DIR / "models"
ALGOS = ("ppo", "sac", "td3", "tqc", "crossq")
# TQC and CrossQ live in sb3-contrib, imported only when asked for.
_CONTRIB = {"tqc": "TQC", "crossq": "CrossQ"}


def register():
    """Register the softarm ids with Gymnasium (idempotent; cheap)."""
    import softarm_env  # noqa: F401  (chooses the headless GL backend first)
    from softarm_env.envs import register_envs

    register_envs()


def load_hyperparams(algo: str, env_id: str) -> dict:
    """The entry ``env_id`` of ``hyperparams/<algo>.yml`` (a copy)."""
    path = HYPERPARAMS_DIR / f"{algo}.yml"
    with open(path) as f:
        table = yaml.safe_load(f) or {}
    if env_id not in table:
        raise ValueError(f"env {env_id!r} has no entry in {path}; known: {sorted(table)}")
    return dict(table[env_id])


def save_yaml(data, path):
    with open(path, "w") as f:
        yaml.safe_dump(data, f, sort_keys=False)


def load_yaml(path):
    with open(path) as f:
        return yaml.safe_load(f)


def algorithm_class(algo: str):
    """The SB3 (or sb3-contrib) class of ``algo`` (one of ALGOS)."""
    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    if algo in _CONTRIB:
        try:
            import sb3_contrib
        except ImportError:
            raise SystemExit(f"algo {algo!r} needs sb3-contrib: pip install sb3-contrib") from None
        return getattr(sb3_contrib, _CONTRIB[algo])
    import stable_baselines3

    return getattr(stable_baselines3, algo.upper())


def env_arguments(env_id):
    """Constructor argument names of the env class behind ``env_id``."""
    import inspect

    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    register()
    creator = load_env_creator(gym.spec(env_id).entry_point)
    return set(inspect.signature(creator).parameters)


def make_registered_env(env_id: str, **env_kwargs):
    """``gym.make(env_id, **env_kwargs)`` after registering the ids.

    SubprocVecEnv workers start in fresh interpreters (forkserver), where the ids may not be
    registered yet; a module-level function bound with functools.partial pickles to them.
    """
    import gymnasium as gym

    register()
    return gym.make(env_id, **env_kwargs)
