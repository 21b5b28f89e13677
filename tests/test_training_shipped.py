"""The shipped agents (training/models/<env id>/) reproduce the metrics stored in their eval.json.

``training/evaluate.py`` stores, next to the metrics of all N episodes, a ``check`` block: the
metrics of the first 3 episodes (same seeds). Re-running those 3 episodes must give the same
numbers: rel 1e-4 on distances and returns (the rollout is deterministic on one machine; the
margin covers float reassociation in other BLAS builds), exactly the same success count.
"""

from __future__ import annotations

import json

import pytest

pytest.importorskip("stable_baselines3")

from softarm_env.agent import MODELS_DIR, load_agent  # noqa: E402
from softarm_env.envs import ENV_IDS  # noqa: E402
from softarm_env.evaluation import evaluate_agent  # noqa: E402

BINDING = {
    "SoftArmReach-v0": ("success_rate", "mean_final_error"),
    "SoftArmCatapult-v0": ("mean_landing_distance",),
    "SoftArmSleeve-v0": ("success_rate", "mean_final_error"),
}
BINDING.update({e.replace("-v0", "-v1"): keys for e, keys in list(BINDING.items())})
SHIPPED = [e for e in ENV_IDS if (MODELS_DIR / e / "eval.json").is_file()]


def test_reach_and_catapult_agents_are_shipped():
    # The demo needs these two; Sleeve is shipped when its agent exists.
    assert {"SoftArmReach-v0", "SoftArmCatapult-v0"} <= set(SHIPPED), SHIPPED


@pytest.mark.parametrize("env_id", SHIPPED)
def test_shipped_agent_reproduces_its_eval_json(env_id):
    folder = MODELS_DIR / env_id
    stored = json.loads((folder / "eval.json").read_text())
    assert stored["env_id"] == env_id
    for key in ("episodes", "baselines") + BINDING[env_id]:
        assert key in stored, key
    check = stored["check"]
    agent = load_agent(folder)
    got = evaluate_agent(agent, episodes=check["episodes"], seed=stored["seed"], with_baselines=False)
    assert got["episodes"] == check["episodes"]
    # A Reach agent trained on mixed targets is also scored in the optimal-length mode.
    modes = [k for k in check if k.endswith("_mode")]
    assert sorted(modes) == sorted(k for k in got if k.endswith("_mode"))
    for want, have in [(check, got)] + [(check[m], got[m]) for m in modes]:
        if "success_rate" in want:
            assert have["success_rate"] == want["success_rate"]
        for key in ("mean_return", "mean_final_error", "mean_landing_distance", "mean_length_error_vs_optimal"):
            if key in want:
                assert have[key] == pytest.approx(want[key], rel=1e-4, abs=1e-9), key


@pytest.mark.parametrize("env_id", [e for e in SHIPPED if e.endswith("-v1")])
def test_v1_eval_json_holds_every_seed_and_their_aggregate(env_id):
    """At least 3 training seeds, each evaluated on the held-out episodes; the aggregate is the
    IQM with its 95 % CI over them; the shipped agent is one of the seeds (the median)."""
    stored = json.loads((MODELS_DIR / env_id / "eval.json").read_text())
    seeds, aggregate = stored["seeds"], stored["aggregate"]
    assert len(seeds) >= 3
    for key in BINDING[env_id]:
        values = [s[key] for s in seeds]
        agg = aggregate[key]
        assert agg["ci95"][0] <= agg["iqm"] <= agg["ci95"][1]
        assert min(values) <= agg["iqm"] <= max(values)
        assert stored[key] in values  # the shipped agent's own evaluation is one seed's
    selection = stored["selection"]
    ranked = sorted(selection["validation_scores"], key=selection["validation_scores"].get)
    assert selection["shipped"] == ranked[(len(ranked) - 1) // 2]
