"""The motor servos do not chatter between their force limits (builder._servo_armature).

MuJoCo's discrete integrator treats a servo's velocity gain implicitly only while its force is
inside forcerange. Without an armature on the servo joints, a saturated clamp or feed servo
overshot to the opposite limit at the next physics step and kept flipping: 27-29 % of the physics
steps of the clamp in random-command Reach and Catapult rollouts, 74 % of the Reach feed's
(with the uncapped return speed of that env). The check: within a control step (the command held),
the servo force never jumps from one force limit to the other.
"""

from __future__ import annotations

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import softarm_env  # noqa: F401
from softarm_env.models.builder import _servo_armature


def _limit_flips(env_id, episodes=3, steps=60, seed=0):
    env = gym.make(env_id)
    u = env.unwrapped
    arm = u.arm
    m, d = arm.model, arm.data
    acts = {}
    for name in ("clamp_motor", "feed_motor"):
        i = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, name)
        if i >= 0 and m.actuator_gainprm[i][0] > 0:
            acts[name] = i
    rng = np.random.default_rng(seed)
    flips = dict.fromkeys(acts, 0)
    saturated = dict.fromkeys(acts, 0)
    n = 0
    for ep in range(episodes):
        env.reset(seed=seed + ep)
        for _ in range(steps):
            a = rng.uniform(-1.0, 1.0, env.action_space.shape).astype(np.float32)
            if env_id.startswith("SoftArmCatapult"):
                a[1] = 0.0  # hold the mass: the clamp servo works against the arm
            u._apply_action(a)
            prev = {k: 0.0 for k in acts}
            for i in range(u.frame_skip):
                arm.step(1)
                n += 1
                for k, j in acts.items():
                    f, lim = d.actuator_force[j], m.actuator_forcerange[j][1]
                    saturated[k] += abs(f) > 0.99 * lim
                    if i > 0 and abs(f) > 0.99 * lim and abs(prev[k]) > 0.99 * lim and f * prev[k] < 0:
                        flips[k] += 1
                    prev[k] = f
            assert not arm.is_unstable()
    env.close()
    return flips, saturated, n


@pytest.mark.parametrize("env_id", ["SoftArmReach-v0", "SoftArmCatapult-v0", "SoftArmSleeve-v0"])
def test_saturated_servos_do_not_flip_between_their_limits(env_id):
    flips, saturated, n = _limit_flips(env_id)
    assert flips, env_id  # at least the clamp servo is checked
    if env_id != "SoftArmSleeve-v0":
        # random +-full-speed commands do saturate the motors (so the check is not vacuous)
        assert min(saturated.values()) > 0.02 * n, saturated
    assert all(v == 0 for v in flips.values()), (flips, n)


def test_servo_armature():
    assert _servo_armature("velocity", 1e4, 200.0, 0.002) == pytest.approx(0.4)
    assert _servo_armature("position", 1e4, 200.0, 0.002) == pytest.approx(0.4 + 0.04)


def test_reach_feed_keeps_the_arm_in_its_length_range():
    """Random full-range feed commands: the outer length stays in length_range to 1 mm (before the
    servo armature and the capped return speed, the chattering feed pulled the arm out beyond
    l_max in 16 of 100 held-out episodes of the shipped agent, up to the end of the rod)."""
    env = gym.make("SoftArmReach-v0")
    l_min, l_max = env.unwrapped.length_range
    rng = np.random.default_rng(1)
    lengths = []
    for ep in range(3):
        env.reset(seed=ep)
        for t in range(200):
            a = rng.uniform(-1.0, 1.0, 2).astype(np.float32)
            a[1] = 1.0 if (t // 60) % 2 == 0 else -1.0  # drive the feed into both ends of the range
            _, _, terminated, truncated, info = env.step(a)
            assert not info["unstable"]
            lengths.append(info["outer_length"])
            if terminated or truncated:
                break
    env.close()
    assert min(lengths) < l_min + 0.01 and max(lengths) > l_max - 0.01  # both ends reached
    assert l_min - 1e-3 < min(lengths) and max(lengths) < l_max + 1e-3
