r"""Shared machinery of the soft-arm environments (Gymnasium ``MujocoEnv`` on an ``ArmModel``).

What lives here, and why it is common:

* ``SoftArmEnv``: subclass of Gymnasium's ``MujocoEnv`` and ``utils.EzPickle``, as the v5 MuJoCo
  environments. ``MujocoEnv`` loads an XML file, so ``_initialize_simulation`` is overridden to
  return the ``MjModel``/``MjData`` of the MjSpec-built :class:`softarm_env.models.ArmModel` (the
  ``model_path`` handed to ``MujocoEnv`` is the existing ``assets/arm.xml``, only checked for
  existence). The control step is ``frame_skip`` physics steps (an integer multiple, as in
  dm_control); ``step`` calls ``ArmModel.step(frame_skip)``, bare ``mj_step`` calls (plus, in
  the sleeve modes, the model's own per-step sleeve update), and skips ``mj_rnePostConstraint``
  (no sensor of the model needs it).
* Readings at the final state: ``mj_step`` evaluates the sensors (the tip position and velocity)
  at the state *before* its integration, so after the physics steps the kinematics and the
  position and velocity sensors are evaluated again at the final state
  (``ArmModel.refresh_readings``) before anything is read. The features come from code of stated
  accuracy: the elastica from tables with error bounds (``softarm_env.elastica.tables``), math
  instead of numpy scalar functions, and the divergence test on MuJoCo's counters alone. The
  frozen -v0 classes (``legacy_v0``) override these few methods with what -v0 did.
* Input checks: every constructor argument is validated (``ValueError`` naming it, from
  :mod:`softarm_env.envs.validation`); a NaN/inf action raises ``ValueError``; the keys of
  ``reset(options=...)`` are checked by each environment.
* Divergence: a non-finite state or one of MuJoCo's bad qpos/qvel/qacc warnings ends the episode with
  ``terminated=True`` and ``info["unstable"] = True``; the returned observation is the last finite
  one, and the next ``reset`` rebuilds the state from scratch (``mj_resetData``), so a vector env
  never crashes.
* Rendering: the keyword arguments of Gymnasium's ``MujocoEnv`` (``camera_id``, ``camera_name``,
  ``default_camera_config``, ``max_geom``, ``visual_options``) with their meanings there;
  ``rgb_array``, ``depth_array`` and, where the installed Gymnasium has it, ``rgbd_tuple``
  offscreen through the backend ``import softarm_env`` chose (OSMesa headless, EGL with a GPU); a
  failure to create a GL context raises a ``RuntimeError`` saying which system package to
  install. ``human`` opens MuJoCo's viewer, and without a display the constructor raises a
  ``RuntimeError`` naming the offscreen modes (GLFW would abort the process).

The elastica lookup tables the envs evaluate in ``step`` are in :mod:`softarm_env.elastica.tables`.
"""

from __future__ import annotations

import importlib.resources
import math
import pathlib

import mujoco
import numpy as np
from gymnasium import spaces, utils
from gymnasium.envs.mujoco import MujocoEnv

from ..elastica.clamp_fast import snap_angle_fast
from ..models.backends import BACKENDS, resolve_backend, resolve_elements
from ..models.params import PRESETS
from ..rendering import HUMAN_HINT, OSMESA_HINT, display_problem
from .validation import Param, check_bool, check_choice, check_int, check_options

__all__ = ["SoftArmEnv", "RENDER_MODES", "SHARED_PARAMS", "MIN_RENDER_SIZE", "MAX_RENDER_SIZE"]

#: Render sizes [px] accepted for width and height: MuJoCo's offscreen buffer takes any positive
#: size (a 1 x 1 frame renders), and 8192 bounds the buffer's memory (256 MB of RGBA).
MIN_RENDER_SIZE, MAX_RENDER_SIZE = 1, 8192


def _render_modes():
    """The render modes of the installed Gymnasium's MuJoCo renderer.

    ``rgbd_tuple`` came with Gymnasium 1.1; its own v5 environments declare it where the renderer
    has it, so their metadata is the feature test.
    """
    modes = ["human", "rgb_array", "depth_array"]
    try:
        from gymnasium.envs.mujoco.hopper_v5 import HopperEnv

        if "rgbd_tuple" in HopperEnv.metadata.get("render_modes", ()):
            modes.append("rgbd_tuple")
    except Exception:  # a Gymnasium without the v5 envs: the three modes every version has
        pass
    return tuple(modes)


RENDER_MODES = _render_modes()


_BADQPOS = int(mujoco.mjtWarning.mjWARN_BADQPOS)
_BADQVEL = int(mujoco.mjtWarning.mjWARN_BADQVEL)
_BADQACC = int(mujoco.mjtWarning.mjWARN_BADQACC)


def _arm_xml_path() -> str:
    """An existing path for MujocoEnv's model_path check (the model itself comes from MjSpec)."""
    try:
        p = importlib.resources.files("softarm_env.assets").joinpath("arm.xml")
        if p.is_file():
            return str(p)
    except (ModuleNotFoundError, FileNotFoundError, TypeError):
        pass
    return str(pathlib.Path(__file__).resolve().parents[2] / "assets" / "arm.xml")


def _check_camera_config(value):
    if value is None:
        return None
    if not isinstance(value, dict):
        raise ValueError(f"default_camera_config must be a dict of mujoco.MjvCamera attributes or None, got {value!r}")
    cam = mujoco.MjvCamera()
    for key in value:
        if not isinstance(key, str) or key.startswith("_") or not hasattr(cam, key):
            names = sorted(k for k in dir(cam) if not k.startswith("_"))
            raise ValueError(f"default_camera_config keys must be mujoco.MjvCamera attributes {names}, got {key!r}")
    return dict(value)


def _check_visual_options(value):
    if value is None:
        return {}
    n = int(mujoco.mjtVisFlag.mjNVISFLAG)
    if not isinstance(value, dict):
        raise ValueError(f"visual_options must be a dict {{mjtVisFlag: bool}} or None, got {value!r}")
    for flag, on in value.items():
        if isinstance(flag, bool) or not isinstance(flag, (int, np.integer)) or not 0 <= int(flag) < n:
            raise ValueError(f"visual_options keys must be mujoco.mjtVisFlag values in [0, {n - 1}], got {flag!r}")
        check_bool(f"visual_options[{int(flag)}]", on)
    return dict(value)


def _check_backend(name, value):
    """A rod of ``models.backends`` ("auto" is the chain), checked by its own resolver."""
    if value is None:
        raise ValueError(f"{name} must be one of {('auto',) + BACKENDS}, got None")
    resolve_backend(value)
    return value


#: The constructor arguments the environments share, each documented and checked from here: an
#: environment's docstring names them by lines ``<name>`` (or ``<render>`` for the rendering group)
#: in its Arguments table, which :class:`SoftArmEnv` replaces by their rows.
SHARED_PARAMS = {
    p.name: p
    for p in (
        Param(
            "backend",
            "str",
            "chain",
            "-",
            'rod backend: "chain" (the body chain; "auto" is the same), "flex" (MuJoCo 4) or "cable" (MuJoCo 3); '
            "the sliding sleeves need the chain",
            check=_check_backend,
        ),
        Param(
            "sleeve",
            "str",
            "ideal",
            "-",
            'sleeve of ``ArmModel``: "ideal" (frictionless ideal sleeve) or "rollers" (the roller device of '
            "thesis ch. 14, timestep <= 1 ms)",
            kind="choice",
            choices=("ideal", "rollers"),
        ),
        Param("frame_skip", "int", 10, "-", "physics steps per control step", kind="int", low=1, high=10_000),
        Param("timestep", "float", 0.002, "s", "physics step", kind="float", low=0.0, high=0.05, low_open=True),
        Param(
            "render_mode",
            "str",
            None,
            "-",
            'None, "human", "rgb_array", "depth_array" or (Gymnasium >= 1.1) "rgbd_tuple"',
            kind="choice",
            choices=(None,) + RENDER_MODES,
        ),
        Param("width", "int", 480, "px", "render width", kind="int", low=MIN_RENDER_SIZE, high=MAX_RENDER_SIZE),
        Param("height", "int", 480, "px", "render height", kind="int", low=MIN_RENDER_SIZE, high=MAX_RENDER_SIZE),
        # camera_name and camera_id are checked against the model's cameras
        Param(
            "camera_name",
            "str",
            "side",
            "-",
            '"side" (fixed), "track" (follows the tip mass) or None (the free camera of `default_camera_config`)',
        ),
        Param(
            "camera_id", "int", None, "-", "camera index (-1: the free camera); when given it replaces `camera_name`"
        ),
        Param(
            "default_camera_config",
            "dict",
            None,
            "-",
            "attributes of the renderer's ``mujoco.MjvCamera`` (distance, elevation, lookat, ...), as in "
            "Gymnasium's MujocoEnv; they place the free camera (camera_name=None or camera_id=-1)",
            check=lambda name, value: _check_camera_config(value),
        ),
        Param("max_geom", "int", 1000, "-", "most geoms rendered", kind="int", low=1, high=1_000_000),
        Param(
            "visual_options",
            "dict",
            None,
            "-",
            "``{mujoco.mjtVisFlag: bool}`` render flags",
            check=lambda name, value: _check_visual_options(value),
        ),
    )
}
_RENDER_GROUP = (
    "render_mode",
    "width",
    "height",
    "camera_name",
    "camera_id",
    "default_camera_config",
    "max_geom",
    "visual_options",
)
#: The shared arguments :meth:`SoftArmEnv._init_base` checks and uses.
BASE_KWARGS = ("frame_skip",) + _RENDER_GROUP


def _expand_shared_rows(doc):
    """The docstring with every line ``<name>`` replaced by the Arguments-table rows of SHARED_PARAMS."""
    out = []
    for line in doc.splitlines(keepends=True):
        key = line.strip()
        if key.startswith("<") and key.endswith(">"):
            names = _RENDER_GROUP if key == "<render>" else (key[1:-1],)
            indent = line[: len(line) - len(line.lstrip())]
            out.extend(f"{indent}{SHARED_PARAMS[n].row()}\n" for n in names)
        else:
            out.append(line)
    return "".join(out)


# ------------------------------------------------------------------------------------------------
class SoftArmEnv(MujocoEnv, utils.EzPickle):
    """Common base of SoftArmReach, SoftArmCatapult and SoftArmSleeve (not registered itself).

    Subclasses build ``self.arm`` (an ``ArmModel``) before calling :meth:`_init_base`, and implement
    ``_apply_action(action)``, ``_observe()``, ``_task_step(action) -> (reward, terminated,
    info)``, ``_reset_task() -> None``, ``_reset_info()`` and, for ``reset(options=...)``,
    ``_parse_reset_options(options) -> dict`` (the checked values, read by ``_reset_task`` from
    ``self._reset_options``) with the allowed keys in ``_reset_option_keys``.
    """

    metadata = {"render_modes": list(RENDER_MODES)}
    _reset_option_keys: tuple = ()
    _hypot = staticmethod(math.hypot)  # the distances of the features and rewards

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        if cls.__doc__:
            cls.__doc__ = _expand_shared_rows(cls.__doc__)

    def _pickle_kwargs(self, local_vars):
        """The constructor's keyword arguments (its ``locals()`` on entry), stored for EzPickle."""
        kwargs = {k: v for k, v in local_vars.items() if k not in ("self", "__class__")}
        utils.EzPickle.__init__(self, **kwargs)
        return kwargs

    @staticmethod
    def _check_rod(kwargs):
        """Check the rod's arguments (preset, backend, n_elements, timestep and, where the env has one, sleeve).

        backend and n_elements by the model's own resolvers (``models.backends``), so that each
        has one rule; returns the resolved number of elements.
        """
        check_choice("preset", kwargs["preset"], sorted(PRESETS))
        SHARED_PARAMS["backend"].validate(kwargs["backend"])
        n = resolve_elements(kwargs["n_elements"], resolve_backend(kwargs["backend"]))
        SHARED_PARAMS["timestep"].validate(kwargs["timestep"])
        if "sleeve" in kwargs:
            SHARED_PARAMS["sleeve"].validate(kwargs["sleeve"])
        return n

    def _init_base(self, *, n_actions, obs_structure, kwargs):
        """Spaces, checks of the shared arguments (``BASE_KWARGS`` of ``kwargs``) and MujocoEnv's constructor."""
        value = {k: SHARED_PARAMS[k].validate(kwargs[k]) for k in BASE_KWARGS}
        self.frame_skip = value["frame_skip"]
        render_mode, camera_name, camera_id = value["render_mode"], value["camera_name"], value["camera_id"]
        m = self.arm.model
        if camera_name is not None and mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, camera_name) < 0:
            names = [m.camera(i).name for i in range(m.ncam)]
            raise ValueError(f"camera_name must be one of {names} or None, got {camera_name!r}")
        if camera_id is not None:
            check_int("camera_id", camera_id, -1, m.ncam - 1)
            camera_name = None  # camera_id wins over the default camera_name (Gymnasium refuses both)
        if render_mode == "human":
            problem = display_problem()
            if problem is not None:
                raise RuntimeError(f"render_mode='human' cannot open a window: {problem}. {HUMAN_HINT}")
        self._n_actions = n_actions
        self._action_shape = (n_actions,)
        self.observation_structure = dict(obs_structure)
        n_obs = sum(self.observation_structure.values())
        self._obs_slices = {}
        i = 0
        for key, n in self.observation_structure.items():
            self._obs_slices[key] = slice(i, i + n)
            i += n
        obs_space = spaces.Box(-np.inf, np.inf, shape=(n_obs,), dtype=np.float32)
        self._last_obs = np.zeros(n_obs, dtype=np.float32)
        self._reset_options = {}
        MujocoEnv.__init__(
            self,
            _arm_xml_path(),
            self.frame_skip,
            observation_space=obs_space,
            render_mode=render_mode,
            width=value["width"],
            height=value["height"],
            camera_id=camera_id,
            camera_name=camera_name,
            default_camera_config=value["default_camera_config"],
            max_geom=value["max_geom"],
            visual_options=value["visual_options"],
        )
        self.metadata = {"render_modes": list(RENDER_MODES), "render_fps": int(np.round(1.0 / self.dt))}
        # A live view of MuJoCo's warning counters (``data.warning`` builds new wrapper objects
        # on every access).
        self._warning_counts = self.data.warning.number

    # --- MujocoEnv hooks -------------------------------------------------------------------------
    def _initialize_simulation(self):
        m = self.arm.model
        m.vis.global_.offwidth = max(m.vis.global_.offwidth, self.width)
        m.vis.global_.offheight = max(m.vis.global_.offheight, self.height)
        return m, self.arm.data

    def _set_action_space(self):
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self._n_actions,), dtype=np.float32)
        return self.action_space

    def reset(self, *, seed=None, options=None):
        """Gymnasium's reset; ``options`` may fix the random start (the keys of the class docstring's Starting State)."""
        # Checked before anything is reset, so that a bad option leaves the episode as it was.
        self._reset_options = self._parse_reset_options(check_options(options, self._reset_option_keys))
        return MujocoEnv.reset(self, seed=seed, options=options)

    def _parse_reset_options(self, options):
        return {}

    def reset_model(self):
        self._reset_task()
        obs = self._observe()
        self._last_obs = obs
        return obs

    def _get_reset_info(self):
        info = self._reset_info()
        info.update(dict.fromkeys(self._reward_keys, 0.0))
        info["unstable"] = False
        self._last_info = info
        return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in info.items()}

    # --- step --------------------------------------------------------------------------------------
    def _check_action(self, action):
        """The action as a tuple of floats clipped to [-1, 1]; ValueError for a wrong shape or NaN/inf."""
        # A float ndarray (what agents pass) converts exactly by tolist(): float16/32/64 values are
        # all exact as Python floats, so this equals the float64 conversion below.
        if type(action) is np.ndarray and action.dtype.char in "efd" and action.shape == self._action_shape:
            vals = action.tolist()
        else:
            a = np.asarray(action, dtype=np.float64)
            if a.shape != self._action_shape:
                raise ValueError(f"action must have shape ({self._n_actions},), got {a.shape}")
            vals = a.tolist()
        out = []
        for v in vals:
            if -1.0 <= v <= 1.0:  # the common case first (False for NaN)
                out.append(v)
            elif math.isfinite(v):
                out.append(-1.0 if v < -1.0 else 1.0)
            else:
                raise ValueError(f"action must be finite (no NaN or inf), got {np.asarray(action, dtype=np.float64)!r}")
        return tuple(out)

    def _diverged(self):
        """Non-finite state or one of MuJoCo's bad qpos/qvel/qacc warnings.

        MuJoCo resets the state itself after those warnings, so the counters are what is left to
        see. ``ArmModel.is_unstable`` also sums qpos and qvel; those sums cannot find anything the
        counters miss after ``step``: every ``mj_step`` rejects (warns and resets) a NaN, inf or
        huge (> 1e10) qpos, qvel or qacc before it integrates, so the state it integrates is
        finite and bounded and so is the next one; a state corrupted between steps is rejected by
        the first ``mj_step`` of the next. So only the counters are read (one list conversion: a
        numpy reduction after the physics costs tens of microseconds with cold caches).
        """
        c = self._warning_counts.tolist()
        return bool(c[_BADQPOS] or c[_BADQVEL] or c[_BADQACC])

    def _advance(self, n):
        """``n`` physics steps, then the readings at the final state."""
        self.arm.step(n)
        self.arm.refresh_readings()

    def step(self, action):
        a = self._check_action(action)
        self._apply_action(a)
        self._advance(self.frame_skip)
        if self._diverged():
            # Keep the vector env alive: report, end the episode, and let reset rebuild the state.
            info = self._unstable_info()
            info["unstable"] = True
            return self._last_obs.copy(), 0.0, True, False, info
        reward, terminated, info = self._task_step(a)
        obs = self._observe()
        self._last_obs = obs
        info["unstable"] = False
        self._last_info = info
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, False, info

    def _unstable_info(self):
        # The last finite diagnostics, with every reward term zero (the reward is 0).
        info = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in self._last_info.items()}
        info.update(dict.fromkeys(self._reward_keys, 0.0))
        if "is_success" in info:
            info["is_success"] = False
        return info

    # --- rendering ---------------------------------------------------------------------------------
    def render(self):
        try:
            return MujocoEnv.render(self)
        except Exception as err:  # GL context creation failed: say what to install
            msg = str(err)
            if any(s in msg.lower() for s in ("gl", "context", "display", "egl", "osmesa")) or isinstance(
                err, (ImportError, AttributeError, OSError)
            ):
                raise RuntimeError(
                    f"rendering with render_mode={self.render_mode!r} failed ({err}): {OSMESA_HINT}"
                ) from err
            raise

    # --- export ------------------------------------------------------------------------------------
    def to_xml(self, path=None) -> str:
        """The env's MuJoCo model as MJCF text, as it is now (``softarm_env.models.export.arm_xml``).

        With ``path``, the text is also written there: a file that refers to no other file, to open
        with ``python -m mujoco.viewer --mjcf=PATH``. Its top comment names the env and lists what
        the env's stepping adds to the model (docs/models.md, "The model as MJCF").
        """
        from ..models.export import arm_xml

        env_id = self.spec.id if self.spec is not None else type(self).__name__
        kwargs = self.spec.kwargs if self.spec is not None else self._ezpickle_kwargs
        xml = arm_xml(self.arm, title=f"{env_id}, keyword arguments {dict(kwargs)!r}")
        if path is not None:
            pathlib.Path(path).write_text(xml)
        return xml

    # --- helpers for subclasses --------------------------------------------------------------------
    @staticmethod
    def _snap_angle(load_ratio):
        """alpha_s [rad] for P/Pcr > 1, +inf otherwise (no snap-back)."""
        return float(snap_angle_fast(load_ratio)) if load_ratio > 1.0 else math.inf

    def _set_tip_mass(self, mass):
        """Change the tip mass [kg] for the next episode (``ArmModel.set_tip_mass``, no recompilation)."""
        self.arm.set_tip_mass(mass)
