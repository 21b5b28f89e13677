"""The assembled model as MJCF: ``env.unwrapped.to_xml()`` and ``softarm model``.

The written file is loaded with ``mujoco.MjModel.from_xml_path`` and compared with the env's own
model: nq, nv, nu, body masses and joint stiffnesses, and a passive rollout of 100 physics steps
from the env's state (the env's model stepped with plain ``mj_step``, as the file would be in
MuJoCo's tools), which must stay within 1e-6 l. Runs under MuJoCo 3 as well
(scripts/test_mujoco3.sh).
"""

import gymnasium as gym
import mujoco
import numpy as np
import pytest

import softarm_env  # noqa: F401  (registers the ids)
from softarm_env.cli import main as cli_main
from softarm_env.cli import parse_key_values
from softarm_env.envs import ENV_IDS
from softarm_env.models.export import EXPORT_KEY

V1_IDS = [e for e in ENV_IDS if e.endswith("-v1")]
TIP_JOINTS = {"tip_x", "tip_y", "tip_z", "tip_rot"}


def _env_after_steps(env_id, seed=3, steps=5, **kwargs):
    env = gym.make(env_id, **kwargs)
    env.reset(seed=seed)
    env.action_space.seed(seed)
    for _ in range(steps):
        env.step(env.action_space.sample())
    return env


def _by_name(model, objtype, values):
    n = {mujoco.mjtObj.mjOBJ_BODY: model.nbody, mujoco.mjtObj.mjOBJ_JOINT: model.njnt}[objtype]
    return {mujoco.mj_id2name(model, objtype, i): values[i] for i in range(n)}


def _model_arrays(m):
    return {f: getattr(m, f).copy() for f in ("body_mass", "body_inertia", "jnt_stiffness", "dof_damping", "eq_data")}


def _written(env, tmp_path):
    path = tmp_path / "arm.xml"
    text = env.unwrapped.to_xml(path)
    assert path.read_text() == text
    return path, text, mujoco.MjModel.from_xml_path(str(path))


def _check_structure(m, m2):
    assert (m2.nq, m2.nv, m2.nu) == (m.nq, m.nv, m.nu)
    mass, mass2 = (_by_name(x, mujoco.mjtObj.mjOBJ_BODY, x.body_mass) for x in (m, m2))
    assert mass.keys() == mass2.keys()
    for name, value in mass.items():
        assert mass2[name] == pytest.approx(value, rel=1e-6, abs=0.0), name
    k, k2 = (_by_name(x, mujoco.mjtObj.mjOBJ_JOINT, x.jnt_stiffness) for x in (m, m2))
    assert set(k) - {"tip_free"} == set(k2) - TIP_JOINTS  # the tip's free joint is split (export.py)
    for name in set(k) - {"tip_free"}:
        assert k2[name] == pytest.approx(k[name], rel=1e-6, abs=0.0), name
    assert all(k2[name] == 0.0 for name in TIP_JOINTS) and k["tip_free"] == 0.0


@pytest.mark.parametrize("env_id", V1_IDS)
def test_written_model_is_the_envs_model(env_id, tmp_path):
    env = _env_after_steps(env_id)
    arm = env.unwrapped.arm
    before = _model_arrays(arm.model)
    path, text, m2 = _written(env, tmp_path)
    m = arm.model
    # the export changes neither the env's model nor its state
    for f, v in _model_arrays(m).items():
        assert np.array_equal(v, before[f]), f
    _check_structure(m, m2)
    assert "file=" not in text  # built-in textures only: the file stands alone

    # Passive rollout (ctrl 0) from the env's state: the env's model stepped by MuJoCo alone (no
    # exit force in qfrc_applied, no warm start), against the file.
    d1 = mujoco.MjData(m)
    for field in ("qpos", "qvel", "act", "ctrl", "eq_active"):
        getattr(d1, field)[:] = getattr(arm.data, field)
    d1.time = arm.data.time
    d2 = mujoco.MjData(m2)
    mujoco.mj_resetDataKeyframe(m2, d2, mujoco.mj_name2id(m2, mujoco.mjtObj.mjOBJ_KEY, EXPORT_KEY))
    assert np.array_equal(d2.qpos, d1.qpos) and np.array_equal(d2.qvel, d1.qvel)
    assert np.array_equal(d2.ctrl, d1.ctrl)
    d1.ctrl[:] = 0.0
    d2.ctrl[:] = 0.0
    ell = arm.params.length
    worst = 0.0
    moved = 0.0
    mujoco.mj_forward(m, d1)
    x0 = d1.xpos.copy()
    for _ in range(100):
        mujoco.mj_step(m, d1)
        mujoco.mj_step(m2, d2)
        worst = max(worst, float(np.abs(d1.xpos - d2.xpos).max()) / ell)
        moved = max(moved, float(np.abs(d1.xpos - x0).max()) / ell)
    assert worst < 1e-6, worst
    assert moved > 1e-4  # the rollout does move the rod (the comparison is not of two resting models)
    env.close()


def test_the_comment_says_what_the_file_cannot_hold(tmp_path):
    sleeve = _env_after_steps("SoftArmSleeve-v1", steps=1)
    _, text, _ = _written(sleeve, tmp_path)
    head = text.split("-->", 1)[0]
    assert text.startswith("<!--") and "SoftArmSleeve-v1" in head
    assert "Ideal sleeve" in head and "M_e^2/(2B)" in head and "Tip damper" not in head
    sleeve.unwrapped.arm.set_tip_damping_ratio(0.04)  # the damper of eq. 12.3 follows l: said so
    assert "Tip damper" in sleeve.unwrapped.to_xml().split("-->", 1)[0]
    assert "tip_x, tip_y, tip_z" in head and mujoco.__version__ in head
    catapult = _env_after_steps("SoftArmCatapult-v1", steps=1)
    head = catapult.unwrapped.to_xml().split("-->", 1)[0]
    assert "Ideal sleeve" not in head and "feed_motor" not in head and "tip_weld" in head
    assert "--" not in head[4:]  # a valid XML comment


def test_released_tip_is_written_inactive():
    env = _env_after_steps("SoftArmCatapult-v1", steps=0)
    env.unwrapped.arm.release_tip()
    m2 = mujoco.MjModel.from_xml_string(env.unwrapped.to_xml())
    assert not m2.eq_active0[mujoco.mj_name2id(m2, mujoco.mjtObj.mjOBJ_EQUALITY, "tip_weld")]


@pytest.mark.parametrize("env_id", [e for e in ENV_IDS if e.endswith("-v0")])
def test_v0_models_are_written(env_id, tmp_path):
    """The -v0 rods (flex; cable on MuJoCo 3) load with the same sizes, masses and stiffnesses."""
    if int(mujoco.__version__.split(".")[0]) < 4 and env_id != "SoftArmCatapult-v0":
        pytest.skip("MuJoCo 3's -v0 rod (the cable) has no sliding sleeve: this id does not build there")
    env = _env_after_steps(env_id, steps=2)
    _, text, m2 = _written(env, tmp_path)
    _check_structure(env.unwrapped.arm.model, m2)
    head = text.split("-->", 1)[0]
    if env.unwrapped.arm.backend == "flex":
        assert "Flex rod" in head
        assert ("Sleeve channel" in head) == (env_id != "SoftArmCatapult-v0")  # the sliding rods have one


def test_softarm_model_command(tmp_path, capsys):
    out = tmp_path / "sub" / "reach.xml"
    code = cli_main(["model", "SoftArmReach-v1", "--env-kwargs", "n_elements=12", "--xml", str(out), "--seed", "4"])
    assert code == 0
    assert f"python -m mujoco.viewer --mjcf={out}" in capsys.readouterr().out
    m2 = mujoco.MjModel.from_xml_path(str(out))
    ref = gym.make("SoftArmReach-v1", n_elements=12)
    ref.reset(seed=4)
    _check_structure(ref.unwrapped.arm.model, m2)
    assert "'n_elements': 12" in out.read_text().split("-->", 1)[0]


def test_softarm_model_command_refuses_bad_input(tmp_path, capsys):
    sleeve = ["model", "SoftArmSleeve-v1", "--env-kwargs"]
    assert cli_main([*sleeve, "p_range", "--xml", str(tmp_path / "a.xml")]) == 2
    assert "key=value" in capsys.readouterr().err
    assert cli_main([*sleeve, "p_range=[-1,2]", "--xml", str(tmp_path / "b.xml")]) == 2
    assert "p_range" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        cli_main(["model", "NoSuchEnv-v0", "--xml", str(tmp_path / "c.xml")])
    assert not list(tmp_path.iterdir())


def test_parse_key_values():
    assert parse_key_values(["a=3", "b=[0.2, 0.4]", "c=true", "d=chain", "e=null", "f=x=y"], "--kw") == {
        "a": 3,
        "b": [0.2, 0.4],
        "c": True,
        "d": "chain",
        "e": None,
        "f": "x=y",
    }
    with pytest.raises(ValueError, match="--kw"):
        parse_key_values(["=3"], "--kw")
