"""MuJoCo models of the soft arm: physical parameters, rod backends and the ArmModel API.

Public API::

    ArmParams, Damping, PRESETS, preset        # physical parameters (params.py)
    ArmModel, SimulationDiverged               # compiled model + named physics queries (arm.py)
    build_spec, asset_text                     # MjSpec assembly from assets/ (builder.py)
    resolve_backend, available_backends, DEFAULT_ELEMENTS   # rod backends (backends.py)

See the docstring of ``softarm_env.models.arm`` for frames, signs and the query methods.
"""

from .arm import ArmModel, SimulationDiverged
from .backends import BACKENDS, DEFAULT_ELEMENTS, available_backends, resolve_backend
from .builder import CONTROL_MODES, SLIDE_MODES, asset_text, build_spec
from .params import PRESETS, ArmParams, Damping, preset

__all__ = [
    "ArmModel",
    "SimulationDiverged",
    "ArmParams",
    "Damping",
    "PRESETS",
    "preset",
    "build_spec",
    "asset_text",
    "BACKENDS",
    "DEFAULT_ELEMENTS",
    "available_backends",
    "resolve_backend",
    "SLIDE_MODES",
    "CONTROL_MODES",
]
