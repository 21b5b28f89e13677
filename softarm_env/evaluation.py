r"""An agent and the scripted baselines of its task on the same seeded episodes.

:func:`evaluate_agent` is what ``training/evaluate.py``, ``training/ship_seeds.py`` and the demo
score agents with; :func:`evaluation_modes` says which target kinds an agent is scored on, and
:func:`baseline_policies` / :func:`rigid_arm_metrics` give the references of each task.
"""

from __future__ import annotations

import numpy as np

from .agent import Agent

__all__ = ["baseline_policies", "rigid_arm_metrics", "evaluation_modes", "evaluate_agent"]


def baseline_policies(env):
    """{name: policy} of the scripted baselines of ``env``'s task (``softarm_env.baselines``).

    Catapult: the elastica throw; Reach: the elastica servo (both ``"elastica_scripted"``);
    Sleeve: ``"equilibrium_scripted"``, the predictive hold on the massless-rod model
    (:class:`~softarm_env.baselines.SleeveEquilibriumPolicy`; it integrates that model for about a
    hundred plans at every step), and ``"fixed_sleeve"``, the sleeve held still at its release
    inclination. The rigid-arm throw is an analytical number, see :func:`rigid_arm_metrics`.
    """
    from . import baselines

    u = env.unwrapped
    name = type(u).__name__
    scripted = {
        "SoftArmCatapultEnv": baselines.ElasticaCatapultPolicy,
        "SoftArmReachEnv": baselines.ElasticaReachPolicy,
    }
    out = {"elastica_scripted": scripted[name](env)} if name in scripted else {}
    if name == "SoftArmSleeveEnv":
        out["equilibrium_scripted"] = baselines.SleeveEquilibriumPolicy(env)
        # The uncontrolled reference: the sleeve held at its release inclination.
        n = env.action_space.shape[0]
        out["fixed_sleeve"] = lambda obs: np.zeros(n, dtype=np.float32)
    return out


def rigid_arm_metrics(env):
    """Metrics of the best rigid-arm throw with the same motor limit (Catapult only), else None."""
    from .baselines import rigid_arm_throw

    u = env.unwrapped
    if not hasattr(u, "ground_y"):
        return None
    ell = u.arm_length
    x, a_best = rigid_arm_throw(ell, u.max_clamp_speed, ground_depth=-u.ground_y / ell, gravity=u.arm.params.gravity)
    return {"mean_landing_distance": x, "release_angle": a_best}


def _task_metrics(metrics, env_kwargs):
    # The length error against l* is the reach metric of the optimal-length mode only: in the
    # workspace mode "optimal_length" is merely the length used to place the target.
    out = dict(metrics)
    if env_kwargs.get("target_mode", "workspace") != "optimal":
        out.pop("mean_length_error_vs_optimal", None)
        out.pop("length_within_5_percent", None)
    return out


def evaluation_modes(agent: Agent):
    """[(name, env kwargs)] the agent is evaluated in: its training env, except that an agent
    trained on Reach's ``target_mode="mixed"`` is scored on workspace targets (success) and,
    separately, on optimal-mode targets (its final length against l*). The task is the env class's
    defaults (SoftArmReach-v1's is "mixed") updated by the id's registered keyword arguments and
    the agent's."""
    import inspect

    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    kw = agent.env_kwargs
    spec = gym.spec(agent.env_id)
    params = inspect.signature(load_env_creator(spec.entry_point)).parameters.values()
    task = {**{p.name: p.default for p in params}, **spec.kwargs, **kw}
    if agent.env_id.startswith("SoftArmReach") and task.get("target_mode") == "mixed":
        return [("workspace", {**kw, "target_mode": "workspace"}), ("optimal", {**kw, "target_mode": "optimal"})]
    return [("training", dict(kw))]


def evaluate_agent(agent: Agent, episodes=10, seed=1_000_000, with_baselines=True):
    """Metrics of ``agent`` and of the baselines over the same ``episodes`` seeded episodes.

    Seeds are ``seed + k``; the default base lies far from the training (0..) and EvalCallback
    (10000..) seeds, so the targets are held out. Returns the dict of the metrics JSON (keys:
    env_id, episodes, success_rate, mean_final_error, mean_length_error_vs_optimal,
    mean_landing_distance, baselines). With two :func:`evaluation_modes`, the first gives the
    top-level metrics, the second's are filed under ``"<name>_mode"`` (for the agent and each
    baseline), and its length error against l* is also the top-level
    ``mean_length_error_vs_optimal``.
    """
    from .baselines import evaluate

    out = {"env_id": agent.env_id, "algo": agent.algo, "seed": int(seed)}
    base = {}
    for k, (mode, env_kwargs) in enumerate(evaluation_modes(agent)):
        env = agent.make_env(**env_kwargs)
        try:
            metrics = {"agent": _task_metrics(evaluate(env, agent, episodes=episodes, seed=seed), env_kwargs)}
            if with_baselines:
                for name, policy in baseline_policies(env).items():
                    metrics[name] = _task_metrics(evaluate(env, policy, episodes=episodes, seed=seed), env_kwargs)
                rigid = rigid_arm_metrics(env)
                if rigid is not None:
                    metrics["rigid_arm"] = rigid
        finally:
            env.close()
        for name, m in metrics.items():
            target = out if name == "agent" else base.setdefault(name, {})
            if k == 0:
                target.update(m)
            else:
                target[f"{mode}_mode"] = m
                if "mean_length_error_vs_optimal" in m:
                    target["mean_length_error_vs_optimal"] = m["mean_length_error_vs_optimal"]
    out["episodes"] = int(episodes)
    out["env_kwargs"] = agent.env_kwargs
    if with_baselines:
        out["baselines"] = base
    return out
