"""Rod backends: which MuJoCo element models the elastic strip, and their default resolution.

* ``flex``  (MuJoCo >= 4): a 1D ``flexcomp`` discrete elastic rod with ``<elasticity section="box">``
  and inextensible edges (``<edge equality="true"/>``), integrated by the ``discrete`` integrator.
* ``cable`` (MuJoCo 3.x): the composite cable with the ``mujoco.elasticity.cable`` plugin.

``backend="auto"`` picks ``flex`` on MuJoCo 4 and ``cable`` on MuJoCo 3.
"""

from __future__ import annotations

import mujoco

__all__ = ["BACKENDS", "DEFAULT_ELEMENTS", "mujoco_major", "available_backends", "resolve_backend", "resolve_elements"]

BACKENDS = ("flex", "cable")

#: Default number of bending elements over the length l. Chosen from the convergence study in
#: tests/test_models_accuracy.py: the static tip error is then < 0.5 % of l up to P/Pcr = 8.
DEFAULT_ELEMENTS = {"flex": 40, "cable": 24}


def mujoco_major():
    """Major version of the installed MuJoCo (3 or 4)."""
    return int(mujoco.__version__.split(".")[0])


def available_backends():
    """The backends the installed MuJoCo supports."""
    return ("flex",) if mujoco_major() >= 4 else ("cable",)


def resolve_backend(backend):
    """Map ``backend`` in {"auto", "flex", "cable"} to a supported backend, or raise ValueError."""
    if backend == "auto":
        return available_backends()[0]
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {('auto',) + BACKENDS}, got {backend!r}")
    if backend not in available_backends():
        raise ValueError(
            f"backend {backend!r} needs {'MuJoCo >= 4' if backend == 'flex' else 'MuJoCo 3.x'}; "
            f"installed MuJoCo {mujoco.__version__} supports {available_backends()}"
        )
    return backend


def resolve_elements(n_elements, backend):
    """Number of bending elements: the backend default for None, else an int >= 2."""
    if n_elements is None:
        return DEFAULT_ELEMENTS[backend]
    if isinstance(n_elements, bool) or not isinstance(n_elements, int) or n_elements < 2:
        raise ValueError(f"n_elements must be an integer >= 2, got {n_elements!r}")
    return n_elements
