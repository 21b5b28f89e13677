"""Tiny training runs through the CLI (training/train.py) in a subprocess, for each algorithm and env.

The default run trains each algorithm once and each env once (PPO on Catapult, SAC on Reach, TD3
on Sleeve: a few hundred steps, 16-unit nets, tiny buffers); the other six combinations are
marked slow. Each run must leave a complete run folder whose model loads and acts.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[1]
TINY = {
    # n_steps x n_envs = 128 env steps per PPO update, one epoch.
    "ppo": ["n_steps=64", "batch_size=32", "n_epochs=1", "policy_kwargs={net_arch: [16, 16]}"],
    "sac": ["learning_starts=100", "buffer_size=1000", "batch_size=32", "policy_kwargs={net_arch: [16, 16]}"],
    "td3": ["learning_starts=100", "buffer_size=1000", "batch_size=32", "policy_kwargs={net_arch: [16, 16]}"],
}
STEPS = 300
DEFAULT_COMBOS = [("ppo", "SoftArmCatapult-v0"), ("sac", "SoftArmReach-v0"), ("td3", "SoftArmSleeve-v0")]
ALL_COMBOS = [
    (a, e) for a in ("ppo", "sac", "td3") for e in ("SoftArmCatapult-v0", "SoftArmReach-v0", "SoftArmSleeve-v0")
]


def _train(tmp_path, algo, env_id, n_envs=1):
    cmd = [
        sys.executable,
        str(ROOT / "training" / "train.py"),
        "--env",
        env_id,
        "--algo",
        algo,
        "--timesteps",
        str(STEPS),
        "--seed",
        "3",
        "--n-envs",
        str(n_envs),
        "--log-folder",
        str(tmp_path),
        "--eval-freq",
        "300",
        "--eval-episodes",
        "1",
        "--no-progress",
        "--hyperparams",
        *TINY[algo],
    ]
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-3000:]
    runs = sorted((tmp_path / algo).glob(f"{env_id}_*"))
    assert len(runs) == 1
    return runs[0]


def _check_run(run, algo, env_id):
    from softarm_env.agent import load_agent

    for name in ("config.yml", "model.zip", "vecnormalize.pkl", "evaluations.npz", "progress.csv"):
        assert (run / name).is_file(), name
    assert list((run / "monitor").glob("*.monitor.csv"))
    ev = np.load(run / "evaluations.npz")
    assert ev["timesteps"].size >= 1 and ev["timesteps"][0] >= 150
    agent = load_agent(run)
    assert (agent.env_id, agent.algo) == (env_id, algo)
    assert agent.model.num_timesteps >= STEPS
    env = agent.make_env()
    obs, _ = env.reset(seed=0)
    for _ in range(3):
        action = agent(obs)
        assert action.shape == env.action_space.shape
        assert np.all(np.abs(action) <= 1.0 + 1e-6)
        obs, *_ = env.step(action)
    env.close()


@pytest.mark.parametrize("algo,env_id", DEFAULT_COMBOS)
def test_tiny_training_run_gives_loadable_model(tmp_path, algo, env_id):
    run = _train(tmp_path, algo, env_id)
    _check_run(run, algo, env_id)


@pytest.mark.slow
@pytest.mark.parametrize("algo,env_id", [c for c in ALL_COMBOS if c not in DEFAULT_COMBOS])
def test_tiny_training_run_other_combinations(tmp_path, algo, env_id):
    run = _train(tmp_path, algo, env_id)
    _check_run(run, algo, env_id)


@pytest.mark.slow
def test_tiny_training_with_subproc_envs(tmp_path):
    run = _train(tmp_path, "ppo", "SoftArmCatapult-v0", n_envs=2)
    _check_run(run, "ppo", "SoftArmCatapult-v0")
    assert "vec_env: BatchedSubprocVecEnv" in (run / "config.yml").read_text()


def test_cli_rejects_unknown_env_and_bad_override(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    base = [
        sys.executable,
        str(ROOT / "training" / "train.py"),
        "--algo",
        "ppo",
        "--log-folder",
        str(tmp_path),
        "--timesteps",
        "10",
    ]
    proc = subprocess.run(
        base + ["--env", "NoSuchEnv-v0"], cwd=ROOT, env=env, capture_output=True, text=True, timeout=120
    )
    assert proc.returncode != 0 and "NoSuchEnv-v0" in proc.stderr
    proc = subprocess.run(
        base + ["--env", "SoftArmCatapult-v0", "--hyperparams", "n_steps"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode != 0 and "key=value" in proc.stderr


def test_evaluate_env_kwargs_override_reaches_agent_and_baselines(tmp_path):
    """--env-kwargs load_ratio_range=[4,4]: the agent and the scripted throw both run at P/Pcr = 4
    on the same episodes (the baseline's metrics are those of the same episodes run directly)."""
    import json

    import gymnasium as gym

    from softarm_env.agent import MODELS_DIR
    from softarm_env.baselines import ElasticaCatapultPolicy, evaluate
    from training.evaluate import main as evaluate_main

    model = MODELS_DIR / "SoftArmCatapult-v0"
    if not (model / "model.zip").is_file():
        pytest.skip("no shipped Catapult agent")
    out = tmp_path / "eval.json"
    assert (
        evaluate_main(
            [
                "--model",
                str(model),
                "--episodes",
                "2",
                "--no-video",
                "--json",
                str(out),
                "--env-kwargs",
                "load_ratio_range=[4,4]",
            ]
        )
        == 0
    )
    ev = json.loads(out.read_text())
    assert ev["env_kwargs"]["load_ratio_range"] == [4, 4] and ev["env_kwargs_override"] == {"load_ratio_range": [4, 4]}
    for key in ("env_id", "episodes", "mean_landing_distance", "baselines", "check"):
        assert key in ev
    assert set(ev["baselines"]) == {"elastica_scripted", "rigid_arm"}
    env = gym.make("SoftArmCatapult-v0", **ev["env_kwargs"])
    direct = evaluate(env, ElasticaCatapultPolicy(env), episodes=2, seed=ev["seed"])
    env.reset(seed=0)
    assert env.unwrapped.load_ratio == 4.0
    env.close()
    assert ev["baselines"]["elastica_scripted"]["mean_landing_distance"] == pytest.approx(
        direct["mean_landing_distance"], abs=1e-12
    )
    default = gym.make("SoftArmCatapult-v0")
    at3 = evaluate(default, ElasticaCatapultPolicy(default), episodes=2, seed=ev["seed"])
    default.close()
    assert at3["mean_landing_distance"] != pytest.approx(direct["mean_landing_distance"])


def test_results_table_shows_the_iqm_across_seeds(tmp_path):
    import json

    from training.results_table import table

    folder = tmp_path / "SoftArmCatapult-v0"
    folder.mkdir()
    ev = {
        "env_id": "SoftArmCatapult-v0",
        "algo": "sac",
        "episodes": 100,
        "mean_landing_distance": 4.5,
        "baselines": {"rigid_arm": {"mean_landing_distance": 1.26}},
        "seeds": [{"mean_landing_distance": x} for x in (4.0, 4.5, 5.0)],
        "aggregate": {"mean_landing_distance": {"iqm": 4.5, "ci95": [4.0, 5.0]}},
    }
    (folder / "eval.json").write_text(json.dumps(ev))
    lines = table(tmp_path).splitlines()
    agent = next(line for line in lines if "sac agent" in line)
    assert "| 4.50 (IQM 4.50, 95 % CI [4.00, 5.00], 3 seeds) | 100 |" in agent
    rigid = next(line for line in lines if "| rigid_arm |" in line)
    assert "IQM" not in rigid and "| 1.26 | analytic |" in rigid


def test_open_loop_baseline_on_the_evaluation_episodes():
    """The open-loop baseline of evaluate.py: searched on its own seeds, thrown on the evaluation episodes."""
    import dataclasses

    import gymnasium as gym

    from softarm_env.agent import MODELS_DIR, load_agent
    from softarm_env.baselines import open_loop_throw
    from training.evaluate import open_loop_metrics

    model = MODELS_DIR / "SoftArmCatapult-v0"
    if not (model / "model.zip").is_file():
        pytest.skip("no shipped Catapult agent")
    agent = load_agent(model)
    agent = dataclasses.replace(agent, env_kwargs={**agent.env_kwargs, "load_ratio_range": [4, 4]})
    grid = dict(speeds=(1.0,), release_steps=(130, 140), refine=0)
    m = open_loop_metrics(agent, episodes=2, seed=1_000_000, search_seeds=[0], **grid)
    assert m["episodes"] == 2 and m["speed"] == 1.0 and m["release_step"] in (130, 140) and m["search_seeds"] == [0]
    env = gym.make("SoftArmCatapult-v0", **agent.env_kwargs)
    direct = [open_loop_throw(env, 1.0, m["release_step"], 1_000_000 + k) for k in range(2)]
    search = open_loop_throw(env, 1.0, m["release_step"], 0)
    env.close()
    assert m["mean_landing_distance"] == pytest.approx(np.mean(direct), abs=1e-12)
    assert m["search_mean_landing_distance"] == pytest.approx(search, abs=1e-12)
    mixed = dataclasses.replace(agent, env_kwargs={**agent.env_kwargs, "load_ratio_range": [3, 4]})
    assert open_loop_metrics(mixed, episodes=1, seed=0, **grid) is None


def test_evaluate_per_load_with_a_reused_open_loop_table(tmp_path, monkeypatch):
    """--load-ratios: the agent and every baseline at each fixed load on the same episodes; the
    open-loop searches are kept in --open-loop-table and reused by a second evaluation."""
    import functools
    import json

    import softarm_env.baselines as baselines
    from softarm_env.agent import MODELS_DIR
    from training.aggregate import seed_metrics
    from training.evaluate import main as evaluate_main

    model = MODELS_DIR / "SoftArmCatapult-v0"
    if not (model / "model.zip").is_file():
        pytest.skip("no shipped Catapult agent")
    small = functools.partial(baselines.best_open_loop_throw, speeds=(1.0,), release_steps=(120, 140), refine=0)
    monkeypatch.setattr(baselines, "best_open_loop_throw", small)
    table = tmp_path / "open_loop.json"
    args = ["--model", str(model), "--episodes", "1", "--no-video", "--open-loop", "--open-loop-table", str(table)]
    args += ["--load-ratios", "2", "5"]
    assert evaluate_main([*args, "--json", str(tmp_path / "a.json")]) == 0
    first = json.loads((tmp_path / "a.json").read_text())
    assert set(first["per_load"]) == {"2", "5"}
    loads = sorted(json.loads(key)[1] for key in json.loads(table.read_text()))
    assert loads == [2.0, 3.0, 5.0]  # and the agent's own load (-v0: P/Pcr = 3) for the top level

    def no_search(*a, **k):
        raise AssertionError("the stored search was not reused")

    monkeypatch.setattr(baselines, "best_open_loop_throw", no_search)
    assert evaluate_main([*args, "--json", str(tmp_path / "b.json")]) == 0
    second = json.loads((tmp_path / "b.json").read_text())
    for r in ("2", "5"):
        a, b = first["per_load"][r], second["per_load"][r]
        assert a == b  # deterministic policy, same episodes, the stored throw
        assert set(a["baselines"]) == {"elastica_scripted", "rigid_arm", "open_loop"}
        assert a["baselines"]["open_loop"]["release_step"] in (120, 140)
    heavy, light = first["per_load"]["5"], first["per_load"]["2"]
    assert heavy["baselines"]["elastica_scripted"] != light["baselines"]["elastica_scripted"]  # the load changed
    m = seed_metrics(first)
    ol = heavy["baselines"]["open_loop"]["mean_landing_distance"]
    assert m["per_load.5.fraction_of_open_loop"] == pytest.approx(heavy["mean_landing_distance"] / ol)
    assert "per_load.2.mean_landing_distance" in m and "per_load.2.fraction_of_elastica_scripted" in m


def test_per_load_table_shows_every_load_with_the_iqm_and_the_baselines(tmp_path):
    import json

    from training.results_table import per_load_table

    folder = tmp_path / "SoftArmCatapult-v1"
    folder.mkdir()
    block = {
        "mean_landing_distance": 5.0,
        "baselines": {
            "elastica_scripted": {"mean_landing_distance": 4.0},
            "open_loop": {"mean_landing_distance": 5.5},
            "rigid_arm": {"mean_landing_distance": 1.26},
        },
    }
    ev = {
        "per_load": {"1.5": block, "8": {**block, "mean_landing_distance": 6.0}},
        "seeds": [{}, {}, {}],
        "aggregate": {
            "per_load.1.5.mean_landing_distance": {"iqm": 4.9, "ci95": [4.5, 5.1]},
            "per_load.1.5.fraction_of_open_loop": {"iqm": 0.9, "ci95": [0.8, 0.95]},
        },
    }
    (folder / "eval.json").write_text(json.dumps(ev))
    lines = per_load_table(models=tmp_path).splitlines()
    assert "3 seeds" in lines[0] and len(lines) == 4
    assert lines[2] == "| 1.5 | 5.00 | 4.90 [4.50, 5.10] | 4.00 | 5.50 | 0.90 [0.80, 0.95] | 1.26 |"
    assert lines[3].startswith("| 8 | 6.00 | - | 4.00 | 5.50 | - |")
    assert per_load_table("SoftArmCatapult-v1", models=tmp_path / "none") == ""


def test_ship_seeds_ships_the_median_with_every_seed_and_the_aggregate(tmp_path):
    """Three 'seeds' (copies of the shipped Catapult agent with different validation logs): the
    median by validation score is shipped, every seed is evaluated on the same episodes, and the
    baselines, computed once, are shared."""
    import json
    import shutil

    import yaml

    from softarm_env.agent import MODELS_DIR
    from training.ship_seeds import main as ship_main

    model = MODELS_DIR / "SoftArmCatapult-v0"
    if not (model / "model.zip").is_file():
        pytest.skip("no shipped Catapult agent")
    runs = []
    for seed, score in ((0, 3.0), (1, 5.0), (2, 4.0)):  # seed 2 is the median
        run = tmp_path / f"run{seed}"
        shutil.copytree(model, run, ignore=shutil.ignore_patterns("eval*"))
        cfg = yaml.safe_load((run / "config.yml").read_text())
        (run / "config.yml").write_text(yaml.safe_dump({**cfg, "seed": seed}))
        np.savez(run / "evaluations.npz", timesteps=[1, 2], results=[[score - 1.0], [score]], ep_lengths=[[1], [1]])
        runs.append(str(run))
    out = tmp_path / "shipped"
    assert ship_main([*runs, "--out", str(out), "--episodes", "1"]) == 0
    ev = json.loads((out / "eval.json").read_text())
    assert ev["selection"]["shipped"] == "seed2" and (out / "eval.mp4").is_file()
    assert [s["source"].rsplit("/", 1)[-1] for s in ev["seeds"]] == ["seed0.json", "seed1.json", "seed2.json"]
    assert ev["aggregate"]["mean_landing_distance"]["ci95"][0] <= ev["aggregate"]["mean_landing_distance"]["iqm"]
    others = [json.loads((out / "seeds" / f"seed{k}.json").read_text()) for k in (0, 1)]
    for other in others:
        assert other["baselines"] == ev["baselines"] and other["baselines_from"].startswith("seed2.json")
        assert other["mean_landing_distance"] == ev["mean_landing_distance"]  # the same agent here
