"""`softarm bench --quick` works and writes the binding JSON keys with finite values.

Speed is not asserted (that is what the bench reports); the checks are that every part ran, the
binding keys are there for every -v1 env id (with its -v0 twin) and case, and the numbers are finite and physically
sane: the tip error falls when elements are added, the rollout reproduces the Python loop.
"""

import json
import math

import pytest

from softarm_env.bench import run_bench
from softarm_env.bench.pyelastica_compare import CASES, pyelastica_available
from softarm_env.envs import ENV_IDS


def _sb3():
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        return False
    return True


def _finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    path = tmp_path_factory.mktemp("bench") / "bench.json"
    result = run_bench(str(path), quick=True, progress=None)
    return result, json.loads(path.read_text())


def test_binding_keys_finite(quick):
    _, data = quick
    v1_ids = {e for e in ENV_IDS if e.endswith("-v1")}
    for key in (
        "env_steps_per_s",
        "env_steps_per_s_flex",
        "env_speedup_over_flex",
        "env_overhead_ratio",
        "elastica_fraction",
    ):
        assert set(data[key]) == v1_ids, key
        assert all(_finite(v) for v in data[key].values()), (key, data[key])
    assert all(v > 0 for v in data["env_steps_per_s_flex"].values())
    for env_id, ratio in data["env_speedup_over_flex"].items():
        assert ratio == pytest.approx(data["env_steps_per_s"][env_id] / data["env_steps_per_s_flex"][env_id], rel=1e-12)
    assert data["default_backend"] == "chain"
    assert all(v > 0 for v in data["env_steps_per_s"].values())
    assert all(v > 0 for v in data["env_overhead_ratio"].values())
    assert all(0.0 <= v < 1.0 for v in data["elastica_fraction"].values())
    assert _finite(data["async_scaling_2"]) and data["async_scaling_2"] > 0


def test_pyelastica_speedup_for_every_case(quick):
    _, data = quick
    if not pyelastica_available():
        assert data["pyelastica_speedup"] == {}
        pytest.skip("PyElastica is not installed (the bench extra): no side-by-side comparison")
    speedups = data["pyelastica_speedup"]
    assert CASES and set(speedups) == set(CASES), speedups
    assert all(_finite(v) and v > 0 for v in speedups.values()), speedups


def test_physics_curve(quick):
    _, data = quick
    rows = [r for r in data["physics"] if "error" not in r]
    assert rows, data["physics"]
    for r in rows:
        assert {"backend", "n_elements", "steps_per_s", "tip_error"} <= set(r)
        assert _finite(r["steps_per_s"]) and r["steps_per_s"] > 0
        assert _finite(r["tip_error"]) and 0 <= r["tip_error"] < 0.2
    assert {r["backend"] for r in rows} >= {"chain"}
    assert set(data["equal_accuracy_speedup"]) <= {"chain_over_flex", "chain_over_cable"}
    for backend in {r["backend"] for r in rows}:
        errs = [r["tip_error"] for r in sorted(rows, key=lambda r: r["n_elements"]) if r["backend"] == backend]
        # Quick settling is short, but 5 -> 10 elements still cuts the error (second-order clamp).
        assert errs[-1] < errs[0], (backend, errs)


def test_rollout_matches_loop(quick):
    result, _ = quick
    b = result["batch"]
    assert b["rollout_completed_steps"] == b["nstep"]
    assert b["max_state_difference"] < 1e-9
    assert b["rollout_1_vs_2_identical"]


def test_targets_reported(quick):
    result, _ = quick
    assert {"env_overhead_ratio", "elastica_fraction", "async_scaling_2"} <= set(result["targets"])


def test_vector_scaling_says_where_time_goes(quick):
    _, data = quick
    assert data["vector"]
    for env_id, configs in data["vector"].items():
        batched = {"batched_1x2", "batched_2x2", "batched_main_2x2"} if _sb3() else set()
        assert set(configs) == {"sync_1", "sync_2", "async_1", "async_2", "async_spin_2"} | batched, env_id
        for key in batched:
            assert configs[key]["n_envs"] == int(key[-3]) * 2, key
        for key, d in configs.items():
            assert _finite(d["steps_per_s"]) and d["steps_per_s"] > 0, (env_id, key)
            assert _finite(d["worker_step_ms"]) and d["worker_step_ms"] > 0, (env_id, key)
            assert (
                _finite(d["worker_step_cpu_ms"]) and 0 < d["worker_step_cpu_ms"] <= 1.5 * d["worker_step_ms"] + 0.1
            ), (env_id, key)
            assert _finite(d["ipc_ms"]), (env_id, key)
    if _sb3():
        assert _finite(data["batched_subprocess_scaling_2"]) and data["batched_subprocess_scaling_2"] > 0
    assert _finite(data["async_spin_scaling_2"]) and data["async_spin_scaling_2"] > 0
    assert _finite(data["gym_async_scaling_2"]) and data["gym_async_scaling_2"] > 0
    # the binding figure is the project's vector env with 2 workers where SB3 is there, else Gymnasium's
    assert data["async_scaling_2_config"] == ("batched_main_2x2" if _sb3() else "async_2")
    want = [
        c[data["async_scaling_2_config"]]["steps_per_s"] / c["sync_1"]["steps_per_s"] for c in data["vector"].values()
    ]
    assert data["async_scaling_2"] == pytest.approx(math.exp(sum(map(math.log, want)) / len(want)), rel=1e-12)
    assert set(data["physics_parallelism_2"]) == set(data["vector"])
    assert all(_finite(x) and 0.2 < x < 2.5 for x in data["physics_parallelism_2"].values())
