r"""The main-job demo: the shipped agents in MuJoCo, their videos, the throw against the elastica.

``run_demo(out_dir, agents_dir=None) -> int`` (wired into ``softarm demo [--agents DIR]``):

1. finds the shipped agents (:func:`find_agents_dir`) and loads those of the recommended ids
   ``SoftArmCatapult-v1``, ``SoftArmReach-v1`` and ``SoftArmSleeve-v1`` (stable-baselines3 model
   + VecNormalize statistics + ``config.yml``; see :func:`load_agent`);
2. runs each for a few seeded episodes in MuJoCo next to the scripted baselines of
   ``softarm_env.baselines`` (and the rigid-arm throw), and renders one episode of each agent to
   mp4 offscreen (``softarm_env.video``);
3. writes ``throw_vs_elastica.png``: the agent's throw against the analysis: the clamp angle at
   which the simulated rod snaps against alpha_s(P/Pcr) (``elastica.snap_angle``), and the
   potential energy V l / B of the simulated rod (bending + load, from its vertices) against the
   elastica's two stable branches, whose drop at alpha_s is E_R (``elastica.energy_release``);
4. writes the analytical figures (``softarm_env.figures.clamp`` and ``.sleeve``);
5. prints a short results table and returns 0.

``load_agent`` is also what ``training/evaluate.py`` uses, so the demo and the evaluation load
agents the same way. stable-baselines3 and torch are imported only when an agent is loaded
(``softarm_env.sb3``).
"""

from __future__ import annotations

import dataclasses
import math
import os
import time
from pathlib import Path

import numpy as np

__all__ = [
    "MODELS_DIR",
    "DEMO_ENV_IDS",
    "PACKAGED_AGENTS_DIR",
    "find_agents_dir",
    "Agent",
    "load_agent",
    "baseline_policies",
    "evaluate_agent",
    "record_agent",
    "throw_trace",
    "simulated_potential_energy",
    "write_throw_figure",
    "run_demo",
]

#: Shipped agents of the repository checkout (``training/models/<env id>/``).
MODELS_DIR = Path(__file__).resolve().parents[1] / "training" / "models"

#: The envs whose shipped agents the demo runs, in order.
DEMO_ENV_IDS = ("SoftArmCatapult-v1", "SoftArmReach-v1", "SoftArmSleeve-v1")


def _holds_agents(folder):
    return any((Path(folder) / e / "model.zip").is_file() for e in DEMO_ENV_IDS)


#: Where a wheel that packages the agents puts them (``softarm_env/agents/<env id>/``).
PACKAGED_AGENTS_DIR = Path(__file__).resolve().parent / "agents"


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
    separately, on optimal-mode targets (its final length against l*). The task is the env id's
    registered keyword arguments (SoftArmReach-v1 registers "mixed") updated by the agent's."""
    import gymnasium as gym

    kw = agent.env_kwargs
    task = {**gym.spec(agent.env_id).kwargs, **kw}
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


# ------------------------------------------------------------------------------------------------
# The throw against the elastica
def simulated_potential_energy(arm, load, alpha):
    r"""V l / B of the simulated rod: (1/2) sum_i dtheta_i^2 / (h_i / l) + (P l^2 / B) y_tip / l.

    The discrete counterpart of ``elastica.clamp.total_energy`` (thesis eq. 2.7 without the rod
    weight): dtheta_i are the turning angles between consecutive edges, starting with the clamp
    tangent (sin alpha, -cos alpha), h_i the Voronoi length of vertex i; y from the clamp.
    """
    p = arm.params
    ell, B = p.length, p.bending_stiffness
    pts = arm.rod_shape()
    if np.hypot(*pts[0]) > 1e-9 * ell:  # the clamp point itself is not a free vertex
        pts = np.vstack([[0.0, 0.0], pts])
    edges = np.diff(pts, axis=0)
    lengths = np.hypot(edges[:, 0], edges[:, 1])
    theta = np.unwrap(
        np.concatenate([[math.atan2(-math.cos(alpha), math.sin(alpha))], np.arctan2(edges[:, 1], edges[:, 0])])
    )
    dtheta = np.diff(theta)
    h = np.concatenate([[0.5 * lengths[0]], 0.5 * (lengths[:-1] + lengths[1:])])
    bending = 0.5 * float(np.sum(dtheta**2 / (h / ell)))
    return bending + load * ell * ell / B * float(arm.tip_position()[1]) / ell


def throw_trace(agent: Agent, seed=1_000_000, policy_factory=None):
    """One seeded catapult episode of ``agent`` with the per-step quantities of the comparison.

    ``policy_factory(env) -> policy`` runs another policy in the agent's env instead (the demo
    uses it for the scripted elastica throw when the agent does not throw).

    Returns a dict of arrays (t [s], alpha [rad], tip / l, moment M(0)/(P l), acceleration / g,
    V l / B while attached, released flag) and scalars (load_ratio, landing_distance / l,
    snap_angle_sim [rad] and energy_release_sim [B/l] from :func:`_snap_from_energy`, or None if
    the rod did not snap while attached).
    """
    env = agent.make_env()
    try:
        u = env.unwrapped
        policy = agent if policy_factory is None else policy_factory(env)
        obs, info = env.reset(seed=int(seed))
        if hasattr(policy, "reset"):
            policy.reset()
        arm = u.arm
        p = arm.params
        ell, g = p.length, p.gravity
        load = u.load_ratio * p.critical_load
        rec = {k: [] for k in ("t", "alpha", "tip", "moment", "accel", "energy", "released")}
        v_prev = np.asarray(info["tip_velocity"])
        done = False
        while not done:
            obs, _, term, trunc, info = env.step(policy(obs))
            done = term or trunc
            v = np.asarray(info["tip_velocity"])
            rec["t"].append(arm.time)
            rec["alpha"].append(info["clamp_angle"])
            rec["tip"].append(np.asarray(info["tip_position"]) / ell)
            rec["moment"].append(info["clamp_moment"] / (load * ell))
            rec["accel"].append(float(np.hypot(*(v - v_prev))) / u.dt / g)
            rec["released"].append(bool(info["released"]))
            rec["energy"].append(
                np.nan if info["released"] else simulated_potential_energy(arm, load, info["clamp_angle"])
            )
            v_prev = v
        out = {k: np.asarray(v) for k, v in rec.items()}
        out.update(load_ratio=float(u.load_ratio), landing_distance=float(info["landing_distance"]))
        out.update(_snap_from_energy(out["alpha"], out["energy"], out["released"]))
        return out
    finally:
        env.close()


def _snap_from_energy(alpha, energy, released):
    """Snap seen in the simulated potential energy V(t) while the mass is attached.

    The rod leaves its branch where V stops growing: the snap angle is the clamp angle at the
    maximum of V, and the energy released is that maximum minus the first minimum of V after it
    (the rod then swings about the destination branch). At the agent's clamp speed the snap lags
    the quasi-static fold alpha_s (dynamic delay), and the motor keeps working during the jump, so
    both numbers are the dynamic counterparts of alpha_s and E_R, not equal to them. (The
    quasi-static detector ``experiments.clamp.detect_snap`` assumes a slow clamp and does not
    apply here.)
    """
    att = np.flatnonzero(~released)
    if att.size < 3:
        return {"snap_angle_sim": None, "energy_release_sim": None, "snap_index": None}
    v = energy[att]
    i = int(np.argmax(v))
    rest = np.flatnonzero(np.diff(v[i:]) > 0)
    j = i + int(rest[0]) if rest.size else v.size - 1
    if j <= i:
        return {"snap_angle_sim": None, "energy_release_sim": None, "snap_index": None}
    return {"snap_angle_sim": float(alpha[att[i]]), "energy_release_sim": float(v[i] - v[j]), "snap_index": int(att[i])}


def _branch_energies(load_ratio, n=241):
    """Elastica V l / B on the stable branch from alpha = 0 (to alpha_s) and on the mirrored branch."""
    from .elastica.clamp import snap_angle, stable_tip_angle, total_energy

    a_s = snap_angle(load_ratio)
    a1 = np.linspace(0.0, a_s, n)
    v1 = np.array([float(total_energy(load_ratio, stable_tip_angle(load_ratio, a))) for a in a1])
    a2 = np.linspace(2.0 * math.pi - a_s, a_s + 0.6, n)
    # Mirrored branch: psi -> 2 pi - psi(2 pi - alpha) (the configuration reflected about the vertical).
    v2 = np.array(
        [float(total_energy(load_ratio, 2.0 * math.pi - stable_tip_angle(load_ratio, 2.0 * math.pi - a))) for a in a2]
    )
    return a1, v1, a2, v2


def write_throw_figure(trace, path, who="agent"):
    """Figure: the simulated throw against the elastica (snap angle, energy released). Returns a summary dict."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from .elastica import energy_release, snap_angle

    r = trace["load_ratio"]
    a_s = snap_angle(r)
    e_r = energy_release(r)
    a1, v1, a2, v2 = _branch_energies(r)
    alpha, energy = trace["alpha"], trace["energy"]
    attached = ~trace["released"]
    a_sim = trace["snap_angle_sim"]
    e_sim = trace["energy_release_sim"]

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    ax = axes[0]
    tip = trace["tip"]
    ax.plot(tip[attached, 0], tip[attached, 1], "C0-", label="tip, attached (MuJoCo)")
    ax.plot(tip[~attached, 0], tip[~attached, 1], "C3--", label="mass in flight (MuJoCo)")
    from .elastica import compass_trajectory

    tr = compass_trajectory(r, n=181)
    ax.plot(tr.x, tr.y, "k:", label="quasi-static elastica to $\\alpha_s$")
    ax.axhline(tip[:, 1].min(), color="0.5", lw=0.8)
    ax.set_aspect("equal")
    ax.set_xlabel("x / l")
    ax.set_ylabel("y / l")
    ax.set_title(f"{who} throw, P/Pcr = {r:.3g}: lands at {trace['landing_distance']:.2f} l")
    ax.legend(fontsize=8, loc="upper left")

    ax = axes[1]
    ax.plot(trace["t"], alpha / math.pi, "C0-", label=f"clamp angle ({who} policy)")
    ax.axhline(a_s / math.pi, color="k", ls=":", label=f"elastica $\\alpha_s/\\pi$ = {a_s / math.pi:.4f}")
    if a_sim is not None:
        ax.axhline(a_sim / math.pi, color="C1", ls="--", label=f"MuJoCo snap (max of V) {a_sim / math.pi:.4f}")
    rel = np.flatnonzero(trace["released"])
    if rel.size:
        ax.axvline(trace["t"][rel[0]], color="C3", lw=0.8, label="release")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$\\alpha / \\pi$")
    ax.set_title("snap angle")
    ax.legend(fontsize=8)

    ax = axes[2]
    ax.plot(a1 / math.pi, v1, "k-", lw=1, label="elastica, branch from $\\alpha$ = 0")
    ax.plot(a2 / math.pi, v2, "k--", lw=1, label="elastica, mirrored branch")
    ax.plot(alpha[attached] / math.pi, energy[attached], "C0.", ms=3, label="MuJoCo rod (attached)")
    ax.annotate(
        "",
        xy=(a_s / math.pi, v1[-1] - e_r),
        xytext=(a_s / math.pi, v1[-1]),
        arrowprops=dict(arrowstyle="->", color="C2"),
    )
    ax.text(
        a_s / math.pi, v1[-1] - 0.5 * e_r, f"$E_R$ = {e_r:.2f} B/l  ", color="C2", fontsize=8, va="center", ha="right"
    )
    if e_sim is not None:
        i = trace["snap_index"]
        ax.annotate(
            "",
            xy=(alpha[i] / math.pi, energy[i] - e_sim),
            xytext=(alpha[i] / math.pi, energy[i]),
            arrowprops=dict(arrowstyle="->", color="C1"),
        )
        ax.text(
            alpha[i] / math.pi,
            energy[i] - 0.5 * e_sim,
            f"  MuJoCo drop {e_sim:.2f} B/l",
            color="C1",
            fontsize=8,
            va="center",
            ha="left",
        )
    ax.set_xlabel("$\\alpha / \\pi$")
    ax.set_ylabel("V l / B")
    ax.set_title("potential energy: snap-back releases $E_R$")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return {
        "load_ratio": r,
        "snap_angle_elastica_over_pi": a_s / math.pi,
        "snap_angle_sim_over_pi": None if a_sim is None else a_sim / math.pi,
        "energy_release_elastica": e_r,
        "energy_release_sim": e_sim,
        "landing_distance": trace["landing_distance"],
    }


# ------------------------------------------------------------------------------------------------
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
