"""``softarm bench``: performance of the soft-arm simulation, measured in one run.

Parts: ``physics`` (accuracy–speed curve of the rod backends), ``pyelastica_compare`` (the same
clamped rod in PyElastica), ``envs`` (env steps/s, overhead over raw physics, elastica cost,
vector scaling), ``batch`` (``mujoco.rollout`` / ``mujoco.batch`` for batch experiments) and
``report`` (table, JSON, plot). ``run_bench`` runs them all. Apart from them, ``cold_start``
(``python -m softarm_env.bench.cold_start``) times a fresh process of every registered id with an
empty cache.
"""

from .suite import run_bench

__all__ = ["run_bench"]
