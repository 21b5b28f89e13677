"""Train a stable-baselines3 agent on a softarm environment (a thin, zoo-style command line).

    python training/train.py --env SoftArmCatapult-v0 --algo sac --seed 0

Hyperparameters come from ``training/hyperparams/<algo>.yml`` (keyed by env id); ``--hyperparams
key=value`` overrides single entries and ``--env-kwargs key=value`` the environment's constructor
arguments (values are parsed as YAML: ``--env-kwargs target_mode=optimal length_range=[0.2,0.42]``).
The run folder ``<log-folder>/<algo>/<env id>_<n>/`` gets the files listed in
``training/common.py``; ``--ship DIR`` copies what loading needs (model, VecNormalize stats,
config) into DIR at the end.
"""

from __future__ import annotations

import argparse
import copy
import datetime
import functools
import os
import platform
import shutil
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

from training.common import ALGOS, load_hyperparams, make_registered_env, parse_key_values, register, save_yaml  # noqa: E402

# Keys of the YAML entries that are not constructor arguments of the algorithm.
_RUN_KEYS = (
    "n_timesteps",
    "n_envs",
    "normalize",
    "env_kwargs",
    "train_env_kwargs",
    "noise_type",
    "noise_std",
    "eval_freq",
    "eval_episodes",
    "success_tolerance_curriculum",
)
# Episode-end info keys worth logging in the Monitor CSVs (the metrics of evaluate.py).
_INFO_KEYS = ("is_success", "landing_distance", "final_error", "length_error_vs_optimal")


def build_parser():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--env", required=True, help="environment id, e.g. SoftArmReach-v0")
    p.add_argument("--algo", required=True, choices=ALGOS)
    p.add_argument("--timesteps", type=int, default=None, help="total env steps (default: n_timesteps of the YAML)")
    p.add_argument("--n-envs", type=int, default=None, help="parallel training envs (default: YAML, else 1)")
    p.add_argument(
        "--vec-env",
        choices=("batched", "subproc", "dummy"),
        default="batched",
        help="vectorisation for n-envs > 1: softarm_env.sb3.vector.BatchedSubprocVecEnv (one block of envs per core, "
        "the first stepped by the main process, the others by worker processes), SB3's SubprocVecEnv "
        "(one process per env) or DummyVecEnv",
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--env-kwargs", nargs="*", default=[], metavar="KEY=VALUE")
    p.add_argument("--hyperparams", nargs="*", default=[], metavar="KEY=VALUE")
    p.add_argument("--log-folder", default="training/logs")
    p.add_argument("--eval-freq", type=int, default=None, help="env steps between evaluations (default: YAML or 10000)")
    p.add_argument("--eval-episodes", type=int, default=None, help="episodes per evaluation (default: YAML or 10)")
    p.add_argument("--no-progress", action="store_true", help="no tqdm progress bar")
    p.add_argument("--torch-threads", type=int, default=1, help="torch CPU threads (the machine is shared)")
    p.add_argument("--max-minutes", type=float, default=None, help="stop after this wall time (the 1 h budget)")
    p.add_argument("--ship", default=None, help="copy model + stats + config into this folder at the end")
    p.add_argument(
        "--ship-best",
        action="store_true",
        help="with --ship: ship the EvalCallback's best checkpoint (and its VecNormalize stats) as the model",
    )
    p.add_argument(
        "--final-eval",
        type=int,
        default=0,
        metavar="N",
        help="with --ship: then run training/evaluate.py on it over N episodes (writes eval.json + mp4)",
    )
    p.add_argument("--verbose", type=int, default=0)
    return p


def _next_run_dir(root: Path, env_id: str) -> Path:
    root.mkdir(parents=True, exist_ok=True)
    n = 1 + max(
        [int(p.name.rsplit("_", 1)[1]) for p in root.glob(f"{env_id}_*") if p.name.rsplit("_", 1)[1].isdigit()] or [0]
    )
    run = root / f"{env_id}_{n}"
    run.mkdir()
    return run


def _algo_kwargs(hp: dict, algo: str, n_actions: int):
    import numpy as np
    from stable_baselines3.common.noise import NormalActionNoise

    kw = {k: v for k, v in hp.items() if k not in _RUN_KEYS}
    kw.pop("policy", None)
    noise_type = hp.get("noise_type")
    if noise_type is not None:
        if noise_type != "normal":
            raise ValueError(f"noise_type must be 'normal', got {noise_type!r}")
        std = float(hp.get("noise_std", 0.1))
        kw["action_noise"] = NormalActionNoise(np.zeros(n_actions), std * np.ones(n_actions))
    if "policy_kwargs" in kw and "activation_fn" in kw["policy_kwargs"]:
        import torch.nn as nn

        kw["policy_kwargs"] = dict(kw["policy_kwargs"])
        kw["policy_kwargs"]["activation_fn"] = getattr(nn, kw["policy_kwargs"]["activation_fn"])
    return kw


def _probe_info_keys(env_id, env_kwargs):
    import gymnasium as gym

    env = gym.make(env_id, **env_kwargs)
    _, info = env.reset(seed=0)
    env.close()
    return tuple(k for k in _INFO_KEYS if k in info)


def train(args) -> Path:
    # Cheap checks first: a typo should fail before torch is imported.
    hp = load_hyperparams(args.algo, args.env)
    hp.update(parse_key_values(args.hyperparams, "--hyperparams"))
    extra_env_kwargs = parse_key_values(args.env_kwargs, "--env-kwargs")
    import torch

    torch.set_num_threads(max(1, args.torch_threads))
    import gymnasium as gym
    import mujoco
    import stable_baselines3
    from stable_baselines3 import PPO, SAC, TD3
    from stable_baselines3.common.callbacks import EvalCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from softarm_env.sb3.vector import BatchedSubprocVecEnv
    from training.callbacks import SaveVecNormalizeOnBest, SuccessToleranceCurriculum, TqdmCallback, WallClockLimit

    register()
    env_id, algo = args.env, args.algo
    env_kwargs = dict(hp.get("env_kwargs") or {})
    env_kwargs.update(extra_env_kwargs)
    timesteps = int(args.timesteps if args.timesteps is not None else hp["n_timesteps"])
    n_envs = int(args.n_envs if args.n_envs is not None else hp.get("n_envs", 1))
    eval_freq = int(args.eval_freq if args.eval_freq is not None else hp.get("eval_freq", 10_000))
    eval_episodes = int(args.eval_episodes if args.eval_episodes is not None else hp.get("eval_episodes", 10))
    normalize = hp.get("normalize", False)
    norm_kwargs = dict(normalize) if isinstance(normalize, dict) else ({} if normalize else None)
    if norm_kwargs is not None and "gamma" in hp:
        norm_kwargs.setdefault("gamma", hp["gamma"])
    # Potential-based shaping leaves the optimal policy unchanged only with the agent's discount.
    if "gamma" in hp and "shaping_gamma" in env_arguments(env_id) and "shaping_gamma" not in env_kwargs:
        env_kwargs["shaping_gamma"] = float(hp["gamma"])

    # Training aids (e.g. exploring starts) apply to the training envs only: the EvalCallback,
    # evaluate.py and the demo run the task itself, env_kwargs.
    train_env_kwargs = {**env_kwargs, **(hp.get("train_env_kwargs") or {})}

    run = _next_run_dir(Path(args.log_folder) / algo, env_id)
    info_keys = _probe_info_keys(env_id, train_env_kwargs)
    vec_cls = (
        {"batched": BatchedSubprocVecEnv, "subproc": SubprocVecEnv}.get(args.vec_env, DummyVecEnv)
        if n_envs > 1
        else DummyVecEnv
    )
    env = make_vec_env(
        functools.partial(make_registered_env, env_id),
        n_envs=n_envs,
        seed=args.seed,
        env_kwargs=train_env_kwargs,
        monitor_dir=str(run / "monitor"),
        monitor_kwargs={"info_keywords": info_keys},
        vec_env_cls=vec_cls,
        vec_env_kwargs={"step_in_main": True} if vec_cls is BatchedSubprocVecEnv else None,
    )
    # The evaluation env is separate and seeded apart from the training envs (seed + 10000).
    eval_env = make_vec_env(
        functools.partial(make_registered_env, env_id),
        n_envs=1,
        seed=args.seed + 10_000,
        env_kwargs=env_kwargs,
        vec_env_cls=DummyVecEnv,
    )
    if norm_kwargs is not None:
        env = VecNormalize(env, **norm_kwargs)
        eval_env = VecNormalize(
            eval_env,
            training=False,
            norm_reward=False,
            **{k: v for k, v in norm_kwargs.items() if k not in ("norm_reward",)},
        )

    config = {
        "env_id": env_id,
        "algo": algo,
        "seed": args.seed,
        "timesteps": timesteps,
        "n_envs": n_envs,
        "vec_env": vec_cls.__name__,
        "env_kwargs": env_kwargs,
        "train_env_kwargs": train_env_kwargs,
        "hyperparams": copy.deepcopy(hp),
        "normalize": norm_kwargs,
        "eval_freq": eval_freq,
        "eval_episodes": eval_episodes,
        "command": getattr(args, "command", None) or " ".join([Path(sys.argv[0]).as_posix()] + sys.argv[1:]),
        "started": datetime.datetime.now().isoformat(timespec="seconds"),
        "versions": {
            "python": platform.python_version(),
            "stable_baselines3": str(stable_baselines3.__version__),
            "torch": str(torch.__version__),
            "gymnasium": str(gym.__version__),
            "mujoco": str(mujoco.__version__),
        },
    }
    save_yaml(config, run / "config.yml")

    cls = {"ppo": PPO, "sac": SAC, "td3": TD3}[algo]
    model = cls(
        hp.get("policy", "MlpPolicy"),
        env,
        seed=args.seed,
        verbose=args.verbose,
        device="cpu",
        **_algo_kwargs(hp, algo, env.action_space.shape[0]),
    )
    model.set_logger(configure(str(run), ["csv"] + (["stdout"] if args.verbose else [])))
    callbacks = [
        EvalCallback(
            eval_env,
            n_eval_episodes=eval_episodes,
            eval_freq=max(1, eval_freq // n_envs),
            log_path=str(run),
            best_model_save_path=str(run),
            callback_on_new_best=SaveVecNormalizeOnBest(run / "best_vecnormalize.pkl")
            if norm_kwargs is not None
            else None,
            deterministic=True,
            verbose=0,
        )
    ]
    curriculum = hp.get("success_tolerance_curriculum")
    if curriculum is not None:  # {start, end, steps}: the training envs only (see SuccessToleranceCurriculum)
        callbacks.append(SuccessToleranceCurriculum(**curriculum))
    limit = WallClockLimit(args.max_minutes) if args.max_minutes else None
    if limit is not None:
        callbacks.append(limit)
    if not args.no_progress:
        callbacks.append(TqdmCallback(timesteps, desc=f"{algo} {env_id}"))
    t0 = time.perf_counter()
    model.learn(total_timesteps=timesteps, callback=callbacks)
    wall = time.perf_counter() - t0
    model.save(run / "model.zip")
    if norm_kwargs is not None:
        env.save(str(run / "vecnormalize.pkl"))
    config["wall_time_s"] = round(wall, 1)
    config["trained_timesteps"] = int(model.num_timesteps)
    if limit is not None:
        config["max_minutes"] = args.max_minutes
        config["stopped_by_wall_clock"] = limit.stopped_at is not None
    config["finished"] = datetime.datetime.now().isoformat(timespec="seconds")
    save_yaml(config, run / "config.yml")
    env.close()
    eval_env.close()
    if args.ship:
        ship(run, Path(args.ship), best=args.ship_best)
        if args.final_eval:
            from training.evaluate import main as evaluate_main

            evaluate_main(["--model", str(args.ship), "--episodes", str(args.final_eval)])
    print(f"run folder: {run}  ({wall:.0f} s)")
    return run


def env_arguments(env_id):
    """Constructor argument names of the env class behind ``env_id``."""
    import inspect

    import gymnasium as gym
    from gymnasium.envs.registration import load_env_creator

    creator = load_env_creator(gym.spec(env_id).entry_point)
    return set(inspect.signature(creator).parameters)


def ship(run: Path, dest: Path, best: bool = False) -> None:
    """Copy what loading the agent needs (model, VecNormalize stats, config, eval log) into ``dest``.

    ``best=True`` ships the EvalCallback's best checkpoint (selected on the evaluation env's own
    seeds, never on the held-out evaluation seeds) as ``model.zip`` / ``vecnormalize.pkl``, and
    records which checkpoint it was in ``config.yml``.
    """
    import numpy as np
    import yaml

    dest.mkdir(parents=True, exist_ok=True)
    prefix = "best_" if best else ""
    names = {
        f"{prefix}model.zip": "model.zip",
        f"{prefix}vecnormalize.pkl": "vecnormalize.pkl",
        "config.yml": "config.yml",
        "evaluations.npz": "evaluations.npz",
    }
    if best and not (run / "best_vecnormalize.pkl").exists():
        names["vecnormalize.pkl"] = "vecnormalize.pkl"
    for src, dst in names.items():
        if (run / src).exists():
            shutil.copy2(run / src, dest / dst)
    if best and (run / "evaluations.npz").exists():
        d = np.load(run / "evaluations.npz")
        i = int(np.argmax(d["results"].mean(axis=1)))
        with open(dest / "config.yml") as f:
            cfg = yaml.safe_load(f)
        cfg["shipped_checkpoint"] = {
            "file": "best_model.zip of the run (EvalCallback best on its own seeds 10000+)",
            "timesteps": int(d["timesteps"][i]),
            "eval_return": float(d["results"].mean(axis=1)[i]),
        }
        save_yaml(cfg, dest / "config.yml")


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    os.environ.setdefault("MPLBACKEND", "Agg")
    train(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
