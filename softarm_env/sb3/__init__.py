"""The parts of softarm_env that need stable-baselines3 (the ``train`` extra).

Imported only on request, so that ``softarm_env`` and its envs work without SB3 and torch:

* :class:`BatchedSubprocVecEnv` (``softarm_env.sb3.vector``): an SB3 ``VecEnv`` whose worker
  processes each step a block of envs per message;
* :func:`load_model` and :func:`load_normalizer` (``softarm_env.sb3.agents``): a trained model and
  its observation normaliser, as ``softarm_env.agent.load_agent`` reads them.
"""

try:
    import stable_baselines3  # noqa: F401
except ImportError as err:  # pragma: no cover - depends on the installed extras
    raise ImportError(
        "softarm_env.sb3 needs stable-baselines3 and torch, the `train` extra: pip install 'softarm-env[train]'"
    ) from err

from .agents import ALGOS, load_model, load_normalizer
from .vector import BatchedSubprocVecEnv, VectorWorkerError, default_n_workers

__all__ = ["ALGOS", "BatchedSubprocVecEnv", "VectorWorkerError", "default_n_workers", "load_model", "load_normalizer"]
