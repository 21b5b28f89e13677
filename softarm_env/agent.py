r"""A trained agent as the package uses it: its SB3 model, observation statistics and env.

:func:`load_agent` reads a run folder of ``training/train.py`` or a shipped agent
(``training/models/<env id>/``: ``config.yml`` + ``model.zip`` + ``vecnormalize.pkl``);
:class:`Agent` acts deterministically on one observation and makes its env; :func:`record_agent`
renders one of its episodes. stable-baselines3 and torch are imported only when an agent is loaded
(``softarm_env.sb3``).
"""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np

__all__ = ["MODELS_DIR", "PACKAGED_AGENTS_DIR", "Agent", "load_agent", "record_agent"]

#: Shipped agents of the repository checkout (``training/models/<env id>/``).
MODELS_DIR = Path(__file__).resolve().parents[1] / "training" / "models"


#: Where a wheel that packages the agents puts them (``softarm_env/agents/<env id>/``).
PACKAGED_AGENTS_DIR = Path(__file__).resolve().parent / "agents"


@dataclasses.dataclass
class Agent:
    """A trained agent: the SB3 model, its observation normaliser and the env it was trained on."""

    env_id: str
    algo: str
    env_kwargs: dict
    model: object
    normalizer: object | None
    path: Path

    def __call__(self, obs):
        """Deterministic action for one (unbatched) observation of the env."""
        o = np.asarray(obs, dtype=np.float32)
        if self.normalizer is not None:
            o = self.normalizer.normalize_obs(o).astype(np.float32)
        action, _ = self.model.predict(o, deterministic=True)
        return action

    def make_env(self, **overrides):
        """A fresh ``gym.make`` of the agent's env with its training kwargs (and ``overrides``)."""
        import gymnasium as gym

        from .envs import register_envs

        register_envs()
        # The spec itself, not its id: the agent was trained on exactly this version, and making
        # it by id would warn whenever a newer version of the env is registered.
        return gym.make(gym.registry[self.env_id], **{**self.env_kwargs, **overrides})


def load_agent(model_dir, best=False) -> Agent:
    """Load an agent from a run folder or a shipped folder (``config.yml`` + ``model.zip``).

    ``best=True`` loads ``best_model.zip`` (the EvalCallback's best checkpoint, with its own
    ``best_vecnormalize.pkl``) instead of the final model. ``vecnormalize.pkl``, where present,
    supplies the observation normalisation (frozen: ``training=False``). Needs the ``train``
    extra (``softarm_env.sb3``).
    """
    import yaml

    path = Path(model_dir)
    cfg_path = path / "config.yml"
    if not cfg_path.is_file():
        raise FileNotFoundError(f"model_dir must hold config.yml (written by training/train.py): {cfg_path} is missing")
    with open(cfg_path) as f:
        cfg = yaml.safe_load(f)
    algo = cfg["algo"]
    zip_path = path / ("best_model.zip" if best else "model.zip")
    if not zip_path.is_file():
        raise FileNotFoundError(f"no model file {zip_path}")
    from .sb3 import load_model, load_normalizer

    model = load_model(zip_path, algo)
    vn_path = path / ("best_vecnormalize.pkl" if best else "vecnormalize.pkl")
    if best and not vn_path.is_file():
        vn_path = path / "vecnormalize.pkl"
    normalizer = load_normalizer(vn_path) if vn_path.is_file() else None
    return Agent(cfg["env_id"], algo, dict(cfg.get("env_kwargs") or {}), model, normalizer, path)


def record_agent(agent: Agent, path, seed=1_000_000, width=512, height=384):
    """Render one seeded episode of ``agent`` to the mp4 ``path``; returns (frames, last info, return).

    The default frame size is a multiple of 16 (the H.264 macroblock), so ffmpeg does not resize.
    """
    from .video import record_episode

    env = agent.make_env()
    try:
        return record_episode(env, agent, path, seed=seed, width=width, height=height)
    finally:
        env.close()
