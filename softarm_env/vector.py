"""Alias of :mod:`softarm_env.sb3.vector`, for importers of the old path (``training/train.py``,
``softarm_env/bench/envs.py``, ``benchmarks/bench_vector_cpu.py``); new code imports
``softarm_env.sb3``."""

from .sb3.vector import BatchedSubprocVecEnv, VectorWorkerError, default_n_workers

__all__ = ["BatchedSubprocVecEnv", "VectorWorkerError", "default_n_workers"]
