"""The simulated best arm length of one Catapult device (softarm_env.baselines.best_fixed_length_throw),
beside the elastica prediction (softarm_env.elastica.predicted_throw), and the figure that shows both."""

from __future__ import annotations

import json
import math

import pytest

from softarm_env.baselines import best_fixed_length_throw, best_open_loop_throw
from softarm_env.elastica import optimal_throw_length, predicted_throw

ENV_ID = "SoftArmCatapult-v1"
L0 = 0.345  # the catapult_short preset's arm length [m]
# One seed at full speed, every third release step after the snap (step ~106 at l0, ~110 at
# 1.2 l0), then one refinement: the best throws last only 2-3 control steps (20 ms each).
SMALL = dict(seeds=[0], speeds=(1.0,), release_steps=range(120, 180, 3), refine=1)


@pytest.fixture(scope="module")
def small():
    return best_fixed_length_throw(ENV_ID, lengths=[L0, 1.2 * L0], **SMALL)


def _device(res):
    keys = ("bending_stiffness", "tip_load", "ground_depth", "max_clamp_speed", "gravity")
    return {k: res[k] for k in keys}


def test_the_device_is_the_envs_own(small):
    assert small["reference_length"] == L0
    assert small["ground_depth"] == pytest.approx(2.0 * L0)  # the env's ground_depth = 2 (in l)
    assert small["max_clamp_speed"] == 2.0
    # P = 3 Pcr(l0) = 3 pi^2 B / (4 l0^2)
    assert small["tip_load"] == pytest.approx(3.0 * math.pi**2 * small["bending_stiffness"] / (4 * L0**2), rel=1e-12)
    assert small["load_ratios"] == pytest.approx([3.0, 3.0 * 1.44], rel=1e-12)


def test_the_reference_length_is_the_env_itself(small):
    direct = best_open_loop_throw(ENV_ID, load_ratio=3.0, **SMALL)
    assert small["distances"][0] == pytest.approx(direct["mean_landing_distance"] * L0, abs=1e-12)
    assert small["throws"][0]["env_kwargs"] == {"ground_depth": pytest.approx(2.0), "max_clamp_speed": 2.0}


def test_a_longer_arm_runs_under_the_same_ground_and_a_scaled_motor(small):
    """l = 1.2 l0: the ground stays 0.69 m down (2 / 1.2 in l), time runs sqrt(1.2) slower (omega sqrt(1.2))."""
    ell = 1.2 * L0
    kw = small["throws"][1]["env_kwargs"]
    assert kw["ground_depth"] == pytest.approx(2.0 / 1.2, rel=1e-12)
    assert kw["max_clamp_speed"] == pytest.approx(2.0 * math.sqrt(1.2), rel=1e-12)
    direct = best_open_loop_throw(ENV_ID, load_ratio=3.0 * 1.44, **SMALL, **kw)
    assert small["distances"][1] == pytest.approx(direct["mean_landing_distance"] * ell, abs=1e-12)
    assert small["distances_over_reference"][1] == pytest.approx(small["distances"][1] / L0)
    i = int(small["distances"][1] > small["distances"][0])
    assert small["best_length"] == small["lengths"][i] and small["best_distance"] == max(small["distances"])


def test_the_simulated_throws_are_near_the_elastica_prediction(small):
    """Within -20 % / +15 %: the prediction leaves out the motor's work after the snap (+0.53 P l at
    l0, measured), which the losses it also leaves out (damping, the rod's inertia, the bending at
    the release: -0.3 to -0.5 P l) about cancel at these two lengths (measured 0.98 and 1.07)."""
    dev = _device(small)
    for ell, d in zip(small["lengths"], small["distances"]):
        assert 0.8 < d / predicted_throw(ell, **dev).distance < 1.15


def test_bad_lengths_name_the_parameter():
    with pytest.raises(ValueError, match="lengths"):
        best_fixed_length_throw(ENV_ID, lengths=[0.19], **SMALL)  # P/Pcr = 0.91: no snap
    with pytest.raises(ValueError, match="lengths"):
        best_fixed_length_throw(ENV_ID, lengths=[0.7], **SMALL)  # below the ground (0.69 m)
    with pytest.raises(ValueError, match="lengths"):
        best_fixed_length_throw(ENV_ID, lengths=[], **SMALL)
    with pytest.raises(ValueError, match="load_ratio_range"):
        best_fixed_length_throw(ENV_ID, lengths=[L0], load_ratio_range=(3.0, 3.0), **SMALL)
    with pytest.raises(ValueError, match="reference_load_ratio"):
        best_fixed_length_throw(ENV_ID, lengths=[L0], reference_load_ratio=1.0, **SMALL)


def test_figure_from_a_recorded_curve(small, tmp_path):
    from softarm_env.figures.throw import write_throw_length_figure

    (tmp_path / "fixed_length.json").write_text(json.dumps(small))
    res = write_throw_length_figure(tmp_path / "out", folder=tmp_path)
    assert (tmp_path / "out" / "throw_length.png").stat().st_size > 10_000
    assert res["simulated"] == (small["best_length"], small["best_distance"])
    best = optimal_throw_length(**_device(small))
    assert res["predicted"] == (best.length, best.distance)
    assert len(res["ratios"]) == 2 and all(0.8 < q < 1.15 for q in res["ratios"])


@pytest.mark.slow
def test_realistic_grid_has_an_interior_optimum_shorter_than_predicted():
    """Five lengths over P/Pcr 2-8 with the recorded search (three seeds): the simulated best length
    lies inside the grid and is shorter than the predicted one, whose distance curve keeps rising
    where the simulated losses (damping) grow fastest; each throw is within -35 % / +10 % of its
    prediction (recorded: 0.71, 0.97, 1.06, 0.96, 0.71)."""
    from softarm_env.figures.throw import RECORDED_SEARCH

    lengths = [L0 * math.sqrt(r / 3.0) for r in (2.0, 3.0, 4.0, 6.0, 8.0)]
    res = best_fixed_length_throw(ENV_ID, lengths=lengths, **RECORDED_SEARCH)
    dev = _device(res)
    assert res["lengths"][0] < res["best_length"] < res["lengths"][-1]
    assert res["best_length"] < 0.8 * optimal_throw_length(**dev).length
    for ell, d in zip(res["lengths"], res["distances"]):
        assert 0.65 < d / predicted_throw(ell, **dev).distance < 1.1
