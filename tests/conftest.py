"""Shared fixtures of the tests: MuJoCo backends of the model tests, and the wheel of the checkout."""

import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from softarm_env.models import backends


def _has_backend(name):
    return name in backends.available_backends()


requires_flex = pytest.mark.skipif(not _has_backend("flex"), reason="flex rods need MuJoCo >= 4")
requires_cable = pytest.mark.skipif(not _has_backend("cable"), reason="composite cable needs MuJoCo 3.x")


@pytest.fixture(scope="session")
def wheel_names(tmp_path_factory):
    """The file names inside a non-editable wheel of the checkout, built once for every test that reads it."""
    out = tmp_path_factory.mktemp("wheel")
    root = Path(__file__).resolve().parents[1]
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(root)],
        check=True,
        capture_output=True,
    )
    (wheel,) = out.glob("softarm_env-*.whl")
    return set(zipfile.ZipFile(wheel).namelist())
