"""Reach: the optimal-length task (why it needs reward_length) and the setpoint action mode."""

import math
import re

import gymnasium as gym
import numpy as np
import pytest

import softarm_env  # noqa: F401  (registers the ids)
from softarm_env.baselines import ElasticaReachPolicy
from softarm_env.elastica import optimal_arm, radial_reach, stable_branch_state
from softarm_env.envs.reach import SETPOINT_ANGLE

LOAD_LENGTH = 0.1  # sqrt(B/P) of the env default [m]
PHIS = (0.375 * math.pi, 0.5 * math.pi, 0.625 * math.pi)


def _reach(length, phi):
    """Radial reach [m] along phi of an arm of length [m] (P/Pcr = (2 l / (pi sqrt(B/P)))^2, eq. 5.5)."""
    return radial_reach((2.0 * length / (math.pi * LOAD_LENGTH)) ** 2, phi).radius * length


@pytest.mark.parametrize("phi", PHIS)
def test_reach_is_flat_in_the_length_at_the_optimum(phi):
    """r(l) has a quadratic maximum at l* (eq. 5.9): a 5 % change of l costs under 1 mm of reach, and arms
    13 % away from l* still reach a target at 0.98 r_max to within the 1 cm tolerance. A reward on the tip
    position alone therefore cannot select l* to 5 %: hence reward_length."""
    arm = optimal_arm(phi)
    l_opt, r_max = arm.arm_length * LOAD_LENGTH, arm.radius * LOAD_LENGTH
    deficit = {d: r_max - _reach(l_opt * (1.0 + d), phi) for d in (-0.13, -0.05, -0.04, -0.02, 0.02, 0.04, 0.05, 0.13)}
    for d in (-0.05, 0.05):
        assert 3e-4 < deficit[d] < 1e-3
    for d in (-0.13, 0.13):
        assert 0.0 < deficit[d] < 0.02 * r_max + 0.01
    for d in (-0.02, 0.02):  # quadratic: doubling the offset quadruples the deficit
        assert deficit[2 * d] / deficit[d] == pytest.approx(4.0, rel=0.08)


def test_reward_length_only_for_optimal_targets():
    for mode, expect_term in (("optimal", True), ("workspace", False)):
        env = gym.make("SoftArmReach-v0", target_mode=mode, length_weight=2.0)
        env.reset(seed=5)
        alpha_opt, l_opt = env.unwrapped.optimal_configuration
        for _ in range(3):
            _, reward, _, _, info = env.step(np.array([0.3, -0.5], np.float32))
            expected = -2.0 * abs(info["outer_length"] - l_opt) / l_opt if expect_term else 0.0
            assert info["reward_length"] == pytest.approx(expected, rel=1e-12, abs=1e-15)
            assert reward == pytest.approx(sum(v for k, v in info.items() if k.startswith("reward_")), rel=1e-12)
        if expect_term:
            assert info["reward_length"] < 0.0
        env.close()


def test_setpoint_mode_servoes_to_the_commanded_configuration():
    env = gym.make("SoftArmReach-v0", action_mode="setpoint", reset_noise_scale=0.0)
    env.reset(seed=1)
    assert env.unwrapped.action_mode == "setpoint"
    l_min, l_max = env.unwrapped.length_range
    alpha_c, l_c = 0.4 * math.pi, 0.3
    action = np.array([alpha_c / SETPOINT_ANGLE, 2.0 * (l_c - l_min) / (l_max - l_min) - 1.0], np.float32)
    arm = env.unwrapped.arm
    commands = []
    for _ in range(150):
        _, _, _, _, info = env.step(action)
        commands.append((arm.data.ctrl[arm._clamp_act], arm.data.ctrl[arm._feed_act]))
    # The speed commands saturate at the motor limits of the velocity mode (the far setpoint asks for more).
    commands = np.abs(commands)
    assert commands[:, 0].max() == pytest.approx(env.unwrapped._w_speed, rel=1e-12)
    assert commands[:, 1].max() <= env.unwrapped._v_feed * (1.0 + 1e-12)
    # A proportional setpoint servo on a velocity motor droops under the bending moment: ~3 mrad here.
    assert info["clamp_angle"] == pytest.approx(alpha_c, abs=5e-3)
    assert info["outer_length"] == pytest.approx(l_c, abs=1e-3)
    env.close()


def test_setpoint_mode_scripted_servo_matches_velocity_mode():
    """The scripted elastica servo commands the same motor speeds in both modes (equal gains)."""
    finals = []
    for mode in ("velocity", "setpoint"):
        env = gym.make("SoftArmReach-v0", action_mode=mode)
        policy = ElasticaReachPolicy(env)
        obs, _ = env.reset(seed=2)
        for _ in range(120):
            obs, _, term, trunc, info = env.step(policy(obs))
            if term or trunc:
                break
        finals.append((info["clamp_angle"], info["outer_length"], info["distance"]))
        env.close()
    np.testing.assert_allclose(finals[0], finals[1], atol=2e-3)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"action_mode": "torque"}, "action_mode"),
        ({"setpoint_gains": (3.0,)}, "setpoint_gains"),
        ({"setpoint_gains": (0.0, 20.0)}, "setpoint_gains[0]"),
        ({"setpoint_gains": (3.0, float("nan"))}, "setpoint_gains[1]"),
        ({"length_weight": -1.0}, "length_weight"),
    ],
)
def test_reach_bad_action_settings_are_rejected(kwargs, name):
    with pytest.raises(ValueError, match=re.escape(name)):
        gym.make("SoftArmReach-v0", **kwargs)


def _tip_of(load_ratio, alpha, arm):
    from softarm_env.elastica.clamp_fast import stable_branch_state

    st = stable_branch_state(load_ratio, alpha)
    return np.array([float(st.x), float(st.y)]) * arm


@pytest.mark.parametrize("seed", range(6))
def test_reaching_arm_inverts_the_stable_tip(seed):
    """Oracle: the stable tip of clamp_fast (an independent solver) at a sampled (alpha, l); the inverse
    must return an arm no longer than the sampled one whose tip is the same point."""
    from softarm_env.elastica import reaching_arm
    from softarm_env.elastica.clamp_fast import tabulated_snap_angle

    rng = np.random.default_rng(seed)
    arm = rng.uniform(2.0, 4.2)
    load = (2.0 * arm / math.pi) ** 2
    alpha = rng.uniform(0.15 * math.pi, min(0.95 * tabulated_snap_angle(load), math.pi) if load > 1 else math.pi)
    point = _tip_of(load, alpha, arm)
    phi, radius = math.atan2(point[0], -point[1]), float(np.hypot(*point))
    out = reaching_arm(phi, radius, (2.0, 4.2))
    assert out.arm_length <= arm + 1e-8 and out.error < 1e-8
    assert out.load_ratio == pytest.approx((2.0 * out.arm_length / math.pi) ** 2, rel=1e-14)
    np.testing.assert_allclose(_tip_of(out.load_ratio, out.alpha, out.arm_length), point, atol=1e-7)


def test_reaching_arm_near_the_optimum_and_out_of_reach():
    from softarm_env.elastica import reaching_arm

    phi = 0.5 * math.pi
    best = optimal_arm(phi)
    # Just inside r_max the two roots close in on l* (double root): the shorter one is within 1 %.
    near = reaching_arm(phi, best.radius * (1.0 - 1e-5), (2.0, 4.2))
    assert near.arm_length == pytest.approx(best.arm_length, rel=1e-2) and near.arm_length < best.arm_length
    assert near.alpha == pytest.approx(best.alpha, abs=0.02)
    # Beyond r_max nothing reaches: the closest arm is l* itself, with the radial gap as its error.
    far = reaching_arm(phi, best.radius * 1.05, (2.0, 4.2))
    assert far.error == pytest.approx(0.05 * best.radius, rel=0.05)
    assert far.arm_length == pytest.approx(best.arm_length, rel=0.1)
    for bad, name in (((-0.1, 1.0, (2, 4)), "phi"), ((1.0, 0.0, (2, 4)), "radius"), ((1.0, 1.0, (4, 2)), "arm_range")):
        with pytest.raises(ValueError, match=name):
            reaching_arm(*bad)


def test_reach_observes_the_reaching_arm():
    assert gym.make("SoftArmReach-v0").observation_space.shape == (20,)
    env = gym.make("SoftArmReach-v0", target_mode="workspace", reaching_arm_observation=True)
    obs, _ = env.reset(seed=3)
    assert obs.shape == (22,)
    u = env.unwrapped
    alpha_e, l_e = u.elastica_configuration
    sl = u._obs_slices["elastica_configuration"]
    np.testing.assert_allclose(obs[sl], [alpha_e / math.pi, l_e / u.length_range[1]], rtol=1e-6)
    # Workspace targets are drawn from a stable configuration: the shortest arm reaching it is at most as long.
    assert u.length_range[0] <= l_e <= u.optimal_configuration[1] + 1e-9
    env.close()


def test_reach_observes_the_error_in_units_of_the_success_condition():
    kw = dict(target_mode="workspace", success_tolerance=0.02, success_speed=0.1)
    plain = gym.make("SoftArmReach-v0", **kw)
    env = gym.make("SoftArmReach-v0", precision_observation=True, reaching_arm_observation=True, **kw)
    assert env.observation_space.shape == (26,)
    obs0, _ = plain.reset(seed=5)
    obs, _ = env.reset(seed=5)
    rng = np.random.default_rng(0)
    for _ in range(30):
        a = rng.uniform(-1, 1, 2).astype(np.float32)
        obs0, *_ = plain.step(a)
        obs, _, _, _, info = env.step(a)
    # The option only appends entries: the physics and the other observations are unchanged.
    np.testing.assert_array_equal(obs[:20], obs0)
    sl_e, sl_v = env.unwrapped._obs_slices["precision_error"], env.unwrapped._obs_slices["precision_speed"]
    e = info["target"] - info["tip_position"]
    v = info["tip_velocity"]
    np.testing.assert_allclose(obs[sl_e], e / (np.linalg.norm(e) + 0.02), rtol=1e-5)
    np.testing.assert_allclose(obs[sl_v], v / (np.linalg.norm(v) + 0.1), rtol=1e-5, atol=1e-7)
    # At the success tolerance the error reads 1/2; it saturates at 1 far away.
    assert 0.0 < np.linalg.norm(obs[sl_e]) < 1.0
    with pytest.raises(ValueError, match="precision_observation"):
        gym.make("SoftArmReach-v0", precision_observation="yes")
    env.close()
    plain.close()


def test_reach_observes_the_optimal_length_of_optimal_targets_only():
    kw = dict(target_mode="mixed", optimal_length_tolerance=0.04)
    plain = gym.make("SoftArmReach-v0", **kw)
    env = gym.make("SoftArmReach-v0", optimal_length_observation=True, **kw)
    assert env.observation_space.shape == (23,)
    u = env.unwrapped
    sl = u._obs_slices["optimal_length"]
    L = u.length_range[1]
    seen = set()
    for seed in range(8):
        obs0, _ = plain.reset(seed=seed)
        obs, info = env.reset(seed=seed)
        for a in ((0.5, 0.8), (-0.2, -1.0)):
            obs0, *_ = plain.step(np.array(a, np.float32))
            obs, _, _, _, info = env.step(np.array(a, np.float32))
        np.testing.assert_array_equal(obs[:20], obs0)  # the option only appends entries
        optimal = u._optimal_target
        seen.add(optimal)
        if optimal:
            l_opt = info["optimal_length"]
            d = (l_opt - info["outer_length"]) / l_opt
            np.testing.assert_allclose(obs[sl], [1.0, l_opt / L, d / (abs(d) + 0.04)], rtol=1e-6)
            assert abs(d) == pytest.approx(info["length_error_vs_optimal"], rel=1e-9)
        else:
            np.testing.assert_array_equal(obs[sl], np.zeros(3, np.float32))
    assert seen == {True, False}
    env.close()
    plain.close()


def test_optimal_length_tolerance_is_part_of_optimal_mode_success():
    """Replaying the scripted servo's actions: the step at which it succeeds without the option is a
    success with a tolerance above its length error and not one with a tolerance below it."""
    seed = 1_000_003
    plain = gym.make("SoftArmReach-v0", target_mode="optimal")
    servo = ElasticaReachPolicy(plain)
    obs, _ = plain.reset(seed=seed)
    actions, done, info = [], False, {}
    while not done:
        actions.append(servo(obs))
        obs, _, terminated, truncated, info = plain.step(actions[-1])
        done = terminated or truncated
    assert terminated and info["is_success"], "the servo succeeds on this target (the premise of the test)"
    err = info["length_error_vs_optimal"]
    assert 0.0 < err < 0.05
    for tol, succeeds in ((2.0 * err, True), (0.5 * err, False)):
        env = gym.make("SoftArmReach-v0", target_mode="optimal", optimal_length_tolerance=tol)
        env.reset(seed=seed)
        for a in actions:
            _, reward, terminated, _, step_info = env.step(a)
        assert step_info["length_error_vs_optimal"] == err
        assert step_info["is_success"] is succeeds and terminated is succeeds
        assert (step_info["reward_success"] > 0.0) is succeeds
        env.close()
    # Workspace targets never ask for a length.
    ws = gym.make("SoftArmReach-v0", target_mode="workspace", optimal_length_tolerance=1e-9)
    ws_plain = gym.make("SoftArmReach-v0", target_mode="workspace")
    ws.reset(seed=2)
    servo_ws = ElasticaReachPolicy(ws_plain)
    obs, _ = ws_plain.reset(seed=2)
    for _ in range(200):
        a = servo_ws(obs)
        obs, _, t0, tr0, i0 = ws_plain.step(a)
        _, _, t1, _, i1 = ws.step(a)
        assert i0["is_success"] == i1["is_success"] and t0 == t1
        if t0 or tr0:
            break
    assert i1["is_success"], "the servo succeeds on this workspace target (the premise of the test)"
    for e in (plain, ws, ws_plain):
        e.close()


@pytest.mark.parametrize(
    "kwargs, name",
    [
        (dict(optimal_length_tolerance=0.0), "optimal_length_tolerance"),
        (dict(optimal_length_tolerance=1.5), "optimal_length_tolerance"),
        (dict(optimal_length_tolerance="5%"), "optimal_length_tolerance"),
        (dict(optimal_length_observation="yes"), "optimal_length_observation"),
    ],
)
def test_optimal_length_options_reject_bad_values(kwargs, name):
    with pytest.raises(ValueError, match=name):
        gym.make("SoftArmReach-v0", **kwargs)


@pytest.mark.parametrize("phi", PHIS)
def test_optimal_length_success_is_feasible(phi):
    """With |l - l*| / l* < 5 % (``optimal_length_tolerance=0.05``) a stable quasi-static tip still comes
    within 2-5 mm of the optimal-mode target at 0.98 r_max, inside the 1 cm success tolerance: the
    condition asks for the optimal arm without making the target unreachable (a 0.5 mrad grid in alpha
    about alpha*)."""
    arm = optimal_arm(phi)
    l_opt, r_max = arm.arm_length * LOAD_LENGTH, arm.radius * LOAD_LENGTH
    target = 0.98 * r_max * np.array([math.sin(phi), -math.cos(phi)])
    for f in (0.95, 1.0, 1.05):
        ell = f * l_opt
        load_ratio = (2.0 * ell / (math.pi * LOAD_LENGTH)) ** 2
        gaps = []
        for alpha in arm.alpha + np.arange(-0.3, 0.3, 5e-4):
            try:
                st = stable_branch_state(load_ratio, float(alpha))
            except ValueError:  # past the snap-back fold: no stable equilibrium there
                continue
            gaps.append(math.hypot(float(st.x) * ell - target[0], float(st.y) * ell - target[1]))
        assert 0.002 < min(gaps) < 0.005
