"""Periodic training checkpoints that survive being killed, and the resume that reads them.

A checkpoint is a folder ``<run>/checkpoints/<env steps, 10 digits>/`` holding

* ``model.zip``         the algorithm (``model.save``: networks, optimisers, step count);
* ``replay_buffer.pkl`` the replay buffer of an off-policy learner;
* ``vecnormalize.pkl``  the VecNormalize statistics, when the run normalises;
* ``state.pkl``         the env steps, the wall time trained so far, the RNG states (Python,
  NumPy, torch, every training env's ``np_random``) and the EvalCallback's log;
* ``manifest.json``     the SHA-256 and size of each file above, written last.

Every file is written under a temporary name and renamed (``os.replace``), and the folder is
assembled under a temporary name and renamed once complete, so a kill at any moment leaves either
a whole checkpoint or none. A checkpoint counts only when its manifest matches its files; the
previous one is deleted only after the next is complete, so one intact checkpoint always
remains.

Checkpoints are taken at the start of a rollout (after the previous update), so a resumed
run neither repeats nor skips an update; the episodes under way at the kill are lost, and the
resumed envs start new ones.
"""

from __future__ import annotations

import hashlib
import json
import os
import pickle
import random
import shutil
from pathlib import Path

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback

CHECKPOINTS = "checkpoints"
MANIFEST = "manifest.json"
STATE = "state.pkl"


class CheckpointError(RuntimeError):
    """A checkpoint that is missing, incomplete or does not match its manifest."""


def _sha256(path: Path) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _atomic_save(path: Path, save) -> None:
    """``save(tmp)`` then rename: the SB3 savers write the file under the name they are given."""
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp{path.suffix}")
    save(tmp)
    os.replace(tmp, path)


def checkpoint_dirs(run: Path) -> list[Path]:
    """The run's complete-looking checkpoint folders, oldest first (temporary folders excluded)."""
    root = Path(run) / CHECKPOINTS
    return sorted(p for p in root.glob("[0-9]" * 10) if p.is_dir()) if root.is_dir() else []


def verify(folder: Path) -> dict:
    """The manifest of ``folder``; CheckpointError naming the file when anything does not match."""
    manifest_path = folder / MANIFEST
    if not manifest_path.is_file():
        raise CheckpointError(f"checkpoint {folder} has no {MANIFEST}: it was not completed")
    try:
        manifest = json.loads(manifest_path.read_text())
    except json.JSONDecodeError as e:
        raise CheckpointError(f"checkpoint {folder}: {MANIFEST} is not valid JSON ({e})") from None
    for name, entry in manifest["files"].items():
        path = folder / name
        if not path.is_file():
            raise CheckpointError(f"checkpoint {folder}: {name} is missing")
        if path.stat().st_size != entry["size"] or _sha256(path) != entry["sha256"]:
            raise CheckpointError(
                f"checkpoint {folder}: {name} does not match its manifest (size or SHA-256): the file is corrupt"
            )
    return manifest


def latest_checkpoint(run: Path) -> Path:
    """The newest checkpoint of ``run``, verified. A corrupt newest one is an error, never skipped
    silently: the message names the intact one before it, which the user may resume from by
    deleting the corrupt folder."""
    folders = checkpoint_dirs(run)
    if not folders:
        raise CheckpointError(f"run {run} has no checkpoint under {CHECKPOINTS}/ to resume from")
    newest = folders[-1]
    try:
        verify(newest)
    except CheckpointError as e:
        intact = []
        for older in reversed(folders[:-1]):
            try:
                verify(older)
                intact.append(older)
                break
            except CheckpointError:
                continue
        hint = (
            f"; the previous checkpoint {intact[0]} is intact: delete {newest} to resume from it"
            if intact
            else "; no intact checkpoint remains"
        )
        raise CheckpointError(f"{e}{hint}") from None
    return newest


def rng_state(vec_env) -> dict:
    import torch

    return {
        "python": random.getstate(),
        "numpy": np.random.get_state(),
        "torch": torch.get_rng_state(),
        "envs": vec_env.get_attr("np_random"),
    }


def set_rng_state(state: dict, vec_env) -> None:
    import torch

    random.setstate(state["python"])
    np.random.set_state(state["numpy"])
    torch.set_rng_state(state["torch"])
    for i, generator in enumerate(state["envs"]):
        vec_env.set_attr("np_random", generator, indices=[i])


def write_checkpoint(run: Path, model, eval_log: dict, wall_time_s: float, keep: int = 2) -> Path:
    """Write the checkpoint of ``model`` at its current step count; keep the newest ``keep``."""
    root = Path(run) / CHECKPOINTS
    root.mkdir(parents=True, exist_ok=True)
    final = root / f"{model.num_timesteps:010d}"
    tmp = root / f".tmp-{model.num_timesteps:010d}-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    _atomic_save(tmp / "model.zip", model.save)
    if hasattr(model, "replay_buffer") and model.replay_buffer is not None:
        _atomic_save(tmp / "replay_buffer.pkl", model.save_replay_buffer)
    vec_normalize = model.get_vec_normalize_env()
    if vec_normalize is not None:
        _atomic_save(tmp / "vecnormalize.pkl", lambda p: vec_normalize.save(str(p)))
    state = {
        "num_timesteps": int(model.num_timesteps),
        "wall_time_s": float(wall_time_s),
        "rng": rng_state(model.get_env()),
        "eval_log": eval_log,
    }
    atomic_write_bytes(tmp / STATE, pickle.dumps(state))
    files = {p.name: {"sha256": _sha256(p), "size": p.stat().st_size} for p in sorted(tmp.iterdir())}
    atomic_write_bytes(tmp / MANIFEST, json.dumps({"num_timesteps": state["num_timesteps"], "files": files}).encode())
    if final.exists():  # the same step count again (a resumed run's first rollout): replace it
        shutil.rmtree(final)
    os.replace(tmp, final)
    for old in checkpoint_dirs(run)[:-keep]:
        shutil.rmtree(old, ignore_errors=True)
    return final


def read_state(folder: Path) -> dict:
    with open(folder / STATE, "rb") as f:
        return pickle.load(f)


class PeriodicCheckpoint(BaseCallback):
    """Checkpoint every ``every`` env steps, at the start of a rollout (see the module doc).

    ``eval_callback`` (an EvalCallback) has its log stored with the checkpoint, so that the resumed
    run continues its evaluations.npz; ``clock`` (a ``training.callbacks.RunClock``) gives the
    run's wall time, earlier processes of a resumed run included; ``on_checkpoint(folder)`` is
    called after each checkpoint (Ray Tune's report).
    """

    def __init__(self, run: Path, every: int, clock, eval_callback=None, on_checkpoint=None):
        super().__init__()
        if int(every) < 1:
            raise ValueError(f"checkpoint every must be >= 1 env step, got {every!r}")
        self.run, self.every, self.clock = Path(run), int(every), clock
        self.eval_callback = eval_callback
        self.on_checkpoint = on_checkpoint
        self._last = None

    def _on_training_start(self) -> None:
        self._last = self.num_timesteps

    def _on_rollout_start(self) -> None:
        if self.num_timesteps - self._last >= self.every:
            self._last = self.num_timesteps
            folder = write_checkpoint(self.run, self.model, eval_log(self.eval_callback), self.clock.elapsed())
            if self.on_checkpoint is not None:
                self.on_checkpoint(folder)

    def _on_step(self) -> bool:
        return True


_EVAL_FIELDS = ("evaluations_results", "evaluations_timesteps", "evaluations_length", "evaluations_successes")


def eval_log(callback) -> dict:
    """What an EvalCallback needs to go on: its logged evaluations and best mean reward."""
    if callback is None:
        return {}
    out = {k: list(getattr(callback, k, [])) for k in _EVAL_FIELDS}
    out["best_mean_reward"] = float(callback.best_mean_reward)
    out["wall_times"] = list(getattr(callback, "wall_times", []))
    return out


def restore_eval_log(callback, log: dict) -> None:
    for k in _EVAL_FIELDS:
        if k in log:
            setattr(callback, k, list(log[k]))
    if "best_mean_reward" in log:
        callback.best_mean_reward = log["best_mean_reward"]
    if "wall_times" in log and hasattr(callback, "wall_times"):
        callback.wall_times = list(log["wall_times"])
