"""The restructured env steps (issue 7) give bit for bit what the code before them gave.

Long seeded rollouts through ``gym.make`` (time limits, resets, throws and landings, injection
and ejection) are reduced to a SHA-256 of everything an agent or a logger sees: the observation
bytes, the reward's bits, terminated/truncated, and every info key with its value's type and
exact bits (arrays: dtype, shape, bytes; floats: ``float.hex``), reset infos included. The
digests below were recorded with the tree before the speed-ups of session 3 (HEAD b443663) and
re-recorded once, in session 4, for a deliberate physics change (the servo armature), so any
other change of a value, a type or a key fails here.

MuJoCo's arithmetic is only reproducible on the same floating-point platform, so the digests are
checked only where a platform fingerprint (a small MJCF model of this file's own, stepped by bare
``mj_step`` calls) matches the one recorded beside them; elsewhere the test is skipped, saying
so (MuJoCo 4.1.0 gives another fingerprint than the pinned 4.0.1). The fingerprint model does not
depend on the project's code, so a change of the project's physics fails here rather than skips.
"""

from __future__ import annotations

import hashlib
import struct

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import softarm_env  # noqa: F401  (registers the ids)

# Recorded with HEAD b443663 (the tree before session 3's changes), x86_64, mujoco 4.0.1, numpy 2.4;
# re-recorded in session 4 after one deliberate physics change, the servo armature of
# builder._servo_armature (the saturated servos chattered between their force limits) and the
# Reach feed's capped return speed: every other change since is checked against these.
PHYSICS_FINGERPRINT = "0e87ba641c89cce114f697c3a444f2299f3ac93346e5fb56fe136aa17b37d4b5"
DIGESTS = {  # case: (digest, episode ends)
    "catapult": ("8e80cbcf3eaff08ee9fa5925cef2418f56bf00696cf8b14b5da3c2d0a2d2f7f2", 53),
    "catapult_aids": ("454ae54eb4c8c77c60fdf7aa848bae08e9fa8ce74c8795e76eb70f12732d112b", 23),
    "catapult_ratios": ("e39f89ed7fe9e346719a0f477417f7b67110e88249997e7d8cd976fd23c214c0", 17),
    "sleeve": ("0ebaf942cad4c522c91ad101ec1356dee6eae8626cebc512bbd06a50092dd09d", 20),
    "sleeve_wide": ("4c77f406ee7d33a774c51632fffc1ec79558388b15cb870be4caca9fc6a28bb3", 11),  # one divergence
    "catapult_long": ("a31875d242f50efc0e79e02c00c3847263b222bf51d628863bdc5c765d215682", 320),
    "sleeve_long": ("dfee4a4383a5925e04e02b95df3fad32400d05a6a82c7483050687e4324df703", 134),
    # Reach: first recorded with session 3's reach.py (its reward terms and action modes settled then)
    "reach": ("576a06e8adfe20b4e8cb8f466d56b493d5465458a71836b4bf39b6e6486a80d3", 4),
    "reach_setpoint": ("abc0a7baec78df52450767d525ec2ab60449e97f29786764de5997724924bc9b", 3),
    "reach_optimal": ("925e1cf1679c9c07ac6a3beaef04a83ab1e1d99fd79ca19a5be2352bfae0be8c", 3),
    "reach_mixed": ("57b052506da0f7e33f37ce94d964dcc3b723f1e6cc1551eca687dcff08f2e793", 3),
}

CASES = {
    # case: (env id, env kwargs, steps, seed)
    "catapult": ("SoftArmCatapult-v0", {}, 1000, 3),
    "catapult_aids": (
        "SoftArmCatapult-v0",
        dict(fast_flight=True, start_wind_up=1.2, landing_shaping_weight=0.5, snap_shaping_weight=0.3, energy_shaping_weight=0.2),
        150,
        4,
    ),
    "catapult_ratios": ("SoftArmCatapult-v0", dict(load_ratio_range=(0.5, 8.0), snap_shaping_weight=0.3), 400, 6),
    "sleeve": ("SoftArmSleeve-v0", {}, 1000, 5),
    "sleeve_wide": ("SoftArmSleeve-v0", dict(p_range=(0.5, 6.0), length_limits=(0.1, 1.95)), 400, 8),
}
# Recorded after the other cases (session 3's reach.py), checked by their own test.
REACH_CASES = {
    "reach": ("SoftArmReach-v0", {}, 800, 3),
    "reach_setpoint": ("SoftArmReach-v0", dict(action_mode="setpoint"), 600, 4),
    "reach_optimal": ("SoftArmReach-v0", dict(target_mode="optimal"), 600, 5),
    "reach_mixed": ("SoftArmReach-v0", dict(target_mode="mixed"), 600, 6),
}
SLOW_CASES = {
    "catapult_long": ("SoftArmCatapult-v0", {}, 6000, 13),
    "sleeve_long": ("SoftArmSleeve-v0", {}, 6000, 15),
}


def _feed(h, value):
    """Hash one value with its type and exact bits (recursing into dicts, lists and tuples)."""
    h.update(type(value).__name__.encode())
    if isinstance(value, np.ndarray):
        h.update(str(value.dtype).encode() + str(value.shape).encode() + np.ascontiguousarray(value).tobytes())
    elif isinstance(value, (bool, np.bool_, int, np.integer, str)):
        h.update(repr(value).encode())
    elif isinstance(value, (float, np.floating)):
        h.update(struct.pack("<d", float(value)))
    elif isinstance(value, dict):
        for k in sorted(value):
            h.update(k.encode())
            _feed(h, value[k])
    elif isinstance(value, (list, tuple)):
        for v in value:
            _feed(h, v)
    elif value is None:
        h.update(b"None")
    else:
        raise TypeError(f"no digest for {type(value)}")


def _actions(env_id, space, rng, n):
    a = rng.uniform(-1.0, 1.0, (n,) + space.shape).astype(np.float32)
    if env_id.startswith("SoftArmCatapult"):
        # sustained release commands in about one step of 40, so that throws, flights and
        # landings all occur; the clamp command keeps winding up for long stretches
        a[:, 1] = np.where(rng.random(n) < 0.025, 1.0, np.where(rng.random(n) < 0.5, 0.95, -1.0))
        a[:, 0] = np.where(rng.random(n) < 0.7, 1.0, a[:, 0])
    return a


def rollout_digest(case):
    """SHA-256 hex digest of a seeded rollout of ``CASES[case]`` (see the module docstring)."""
    env_id, kwargs, steps, seed = {**CASES, **SLOW_CASES, **REACH_CASES}[case]
    env = gym.make(env_id, **kwargs)
    h = hashlib.sha256()
    obs, info = env.reset(seed=seed)
    _feed(h, obs)
    _feed(h, info)
    ends = 0
    for a in _actions(env_id, env.action_space, np.random.default_rng(seed), steps):
        obs, reward, terminated, truncated, info = env.step(a)
        for v in (obs, reward, terminated, truncated, info):
            _feed(h, v)
        if terminated or truncated:
            ends += 1
            obs, info = env.reset()
            _feed(h, obs)
            _feed(h, info)
    env.close()
    return h.hexdigest(), ends


# A model of this file's own, independent of the project's builder: its fingerprint identifies the
# platform's arithmetic (MuJoCo build, CPU, libm), not the project's physics, so a change of the
# project's models fails the digests instead of skipping them. A hinge chain driven by a
# force-limited velocity servo, a slide, a welded free body and a flex cable with elasticity: the
# solver paths the arm uses (Newton, discrete integrator, equality, flex).
_PLATFORM_MJCF = """
<mujoco>
  <option timestep="0.002" integrator="discrete" solver="Newton" iterations="100" gravity="0 -9.81 0"/>
  <worldbody>
    <body name="hub">
      <joint name="hinge" type="hinge" axis="0 0 1" armature="0.01"/>
      <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.005" mass="0.05" contype="0" conaffinity="0"/>
      <body name="carriage" pos="0.1 0 0">
        <joint name="slide" type="slide" axis="1 0 0" range="-0.05 0.05" limited="true"/>
        <geom type="box" size="0.01 0.01 0.01" mass="0.02" contype="0" conaffinity="0"/>
        <body name="link" pos="0.02 0 0">
          <joint name="bend" type="hinge" axis="0 0 1" stiffness="0.5" damping="0.001"/>
          <geom type="capsule" fromto="0 0 0 0.1 0 0" size="0.004" mass="0.03" contype="0" conaffinity="0"/>
        </body>
      </body>
    </body>
    <body name="mass" pos="0.22 0 0">
      <freejoint/>
      <geom type="sphere" size="0.01" mass="0.2" contype="0" conaffinity="0"/>
    </body>
    <flexcomp name="cable" type="grid" count="6 1 1" spacing="0.03 0.03 0.03" pos="0 -0.2 0" dim="1" radius="0.003" mass="0.02">
      <elasticity young="1e7" poisson="0" thickness="0.003"/>
      <edge equality="true"/>
      <pin id="0"/>
      <contact contype="0" conaffinity="0"/>
    </flexcomp>
  </worldbody>
  <equality>
    <weld body1="link" body2="mass" relpose="0.1 0 0 1 0 0 0"/>
  </equality>
  <actuator>
    <general joint="hinge" gainprm="5" biasprm="0 0 -5" biastype="affine" forcelimited="true" forcerange="-0.3 0.3"/>
    <general joint="slide" gainprm="50" biasprm="0 0 -50" biastype="affine" forcelimited="true" forcerange="-2 2"/>
  </actuator>
</mujoco>
"""


def physics_fingerprint():
    """SHA-256 of the state after 400 steps of ``_PLATFORM_MJCF`` under fixed commands: the platform's arithmetic."""
    m = mujoco.MjModel.from_xml_string(_PLATFORM_MJCF)
    d = mujoco.MjData(m)
    h = hashlib.sha256()
    for k in range(4):
        d.ctrl[:] = (2.0 * (-1) ** k, 0.3 * (-1) ** k)
        mujoco.mj_step(m, d, nstep=100)
        h.update(d.qpos.tobytes())
        h.update(d.qvel.tobytes())
    return h.hexdigest()


@pytest.fixture(scope="module")
def same_platform():
    got = physics_fingerprint()
    if got != PHYSICS_FINGERPRINT:
        pytest.skip(f"the platform's arithmetic differs from the recording platform's ({got[:12]} vs {PHYSICS_FINGERPRINT[:12]}): digests not comparable")


@pytest.mark.parametrize("case", sorted(CASES))
def test_rollout_is_bitwise_that_of_the_recorded_tree(case, same_platform):
    digest, ends = rollout_digest(case)
    want_digest, want_ends = DIGESTS[case]
    assert ends == want_ends  # the same number of episode ends first (a coarse, readable check)
    assert digest == want_digest


@pytest.mark.parametrize("case", sorted(REACH_CASES))
def test_reach_rollout_is_bitwise_that_of_the_recorded_tree(case, same_platform):
    assert rollout_digest(case) == tuple(DIGESTS[case])


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(SLOW_CASES))
def test_long_rollout_is_bitwise_that_of_the_recorded_tree(case, same_platform):
    assert rollout_digest(case) == tuple(DIGESTS[case])


if __name__ == "__main__":  # print the constants to record (run with the tree to record on sys.path)
    import sys

    if sys.argv[1:]:  # only the cases named
        for c in sys.argv[1:]:
            print(f"    {c!r}: {rollout_digest(c)!r},")
        raise SystemExit
    print("PHYSICS_FINGERPRINT =", repr(physics_fingerprint()))
    print("DIGESTS = {")
    for c in {**CASES, **SLOW_CASES}:
        print(f"    {c!r}: {rollout_digest(c)!r},")
    print("}")
