"""Packaging: cheap imports, the analytical module free of simulator imports, assets and agents in the wheel."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _modules_after_import(module: str) -> set[str]:
    code = f"import sys, {module}; print(' '.join(sorted(sys.modules)))"
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, capture_output=True, text=True)
    return set(out.stdout.split())


def test_elastica_is_pure_numpy_scipy():
    loaded = _modules_after_import("softarm_env.elastica")
    assert not {"mujoco", "gymnasium", "matplotlib"} & loaded


def test_package_import_is_cheap():
    loaded = _modules_after_import("softarm_env")
    assert not {"mujoco", "gymnasium", "matplotlib", "torch"} & loaded


def test_stable_baselines3_is_imported_only_with_softarm_env_sb3():
    loaded = _modules_after_import(
        "softarm_env.demo, softarm_env.agent, softarm_env.evaluation, softarm_env.video, softarm_env._vector_worker, "
        "softarm_env.envs"
    )
    assert not {"stable_baselines3", "torch"} & loaded


def test_sb3_subpackage_without_stable_baselines3_names_the_train_extra():
    code = (
        "import sys\n"
        "sys.modules['stable_baselines3'] = None  # import of it raises ImportError\n"
        "try:\n"
        "    import softarm_env.sb3\n"
        "except ImportError as err:\n"
        "    print(err)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, capture_output=True, text=True).stdout
    assert "train" in out and "pip install 'softarm-env[train]'" in out, out


@pytest.mark.parametrize(
    "code",
    [
        "import softarm_env, gymnasium as gym; gym.spec('SoftArmCatapult-v0')",
        "import gymnasium as gym, softarm_env; gym.spec('SoftArmReach-v0')",
        "import gymnasium as gym; gym.make('softarm_env:SoftArmCatapult-v0').close()",
    ],
)
def test_ids_registered_whatever_the_import_order(code):
    """Registration is deferred until Gymnasium's registry loads, in either import order."""
    subprocess.run([sys.executable, "-c", code], cwd=ROOT, check=True, capture_output=True)


def test_wheel_ships_package_and_assets(wheel_names):
    """A non-editable build holds every module and every hand-written MJCF piece of assets/."""
    names = wheel_names
    assets = sorted(p.name for p in (ROOT / "assets").glob("*.xml"))
    assert assets, "assets/ holds no MJCF files"
    for name in assets:
        assert f"softarm_env/assets/{name}" in names
    sources = [p.relative_to(ROOT).as_posix() for p in (ROOT / "softarm_env").rglob("*.py")]
    missing = [s for s in sources if s not in names]
    assert not missing, f"modules missing from the wheel: {missing}"
    # the shipped agents, where the demo of a non-editable install finds them (demo.PACKAGED_AGENTS_DIR)
    models = ROOT / "training" / "models"
    agents = [
        p.relative_to(models).as_posix()
        for n in ("model.zip", "vecnormalize.pkl", "config.yml")
        for p in models.glob(f"*/{n}")
    ]
    assert agents, "training/models holds no agents"
    missing = [a for a in agents if f"softarm_env/agents/{a}" not in names]
    assert not missing, f"agents missing from the wheel: {missing}"
