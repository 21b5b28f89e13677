"""Train a stable-baselines3 agent on a softarm environment (a thin, zoo-style command line).

    python training/train.py --env SoftArmCatapult-v0 --algo sac --seed 0

Hyperparameters come from ``training/hyperparams/<algo>.yml`` (keyed by env id); ``--hyperparams
key=value`` overrides single entries and ``--env-kwargs key=value`` the environment's constructor
arguments (values are parsed as YAML: ``--env-kwargs target_mode=optimal length_range=[0.2,0.42]``).
The run folder ``<log-folder>/<algo>/<env id>_<n>/`` gets the files listed in
``training/common.py``; ``--ship DIR`` copies what loading needs (model, VecNormalize stats,
config) into DIR at the end.

A run checkpoints every ``--checkpoint-every`` env steps (``training/checkpoints.py``: model,
replay buffer, VecNormalize statistics, step count, RNG states, each file written atomically);
``train.py --resume RUN_DIR`` continues a killed run to its budget with the run's own settings.
``--warm-start DIR`` starts from the networks (and the observation statistics) of a trained agent
whose observation and action spaces are the same, e.g. a ``-v0`` agent on its ``-v1`` task.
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
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

from training.common import (  # noqa: E402
    ALGOS,
    algorithm_class,
    env_arguments,
    load_hyperparams,
    load_yaml,
    make_registered_env,
    parse_key_values,
    register,
    save_yaml,
)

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
    p.add_argument("--env", help="environment id, e.g. SoftArmReach-v1 (required unless --resume)")
    p.add_argument("--algo", choices=ALGOS, help="required unless --resume")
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
    p.add_argument(
        "--checkpoint-every",
        type=int,
        default=20_000,
        metavar="STEPS",
        help="env steps between checkpoints (<run>/checkpoints/, the newest two kept; 0: none)",
    )
    p.add_argument("--resume", default=None, metavar="RUN_DIR", help="continue the killed run RUN_DIR to its budget")
    p.add_argument(
        "--warm-start",
        default=None,
        metavar="DIR",
        help="start from the networks and observation statistics of the agent in DIR (same spaces and algo)",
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


def _resumed_args(run: Path):
    """The parsed command line of the run ``run`` (its config.yml), and its newest intact checkpoint."""
    from training.checkpoints import latest_checkpoint

    config_path = run / "config.yml"
    if not config_path.is_file():
        raise SystemExit(f"--resume {run}: no config.yml there; is it a run folder of train.py?")
    checkpoint = latest_checkpoint(run)
    args = build_parser().parse_args(load_yaml(config_path)["argv"])
    return args, checkpoint


def train(args, on_checkpoint=None) -> Path:
    """Train (or, with ``args.resume``, continue) one run; returns its folder. ``on_checkpoint(folder)``
    is called after every checkpoint (the sweep's report to Ray Tune)."""
    resume = Path(args.resume) if getattr(args, "resume", None) else None
    checkpoint = None
    if resume is not None:
        no_progress = args.no_progress
        args, checkpoint = _resumed_args(resume)
        args.no_progress = no_progress
    # Cheap checks first: a typo should fail before torch is imported.
    hp = load_hyperparams(args.algo, args.env)
    hp.update(parse_key_values(args.hyperparams, "--hyperparams"))
    extra_env_kwargs = parse_key_values(args.env_kwargs, "--env-kwargs")
    import torch

    torch.set_num_threads(max(1, args.torch_threads))
    import gymnasium as gym
    import mujoco
    import stable_baselines3
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv, VecNormalize

    from softarm_env.sb3.vector import BatchedSubprocVecEnv
    from training import checkpoints
    from training.callbacks import (
        LearnerRate,
        RunClock,
        SaveVecNormalizeOnBest,
        SuccessToleranceCurriculum,
        TimedEvalCallback,
        TqdmCallback,
        WallClockLimit,
    )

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

    run = resume if resume is not None else _next_run_dir(Path(args.log_folder) / algo, env_id)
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
        monitor_kwargs={"info_keywords": info_keys, "override_existing": resume is None},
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
        env = (
            VecNormalize.load(str(checkpoint / "vecnormalize.pkl"), env)
            if checkpoint is not None
            else VecNormalize(env, **norm_kwargs)
        )
        eval_env = VecNormalize(
            eval_env,
            training=False,
            norm_reward=False,
            **{k: v for k, v in norm_kwargs.items() if k not in ("norm_reward",)},
        )

    if resume is not None:
        config = load_yaml(run / "config.yml")
        config.setdefault("resumed_from", []).append(checkpoint.name)
    else:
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
            "warm_start": args.warm_start,
            "command": getattr(args, "command", None) or " ".join([Path(sys.argv[0]).as_posix()] + sys.argv[1:]),
            "argv": _argv_of(args),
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

    cls = algorithm_class(algo)
    if checkpoint is not None:
        model = cls.load(checkpoint / "model.zip", env=env, device="cpu")
        if (checkpoint / "replay_buffer.pkl").is_file():
            model.load_replay_buffer(checkpoint / "replay_buffer.pkl")
        state = checkpoints.read_state(checkpoint)
        checkpoints.set_rng_state(state["rng"], env)
        if (run / "progress.csv").is_file():  # SB3's CSV logger truncates its file: keep the earlier part
            os.replace(run / "progress.csv", run / f"progress_until_{state['num_timesteps']}.csv")
    else:
        state = None
        model = cls(
            hp.get("policy", "MlpPolicy"),
            env,
            seed=args.seed,
            verbose=args.verbose,
            device="cpu",
            **_algo_kwargs(hp, algo, env.action_space.shape[0]),
        )
        if args.warm_start:
            _warm_start(model, Path(args.warm_start), env)
    model.set_logger(configure(str(run), ["csv"] + (["stdout"] if args.verbose else [])))
    clock = RunClock(state["wall_time_s"] if state else 0.0)
    evaluation = TimedEvalCallback(
        eval_env,
        n_eval_episodes=eval_episodes,
        eval_freq=max(1, eval_freq // n_envs),
        log_path=str(run),
        best_model_save_path=str(run),
        callback_on_new_best=SaveVecNormalizeOnBest(run / "best_vecnormalize.pkl") if norm_kwargs is not None else None,
        deterministic=True,
        verbose=0,
        clock=clock,
    )
    if state is not None:
        checkpoints.restore_eval_log(evaluation, state["eval_log"])
        evaluation.n_calls = state["num_timesteps"] // n_envs  # the evaluations keep their schedule
    rate = LearnerRate(hp.get("learning_starts", 0) if algo != "ppo" else 0)
    callbacks = [evaluation, rate]
    if args.checkpoint_every:
        callbacks.append(checkpoints.PeriodicCheckpoint(run, args.checkpoint_every, clock, evaluation, on_checkpoint))
    curriculum = hp.get("success_tolerance_curriculum")
    if curriculum is not None:  # {start, end, steps}: the training envs only (see SuccessToleranceCurriculum)
        callbacks.append(SuccessToleranceCurriculum(**curriculum))
    limit = WallClockLimit(args.max_minutes, clock) if args.max_minutes else None
    if limit is not None:
        callbacks.append(limit)
    if not args.no_progress:
        callbacks.append(TqdmCallback(timesteps, desc=f"{algo} {env_id}"))
    remaining = timesteps - (state["num_timesteps"] if state else 0)
    clock.start()
    model.learn(total_timesteps=remaining, callback=callbacks, reset_num_timesteps=state is None)
    wall = clock.elapsed()
    model.save(run / "model.zip")
    if norm_kwargs is not None:
        env.save(str(run / "vecnormalize.pkl"))
    config["wall_time_s"] = round(wall, 1)
    config["trained_timesteps"] = int(model.num_timesteps)
    config["steps_per_second"] = round(model.num_timesteps / wall, 1) if wall > 0 else None
    if rate.steps_per_second is not None:  # this process's rate once learning started
        config["steps_per_second_learning"] = round(rate.steps_per_second, 1)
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


def _argv_of(args) -> list:
    """The train.py command line that reproduces ``args`` (stored in config.yml for --resume)."""
    parser = build_parser()
    argv = []
    for action in parser._actions:
        if not action.option_strings or action.dest in ("help", "resume"):
            continue
        value = getattr(args, action.dest)
        if value is None or value is False or value == action.default and action.dest not in ("env", "algo"):
            continue
        flag = action.option_strings[-1]
        if value is True:
            argv.append(flag)
        elif isinstance(value, list):
            argv += [flag, *map(str, value)] if value else []
        else:
            argv += [flag, str(value)]
    return argv


def _warm_start(model, source: Path, env) -> None:
    """Load the networks of the agent in ``source`` into ``model``, and its observation statistics
    into the training VecNormalize; the spaces must be the same."""
    import pickle

    if not (source / "model.zip").is_file():
        raise SystemExit(f"--warm-start {source}: no model.zip there")
    from stable_baselines3.common.save_util import load_from_zip_file

    data, _, _ = load_from_zip_file(source / "model.zip", device="cpu")
    for space in ("observation_space", "action_space"):
        theirs, ours = data.get(space), getattr(model, space)
        if theirs is not None and theirs.shape != ours.shape:
            raise SystemExit(f"--warm-start {source}: its {space} has shape {theirs.shape}, this env's {ours.shape}")
    model.set_parameters(str(source / "model.zip"), exact_match=True, device="cpu")
    stats = source / "vecnormalize.pkl"
    vec = model.get_vec_normalize_env()
    if vec is not None and stats.is_file():
        with open(stats, "rb") as f:
            vec.obs_rms = pickle.load(f).obs_rms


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
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.resume is None and (args.env is None or args.algo is None):
        parser.error("--env and --algo are required (or --resume RUN_DIR)")
    os.environ.setdefault("MPLBACKEND", "Agg")
    from training.checkpoints import CheckpointError

    try:
        train(args)
    except CheckpointError as e:
        print(f"train.py: cannot resume: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
