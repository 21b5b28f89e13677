r"""The main-job demo: the shipped agents in MuJoCo, their videos, the throw against the elastica.

``run_demo(out_dir, agents_dir=None) -> int`` (wired into ``softarm demo [--agents DIR]``):

1. finds the shipped agents (:func:`find_agents_dir`) and loads those of the recommended ids
   ``SoftArmCatapult-v1``, ``SoftArmReach-v1`` and ``SoftArmSleeve-v1`` (stable-baselines3 model
   + VecNormalize statistics + ``config.yml``; see ``softarm_env.agent.load_agent``);
2. runs each for a few seeded episodes in MuJoCo next to the scripted baselines of
   ``softarm_env.baselines`` (and the rigid-arm throw; ``softarm_env.evaluation``), and renders
   one episode of each agent to mp4 offscreen (``softarm_env.video``);
3. writes ``throw_vs_elastica.png`` (``softarm_env.figures.snap_energy``): the agent's throw
   against the analysis, its snap angle and the energy it releases;
4. writes the analytical figures (``softarm_env.figures.clamp`` and ``.sleeve``);
5. prints a short results table and returns 0.

The demo loads and scores agents with the same functions as ``training/evaluate.py``.
"""

from __future__ import annotations

import os
import time
from pathlib import Path

from .agent import MODELS_DIR, PACKAGED_AGENTS_DIR, load_agent, record_agent
from .evaluation import evaluate_agent
from .figures.snap_energy import throw_trace, write_throw_figure

__all__ = ["DEMO_ENV_IDS", "find_agents_dir", "run_demo"]

#: The envs whose shipped agents the demo runs, in order.
DEMO_ENV_IDS = ("SoftArmCatapult-v1", "SoftArmReach-v1", "SoftArmSleeve-v1")


def _holds_agents(folder):
    return any((Path(folder) / e / "model.zip").is_file() for e in DEMO_ENV_IDS)


def find_agents_dir(agents_dir=None) -> Path:
    """The folder of shipped agents (``<folder>/<env id>/model.zip``) the demo runs.

    In this order: ``agents_dir`` if given (it must hold agents); the checkout's
    ``training/models`` (:data:`MODELS_DIR`: a source checkout or an editable install); the
    ``training/models`` of the current directory (a checkout, with the package installed
    non-editable elsewhere); the agents packaged in the wheel (:data:`PACKAGED_AGENTS_DIR`).
    FileNotFoundError, naming ``--agents``, if none holds an agent.
    """
    if agents_dir is not None:
        folder = Path(agents_dir)
        if not _holds_agents(folder):
            raise FileNotFoundError(
                f"--agents {folder}: no agent there; "
                f"it must hold <env id>/model.zip for one of {', '.join(DEMO_ENV_IDS)}"
            )
        return folder
    candidates = [MODELS_DIR, Path.cwd() / "training" / "models", PACKAGED_AGENTS_DIR]
    for folder in candidates:
        if _holds_agents(folder):
            return folder
    looked = ", ".join(str(c) for c in candidates)
    raise FileNotFoundError(
        f"no shipped agents found (looked in {looked}); pass the folder that holds <env id>/model.zip "
        "with --agents DIR (training/models of the repository checkout)"
    )


def _fmt(v):
    return "-" if v is None else (f"{v:.3f}" if isinstance(v, float) else str(v))


def run_demo(out_dir="out/demo", agents_dir=None, episodes=5, analytical_figures=True) -> int:
    """The main job: shipped agents, videos, throw-vs-elastica figure, analytical figures, table.

    ``agents_dir``: the folder of shipped agents (default: :func:`find_agents_dir`). Writes into
    ``out_dir``: ``<env id>.mp4`` for each agent, ``throw_vs_elastica.png``,
    ``demo_results.json`` and the analytical figures. Returns 0, or 1 if no agent is found (the
    message says where it looked and names ``--agents``).
    """
    import json

    os.environ.setdefault("MPLBACKEND", "Agg")
    try:
        models = find_agents_dir(agents_dir)
    except FileNotFoundError as err:
        print(f"[demo] {err}", flush=True)
        return 1
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    rows, summary = [], {}
    print(f"[demo] agents: {models}", flush=True)
    for env_id in DEMO_ENV_IDS:
        folder = models / env_id
        if not (folder / "model.zip").is_file():
            print(
                f"[demo] {env_id}: no agent in {folder}, skipped (train one with "
                f"`python training/train.py --env {env_id} --algo sac --ship {folder}`)",
                flush=True,
            )
            continue
        print(f"[demo] {env_id}: loading {folder} ...", flush=True)
        agent = load_agent(folder)
        metrics = evaluate_agent(agent, episodes=episodes)
        n, info, _ = record_agent(agent, out / f"{env_id}.mp4")
        print(f"[demo] {env_id}: wrote {out / (env_id + '.mp4')} ({n} frames)", flush=True)
        summary[env_id] = metrics
        key = "mean_landing_distance" if env_id.startswith("SoftArmCatapult") else "success_rate"
        unit = "landing distance / l" if key == "mean_landing_distance" else "success rate"
        rows.append((env_id, f"{agent.algo} agent", unit, metrics.get(key)))
        for name, m in metrics.get("baselines", {}).items():
            rows.append((env_id, name, unit, m.get(key)))
        if env_id.startswith("SoftArmCatapult"):
            print("[demo] throw against the elastica ...", flush=True)
            trace, who = throw_trace(agent), "agent"
            if trace["landing_distance"] <= 0.0:
                # The figure is about the physics of the throw: if the agent did not throw, show
                # the scripted elastica throw in the same env instead (and say so).
                from .baselines import ElasticaCatapultPolicy

                print("[demo]   the agent did not throw; the figure shows the scripted elastica throw", flush=True)
                trace, who = throw_trace(agent, policy_factory=ElasticaCatapultPolicy), "scripted elastica"
            summary["throw_vs_elastica"] = write_throw_figure(trace, out / "throw_vs_elastica.png", who=who)
            summary["throw_vs_elastica"]["policy"] = who
    if analytical_figures:
        from .figures import clamp, sleeve

        for name, module in (("rotating clamp (ch. 4-5)", clamp), ("sliding sleeve (ch. 13)", sleeve)):
            print(f"[demo] analytical figures: {name} ...", flush=True)
            module.write_figures(out)
    with open(out / "demo_results.json", "w") as f:
        json.dump(summary, f, indent=2, default=float)

    print(f"\n[demo] results ({episodes} held-out seeded episodes each, deterministic policies)")
    print(f"  {'env':<20} {'policy':<20} {'metric':<22} value")
    for env_id, policy, unit, value in rows:
        print(f"  {env_id:<20} {policy:<20} {unit:<22} {_fmt(value)}")
    t = summary.get("throw_vs_elastica", {})
    print(f"  throw of the figure: {t.get('policy', '-')} policy")
    print(
        f"  snap angle / pi: elastica {_fmt(t.get('snap_angle_elastica_over_pi'))}, "
        f"MuJoCo throw {_fmt(t.get('snap_angle_sim_over_pi'))}"
    )
    print(
        f"  energy released E_R l/B: elastica {_fmt(t.get('energy_release_elastica'))}, "
        f"MuJoCo throw {_fmt(t.get('energy_release_sim'))}"
    )
    print(f"[demo] done in {time.perf_counter() - start:.0f} s; outputs in {out}")
    return 0
