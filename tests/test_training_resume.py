"""A training run killed with SIGKILL resumes from its last checkpoint to its budget
(training/checkpoints.py, ``train.py --resume``); a corrupt checkpoint is a clear error that leaves
the previous one in place."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

ROOT = Path(__file__).resolve().parents[1]
STEPS = 2400
EVERY = 500
# One update per 8 env steps keeps the tiny run fast; the replay buffer is still checkpointed.
TINY_SAC = [
    "learning_starts=100", "buffer_size=5000", "batch_size=32", "train_freq=8", "policy_kwargs={net_arch: [16, 16]}"
]  # fmt: skip


def _cmd(*args):
    return [sys.executable, str(ROOT / "training" / "train.py"), *args]


def _env():
    return dict(os.environ, PYTHONPATH=str(ROOT))


def _complete_checkpoints(run_root):
    from training.checkpoints import MANIFEST, checkpoint_dirs

    runs = list(run_root.glob("sac/SoftArmCatapult-v1_*"))
    return [c for c in checkpoint_dirs(runs[0]) if (c / MANIFEST).is_file()] if runs else []


def test_killed_run_resumes_to_its_budget_and_corrupt_checkpoint_is_reported(tmp_path):
    from training.checkpoints import verify

    proc = subprocess.Popen(
        _cmd(
            "--env", "SoftArmCatapult-v1", "--algo", "sac", "--seed", "1", "--timesteps", str(STEPS),
            "--log-folder", str(tmp_path), "--eval-freq", "200", "--eval-episodes", "1",
            "--checkpoint-every", str(EVERY), "--no-progress", "--hyperparams", *TINY_SAC,
        ),
        cwd=ROOT, env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
    )  # fmt: skip
    deadline = time.monotonic() + 180
    while len(_complete_checkpoints(tmp_path)) < 2:
        assert proc.poll() is None, f"the run ended before its second checkpoint: {proc.stderr.read()[-2000:]}"
        assert time.monotonic() < deadline, "no second checkpoint within 180 s"
        time.sleep(0.05)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    run = next(tmp_path.glob("sac/SoftArmCatapult-v1_*"))
    assert not (run / "model.zip").exists(), "killed before the end: no final model"
    older, newest = _complete_checkpoints(tmp_path)[-2:]
    killed_at = int(newest.name)
    assert 0 < killed_at < STEPS

    # A corrupt newest checkpoint: a clear error naming the file and the intact one before it.
    model = newest / "model.zip"
    model.write_bytes(model.read_bytes()[:-100])
    bad = subprocess.run(_cmd("--resume", str(run)), cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2
    assert "model.zip" in bad.stderr and "corrupt" in bad.stderr and str(older) in bad.stderr, bad.stderr[-2000:]
    assert newest.is_dir() and older.is_dir()
    verify(older)  # still intact

    # Deleting the corrupt one, as the message says, resumes from the one before it to the budget.
    shutil.rmtree(newest)
    good = subprocess.run(_cmd("--resume", str(run)), cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=240)
    assert good.returncode == 0, good.stderr[-3000:]

    from softarm_env.agent import load_agent
    from training.common import load_yaml

    config = load_yaml(run / "config.yml")
    assert config["trained_timesteps"] == STEPS
    assert config["resumed_from"] == [older.name]
    agent = load_agent(run)
    assert agent.model.num_timesteps == STEPS
    env = agent.make_env()
    obs, _ = env.reset(seed=0)
    assert agent(obs).shape == env.action_space.shape
    env.close()
    # The evaluations logged before the kill are kept, and the resumed ones follow them.
    log = np.load(run / "evaluations.npz")
    assert np.all(np.diff(log["timesteps"]) > 0) and log["timesteps"][0] <= int(older.name) < log["timesteps"][-1]
    assert log["wall_time_s"].shape == log["timesteps"].shape and np.all(np.diff(log["wall_time_s"]) > 0)
    # The final checkpoint of the resumed run is intact.
    verify(_complete_checkpoints(tmp_path)[-1])


def test_stored_command_line_reproduces_the_arguments():
    from training.train import _argv_of, build_parser

    parser = build_parser()
    args = parser.parse_args(
        ["--env", "SoftArmReach-v1", "--algo", "ppo", "--seed", "4", "--n-envs", "8", "--max-minutes", "20",
         "--hyperparams", "n_steps=256", "batch_size=256", "--no-progress", "--checkpoint-every", "5000"]
    )  # fmt: skip
    assert parser.parse_args(_argv_of(args)) == args


def test_resume_without_checkpoint_is_a_clear_error(tmp_path):
    from training.checkpoints import CheckpointError, latest_checkpoint

    with pytest.raises(CheckpointError, match="no checkpoint"):
        latest_checkpoint(tmp_path)
    half = tmp_path / "checkpoints" / f"{1000:010d}"
    half.mkdir(parents=True)
    (half / "model.zip").write_bytes(b"x")
    with pytest.raises(CheckpointError, match="not completed"):
        latest_checkpoint(tmp_path)
