"""Pieces of the demo: the simulated rod energy against the elastica, finding and loading the shipped agents."""

from __future__ import annotations

import math

import numpy as np
import pytest

import softarm_env  # noqa: F401
from softarm_env.envs import ENV_IDS
from softarm_env.figures.snap_energy import _snap_from_energy, simulated_potential_energy


def test_simulated_potential_energy_follows_the_elastica_branch_while_turning_slowly():
    """Quasi-static rotation (position servo, settled): V of the MuJoCo rod vs total_energy of the elastica."""
    from softarm_env.elastica.clamp import stable_tip_angle, total_energy
    from softarm_env.experiments.clamp import (
        make_clamp_arm,
        static_equilibrium,  # noqa: F401  (the same model family)
    )

    r = 3.0
    arm = make_clamp_arm(r)
    p = arm.params
    arm.reset(alpha=0.0)
    errs = []
    for alpha in (0.5 * math.pi, 1.0 * math.pi, 1.25 * math.pi):
        # Ramp slowly to alpha and settle (critical tip damping of make_clamp_arm).
        a0 = arm.clamp_angle()
        n = int(4.0 / arm.timestep)
        for i in range(n):
            arm.set_clamp_target(a0 + (alpha - a0) * min(1.0, (i + 1) / (0.5 * n)))
            arm.step()
        v_sim = simulated_potential_energy(arm, p.load, arm.clamp_angle())
        v_ela = float(total_energy(r, stable_tip_angle(r, alpha)))
        errs.append(abs(v_sim - v_ela))
    scale = r * math.pi**2 / 4  # omega_l^2 = P l^2 / B, the energy scale of the load term
    # 12 elements: the static tip error is ~1-2 % l, so V agrees to a few % of the load scale.
    assert max(errs) < 0.05 * scale, errs


def test_snap_from_energy_on_a_synthetic_trace():
    alpha = np.linspace(0.0, 2.0 * math.pi, 101)
    v = np.concatenate([np.linspace(0.0, 10.0, 60), np.linspace(10.0, -4.0, 20)[1:], np.linspace(-4.0, -1.0, 22)])
    released = np.zeros(101, dtype=bool)
    out = _snap_from_energy(alpha, v, released)
    assert out["snap_index"] == 59
    assert out["snap_angle_sim"] == pytest.approx(alpha[59])
    assert out["energy_release_sim"] == pytest.approx(14.0)
    none = _snap_from_energy(alpha, v, np.ones(101, dtype=bool))
    assert none["snap_angle_sim"] is None


def _fake_agent(folder, env_id="SoftArmSleeve-v1"):
    (folder / env_id).mkdir(parents=True)
    (folder / env_id / "model.zip").write_bytes(b"")
    return folder


def test_agents_dir_given_explicitly_must_hold_agents(tmp_path):
    from softarm_env.demo import find_agents_dir

    assert find_agents_dir(_fake_agent(tmp_path / "mine")) == tmp_path / "mine"
    with pytest.raises(FileNotFoundError, match="--agents"):
        find_agents_dir(tmp_path)


def test_agents_found_in_the_current_checkout_when_the_package_is_installed_elsewhere(tmp_path, monkeypatch):
    """A non-editable install: the package's own parent holds no training/models."""
    from softarm_env import demo

    monkeypatch.setattr(demo, "MODELS_DIR", tmp_path / "site-packages" / "training" / "models")
    monkeypatch.setattr(demo, "PACKAGED_AGENTS_DIR", tmp_path / "site-packages" / "softarm_env" / "agents")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FileNotFoundError, match="--agents DIR"):
        demo.find_agents_dir()
    _fake_agent(tmp_path / "site-packages" / "softarm_env" / "agents")
    assert demo.find_agents_dir() == demo.PACKAGED_AGENTS_DIR
    _fake_agent(tmp_path / "training" / "models")
    assert demo.find_agents_dir() == tmp_path / "training" / "models"  # the checkout comes before the package


def test_demo_without_agents_names_the_option(tmp_path, capsys):
    from softarm_env.cli import main

    assert main(["demo", "--agents", str(tmp_path), "--out", str(tmp_path / "out")]) == 1
    assert "--agents" in capsys.readouterr().out
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("env_id", ENV_IDS)
def test_shipped_agents_load_without_warnings(env_id):
    """SB3 warns on loading an n-step SAC model as saved ("n_steps is ignored"); load_agent must not."""
    import warnings

    pytest.importorskip("stable_baselines3")
    from softarm_env.agent import MODELS_DIR, load_agent

    if not (MODELS_DIR / env_id / "model.zip").is_file():
        pytest.skip(f"no shipped agent for {env_id}")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        agent = load_agent(MODELS_DIR / env_id)
    if agent.algo in ("sac", "td3"):  # the n-step buffer is set up as in training
        want = "NStepReplayBuffer" if agent.model.n_steps > 1 else "ReplayBuffer"
        assert type(agent.model.replay_buffer).__name__ == want


def test_reach_v1_agents_are_scored_on_both_target_kinds():
    """SoftArmReach-v1 registers target_mode="mixed": an agent trained on it without env kwargs is
    scored on workspace and on optimal-mode targets, as one trained on -v0 with "mixed"."""
    from softarm_env.agent import Agent
    from softarm_env.evaluation import evaluation_modes

    modes = evaluation_modes(Agent("SoftArmReach-v1", "sac", {"shaping_gamma": 0.99}, None, None, None))
    assert [(name, kw["target_mode"]) for name, kw in modes] == [("workspace", "workspace"), ("optimal", "optimal")]
    assert all(kw["shaping_gamma"] == 0.99 for _, kw in modes)
    assert [name for name, _ in evaluation_modes(Agent("SoftArmReach-v0", "sac", {}, None, None, None))] == ["training"]
