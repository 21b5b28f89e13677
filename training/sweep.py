"""Sweeps over seeds, env kwargs and hyperparameters on Ray Tune, each trial one train.py run.

    python training/sweep.py training/sweeps/catapult.yml                    # Ray started locally
    python training/sweep.py training/sweeps/catapult.yml --address auto     # an existing Ray cluster

A sweep YAML (``training/sweeps/*.yml``) names the task (``env``, ``algo``, optional
``timesteps``), the ``train`` options of ``training/train.py`` (``eval_freq``, ``eval_episodes``,
``n_envs``), the final ``evaluation`` of each trial (``episodes``, ``seed``, ``baselines``,
``load_ratios``, ``open_loop``, ``open_loop_table``: as ``training/evaluate.py``), the
``search`` (``grid``, or ``optuna``: ``ray.tune.search.optuna.OptunaSearch`` with
``num_samples`` trials, optimising ``metric`` in ``mode``) and the ``space``:
``seed``, ``env_kwargs`` and ``hyperparams``, whose values are constants or one-key maps
``{grid: [...]}``, ``{choice: [...]}``, ``{uniform: [lo, hi]}``, ``{loguniform: [lo, hi]}``,
``{randint: [lo, hi]}`` (Ray Tune's search spaces; Optuna takes every kind but ``grid``);
``bootstrap_reps`` sets the replications of the summary's confidence intervals.

A learner study compares algorithms and their settings on one task: ``learners`` maps a name to
``{algo, hyperparams, train}`` (each trial's algo, its hyperparameter overrides and its train.py
options, e.g. ``n_envs``, ``vec_env``, ``max_minutes``, ``warm_start``), in place of ``algo``, and
the space's ``learner`` (default: a grid over all of them) picks one per trial. With
``train: {max_minutes: M}`` every learner gets the same wall-clock budget.

Each trial calls ``training.train.train`` in its Ray worker (one CPU per trial by default), then
evaluates the final model with ``training.evaluate`` on held-out seeds and reports the run folder
with its ``eval.json`` as the trial's checkpoint. Everything lands in one sweep folder,
``<storage>/<name>/``: Ray's experiment state and trial folders (``params.json``,
``result.json``, ``checkpoint_000000/`` = the run folder), then the summary of
``training/sweep_summary.py`` (``summary.md``, ``summary.json``, ``curves.png``,
``groups/<group>/eval.json``: IQM and 95 % CI across seeds, rliable). Running the same command
again resumes an interrupted sweep (``Tuner.restore``: finished trials are kept, the others rerun).
On a cluster the storage folder must be shared by all nodes, and every node needs this checkout at
the same path (or softarm-env installed).
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout without install

from training.aggregate import REPS  # noqa: E402
from training.common import TRAINING_DIR, load_yaml  # noqa: E402

ROOT = TRAINING_DIR.parent
DEFAULT_STORAGE = TRAINING_DIR / "logs" / "sweeps"
SEARCHES = ("grid", "optuna")
DISTRIBUTIONS = ("grid", "choice", "uniform", "loguniform", "randint")


def search_space(value):
    """Ray Tune's search space of a YAML value: one-key maps {grid|choice|uniform|loguniform|randint: ...}
    become ``tune.grid_search`` etc., other maps are walked, everything else is a constant."""
    from ray import tune

    if isinstance(value, dict) and len(value) == 1 and next(iter(value)) in DISTRIBUTIONS:
        kind, arg = next(iter(value.items()))
        if kind == "grid":
            return tune.grid_search(list(arg))
        if kind == "choice":
            return tune.choice(list(arg))
        lo, hi = arg
        return {"uniform": tune.uniform, "loguniform": tune.loguniform, "randint": tune.randint}[kind](lo, hi)
    if isinstance(value, dict):
        return {k: search_space(v) for k, v in value.items()}
    return value


def load_spec(path, **overrides) -> dict:
    """The sweep YAML ``path`` with defaults filled in and ``overrides`` (non-None) applied."""
    spec = dict(load_yaml(path))
    spec.setdefault("name", Path(path).stem)
    spec.setdefault("search", "grid")
    spec.setdefault("num_samples", 1)
    spec.setdefault("cpus_per_trial", 1)
    spec.setdefault("train", {})
    spec.setdefault("evaluation", {})
    spec.setdefault("space", {})
    spec.setdefault("bootstrap_reps", REPS)
    spec.update({k: v for k, v in overrides.items() if v is not None})
    learners = spec.get("learners")
    for key in ("env", "metric", "mode") + (() if learners else ("algo",)):
        if key not in spec:
            raise ValueError(f"sweep {path}: {key!r} is missing")
    if learners:
        _check_learners(path, learners, spec["space"])
    if spec["search"] not in SEARCHES:
        raise ValueError(f"sweep {path}: search must be one of {SEARCHES}, got {spec['search']!r}")
    unknown = set(spec["space"]) - {"seed", "env_kwargs", "hyperparams", "learner"}
    if unknown:
        raise ValueError(
            f"sweep {path}: space keys must be seed, env_kwargs, hyperparams, learner; got {sorted(unknown)}"
        )
    return spec


def _check_learners(path, learners, space):
    from training.common import ALGOS

    if not isinstance(learners, dict):
        raise ValueError(f"sweep {path}: learners must map names to {{algo, hyperparams, train}}")
    for name, learner in learners.items():
        if not isinstance(learner, dict) or learner.get("algo") not in ALGOS:
            raise ValueError(f"sweep {path}: learner {name!r} needs an algo in {ALGOS}, got {learner!r}")
        extra = set(learner) - {"algo", "hyperparams", "train"}
        if extra:
            raise ValueError(f"sweep {path}: learner {name!r}: unknown keys {sorted(extra)}")
    picked = space.setdefault("learner", {"grid": list(learners)})
    names = next(iter(picked.values())) if isinstance(picked, dict) else [picked]
    missing = set(names) - set(learners)
    if missing:
        raise ValueError(f"sweep {path}: space.learner names unknown learners {sorted(missing)}")


def param_space(spec) -> dict:
    """The trial config of every trial: the task, the train and evaluation options, the searched space."""
    space = spec["space"]
    learners = spec.get("learners")
    return {
        "env": spec["env"],
        "algo": spec.get("algo"),
        **({"learner": search_space(space["learner"]), "learners": learners} if learners else {}),
        "timesteps": spec.get("timesteps"),
        "train": dict(spec["train"]),
        "evaluation": dict(spec["evaluation"]),
        "seed": search_space(space.get("seed", 0)),
        "env_kwargs": search_space(space.get("env_kwargs") or {}),
        "hyperparams": search_space(space.get("hyperparams") or {}),
    }


def _key_values(d):
    """{k: v} -> ["k=<v as JSON>"]: train.py parses the values as YAML, of which JSON is a subset."""
    return [f"{k}={json.dumps(v)}" for k, v in d.items()]


def resolved_learner(config):
    """(algo, train options, hyperparameters) of a trial: the sweep's, with its learner's on top."""
    train, hyperparams = dict(config.get("train") or {}), dict(config.get("hyperparams") or {})
    if config.get("learner") is None:
        return config["algo"], train, hyperparams
    learner = config["learners"][config["learner"]]
    return (
        learner["algo"],
        {**train, **(learner.get("train") or {})},
        {**(learner.get("hyperparams") or {}), **hyperparams},
    )


def train_argv(config, log_folder) -> list:
    """The train.py command line of a trial config."""
    algo, train, hyperparams = resolved_learner(config)
    if train.get("warm_start"):  # a relative path is the repository's (trials run elsewhere)
        source = Path(train["warm_start"])
        train["warm_start"] = str(source if source.is_absolute() else ROOT / source)
    argv = [
        "--env",
        config["env"],
        "--algo",
        algo,
        "--seed",
        str(int(config["seed"])),
        "--log-folder",
        str(log_folder),
        "--no-progress",
    ]
    if config.get("timesteps") is not None:
        argv += ["--timesteps", str(int(config["timesteps"]))]
    for key, value in train.items():
        argv += [f"--{key.replace('_', '-')}", str(value)]
    if config.get("env_kwargs"):
        argv += ["--env-kwargs", *_key_values(config["env_kwargs"])]
    if hyperparams:
        argv += ["--hyperparams", *_key_values(hyperparams)]
    return argv


def evaluate_argv(config, run) -> list:
    """The evaluate.py command line of a trial's final evaluation (no video)."""
    ev = config.get("evaluation") or {}
    argv = [
        "--model",
        str(run),
        "--json",
        str(Path(run) / "eval.json"),
        "--no-video",
        "--episodes",
        str(int(ev.get("episodes", 100))),
    ]
    if "seed" in ev:
        argv += ["--seed", str(int(ev["seed"]))]
    if not ev.get("baselines", True):
        argv.append("--no-baselines")
    if ev.get("load_ratios"):
        argv += ["--load-ratios", *(str(float(r)) for r in ev["load_ratios"])]
    if ev.get("open_loop"):
        argv.append("--open-loop")
        if ev.get("open_loop_table"):  # a relative path is the repository's (trials run elsewhere)
            table = Path(ev["open_loop_table"])
            argv += ["--open-loop-table", str(table if table.is_absolute() else ROOT / table)]
    return argv


def run_trial(config):
    """Ray Tune trainable: train, evaluate, report the evaluation metrics with the run folder as checkpoint.

    The run folder is also reported at each of train.py's periodic checkpoints, so that a trial
    cut short (a pre-empted node, a killed sweep) continues from its last one when the sweep is
    restored (``Tuner.restore``: ``tune.get_checkpoint()`` then holds the run folder, which
    ``train.py --resume`` takes up)."""
    from ray import tune

    from training.aggregate import seed_metrics
    from training.evaluate import main as evaluate_main
    from training.train import build_parser, train

    work = Path(tempfile.mkdtemp(prefix="sweep_trial_"))
    try:
        argv = train_argv(config, work)
        args = build_parser().parse_args(argv)
        args.command = " ".join(["training/train.py", *argv])
        restored = tune.get_checkpoint()
        if restored is not None:
            run = work / "run"
            with restored.as_directory() as folder:
                shutil.copytree(folder, run)
            args.resume = str(run)

        def report_checkpoint(checkpoint):
            run_folder = checkpoint.parents[1]
            tune.report(
                {"trained_timesteps": int(checkpoint.name), "training": True},
                checkpoint=tune.Checkpoint.from_directory(str(run_folder)),
            )

        run = train(args, on_checkpoint=report_checkpoint)
        evaluate_main(evaluate_argv(config, run))
        ev = json.loads((run / "eval.json").read_text())
        cfg = load_yaml(run / "config.yml")
        metrics = {
            **seed_metrics(ev),
            "trained_timesteps": cfg["trained_timesteps"],
            "wall_time_s": cfg["wall_time_s"],
            "training": False,
        }
        tune.report(metrics, checkpoint=tune.Checkpoint.from_directory(str(run)))
    finally:
        shutil.rmtree(work, ignore_errors=True)


def _progress_callback(metric, mode, total):
    """A Ray Tune callback drawing one tqdm line: trials done (of ``total``) and the best ``metric`` so far."""
    from ray import tune
    from tqdm.auto import tqdm

    class TqdmTrials(tune.Callback):
        def __init__(self):
            self.bar = None
            self.best = None

        def on_trial_start(self, iteration, trials, trial, **info):
            if self.bar is None:
                self.bar = tqdm(total=total, desc="trials", unit="trial", dynamic_ncols=True)

        def on_trial_complete(self, iteration, trials, trial, **info):
            value = (trial.last_result or {}).get(metric)
            if value is not None and (self.best is None or (value > self.best if mode == "max" else value < self.best)):
                self.best = value
            if self.bar is not None:
                self.bar.update(1)
                self.bar.set_postfix_str(f"best {metric} {self.best:.4g}" if self.best is not None else "")

        def on_experiment_end(self, trials, **info):
            if self.bar is not None:
                self.bar.close()

    return TqdmTrials()


def _n_trials(space, num_samples):
    """Trials of a grid (the product of the grid sizes, times num_samples) or of a search (num_samples)."""
    n = 1
    stack = [space]
    while stack:
        d = stack.pop()
        for v in d.values():
            if isinstance(v, dict) and "grid_search" in v:
                n *= len(v["grid_search"])
            elif isinstance(v, dict):
                stack.append(v)
    return n * int(num_samples)


def init_ray(address=None, num_cpus=None):
    """Connect to the Ray cluster at ``address``, else start Ray here (no dashboard); True if started here."""
    import ray

    if ray.is_initialized():
        return False
    os.environ.setdefault("RAY_USAGE_STATS_ENABLED", "0")
    runtime_env = {
        "env_vars": {
            "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]).rstrip(os.pathsep),
            "MPLBACKEND": "Agg",
        }
    }
    if address:
        ray.init(address=address, runtime_env=runtime_env)
    else:
        ray.init(num_cpus=num_cpus, include_dashboard=False, runtime_env=runtime_env)
    return True


def run_sweep(spec, storage=DEFAULT_STORAGE, address=None, num_cpus=None, max_concurrent=None):
    """Run (or resume) the sweep ``spec`` (see :func:`load_spec`); returns the sweep folder, with its summary."""
    import ray
    from ray import tune

    from training.sweep_summary import write_summary

    storage = Path(storage).resolve()
    folder = storage / spec["name"]
    started = init_ray(address, num_cpus)
    try:
        space = param_space(spec)
        trainable = tune.with_resources(run_trial, {"cpu": float(spec["cpus_per_trial"])})
        total = _n_trials(space, spec["num_samples"]) if spec["search"] == "grid" else int(spec["num_samples"])
        callback = _progress_callback(spec["metric"], spec["mode"], total)
        if tune.Tuner.can_restore(str(folder)):
            print(f"resuming the sweep in {folder}")
            tuner = tune.Tuner.restore(str(folder), trainable=trainable, resume_errored=True, param_space=space)
        else:
            search_alg = None
            if spec["search"] == "optuna":
                from ray.tune.search.optuna import OptunaSearch

                search_alg = OptunaSearch(seed=int(spec.get("search_seed", 0)))
            tuner = tune.Tuner(
                trainable,
                param_space=space,
                tune_config=tune.TuneConfig(
                    metric=spec["metric"],
                    mode=spec["mode"],
                    search_alg=search_alg,
                    num_samples=int(spec["num_samples"]),
                    max_concurrent_trials=max_concurrent,
                ),
                run_config=tune.RunConfig(
                    name=spec["name"],
                    storage_path=str(storage),
                    callbacks=[callback],
                    verbose=0,
                    # the newest two: the final one holds eval.json, the periodic ones a resumable run
                    checkpoint_config=tune.CheckpointConfig(num_to_keep=2),
                ),
            )
        results = tuner.fit()
        errors = [r.error for r in results if r.error is not None]
        if errors:
            print(f"{len(errors)} trial(s) failed; first error: {errors[0]}", file=sys.stderr)
    finally:
        if started:
            ray.shutdown()
    write_summary(folder, metric=spec["metric"], mode=spec["mode"], reps=int(spec["bootstrap_reps"]))
    return folder


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("spec", help="sweep YAML (training/sweeps/*.yml)")
    p.add_argument(
        "--address", default=None, help="Ray cluster address (e.g. auto, ray://host:10001); default: start Ray here"
    )
    p.add_argument("--num-cpus", type=int, default=None, help="CPUs of the local Ray (default: all)")
    p.add_argument(
        "--storage", default=str(DEFAULT_STORAGE), help="parent of the sweep folder (shared by all nodes on a cluster)"
    )
    p.add_argument("--name", default=None, help="sweep folder name (default: the YAML's name)")
    p.add_argument("--timesteps", type=int, default=None, help="override the env steps of every trial")
    p.add_argument("--max-concurrent", type=int, default=None, help="at most this many trials at once")
    args = p.parse_args(argv)
    spec = load_spec(args.spec, name=args.name, timesteps=args.timesteps)
    folder = run_sweep(
        spec, storage=args.storage, address=args.address, num_cpus=args.num_cpus, max_concurrent=args.max_concurrent
    )
    print((folder / "summary.md").read_text())
    print(f"sweep folder: {folder}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
