"""Pick MuJoCo's OpenGL backend for offscreen rendering before mujoco is imported; check for a display.

MuJoCo reads ``MUJOCO_GL`` once, when ``mujoco`` is first imported, so the choice has to be made
by ``import softarm_env``. With a display the default (GLFW) is kept; headless, EGL is used where a
GPU device node exists and OSMesa otherwise. An explicit ``MUJOCO_GL`` is always respected.
"""

from __future__ import annotations

import ctypes.util
import glob
import os

OSMESA_HINT = (
    "no offscreen OpenGL backend could be loaded. Install OSMesa "
    "(Debian/Ubuntu: `apt-get install libosmesa6`; Fedora: `dnf install mesa-libOSMesa`) "
    "or, on a GPU machine, EGL (`apt-get install libegl1`), or set MUJOCO_GL yourself."
)


def _has_gpu_device() -> bool:
    return bool(glob.glob("/dev/nvidia[0-9]*") or glob.glob("/dev/dri/renderD*"))


def headless_backend() -> str | None:
    """The backend to use when no display is available, or None if no library is installed."""
    if _has_gpu_device() and ctypes.util.find_library("EGL"):
        return "egl"
    if ctypes.util.find_library("OSMesa"):
        return "osmesa"
    return None


def configure_gl_backend() -> str | None:
    """Set MUJOCO_GL for a headless process (no-op with a display or an explicit choice)."""
    if "MUJOCO_GL" in os.environ:
        return os.environ["MUJOCO_GL"]
    if os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        return None
    backend = headless_backend()
    if backend is not None:
        os.environ["MUJOCO_GL"] = backend
        # PyOpenGL must agree with MuJoCo or its context calls fail.
        os.environ.setdefault("PYOPENGL_PLATFORM", backend)
    return backend


HUMAN_HINT = (
    "render_mode='human' opens a GLFW window and needs a display. Without one, use "
    "render_mode='rgb_array' (or 'depth_array'), which renders offscreen through OSMesa "
    "(MUJOCO_GL=osmesa, CPU) or EGL (MUJOCO_GL=egl, GPU), e.g. with gymnasium.wrappers.RecordVideo."
)


def display_problem() -> str | None:
    """Why a GLFW window cannot be opened here, or None if it can.

    GLFW's failure is not an exception: Gymnasium's window viewer goes on to query the primary
    monitor, and GLFW then aborts the whole process (``monitor != NULL``), so this is checked
    before the viewer is created.
    """
    if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
        return "neither DISPLAY nor WAYLAND_DISPLAY is set"
    try:
        import glfw
    except Exception as err:  # the GLFW shared library itself is missing
        return f"GLFW could not be loaded ({err})"
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        ok = glfw.init()
    if not ok:
        why = "; ".join(str(w.message) for w in caught) or "glfw.init() failed"
        return f"GLFW could not be initialised ({why})"
    return None
