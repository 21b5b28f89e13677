"""Physical parameters, model assembly, the ArmModel API and input validation."""

import math

import mujoco
import numpy as np
import pytest

from softarm_env.models import PRESETS, ArmModel, ArmParams, Damping, SimulationDiverged, build_spec, preset
from softarm_env.models.backends import DEFAULT_ELEMENTS, available_backends, resolve_backend


@pytest.fixture(params=available_backends())
def rod_backend(request):
    """Every backend the installed MuJoCo supports (chain, and flex or cable)."""
    return request.param


def test_preset_values_match_design():
    short = preset("catapult_short")
    assert short.youngs_modulus == 2350e6 and short.density == 1180.0
    assert (short.width, short.thickness, short.length) == (0.025, 0.003, 0.345)
    # B = E w t^3 / 12 = 2.35e9 * 0.025 * 2.7e-8 / 12 = 0.13219 N m^2
    assert short.bending_stiffness == pytest.approx(0.1321875, rel=1e-12)
    assert short.critical_load == pytest.approx(math.pi**2 * 0.1321875 / (4 * 0.345**2), rel=1e-12)
    assert preset("sleeve_carbon").youngs_modulus == 80148e6
    assert preset("sleeve_pc_800").length == 0.8 and preset("catapult_long").thickness == 0.00285
    assert set(PRESETS) == {"catapult_short", "catapult_long", "sleeve_pc_550", "sleeve_pc_800", "sleeve_carbon"}


@pytest.mark.parametrize("ratio", [0.469, 1.142, 7.795])
def test_from_load_ratio_and_p(ratio):
    prm = ArmParams.from_load_ratio(ratio, preset="catapult_long")
    assert prm.load_ratio == pytest.approx(ratio, rel=1e-12)
    # p = P l^2 / B = (4 / pi^2) P / Pcr
    assert prm.p == pytest.approx(math.pi**2 / 4 * ratio, rel=1e-12)  # p = P l^2 / B = (pi^2/4) P/Pcr
    q = ArmParams.from_p(2.5, preset="sleeve_pc_800")
    assert q.p == pytest.approx(2.5, rel=1e-12)
    assert q.tip_mass * q.gravity * q.length**2 / q.bending_stiffness == pytest.approx(2.5, rel=1e-12)


def test_tip_damper_eq_12_3():
    prm = ArmParams.from_p(2.0, damping=Damping.tip(0.04))
    expected = 2 * 0.04 * math.sqrt(3 * prm.tip_mass * prm.bending_stiffness / prm.length**3)
    assert prm.tip_damper() == pytest.approx(expected, rel=1e-12)
    assert prm.tip_damper(prm.length / 2) == pytest.approx(expected * 2**1.5, rel=1e-12)
    assert Damping.fe_model() == Damping(1e-2, 5e-3, 0.0)


@pytest.mark.parametrize(
    "field, value",
    [
        ("width", -0.01),
        ("thickness", 0.0),
        ("length", -1.0),
        ("youngs_modulus", float("nan")),
        ("tip_mass", -1.0),
        ("density", 0.0),
        ("gravity", -9.81),
    ],
)
def test_invalid_params_raise_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        preset("catapult_short", **{field: value})


def test_invalid_model_arguments_raise():
    prm = ArmParams.from_load_ratio(1.0)
    with pytest.raises(ValueError, match="preset"):
        ArmParams.from_load_ratio(1.0, preset="nonexistent")
    with pytest.raises(ValueError, match="load_ratio"):
        ArmParams.from_load_ratio(-1.0)
    with pytest.raises(ValueError, match="n_elements"):
        build_spec(prm, n_elements=0)
    with pytest.raises(ValueError, match="n_elements"):
        build_spec(prm, n_elements=-5)
    with pytest.raises(ValueError, match="backend"):
        build_spec(prm, backend="rubber")
    with pytest.raises(ValueError, match="slide"):
        build_spec(prm, slide="sideways")
    with pytest.raises(ValueError, match="clamp_control"):
        build_spec(prm, clamp_control="torque!")
    with pytest.raises(ValueError, match="timestep"):
        build_spec(prm, timestep=0.0)
    other = "cable" if "flex" in available_backends() else "flex"
    with pytest.raises(ValueError, match="backend"):
        resolve_backend(other)


def test_every_element_named_and_two_cameras(rod_backend):
    slide = "locked" if rod_backend == "cable" else "feed"  # the cable has no sleeve modes
    arm = ArmModel(ArmParams.from_load_ratio(1.0), backend=rod_backend, n_elements=6, slide=slide)
    m = arm.model
    cams = {m.camera(i).name for i in range(m.ncam)}
    assert {"side", "track"} <= cams
    for kind, count in (
        (mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu),
        (mujoco.mjtObj.mjOBJ_SENSOR, m.nsensor),
        (mujoco.mjtObj.mjOBJ_EQUALITY, m.neq),
        (mujoco.mjtObj.mjOBJ_SITE, m.nsite),
        (mujoco.mjtObj.mjOBJ_GEOM, m.ngeom),
        (mujoco.mjtObj.mjOBJ_CAMERA, m.ncam),
    ):
        for i in range(count):
            assert mujoco.mj_id2name(m, kind, i), f"unnamed {kind} {i}"
    for i in range(1, m.nbody):
        assert mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, i)


def test_bending_length_is_l_and_default_resolution(rod_backend):
    prm = ArmParams.from_load_ratio(1.0)
    arm = ArmModel(prm, backend=rod_backend)
    assert arm.n_elements == DEFAULT_ELEMENTS[rod_backend]
    # Straight hanging rod: the tip sits at distance l below the clamp point.
    assert arm.tip_position() == pytest.approx([0.0, -prm.length], abs=1e-12)
    # chain: hinge 0 at the clamp point; flex/cable: clamp point at the midpoint of the root edge.
    cells = arm.n_elements if rod_backend == "chain" else arm.n_elements + 0.5
    assert arm.element_length == pytest.approx(prm.length / cells, rel=1e-12)
    assert arm.outer_length() == prm.length


def test_reset_pose_and_servo_targets():
    prm = ArmParams.from_load_ratio(0.5)
    arm = ArmModel(prm, n_elements=8)
    arm.reset(alpha=math.pi / 2)
    assert arm.clamp_angle() == pytest.approx(math.pi / 2)
    assert arm.tip_position() == pytest.approx([prm.length, 0.0], abs=1e-12)
    with pytest.raises(ValueError, match="slide='feed'"):
        arm.set_feed_target(0.3)
    with pytest.raises(ValueError, match="length"):
        arm.reset(length=0.2)


def test_release_tip_frees_the_mass():
    prm = ArmParams.from_load_ratio(0.5)
    arm = ArmModel(prm, n_elements=8)
    arm.reset(alpha=0.0)
    arm.release_tip()
    assert not arm.tip_attached()
    arm.step(50)  # 0.1 s of free fall: y = -l - g t^2 / 2, to the O(g t h) lag of a first-order step
    t, h = arm.time, arm.timestep
    assert arm.tip_position()[1] == pytest.approx(-prm.length - 0.5 * prm.gravity * t**2, abs=prm.gravity * t * h)


def test_divergence_is_detected_not_returned_as_nan():
    prm = ArmParams.from_load_ratio(0.5)
    arm = ArmModel(prm, n_elements=8)
    arm.reset(alpha=0.3)
    arm.data.qvel[:] = np.nan  # a blown-up state: MuJoCo flags it and resets
    arm.step()
    assert arm.is_unstable()
    with pytest.raises(SimulationDiverged, match="diverged"):
        arm.check()


def test_save_restore_state_is_exact():
    arm = ArmModel(ArmParams.from_load_ratio(2.0), n_elements=8)
    arm.reset(alpha=0.5)
    arm.step(20)
    s = arm.save_state()
    arm.step(30)
    tip_a = arm.tip_position()
    arm.restore_state(s)
    arm.step(30)
    assert np.array_equal(arm.tip_position(), tip_a)


def test_velocity_servo_and_torque_limit():
    prm = ArmParams.from_load_ratio(0.5, damping=Damping(1e-2, 5e-3, 1.0))
    arm = ArmModel(prm, n_elements=8, clamp_control="velocity")
    arm.reset(alpha=0.0)
    arm.set_clamp_target(0.5)  # rad/s
    arm.step(500)  # 1 s
    assert arm.clamp_velocity() == pytest.approx(0.5, rel=2e-2)
    # A torque limit below the load moment: the motor saturates at it and the arm falls back.
    limit = 0.2 * prm.load * prm.length
    weak = ArmModel(prm, n_elements=8, clamp_torque_limit=limit)
    weak.reset(alpha=math.pi / 2)
    weak.step(500)
    assert weak.clamp_torque() == pytest.approx(limit, rel=1e-9)
    assert weak.clamp_angle() < math.pi / 2 - 0.05


def test_feed_servo_moves_the_outer_length(rod_backend):
    if rod_backend == "cable":
        pytest.skip("the cable backend has no sleeve modes")
    prm = ArmParams.from_p(1.0, damping=Damping(1e-2, 5e-3, 1.0))
    arm = ArmModel(prm, backend=rod_backend, n_elements=10, slide="feed")
    arm.reset(alpha=0.0)  # hanging down
    target = 0.8 * prm.length
    arm.set_feed_target(target)
    arm.step(1000)
    assert arm.outer_length() == pytest.approx(target, abs=1e-3 * prm.length)
    # Hanging straight: the feed motor carries the weight, F = -P (outward axis points down).
    assert arm.feed_force() == pytest.approx(-prm.load, rel=1e-2)
    assert arm.tip_position() == pytest.approx([0.0, -target], abs=1e-3 * prm.length)


def test_set_tip_mass_changes_the_load_in_place():
    prm = ArmParams.from_load_ratio(1.0, damping=Damping(1e-2, 5e-3, 1.0))
    arm = ArmModel(prm, n_elements=8)
    arm.set_tip_mass(2.0 * prm.tip_mass)
    assert arm.params.load_ratio == pytest.approx(2.0, rel=1e-12)
    ref = ArmModel(ArmParams.from_load_ratio(2.0, damping=Damping(1e-2, 5e-3, 1.0)), n_elements=8)
    for a in (arm, ref):
        a.reset(alpha=math.pi / 2)
        a.step(300)
    assert arm.tip_position() == pytest.approx(ref.tip_position(), abs=2e-3 * prm.length)
    with pytest.raises(ValueError, match="mass"):
        arm.set_tip_mass(-1.0)
