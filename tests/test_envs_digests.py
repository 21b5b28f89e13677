"""Seeded env rollouts give exactly the recorded results: bit for bit where the platform's
arithmetic is the recording platform's, within a tolerance elsewhere.

Long seeded rollouts through ``gym.make`` (time limits, resets, throws and landings, injection
and ejection) are reduced to a SHA-256 of everything an agent or a logger sees: the observation
bytes, the reward's bits, terminated/truncated, and every info key with its value's type and
exact bits (arrays: dtype, shape, bytes; floats: ``float.hex``), reset infos included. The
digests pin the physics and the task code: a change of any value, type or key fails here, and a
deliberate change of the physics re-records them (and ``VALUES``).

MuJoCo's arithmetic is only reproducible on the same floating-point platform, so the digests are
checked only where a platform fingerprint (a small MJCF model of this file's own, stepped by bare
``mj_step`` calls, the numpy, BLAS, scipy.special and libm functions the envs call, and the CPU
features numpy detects) matches the one recorded beside them; elsewhere that test is skipped,
saying so (MuJoCo 4.1.0 gives another fingerprint than the pinned 4.0.1). The fingerprint model
does not depend on the project's code, so a change of the project's physics fails here rather
than skips.

On every platform, the same rollouts are also compared with recorded numbers (``VALUES``: episode
ends, returns, the final tip position and observation entries) to ``RTOL``, so that other CPUs
still check the physics.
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

# Recorded on x86_64 (AMD EPYC, AVX2, no AVX-512), mujoco 4.0.1, numpy 2.4. Matching MuJoCo
# fingerprints alone proved not enough (two machines differed in the Reach digests): the
# fingerprint also covers the library arithmetic and the CPU features.
PHYSICS_FINGERPRINT = "0ab66a4e4e0ca21771d7b328b81c6b302159f1312fe5b1117a9149d0544ea961"
DIGESTS = {  # case: (digest, episode ends)
    "catapult": ("8e80cbcf3eaff08ee9fa5925cef2418f56bf00696cf8b14b5da3c2d0a2d2f7f2", 53),
    "catapult_aids": ("e658cb9cf53a330348009ebd221def532c0cc18d2d0bf3fc2cc5bbb40f76a995", 23),
    "catapult_ratios": ("2669f7efdff127c3e7fb8469a787709a8f6b8bdeeb1edecdd4658cc4d3bb9627", 17),
    "sleeve": ("c3672d78c1978d9833dddd0b507ff0286b2bff2ef1d7ba5a599d7a624077fa21", 20),
    "sleeve_wide": ("5e8c33e9e9bb0dc053d853fcbe16b44a2adb0b277b43220cd9b08c6e909c393c", 11),  # one divergence
    "catapult_long": ("907d70f83bb40a06654b0be5ac0d42a6b5bed983a1e4e38e8c9f214f91f71eee", 320),
    "sleeve_long": ("6fba0ceaad1e28002f60504f55f79c82a5f9f41a7080fbf8875352b6aa829065", 134),
    "reach": ("fb6771a469947124d954153e06ef4a45c3292ded275b176812f8dc16dbaa727b", 4),
    "reach_setpoint": ("09d2972e15b75dd9767c5d1072f365daf15e1485bd94394fcf7254417586b781", 3),
    "reach_optimal": ("10f1c833ef437b3ce6d8314e554fe700d9ec5fed1f19da08c572f4b19c5255f9", 3),
    "reach_mixed": ("9efd5485fc3cc3a0125c3ed0d9c07756fffefd85d2de4f1e06b034d22a5e4720", 3),
    "catapult_v1": ("cf9863dd0f4a2867ab19c68c29adada3f0402ca011ae30164b28a198e51e7630", 34),
    "reach_v1": ("ffe94b3d998cea2fb89d5e51955bb95f3c0f65bf45e66a00e45f81894100341a", 3),
    "sleeve_v1": ("5b9fc216c3bd89f934a4ec6b232eba0bd70c9e83c9245c408fc6617094c7c7f6", 4),
}

CASES = {
    # case: (env id, env kwargs, steps, seed)
    "catapult": ("SoftArmCatapult-v0", {}, 1000, 3),
    "catapult_aids": (
        "SoftArmCatapult-v0",
        dict(
            fast_flight=True,
            start_wind_up=1.2,
            landing_shaping_weight=0.5,
            snap_shaping_weight=0.3,
            energy_shaping_weight=0.2,
        ),
        150,
        4,
    ),
    "catapult_ratios": ("SoftArmCatapult-v0", dict(load_ratio_range=(0.5, 8.0), snap_shaping_weight=0.3), 400, 6),
    "sleeve": ("SoftArmSleeve-v0", {}, 1000, 5),
    "sleeve_wide": ("SoftArmSleeve-v0", dict(p_range=(0.5, 6.0), length_limits=(0.1, 1.95)), 400, 8),
}
# Reach cases, checked by their own test.
REACH_CASES = {
    "reach": ("SoftArmReach-v0", {}, 800, 3),
    "reach_setpoint": ("SoftArmReach-v0", dict(action_mode="setpoint"), 600, 4),
    "reach_optimal": ("SoftArmReach-v0", dict(target_mode="optimal"), 600, 5),
    "reach_mixed": ("SoftArmReach-v0", dict(target_mode="mixed"), 600, 6),
}
# The -v1 ids at their registered defaults (chain rod, ideal sleeve, synchronous observations).
V1_CASES = {
    "catapult_v1": ("SoftArmCatapult-v1", {}, 600, 3),
    "reach_v1": ("SoftArmReach-v1", {}, 600, 3),
    "sleeve_v1": ("SoftArmSleeve-v1", {}, 600, 5),
}
SLOW_CASES = {
    "catapult_long": ("SoftArmCatapult-v0", {}, 6000, 13),
    "sleeve_long": ("SoftArmSleeve-v0", {}, 6000, 15),
}


# rollout_values of each case, recorded where the digests were (their tree and platform).
# RTOL: a velocity kick of 1e-13 m/s to every dof at every reset (1e3 times the round-off of these
# velocities) moved every value below by at most 4e-10 relative (the float32 observations not at
# all): 1e-6 leaves a factor of 1e3 for another CPU's round-off (and BLAS/libm kernels) to grow
# through a rollout, while a change of the physics or of a reward moves these numbers by far more
# (a change of the rod model moved the sleeve's episode ends from 20 to 15). ATOL [m, reward
# units] is for values near zero, where a relative tolerance means nothing.
RTOL, ATOL = 1e-6, 1e-9
VALUES = {  # case: rollout_values(case) on the digests' recording platform
    "catapult": {
        "ends": 53,
        "return": 2.5434791933424923,
        "first_return": -0.04812631575441106,
        "tip": [-0.002229179756962846, -0.34449342976901975],
        "obs": [-0.006461390759795904, -0.998531699180603, 0.05129372701048851, -0.004559692461043596],
    },
    "catapult_aids": {
        "ends": 23,
        "return": -6.493275984745903,
        "first_return": 0.10944021098737775,
        "tip": [-0.34100143971490143, -0.03010904434577079],
        "obs": [-0.9884099960327148, -0.08727259188890457, 0.06644807755947113, -1.7063710689544678],
    },
    "catapult_ratios": {
        "ends": 17,
        "return": 0.5233353668486013,
        "first_return": -0.010409080924655707,
        "tip": [0.0041241550836402996, -0.6006544824864981],
        "obs": [0.01195407286286354, -1.7410274744033813, 0.005965312477201223, -1.162333369255066],
    },
    "reach": {
        "ends": 4,
        "return": -264.8907045124406,
        "first_return": -42.91358877433161,
        "tip": [-0.006863616488327118, -0.2779423938848556],
        "obs": [-0.01634194329380989, -0.6617676019668579, -0.01835215836763382, 0.03715265169739723],
    },
    "reach_mixed": {
        "ends": 3,
        "return": -395.8005605467795,
        "first_return": -83.03370575376003,
        "tip": [0.06251680464899102, -0.4026405643552695],
        "obs": [0.14884953200817108, -0.9586679935455322, 0.02789977937936783, -0.0170994084328413],
    },
    "reach_optimal": {
        "ends": 3,
        "return": -466.8764263072871,
        "first_return": -173.9555658039334,
        "tip": [0.04640114134830255, -0.3812902986303814],
        "obs": [0.11047890782356262, -0.9078340530395508, 0.024011580273509026, 0.03174537792801857],
    },
    "reach_setpoint": {
        "ends": 3,
        "return": -324.2648299953276,
        "first_return": -138.6256144936924,
        "tip": [0.009728293416991333, -0.30300828371194033],
        "obs": [0.0231626033782959, -0.7214483022689819, 0.0380428321659565, -0.11664367467164993],
    },
    "sleeve": {
        "ends": 20,
        "return": 506.4532836864213,
        "first_return": 13.629635491890209,
        "tip": [0.684932305913654, -0.2653151601063953],
        "obs": [1.4830989837646484, 0.6983155608177185, 0.4718795120716095, 0.8816630244255066],
    },
    "sleeve_wide": {
        "ends": 11,
        "return": -1517.4705477916714,
        "first_return": 17.051807886658374,
        "tip": [0.34296341141953446, 0.4292774748391604],
        "obs": [0.998808741569519, -0.026817813515663147, 0.7944466471672058, 0.6073339581489563],
    },
    "catapult_v1": {
        "ends": 34,
        "return": 0.23833419709475945,
        "first_return": -0.033397612542560906,
        "tip": [0.004436385330919604, -0.41567530430093463],
        "obs": [0.012859088368713856, -1.2048559188842773, 0.0010005348594859242, -0.6358169913291931],
    },
    "reach_v1": {
        "ends": 3,
        "return": -694.452782552279,
        "first_return": -75.52577545718334,
        "tip": [0.06365006089066551, -0.38006082504672545],
        "obs": [0.14144457876682281, -0.8445796370506287, 0.006137376185506582, -0.11531152576208115],
    },
    "sleeve_v1": {
        "ends": 4,
        "return": 444.6678742128992,
        "first_return": 24.46472342671324,
        "tip": [0.14257784180223615, 0.3902833763994734],
        "obs": [0.7569996118545532, -0.1339351385831833, 0.8752555847167969, 0.48366066813468933],
    },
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


def _rollout(case):
    """The seeded rollout of ``case``: yields ``(obs, info)`` after each reset and
    ``(obs, reward, terminated, truncated, info)`` after each step."""
    env_id, kwargs, steps, seed = {**CASES, **SLOW_CASES, **REACH_CASES, **V1_CASES}[case]
    env = gym.make(env_id, **kwargs)
    try:
        yield env.reset(seed=seed)
        for a in _actions(env_id, env.action_space, np.random.default_rng(seed), steps):
            out = env.step(a)
            yield out
            if out[2] or out[3]:
                yield env.reset()
    finally:
        env.close()


def rollout_digest(case):
    """SHA-256 hex digest of a seeded rollout of ``case`` and its episode ends (see the module docstring)."""
    h = hashlib.sha256()
    ends = 0
    for event in _rollout(case):
        for v in event:
            _feed(h, v)
        ends += len(event) == 5 and (event[2] or event[3])
    return h.hexdigest(), int(ends)


def rollout_values(case):
    """Numbers of the seeded rollout of ``case``: episode ends, total and first-episode return,
    and the tip position [m] and first observation entries after the last step."""
    ends, total, first = 0, 0.0, None
    for event in _rollout(case):
        if len(event) == 2:
            continue
        obs, reward, terminated, truncated, info = event
        total += float(reward)
        if terminated or truncated:
            ends += 1
            first = total if first is None else first
    return {
        "ends": ends,
        "return": total,
        "first_return": total if first is None else first,
        "tip": [float(v) for v in info["tip_position"]],
        "obs": [float(v) for v in obs[:4]],
    }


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
    <flexcomp name="cable" type="grid" count="6 1 1" spacing="0.03 0.03 0.03" pos="0 -0.2 0" dim="1"
              radius="0.003" mass="0.02">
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
    a = x[: 37 * 27].reshape(37, 27)
    square = a[:27] + 30.0 * np.eye(27)
    for y in (
        np.sin(x),
        np.cos(x),
        np.tan(x),
        np.exp(x),
        np.log(np.abs(x)),
        np.sqrt(np.abs(x)),
        np.hypot(x, x[::-1]),
        np.arctan2(x, x[::-1]),
        np.arcsin(u),
        np.cosh(x),
        np.cbrt(x),
        np.power(np.abs(x), 1.5),
        x @ x[::-1],
        a @ x[:27],
        a.T @ a,
        np.linalg.solve(square, x[:27]),
        special.ellipk(m),
        special.ellipkm1(1.0 - m),
        special.ellipe(m),
        special.ellipkinc(x, m),
        special.ellipeinc(x, m),
        *special.ellipj(x, m),
        np.array([f(v) for f in (math.sin, math.cos, math.exp, math.log1p) for v in np.abs(x[:64])]),
        np.array(
            [
                math.atan2(p, q) + math.hypot(p, q) + math.sqrt(abs(p)) + math.asin(p / 3.0)
                for p, q in zip(x[:64], x[64:128])
            ]
        ),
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
        pytest.skip(
            "the platform's arithmetic differs from the recording platform's "
            f"({got[:12]} vs {PHYSICS_FINGERPRINT[:12]}): digests not comparable"
        )


@pytest.mark.parametrize("case", sorted(CASES))
def test_rollout_is_bitwise_that_of_the_recorded_tree(case, same_platform):
    digest, ends = rollout_digest(case)
    want_digest, want_ends = DIGESTS[case]
    assert ends == want_ends  # the same number of episode ends first (a coarse, readable check)
    assert digest == want_digest


@pytest.mark.parametrize("case", sorted(REACH_CASES))
def test_reach_rollout_is_bitwise_that_of_the_recorded_tree(case, same_platform):
    assert rollout_digest(case) == tuple(DIGESTS[case])


@pytest.mark.parametrize("case", sorted(V1_CASES))
def test_v1_rollout_is_bitwise_that_of_the_recorded_tree(case, same_platform):
    assert rollout_digest(case) == tuple(DIGESTS[case])


@pytest.mark.parametrize("case", sorted({**CASES, **REACH_CASES, **V1_CASES}))
def test_rollout_gives_the_recorded_numbers_on_any_platform(case):
    got, want = rollout_values(case), VALUES[case]
    assert set(got) == set(want)
    assert got["ends"] == want["ends"]
    for key in ("return", "first_return", "tip", "obs"):
        np.testing.assert_allclose(got[key], want[key], rtol=RTOL, atol=ATOL, err_msg=f"{case}: {key}")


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
    print("VALUES = {")
    for c in sorted({**CASES, **REACH_CASES}):
        print(f"    {c!r}: {rollout_values(c)!r},")
    print("}")
