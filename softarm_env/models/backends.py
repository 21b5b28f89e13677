"""Rod backends: which MuJoCo element models the elastic strip, and their default resolution.

* ``chain`` (MuJoCo 3 and 4): rigid segments joined by hinges about the plane normal, each hinge a
  bending spring (``builder._add_chain``); what MuJoCo 3's composite cable was, in plain MjSpec.
* ``flex``  (MuJoCo >= 4): a 1D ``flexcomp`` discrete elastic rod with ``<elasticity section="box">``
  and inextensible edges (``<edge equality="true"/>``), integrated by the ``discrete`` integrator.
* ``cable`` (MuJoCo 3.x): the composite cable with the ``mujoco.elasticity.cable`` plugin.

``backend="auto"`` picks ``chain`` on either MuJoCo major version. ``backend=None`` is the rod of
the frozen ``-v0`` environments: ``flex`` on MuJoCo 4, ``cable`` on MuJoCo 3.
"""

from __future__ import annotations

import mujoco
import numpy as np

__all__ = [
    "BACKENDS",
    "DEFAULT_ELEMENTS",
    "MAX_ELEMENTS",
    "mujoco_major",
    "available_backends",
    "v0_backend",
    "resolve_backend",
    "resolve_elements",
]

BACKENDS = ("chain", "flex", "cable")

#: Default number of bending elements over the length l: the coarsest resolution at which the
#: static tip error is < 0.5 % of l up to P/Pcr = 8 (tests/test_models_accuracy.py).
DEFAULT_ELEMENTS = {"chain": 16, "flex": 40, "cable": 24}
#: Most bending elements: beyond it the per-step cost (hundreds of bodies) serves no accuracy bar.
MAX_ELEMENTS = 400


def mujoco_major():
    """Major version of the installed MuJoCo (3 or 4)."""
    return int(mujoco.__version__.split(".")[0])


def available_backends():
    """The backends the installed MuJoCo supports, the default first."""
    return ("chain", "flex") if mujoco_major() >= 4 else ("chain", "cable")


def v0_backend():
    """The rod of the frozen -v0 environments: ``flex`` on MuJoCo 4, ``cable`` on MuJoCo 3."""
    return "flex" if mujoco_major() >= 4 else "cable"


def resolve_backend(backend):
    """Map ``backend`` in {"auto", None, "chain", "flex", "cable"} to a supported backend, or raise ValueError."""
    if backend == "auto":
        return "chain"
    if backend is None:
        return v0_backend()
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {('auto', None) + BACKENDS}, got {backend!r}")
    if backend not in available_backends():
        raise ValueError(
            f"backend {backend!r} needs {'MuJoCo >= 4' if backend == 'flex' else 'MuJoCo 3.x'}; "
            f"installed MuJoCo {mujoco.__version__} supports {available_backends()}"
        )
    return backend


def resolve_elements(n_elements, backend):
    """Number of bending elements: the backend default for None, else an integer in [2, MAX_ELEMENTS].

    The one check of ``n_elements``, for the model and the environments alike.
    """
    if n_elements is None:
        return DEFAULT_ELEMENTS[backend]
    if (
        isinstance(n_elements, bool)
        or not isinstance(n_elements, (int, np.integer))
        or not 2 <= n_elements <= MAX_ELEMENTS
    ):
        raise ValueError(f"n_elements must be None or an integer in [2, {MAX_ELEMENTS}], got {n_elements!r}")
    return int(n_elements)
