"""Shared fixtures of the MuJoCo model tests (models / experiments)."""

import pytest

from softarm_env.models import backends


def _has_backend(name):
    return name in backends.available_backends()


requires_flex = pytest.mark.skipif(not _has_backend("flex"), reason="flex rods need MuJoCo >= 4")
requires_cable = pytest.mark.skipif(not _has_backend("cable"), reason="composite cable needs MuJoCo 3.x")
