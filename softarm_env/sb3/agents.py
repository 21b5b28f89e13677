"""Loading trained stable-baselines3 models and their VecNormalize statistics."""

from __future__ import annotations

import pickle
from pathlib import Path

__all__ = ["ALGOS", "load_model", "load_normalizer"]

ALGOS = ("ppo", "sac", "td3")


def load_model(zip_path, algo):
    """The SB3 model of ``algo`` ("ppo", "sac" or "td3") saved in ``zip_path``, on the CPU.

    Torch runs on one thread: the arithmetic of the evaluation that wrote ``eval.json``.
    """
    import torch
    from stable_baselines3 import PPO, SAC, TD3

    if algo not in ALGOS:
        raise ValueError(f"algo must be one of {ALGOS}, got {algo!r}")
    torch.set_num_threads(1)
    # An off-policy model trained with n-step returns saves both n_steps and the NStepReplayBuffer
    # class that n_steps made SB3 choose; loaded back as saved, SB3 takes that class for a custom
    # one and warns that n_steps is ignored. Without the class, SB3 sets up the same n-step buffer
    # from n_steps, as in training (training/train.py never passes a replay buffer class).
    custom = {"replay_buffer_class": None} if algo in ("sac", "td3") else None
    return {"ppo": PPO, "sac": SAC, "td3": TD3}[algo].load(str(zip_path), device="cpu", custom_objects=custom)


def load_normalizer(pkl_path):
    """The frozen VecNormalize of ``pkl_path`` (no statistics updates, rewards not scaled)."""
    with open(Path(pkl_path), "rb") as f:
        normalizer = pickle.load(f)  # VecNormalize pickles without its venv; normalize_obs needs none
    normalizer.training = False
    normalizer.norm_reward = False
    return normalizer
