"""The allocation-light per-step paths of ``ArmModel`` give bitwise the numbers of the plain ones.

``SpringChannel._update_channel`` writes the channel stiffness only where the exit profile is not one
of its two constants (the exit vertex), ``ArmModel._tip_force_moment_about`` reads plain floats, and ``step`` runs
slide="locked" as one ``mj_step(nstep=n)`` call. Each is checked here against the plain
computation it replaces (``np.interp`` over every channel vertex, the numpy-scalar moment
formula, a Python loop of ``mj_step``), with exact equality, because trained agents are shipped
and re-evaluated bit for bit.
"""

import math

import mujoco
import numpy as np
import pytest
from conftest import requires_flex

from softarm_env.models import ArmModel, ArmParams, Damping
from softarm_env.models.params import PRESETS

pytestmark = requires_flex

BASE = PRESETS["catapult_short"]
TIP_MASS = BASE.bending_stiffness / (BASE.gravity * 0.1**2)
L_MID, L_MAX, N_EL = 0.31, 0.42, 10
H = L_MID / (N_EL + 0.5)


@pytest.fixture(scope="module", params=["feed", "free"])
def sleeve_arm(request):
    prm = BASE.replace(length=L_MID, tip_mass=TIP_MASS, damping=Damping(1e-2, 5e-3, 0.0))
    return ArmModel(prm, backend=None, n_elements=N_EL, slide=request.param, rod_length=L_MAX + 2.0 * H)


def _reference_stiffness(arm):
    """k(xi) of every channel vertex the plain way: np.interp over the whole exit-profile table."""
    chan = arm.sleeve
    xi = arm.data.qpos[arm._slide_qadr] - chan._channel_offset
    return np.interp(xi, chan._taper_x, chan._taper_k)


def test_channel_stiffness_bitwise_over_slide_paths(sleeve_arm):
    arm = sleeve_arm
    chan = arm.sleeve
    rng = np.random.default_rng(0)
    q = arm.data.qpos
    h = arm.element_length
    # slow slides (the incremental path), jumps (window changes), and positions on the table nodes
    slow = 0.25 + np.cumsum(rng.normal(0.0, 2e-4, 3000))
    jumps = rng.uniform(0.0, L_MAX + 2.0 * H, 500)
    nodes = (chan._channel_offset[:, None] + chan._taper_x[None, ::7]).ravel()
    nodes = nodes[(nodes >= 0.0) & (nodes <= L_MAX + 2.0 * H)]
    for s in np.concatenate([slow, jumps, nodes, np.nextafter(nodes, 0.0), slow[::-1]]):
        q[arm._slide_qadr] = s
        chan._update_channel()
        got = arm.model.jnt_stiffness[chan._channel_yjnt]
        want = _reference_stiffness(arm)
        assert np.array_equal(got, want), (s, got - want)
    # the profile really varies at the exit vertex: the check above is not between constants
    assert chan._chan_x_hi - chan._chan_x_lo == pytest.approx(h, rel=1e-9)


def test_exit_moment_is_the_plain_numpy_formula(sleeve_arm):
    arm = sleeve_arm
    arm.reset(0.9, length=0.3)
    for _ in range(30):
        arm.step(1)
    d, ta = arm.data, arm._tip_dadr
    g = arm.model.opt.gravity
    c = arm.model.dof_damping[ta]
    fx = arm._tip_mass * (g[0] - d.qacc[ta]) - c * d.qvel[ta]
    fy = arm._tip_mass * (g[1] - d.qacc[ta + 1]) - c * d.qvel[ta + 1]
    p = d.xpos[arm._rod_last]
    assert arm._tip_force_moment_about(0.0, 0.0) == float(p[0] * fy - p[1] * fx)
    assert abs(arm._tip_force_moment_about(0.0, 0.0)) > 0.0


def test_locked_step_is_the_mj_step_loop():
    arm = ArmModel(ArmParams.from_load_ratio(3.0), backend=None, n_elements=8, slide="locked", clamp_control="position")
    arm.reset(0.0)
    arm.set_clamp_target(2.0)
    arm.step(5)
    state = arm.save_state()
    arm.step(17)
    after = arm.save_state()
    arm.restore_state(state)
    for _ in range(17):
        mujoco.mj_step(arm.model, arm.data)
    assert np.array_equal(arm.save_state(), after)
    assert not math.isclose(after[0], state[0])  # time advanced


@pytest.mark.parametrize("slide", ["feed", "free"])
def test_sleeve_step_is_the_plain_per_step_update(slide):
    """step(n) = n x (full channel + exit-force update, mj_step), bitwise, readings included.

    In feed mode the configurational force is not applied, and step() evaluates it before the
    last physics step only: the readings after the step must still be those of the plain loop.
    Two identical fresh models run the same history.
    """
    prm = BASE.replace(length=L_MID, tip_mass=TIP_MASS, damping=Damping(1e-2, 5e-3, 0.0))
    runs = []
    for plain in (False, True):
        arm = ArmModel(prm, backend=None, n_elements=N_EL, slide=slide, rod_length=L_MAX + 2.0 * H)
        arm.reset(0.4, length=0.28)
        arm.set_clamp_target(1.2)
        if slide == "feed":
            arm.set_feed_target(0.33)
        arm.step(25)
        if plain:
            for _ in range(10):
                arm.sleeve._update_channel()
                mujoco.mj_step(arm.model, arm.data)
        else:
            arm.step(10)
        runs.append((arm.save_state(), arm.feed_force(), arm.exit_moment(), arm.configurational_force()))
    got, want = runs
    assert np.array_equal(got[0], want[0])
    assert got[1:] == want[1:]
    assert want[3] > 0.0  # the configurational force is really there


def test_restore_state_is_exact_in_sleeve_modes(sleeve_arm):
    """Two runs from one restored state are identical (the channel stiffness, a model field that
    follows the slide, is brought to the restored slide before mj_forward; it used to keep the
    values of the last step before the restore, and the runs differed by up to 7e-5 in qpos)."""
    arm = sleeve_arm
    arm.reset(0.4, length=0.28)
    arm.set_clamp_target(1.2)
    arm.step(25)
    state = arm.save_state()
    runs = []
    for _ in range(3):
        arm.restore_state(state)
        arm.step(10)
        runs.append(arm.save_state())
    assert np.array_equal(runs[0], runs[1]) and np.array_equal(runs[1], runs[2])
    assert not np.array_equal(runs[0], state)
