"""Results with error bars (training/aggregate.py: IQM and 95 % bootstrap CI with rliable) and the Ray
Tune sweep (training/sweep.py, training/sweep_summary.py): synthetic data with known answers, and a
tiny two-trial local sweep."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip("rliable")

from training.aggregate import aggregate_evaluations, iqm_curve, iqm_interval, seed_metrics  # noqa: E402

REPS = 2_000


def test_iqm_is_the_interquartile_mean_not_the_mean():
    # 5 seeds: the 25 % trimmed mean drops one value at each end: mean(2, 3, 4) = 3 (the mean is 22)
    iqm, (lo, hi) = iqm_interval([1.0, 2.0, 3.0, 4.0, 100.0], reps=REPS)
    assert iqm == pytest.approx(3.0)
    assert 1.0 <= lo <= iqm <= hi <= 100.0 and lo < hi
    # 8 seeds 0..7: two dropped at each end, mean(2..5) = 3.5
    assert iqm_interval(np.arange(8.0), reps=REPS)[0] == pytest.approx(3.5)
    # identical seeds: no spread
    iqm, ci = iqm_interval([2.5] * 4, reps=REPS)
    assert iqm == pytest.approx(2.5) and ci == pytest.approx([2.5, 2.5])


def test_ci_is_the_bootstrap_interval_of_the_iqm():
    rng = np.random.default_rng(0)
    x = rng.normal(5.0, 1.0, size=40)
    iqm, (lo, hi) = iqm_interval(x, reps=REPS)
    # the CI brackets the true centre and has about the width of the IQM's sampling spread
    assert lo < 5.0 < hi
    boot = [np.mean(np.sort(rng.choice(x, x.size))[10:30]) for _ in range(REPS)]
    assert hi - lo == pytest.approx(np.percentile(boot, 97.5) - np.percentile(boot, 2.5), rel=0.25)


def test_iqm_curve_per_point():
    curves = np.array([[0.0, 1.0, 2.0], [1.0, 2.0, 3.0], [2.0, 3.0, 4.0], [3.0, 4.0, 50.0]])
    iqm, ci = iqm_curve(curves, reps=REPS)
    assert iqm == pytest.approx([1.5, 2.5, 3.5])  # 4 runs: the middle two at each point
    assert ci.shape == (2, 3) and np.all(ci[0] <= iqm) and np.all(iqm <= ci[1])


def test_learning_curve_band_of_synthetic_runs(tmp_path):
    from training.plot import eval_curves, plot_seed_bands

    runs = []
    for i, n in enumerate((4, 4, 3)):  # the third run stopped earlier: the curves end at its last point
        run = tmp_path / f"run{i}"
        run.mkdir()
        t = 1000 * np.arange(1, n + 1)
        wall = 60.0 * (i + 1) * np.arange(1, n + 1)  # run i makes 1000 steps in (i + 1) min
        results = np.stack([t / 1000 + i - 0.5, t / 1000 + i + 0.5], axis=1)
        np.savez(run / "evaluations.npz", timesteps=t, results=results, wall_time_s=wall)
        runs.append(run)
    t, curves = eval_curves(runs)
    assert t.tolist() == [1000, 2000, 3000]
    np.testing.assert_allclose(curves, [[1, 2, 3], [2, 3, 4], [3, 4, 5]])
    # against wall time: the span all runs cover (1 to 4 min), each run's return at that time
    w, by_time = eval_curves(runs, x="wall_time_s")
    assert w[0] == pytest.approx(180.0) and w[-1] == pytest.approx(240.0)
    np.testing.assert_allclose(by_time[:, -1], [4.0, 2.0 + 1.0, 4.0 / 3.0 + 2.0])
    with pytest.raises(ValueError, match="x must be"):
        eval_curves(runs, x="episodes")
    out = plot_seed_bands({"synthetic": runs}, tmp_path / "curves.png", reps=200, xs=("timesteps", "wall_time_s"))
    assert out.stat().st_size > 0


def _eval_json(path, landing, **extra):
    ev = {
        "env_id": "SoftArmCatapult-v0",
        "algo": "sac",
        "episodes": 100,
        "mean_return": landing - 0.1,
        "mean_landing_distance": landing,
        "baselines": {"elastica_scripted": {"mean_landing_distance": 4.0}},
        **extra,
    }
    path.write_text(json.dumps(ev))
    return path


def test_aggregate_evaluations_keeps_the_shipped_keys(tmp_path):
    paths = [_eval_json(tmp_path / f"s{i}.json", v) for i, v in enumerate([1.0, 2.0, 3.0, 4.0, 100.0])]
    out = aggregate_evaluations(paths, shipped=paths[2], reps=REPS)
    assert out["mean_landing_distance"] == 3.0 and out["baselines"]["elastica_scripted"]["mean_landing_distance"] == 4.0
    assert [s["mean_landing_distance"] for s in out["seeds"]] == [1.0, 2.0, 3.0, 4.0, 100.0]
    assert out["aggregate"]["mean_landing_distance"]["iqm"] == pytest.approx(3.0)
    assert out["aggregate"]["mean_return"]["iqm"] == pytest.approx(2.9)
    assert len(out["aggregate"]["mean_landing_distance"]["ci95"]) == 2
    # evaluation modes are metrics of their own
    m = seed_metrics({"success_rate": 1.0, "optimal_mode": {"success_rate": 0.5, "episodes": 100}, "episodes": 100})
    assert m == {"success_rate": 1.0, "optimal_mode.success_rate": 0.5}
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"env_id": "SoftArmReach-v0", "success_rate": 1.0}))
    with pytest.raises(ValueError, match="different envs"):
        aggregate_evaluations([paths[0], other], reps=REPS)


def test_search_space_and_trial_command_line():
    pytest.importorskip("ray")
    from training.sweep import param_space, train_argv

    spec = {
        "env": "SoftArmReach-v0",
        "algo": "sac",
        "timesteps": 300,
        "train": {"eval_freq": 100},
        "evaluation": {},
        "space": {
            "seed": {"grid": [0, 1]},
            "env_kwargs": {"target_mode": "optimal"},
            "hyperparams": {"learning_rate": {"loguniform": [1e-4, 1e-3]}, "policy_kwargs": {"net_arch": [16]}},
        },
    }
    space = param_space(spec)
    assert space["seed"] == {"grid_search": [0, 1]}
    assert type(space["hyperparams"]["learning_rate"]).__name__ == "Float"
    assert space["hyperparams"]["policy_kwargs"] == {"net_arch": [16]}
    config = {**space, "seed": 1, "hyperparams": {"learning_rate": 3e-4, "policy_kwargs": {"net_arch": [16]}}}
    from training.train import build_parser

    args = build_parser().parse_args(train_argv(config, "/tmp/x"))
    assert (args.seed, args.timesteps, args.eval_freq) == (1, 300, 100)
    from training.common import parse_key_values

    assert parse_key_values(args.env_kwargs, "e") == {"target_mode": "optimal"}
    assert parse_key_values(args.hyperparams, "h") == {"learning_rate": 3e-4, "policy_kwargs": {"net_arch": [16]}}
    from training.evaluate import build_parser as evaluate_parser
    from training.sweep import evaluate_argv

    evaluation = {"episodes": 7, "load_ratios": [1.5, 8], "open_loop": True, "open_loop_table": "/tmp/t.json"}
    ev = evaluate_parser().parse_args(evaluate_argv({"evaluation": evaluation}, "/tmp/run"))
    assert (ev.episodes, ev.load_ratios, ev.open_loop, ev.open_loop_table) == (7, [1.5, 8.0], True, "/tmp/t.json")
    assert ev.json == "/tmp/run/eval.json" and ev.no_video


TINY_SWEEP = {
    "name": "tiny",
    "env": "SoftArmCatapult-v0",
    "algo": "ppo",
    "timesteps": 256,
    "search": "grid",
    "metric": "mean_landing_distance",
    "mode": "max",
    "train": {"eval_freq": 128, "eval_episodes": 1},
    "evaluation": {"episodes": 2, "baselines": False},
    "bootstrap_reps": 500,
    "space": {
        "seed": {"grid": [0, 1]},
        "env_kwargs": {"max_episode_steps": 50},  # gym.make's time limit: short evaluation episodes
        "hyperparams": {"n_steps": 64, "batch_size": 32, "n_epochs": 1, "policy_kwargs": {"net_arch": [16, 16]}},
    },
}


def test_tiny_local_sweep_and_its_summary(tmp_path):
    """Two trials (seeds 0 and 1) of 256 PPO steps on a local 2-CPU Ray; then the same sweep again,
    which restores the finished one (Tuner.restore) instead of training anew."""
    ray = pytest.importorskip("ray")
    pytest.importorskip("stable_baselines3")
    from training.sweep import init_ray, load_spec, run_sweep

    spec_path = tmp_path / "tiny.yml"
    spec_path.write_text(yaml.safe_dump(TINY_SWEEP))
    spec = load_spec(spec_path)
    assert init_ray(num_cpus=2)  # one Ray for both runs (run_sweep leaves a running Ray alone)
    try:
        folder = run_sweep(spec, storage=tmp_path / "sweeps")
        models = sorted(p.stat().st_mtime_ns for p in folder.glob("*/checkpoint_*/model.zip"))
        (folder / "summary.json").unlink()
        assert run_sweep(spec, storage=tmp_path / "sweeps") == folder
    finally:
        ray.shutdown()
    assert len(models) == 2
    assert sorted(p.stat().st_mtime_ns for p in folder.glob("*/checkpoint_*/model.zip")) == models
    assert folder == (tmp_path / "sweeps" / "tiny").resolve()
    summary = json.loads((folder / "summary.json").read_text())
    assert len(summary["groups"]) == 1
    group = summary["groups"][0]
    assert group["seeds"] == [0, 1] and group["label"] == "SoftArmCatapult-v0 ppo"
    assert summary["best"] == group["label"]
    per_seed = []
    for run in map(Path, group["runs"]):
        for name in ("model.zip", "config.yml", "evaluations.npz", "eval.json"):
            assert (run / name).is_file(), name
        ev = json.loads((run / "eval.json").read_text())
        assert ev["episodes"] == 2 and ev["env_kwargs"]["max_episode_steps"] == 50
        per_seed.append(ev["mean_landing_distance"])
        assert yaml.safe_load((run / "config.yml").read_text())["timesteps"] == 256
    agg = group["aggregate"]["mean_landing_distance"]
    assert agg["iqm"] == pytest.approx(np.mean(per_seed))  # 2 seeds: nothing is trimmed
    assert min(per_seed) - 1e-9 <= agg["ci95"][0] <= agg["ci95"][1] <= max(per_seed) + 1e-9
    grouped = json.loads((folder / "groups" / "0" / "eval.json").read_text())
    assert grouped["env_id"] == "SoftArmCatapult-v0" and len(grouped["seeds"]) == 2
    assert "| SoftArmCatapult-v0 ppo | mean_landing_distance |" in (folder / "summary.md").read_text()
    assert (folder / "curves.png").stat().st_size > 0


def test_learner_study_spec_resolves_each_learner(tmp_path):
    pytest.importorskip("ray")
    from training.common import parse_key_values
    from training.sweep import ROOT, load_spec, param_space, train_argv
    from training.train import build_parser

    spec = {
        "env": "SoftArmCatapult-v1",
        "metric": "mean_landing_distance",
        "mode": "max",
        "train": {"max_minutes": 10, "eval_freq": 20000},
        "learners": {
            "sac_every_8": {"algo": "sac", "hyperparams": {"train_freq": 8}},
            "ppo_8_envs": {"algo": "ppo", "train": {"n_envs": 8, "vec_env": "dummy"}, "hyperparams": {"n_steps": 256}},
            "sac_warm": {"algo": "sac", "train": {"warm_start": "training/models/SoftArmCatapult-v0"}},
        },
        "space": {"seed": {"grid": [0, 1]}, "hyperparams": {"gamma": 0.99}},
    }
    path = tmp_path / "study.yml"
    path.write_text(yaml.safe_dump(spec))
    loaded = load_spec(path)
    space = param_space(loaded)
    assert sorted(space["learner"]["grid_search"]) == ["ppo_8_envs", "sac_every_8", "sac_warm"]  # all, by default
    base = {**space, "seed": 0}
    ppo = build_parser().parse_args(train_argv({**base, "learner": "ppo_8_envs"}, "/tmp/x"))
    assert (ppo.algo, ppo.n_envs, ppo.vec_env, ppo.max_minutes, ppo.eval_freq) == ("ppo", 8, "dummy", 10.0, 20000)
    assert parse_key_values(ppo.hyperparams, "h") == {"n_steps": 256, "gamma": 0.99}  # the space's on top
    sac = build_parser().parse_args(train_argv({**base, "learner": "sac_every_8"}, "/tmp/x"))
    assert (sac.algo, sac.n_envs) == ("sac", None)
    assert parse_key_values(sac.hyperparams, "h") == {"train_freq": 8, "gamma": 0.99}
    warm = build_parser().parse_args(train_argv({**base, "learner": "sac_warm"}, "/tmp/x"))
    assert warm.warm_start == str(ROOT / "training/models/SoftArmCatapult-v0")
    for bad, match in (
        ({"learners": {"x": {"algo": "dqn"}}}, "needs an algo"),
        ({"learners": {"x": {"algo": "sac", "lr": 1}}}, "unknown keys"),
        ({"space": {"learner": {"grid": ["nope"]}}}, "unknown learners"),
    ):
        path.write_text(yaml.safe_dump({**spec, **bad}))
        with pytest.raises(ValueError, match=match):
            load_spec(path)


@pytest.mark.slow
def test_killed_sweep_restores_its_unfinished_trial_from_the_last_checkpoint(tmp_path):
    """A sweep killed (SIGKILL, driver and Ray) after its trial's first periodic checkpoint: running
    the same command again continues that trial from the checkpoint to its budget."""
    import os
    import signal
    import subprocess
    import sys
    import time

    pytest.importorskip("ray")
    root = Path(__file__).resolve().parents[1]
    spec = {
        **TINY_SWEEP,
        "name": "killed",
        "algo": "sac",
        "timesteps": 3000,
        "train": {"eval_freq": 500, "eval_episodes": 1, "checkpoint_every": 500},
        "space": {
            "seed": 0,
            "env_kwargs": {"max_episode_steps": 50},
            "hyperparams": {"learning_starts": 100, "train_freq": 8, "policy_kwargs": {"net_arch": [16, 16]}},
        },
    }
    spec_path = tmp_path / "killed.yml"
    spec_path.write_text(yaml.safe_dump(spec))
    cmd = [
        sys.executable,
        str(root / "training" / "sweep.py"),
        str(spec_path),
        "--storage",
        str(tmp_path),
        "--num-cpus",
        "1",
    ]
    env = dict(os.environ, PYTHONPATH=str(root))
    proc = subprocess.Popen(
        cmd, cwd=root, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.monotonic() + 300
    while not list(tmp_path.glob("killed/*/checkpoint_*/checkpoints/*/manifest.json")):
        assert proc.poll() is None and time.monotonic() < deadline, "no trial checkpoint"
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    ray_cli = Path(sys.executable).parent / "ray"
    subprocess.run([str(ray_cli), "stop", "--force"], capture_output=True)  # whatever Ray left running
    assert not list(tmp_path.glob("killed/*/checkpoint_*/eval.json"))
    again = subprocess.run(cmd, cwd=root, env=env, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr[-3000:]
    (final,) = [c for c in tmp_path.glob("killed/*/checkpoint_*") if (c / "eval.json").is_file()]
    config = yaml.safe_load((final / "config.yml").read_text())
    assert config["trained_timesteps"] == 3000 and config["resumed_from"], config
