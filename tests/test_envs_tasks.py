"""Task design of the Catapult and Reach envs: release mechanism, shaping potentials, target modes."""

import math

import gymnasium as gym
import numpy as np
import pytest

import softarm_env  # noqa: F401  (registers the ids)
from softarm_env.baselines import ElasticaCatapultPolicy
from softarm_env.envs.catapult import _energy_table

HOLD = np.array([1.0, -1.0], np.float32)
PULL = np.array([1.0, 1.0], np.float32)


def _release_command(env, obs):
    return float(obs[env.unwrapped._obs_slices["release_command"]][0])


def test_catapult_release_needs_sustained_command():
    env = gym.make("SoftArmCatapult-v0", reset_noise_scale=0.0, release_hold_steps=3)
    obs, _ = env.reset(seed=0)
    assert _release_command(env, obs) == 0.0
    # Two commanding steps, one pause: the count restarts, nothing is released.
    for a, count in [(PULL, 1), (PULL, 2), (HOLD, 0), (PULL, 1), (PULL, 2)]:
        obs, _, _, _, info = env.step(a)
        assert _release_command(env, obs) == pytest.approx(count / 3)
        assert not info["released"]
    obs, _, _, _, info = env.step(PULL)
    assert info["released"] and _release_command(env, obs) == 1.0
    # Irreversible: the command no longer matters.
    obs, _, _, _, info = env.step(HOLD)
    assert info["released"] and _release_command(env, obs) == 1.0
    env.close()


def test_catapult_shaping_is_potential_based_over_a_throw():
    """Potentials >= 0 (snap, energy <= their weights) while attached, frozen in flight, 0 at the landing;
    the discounted shaping of a whole episode telescopes to -Phi(s0) (Ng et al. 1999)."""
    gamma = 0.99
    env = gym.make(
        "SoftArmCatapult-v0",
        shaping_gamma=gamma,
        landing_shaping_weight=1.0,
        snap_shaping_weight=1.0,
        energy_shaping_weight=1.0,
    )
    u = env.unwrapped
    policy = ElasticaCatapultPolicy(env)
    obs, _ = env.reset(seed=3)
    phi0 = sum(u._phi_parts)
    weights = (u._w_landing, u._w_snap, u._w_energy)
    discounted, t, frozen, done = 0.0, 0, None, False
    while not done:
        obs, r, term, trunc, info = env.step(policy(obs))
        done = term or trunc
        shaping = info["reward_landing_shaping"] + info["reward_snap_shaping"] + info["reward_energy_shaping"]
        discounted += gamma**t * shaping
        t += 1
        parts = u._phi_parts
        if info["landed"]:
            assert parts == (0.0, 0.0, 0.0)
            # The landing step pays -Phi(frozen): the release itself was not rewarded.
            assert shaping == pytest.approx(-sum(frozen))
        elif info["released"]:
            frozen = frozen or parts
            assert parts == frozen
        else:
            assert parts[0] >= 0.0 and all(0.0 <= p <= w + 1e-12 for p, w in zip(parts[1:], weights[1:]))
    assert info["landed"] and info["landing_distance"] > 2.0
    assert discounted == pytest.approx(-phi0, abs=1e-9)
    env.close()


@pytest.mark.parametrize("load_ratio", [1.5, 3.0, 8.0])
def test_catapult_energy_potential_spans_the_bistable_range(load_ratio):
    from softarm_env.elastica import snap_angle

    grid, vals = _energy_table(load_ratio)
    a_s = snap_angle(load_ratio)
    assert grid[0] == pytest.approx(2 * math.pi - a_s) and grid[-1] == pytest.approx(a_s)
    # Delta E is antisymmetric about the Maxwell line alpha = pi: -E_R .. 0 .. E_R.
    assert vals[0] == pytest.approx(0.0, abs=1e-9) and vals[-1] == pytest.approx(1.0, abs=1e-9)
    assert vals[len(vals) // 2] == pytest.approx(0.5, abs=1e-6)
    assert np.all(np.diff(vals) > 0)


def test_reach_mixed_mode_draws_both_target_kinds():
    from softarm_env.envs.reach import optimal_arm_table

    env = gym.make("SoftArmReach-v0", target_mode="mixed")
    u = env.unwrapped
    _, radii, _ = optimal_arm_table(*u._phi_range)
    kinds = []
    for seed in range(40):
        _, info = env.reset(seed=seed)
        x, y = info["target"]
        phi = math.atan2(abs(x), -y)
        on_rim = u._phi_range[0] <= phi <= u._phi_range[1] and math.isclose(
            math.hypot(x, y), (1 - u._margin) * float(radii(phi)) * u._load_length, rel_tol=1e-9
        )
        kinds.append(on_rim)
    assert 8 < sum(kinds) < 32  # ~Binomial(40, 1/2)
    env.close()


def test_reach_proximity_and_settle_terms():
    gamma, scale, v_scale, weight = 0.97, 0.03, 0.2, 2.0
    env = gym.make(
        "SoftArmReach-v0",
        shaping_gamma=gamma,
        proximity_scale=scale,
        proximity_speed_scale=v_scale,
        proximity_weight=weight,
    )

    def psi(info):
        return math.exp(-info["distance"] / scale - math.hypot(*info["tip_velocity"]) / v_scale)

    _, info = env.reset(seed=5)
    psi_prev = psi(info)
    rng = np.random.default_rng(0)
    for _ in range(30):
        _, _, term, trunc, info = env.step(rng.uniform(-1, 1, 2).astype(np.float32))
        psi_new = 0.0 if term else psi(info)
        assert info["reward_proximity"] == pytest.approx(weight * (gamma * psi_new - psi_prev), abs=1e-12)
        psi_prev = psi_new
        speed = math.hypot(*info["tip_velocity"])
        assert info["reward_settle"] == pytest.approx(
            -0.1 * math.exp(-info["distance"] / scale) * speed / v_scale, abs=1e-12
        )
        if term or trunc:
            break
    env.close()


def test_mixed_reach_agent_is_evaluated_in_both_modes():
    from softarm_env.agent import Agent
    from softarm_env.evaluation import evaluation_modes

    mixed = Agent("SoftArmReach-v0", "sac", {"target_mode": "mixed", "n_elements": 8}, None, None, None)
    assert evaluation_modes(mixed) == [
        ("workspace", {"target_mode": "workspace", "n_elements": 8}),
        ("optimal", {"target_mode": "optimal", "n_elements": 8}),
    ]
    plain = Agent("SoftArmCatapult-v0", "sac", {}, None, None, None)
    assert evaluation_modes(plain) == [("training", {})]


def test_catapult_exploring_starts_wind_up_on_the_primary_branch():
    env = gym.make("SoftArmCatapult-v0", start_wind_up=0.95, reset_noise_scale=0.0)
    u = env.unwrapped
    angles = []
    for seed in range(12):
        _, info = env.reset(seed=seed)
        a = info["clamp_angle"]
        angles.append(a)
        assert -0.05 < a < 0.95 * u.snap_angle + 0.05 and not info["released"]
        assert info["clamp_velocity"] > 0.5 * u.max_clamp_speed or a < 0.1  # moving, as in a throw
        assert info["elastica_branch"] == 0  # not snapped yet
    assert max(angles) > 0.5 * u.snap_angle and min(angles) < 0.5 * u.snap_angle
    env.close()


def test_catapult_fast_flight_lands_where_stepping_lands():
    """fast_flight only regroups the same control steps: same landing, rewarded at the release."""
    results = []
    for fast in (False, True):
        env = gym.make("SoftArmCatapult-v0", fast_flight=fast)
        policy = ElasticaCatapultPolicy(env)
        obs, _ = env.reset(seed=2)
        steps, done = 0, False
        while not done:
            obs, r, term, trunc, info = env.step(policy(obs))
            steps += 1
            done = term or trunc
            if fast and info["released"]:
                assert term  # the release step is the landing step
        results.append((info["landing_distance"], r, steps))
        env.close()
    (x_slow, r_slow, n_slow), (x_fast, r_fast, n_fast) = results
    assert x_fast == pytest.approx(x_slow, abs=1e-9) and x_fast > 2.0
    assert r_fast == pytest.approx(r_slow, abs=1e-3)  # only the control cost of the flight steps differs
    assert n_fast < n_slow


def test_reach_load_range_moves_the_optimal_length_with_the_load():
    """load_length_range: each episode its own tip mass m = B / (g l_P^2), and the optimal-mode
    target's l* = l_P lambda*(phi) scales with l_P at a fixed direction."""
    env = gym.make("SoftArmReach-v1", target_mode="optimal")
    u = env.unwrapped
    assert u.load_length_range == (0.08, 0.11)
    found = {}
    for l_p in (0.08, 0.11):
        env.reset(seed=0, options={"load_length": l_p, "target_direction": 1.2})
        assert u.load_length == l_p
        p = u.arm.params
        assert p.tip_mass * p.gravity * l_p**2 == pytest.approx(p.bending_stiffness, rel=1e-12)
        assert u._tip_base_damping == pytest.approx(p.damping.rayleigh_mass * p.tip_mass, rel=1e-12)  # A m
        found[l_p] = u.optimal_configuration[1]
    assert found[0.11] / found[0.08] == pytest.approx(0.11 / 0.08, rel=1e-9)
    draws = {round(env.reset(seed=s)[1]["load_ratio"] / u.arm.outer_length() ** 2, 9) for s in range(6)}
    assert len(draws) == 6  # a new load every episode
    env.close()
    with pytest.raises(ValueError, match="load_length_range"):
        gym.make("SoftArmReach-v1", load_length_range=(0.05, 0.11))  # l* would leave length_range
    with pytest.raises(ValueError, match="needs load_length_range"):
        gym.make("SoftArmReach-v0").reset(seed=0, options={"load_length": 0.1})
