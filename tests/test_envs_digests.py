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
``mj_step`` calls, the numpy, BLAS, scipy.special and libm functions the envs call, and the CPU
features numpy detects) matches the one recorded beside them; elsewhere the test is skipped, saying
so (MuJoCo 4.1.0 gives another fingerprint than the pinned 4.0.1). The fingerprint model does not
depend on the project's code, so a change of the project's physics fails here rather than skips.
"""

from __future__ import annotations

import hashlib
import math
import struct

import gymnasium as gym
import mujoco
import numpy as np
import pytest
from numpy._core._multiarray_umath import __cpu_features__
from scipy import special

import softarm_env  # noqa: F401  (registers the ids)

# Recorded with HEAD b443663 (the tree before session 3's changes), x86_64, mujoco 4.0.1, numpy 2.4;
# re-recorded in session 4 after one deliberate physics change, the servo armature of
# builder._servo_armature (the saturated servos chattered between their force limits) and the
# Reach feed's capped return speed: every other change since is checked against these.
# Session 5 found a machine (AMD EPYC, AVX2, no AVX-512) on which session 4's tree (600455a)
# gave other digests than its recording machine although the MuJoCo part of the fingerprint
# matched; the fingerprint now also covers the library arithmetic and the CPU features, and the
# digests below are those of session 4's tree (87c503c) recomputed on that machine.
PHYSICS_FINGERPRINT = "0ab66a4e4e0ca21771d7b328b81c6b302159f1312fe5b1117a9149d0544ea961"
DIGESTS = {  # case: (digest, episode ends)
    "catapult": ("8e80cbcf3eaff08ee9fa5925cef2418f56bf00696cf8b14b5da3c2d0a2d2f7f2", 53),
    "catapult_aids": ("e658cb9cf53a330348009ebd221def532c0cc18d2d0bf3fc2cc5bbb40f76a995", 23),
    "catapult_ratios": ("2669f7efdff127c3e7fb8469a787709a8f6b8bdeeb1edecdd4658cc4d3bb9627", 17),
    "sleeve": ("c3672d78c1978d9833dddd0b507ff0286b2bff2ef1d7ba5a599d7a624077fa21", 20),
    "sleeve_wide": ("5e8c33e9e9bb0dc053d853fcbe16b44a2adb0b277b43220cd9b08c6e909c393c", 11),  # one divergence
    "catapult_long": ("907d70f83bb40a06654b0be5ac0d42a6b5bed983a1e4e38e8c9f214f91f71eee", 320),
    "sleeve_long": ("6fba0ceaad1e28002f60504f55f79c82a5f9f41a7080fbf8875352b6aa829065", 134),
    # Reach: first recorded with session 3's reach.py (its reward terms and action modes settled then)
    "reach": ("fb6771a469947124d954153e06ef4a45c3292ded275b176812f8dc16dbaa727b", 4),
    "reach_setpoint": ("09d2972e15b75dd9767c5d1072f365daf15e1485bd94394fcf7254417586b781", 3),
    "reach_optimal": ("10f1c833ef437b3ce6d8314e554fe700d9ec5fed1f19da08c572f4b19c5255f9", 3),
    "reach_mixed": ("9efd5485fc3cc3a0125c3ed0d9c07756fffefd85d2de4f1e06b034d22a5e4720", 3),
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


def _feed_library_arithmetic(h):
    """Hash the numpy, BLAS/LAPACK, scipy.special and libm functions the envs and the elastica call,
    on fixed inputs.

    MuJoCo is not the only platform-dependent arithmetic: numpy picks its transcendental kernels and
    OpenBLAS its matrix kernels by the CPU at run time (SIMD bodies and tails: hence odd sizes), and
    scipy and libm have their own builds. Two machines whose MuJoCo fingerprints matched gave
    different Reach digests, so the CPU features numpy detected are hashed too.
    """
    h.update(",".join(sorted(k for k, on in __cpu_features__.items() if on)).encode())
    x = np.random.default_rng(0).uniform(-3.0, 3.0, 1031)
    m = np.abs(x) / 3.0 * 0.999  # elliptic parameters in [0, 1)
    u = x / 3.0
    a = x[:37 * 27].reshape(37, 27)
    square = a[:27] + 30.0 * np.eye(27)
    for y in (
        np.sin(x), np.cos(x), np.tan(x), np.exp(x), np.log(np.abs(x)), np.sqrt(np.abs(x)), np.hypot(x, x[::-1]),
        np.arctan2(x, x[::-1]), np.arcsin(u), np.cosh(x), np.cbrt(x), np.power(np.abs(x), 1.5),
        x @ x[::-1], a @ x[:27], a.T @ a, np.linalg.solve(square, x[:27]),
        special.ellipk(m), special.ellipkm1(1.0 - m), special.ellipe(m),
        special.ellipkinc(x, m), special.ellipeinc(x, m), *special.ellipj(x, m),
        np.array([f(v) for f in (math.sin, math.cos, math.exp, math.log1p) for v in np.abs(x[:64])]),
        np.array([math.atan2(p, q) + math.hypot(p, q) + math.sqrt(abs(p)) + math.asin(p / 3.0) for p, q in zip(x[:64], x[64:128])]),
    ):
        h.update(np.ascontiguousarray(y).tobytes())


def physics_fingerprint():
    """SHA-256 of the state after 400 steps of ``_PLATFORM_MJCF`` under fixed commands, and of the
    library functions of ``_feed_library_arithmetic``: the platform's arithmetic."""
    m = mujoco.MjModel.from_xml_string(_PLATFORM_MJCF)
    d = mujoco.MjData(m)
    h = hashlib.sha256()
    for k in range(4):
        d.ctrl[:] = (2.0 * (-1) ** k, 0.3 * (-1) ** k)
        mujoco.mj_step(m, d, nstep=100)
        h.update(d.qpos.tobytes())
        h.update(d.qvel.tobytes())
    _feed_library_arithmetic(h)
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
