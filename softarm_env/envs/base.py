r"""Shared machinery of the soft-arm environments (Gymnasium ``MujocoEnv`` on an ``ArmModel``).

What lives here, and why it is common:

* ``SoftArmEnv``: subclass of Gymnasium's ``MujocoEnv`` and ``utils.EzPickle``, as the v5 MuJoCo
  environments. ``MujocoEnv`` loads an XML file, so ``_initialize_simulation`` is overridden to
  return the ``MjModel``/``MjData`` of the MjSpec-built :class:`softarm_env.models.ArmModel` (the
  ``model_path`` handed to ``MujocoEnv`` is the existing ``assets/arm.xml``, only checked for
  existence). The control step is ``frame_skip`` physics steps (an integer multiple, as in
  dm_control); ``step`` runs bare ``mj_step`` calls and skips ``mj_rnePostConstraint`` (no sensor
  of the model needs it).
* Input checks: every constructor argument is validated (``ValueError`` naming it); a NaN/inf
  action raises ``ValueError``.
* Divergence: a non-finite state or one of MuJoCo's bad qpos/qvel/qacc warnings ends the episode with
  ``terminated=True`` and ``info["unstable"] = True``; the returned observation is the last finite
  one, and the next ``reset`` rebuilds the state from scratch (``mj_resetData``), so a vector env
  never crashes.
* The quasi-static elastica prediction of the clamped rod on the branch it is on
  (:func:`branch_prediction`), through the exact fast path
  (:func:`softarm_env.elastica.clamp_fast.primary_tip_or_none`, the scalar solve of
  ``stable_branch_state``, ~20-30 us a call), solved only for the branches that can be the
  nearest (:class:`BranchTipGrid` rules the others out), or from a per-load-ratio table of it
  (:class:`BranchTable`, ~1 us, error < 1e-5 l) where the load ratio is fixed during an episode
  (Catapult); :class:`SnapAngleTable` for alpha_s(P/Pcr) inside step.
* :func:`set_tip_mass`: the tip mass changed in place for domain randomisation (a stop-gap
  until ``ArmModel`` offers it).
* The control step: ``step`` calls ``ArmModel.step(frame_skip)``, which runs bare ``mj_step``
  calls (plus, in the sleeve modes, the model's own per-step channel update).
* Rendering: ``rgb_array`` offscreen through the backend ``import softarm_env`` chose (OSMesa
  headless, EGL with a GPU); a failure to create a GL context raises a ``RuntimeError`` saying
  which system package to install. ``human`` opens MuJoCo's viewer.
"""

from __future__ import annotations

import functools
import importlib.resources
import math
import pathlib

import mujoco
import numpy as np
from gymnasium import spaces, utils
from gymnasium.envs.mujoco import MujocoEnv

from ..elastica.clamp_fast import (
    MAX_LOAD_RATIO,
    primary_tip_or_none,
    snap_angle_fast,
    stable_branch_state,
    tabulated_snap_angle,
)
from ..rendering import OSMESA_HINT

__all__ = [
    "SoftArmEnv",
    "branch_prediction",
    "ballistic_landing",
    "SnapAngleTable",
    "BranchTable",
    "branch_table",
    "BranchTipGrid",
    "branch_tip_grid",
    "set_tip_mass",
    "check_number",
    "check_int",
    "check_range",
    "check_choice",
    "check_bool",
    "TWO_PI",
]

TWO_PI = 2.0 * math.pi
RENDER_MODES = ("human", "rgb_array", "depth_array")


def _arm_xml_path() -> str:
    """An existing path for MujocoEnv's model_path check (the model itself comes from MjSpec)."""
    try:
        p = importlib.resources.files("softarm_env.assets").joinpath("arm.xml")
        if p.is_file():
            return str(p)
    except (ModuleNotFoundError, FileNotFoundError, TypeError):
        pass
    return str(pathlib.Path(__file__).resolve().parents[2] / "assets" / "arm.xml")


# ------------------------------------------------------------------------------------------------
# Argument validation (ValueError naming the parameter and its valid range)
def check_number(name, value, low=None, high=None, *, low_open=False, high_open=False):
    """A finite real number in the given range, as float."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    lo = "-inf" if low is None else repr(low)
    hi = "inf" if high is None else repr(high)
    rng = f"{'(' if low_open or low is None else '['}{lo}, {hi}{')' if high_open or high is None else ']'}"
    bad = not math.isfinite(v)
    bad |= low is not None and (v < low or (low_open and v == low))
    bad |= high is not None and (v > high or (high_open and v == high))
    if bad:
        raise ValueError(f"{name} must be a finite number in {rng}, got {value!r}")
    return v


def check_int(name, value, low=None, high=None):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise ValueError(f"{name} must be an integer, got {value!r}")
    if (low is not None and value < low) or (high is not None and value > high):
        raise ValueError(f"{name} must be an integer in [{low}, {high if high is not None else 'inf'}], got {value!r}")
    return int(value)


def check_range(name, value, low=None, high=None, *, allow_equal=True):
    """A (lo, hi) pair of finite numbers with low <= lo <= hi <= high, as a tuple of floats."""
    try:
        lo, hi = value
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (low, high), got {value!r}") from None
    lo = check_number(f"{name}[0]", lo, low, high)
    hi = check_number(f"{name}[1]", hi, low, high)
    if hi < lo or (not allow_equal and hi == lo):
        raise ValueError(f"{name} must satisfy low {'<=' if allow_equal else '<'} high, got {value!r}")
    return (lo, hi)


def check_choice(name, value, choices):
    if value not in choices:
        raise ValueError(f"{name} must be one of {tuple(choices)}, got {value!r}")
    return value


def check_bool(name, value):
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


# ------------------------------------------------------------------------------------------------
# Analytical helpers used inside step
def branch_prediction(load_ratio, alpha, tip_xy_over_l=None, prefer=None, accept=0.25):
    r"""Quasi-static tip (x/l, y/l) of the clamped elastica at clamp angle alpha, on the branch the rod is on.

    For P <= Pcr there is one stable branch for every alpha. For P > Pcr the stable branches are
    the primary one (through alpha = 0) shifted by 2 pi k, branch k existing for
    |alpha - 2 pi k| <= alpha_s (thesis ch. 4; a shift by 2 pi is the same configuration with
    psi_l -> psi_l + 2 pi, so branch k at alpha is the primary branch at alpha - 2 pi k). Where two
    branches exist (bistability, e.g. alpha in [2 pi - alpha_s, alpha_s] after a snap-back) the
    branch the rod is on is the one whose tip is nearest the simulated tip ``tip_xy_over_l``.
    Without a simulated tip, branch 0 is returned where it exists.
    ``prefer`` (the branch of the previous step) is accepted without looking at the others when
    its tip lies within ``accept`` (in l) of the simulated tip: the two coexisting tips are then
    far apart, and this halves the cost inside step.

    Returns (x, y, k): tip / l and the branch index k (0 = the branch through alpha = 0).
    Each candidate that can win costs one exact closed-form solve
    (:func:`softarm_env.elastica.clamp_fast.primary_tip_or_none`, the scalar path of
    ``stable_branch_state``); a branch that does not exist at alpha is skipped. A candidate whose
    tip is provably farther from the simulated tip than one already solved, by the coarse table
    :class:`BranchTipGrid` and its error bound, is not solved: the result is the same as solving
    every candidate (tests/test_envs_branch_tables.py), at about half the cost where the preferred
    branch is not accepted (the sleeve).
    """
    r = float(load_ratio)
    a = float(alpha)
    if r <= 1.0:
        x, y = primary_tip_or_none(r, a)
        return x, y, 0

    def primary(ak):
        if abs(ak) >= TWO_PI:  # alpha_s < 2 pi: no branch this far
            return None
        return primary_tip_or_none(r, ak)

    use_grid = tip_xy_over_l is not None and BranchTipGrid.MIN_LOAD_RATIO <= r <= MAX_LOAD_RATIO
    bound = (lambda ak: branch_tip_grid().tip(r, ak)) if use_grid else None  # built on first need
    return _select_branch(a, primary, tip_xy_over_l, prefer, accept, bound, BranchTipGrid.ERROR_BOUND)


def _select_branch(alpha, primary, tip_xy_over_l, prefer, accept, approx=None, approx_error=0.0):
    """Pick the branch k (primary branch shifted by 2 pi k) the rod is on; see branch_prediction.

    ``primary(alpha - 2 pi k)`` returns the tip (x, y) / l of branch k, or None where it does not
    exist. ``approx(alpha - 2 pi k)``, if given, returns that tip to within ``approx_error`` (in l),
    or None only where the branch certainly does not exist; a candidate whose approximate distance
    minus ``approx_error`` exceeds the best exact distance so far cannot be the nearest and is not
    solved. Returns (x, y, k), or None if no candidate branch exists.
    """
    best = None
    if tip_xy_over_l is not None:
        tx, ty = float(tip_xy_over_l[0]), float(tip_xy_over_l[1])
        if prefer is not None:
            # The preferred branch first, before the candidate list is built: the common case
            # inside step, where the rod stays on its branch.
            tip = primary(alpha - TWO_PI * prefer)
            if tip is not None:
                x, y = tip
                d = (x - tx) ** 2 + (y - ty) ** 2
                if d < accept * accept:
                    return x, y, prefer
                best = (d, x, y, prefer)
    elif prefer is None:
        prefer = 0  # no simulated tip to decide: the branch through alpha = 0 where it exists
    k0 = math.floor(alpha / TWO_PI + 0.5)
    cands = (k0, k0 - 1, k0 + 1) if alpha - TWO_PI * k0 >= 0.0 else (k0, k0 + 1, k0 - 1)
    if prefer is not None:
        others = tuple(k for k in cands if k != prefer)
        cands = others if tip_xy_over_l is not None else (prefer,) + others  # with a tip: tried above
    for k in cands:
        ak = alpha - TWO_PI * k
        if approx is not None and best is not None:
            guess = approx(ak)
            if guess is None:
                continue
            lower = math.sqrt((guess[0] - tx) ** 2 + (guess[1] - ty) ** 2) - approx_error
            if lower > 0.0 and lower * lower > best[0]:
                continue  # provably farther than the best candidate solved so far
        tip = primary(ak)
        if tip is None:
            continue
        x, y = tip
        if tip_xy_over_l is None:
            return x, y, k
        d = (x - tx) ** 2 + (y - ty) ** 2
        if best is None or d < best[0]:
            best = (d, x, y, k)
    return None if best is None else best[1:]


class BranchTipGrid:
    r"""Coarse table of the primary-branch tip over (P/Pcr > 1, alpha), to rule out branches quickly.

    Not an elastica result: :func:`branch_prediction` uses it only to skip the exact solve of a
    branch that is provably not the nearest one, with the bound ``ERROR_BOUND`` (in l) on the
    table's error, for P/Pcr in [``MIN_LOAD_RATIO``, 25]. Rows rho = sqrt(sigma / sigma_max),
    sigma = sqrt(P/Pcr - 1) in [sqrt(1e-3), sqrt(24)] (129, uniform in rho: the branch changes
    fastest near Pcr), columns
    c = 1 - sqrt(1 - |alpha|/alpha_s) (129, uniform; the tip has a square-root singularity at the
    fold alpha_s), each row at its own alpha_s; values from one vectorised exact call of
    ``stable_branch_state`` (~0.3 s, once per process); bilinear interpolation, x odd and y even
    in alpha, with alpha_s of the query from the fast path's table
    (:func:`softarm_env.elastica.clamp_fast.tabulated_snap_angle`), so that it says "no branch"
    exactly where the fast path does. The largest error found on random points is given in
    tests/test_envs_branch_tables.py; ``ERROR_BOUND`` is several times that.
    """

    ERROR_BOUND = 0.01
    #: Below this load ratio the table is not used (the branch changes fastest near Pcr).
    MIN_LOAD_RATIO = 1.001
    _ROWS, _COLS = 129, 129

    def __init__(self):
        self._smax = math.sqrt(MAX_LOAD_RATIO - 1.0)
        self._rho0 = math.sqrt(math.sqrt(self.MIN_LOAD_RATIO - 1.0) / self._smax)
        rho = np.linspace(self._rho0, 1.0, self._ROWS)
        r = 1.0 + (self._smax * rho**2) ** 2
        self._row_scale = (self._ROWS - 1) / (1.0 - self._rho0)
        alpha_s = np.asarray(snap_angle_fast(r), float)
        c = np.linspace(0.0, 1.0, self._COLS)
        a = alpha_s[:, None] * (1.0 - (1.0 - c[None, :]) ** 2)
        st = stable_branch_state(np.broadcast_to(r[:, None], a.shape), np.minimum(a, alpha_s[:, None]))
        self._x = st.x.tolist()
        self._y = st.y.tolist()

    def tip(self, load_ratio, alpha):
        """Approximate (x, y) / l on the primary branch at P/Pcr in [MIN_LOAD_RATIO, 25], or None past the fold (no branch)."""
        a_s = tabulated_snap_angle(load_ratio)
        u = abs(alpha) / a_s
        if abs(alpha) > a_s + 1e-6:  # the fast path's own first test: no branch
            return None
        rho = math.sqrt(math.sqrt(load_ratio - 1.0) / self._smax)
        pos = min(max(rho - self._rho0, 0.0) * self._row_scale, self._ROWS - 1.000001)
        i = int(pos)
        f = pos - i
        cpos = (1.0 - math.sqrt(max(1.0 - u, 0.0))) * (self._COLS - 1)
        j = min(int(cpos), self._COLS - 2)
        g = cpos - j
        x0, x1, y0, y1 = self._x[i], self._x[i + 1], self._y[i], self._y[i + 1]
        x = (1.0 - f) * (x0[j] + g * (x0[j + 1] - x0[j])) + f * (x1[j] + g * (x1[j + 1] - x1[j]))
        y = (1.0 - f) * (y0[j] + g * (y0[j + 1] - y0[j])) + f * (y1[j] + g * (y1[j + 1] - y1[j]))
        return (-x if alpha < 0.0 else x), y


@functools.lru_cache(maxsize=None)
def branch_tip_grid():
    """The process-wide :class:`BranchTipGrid` (built on first use)."""
    return BranchTipGrid()


def set_tip_mass(arm, mass):
    """Change the tip mass of a compiled ArmModel in place (domain randomisation without recompiling).

    Stop-gap until ``ArmModel`` offers it: scales the tip body's mass and inertia, and updates
    what ArmModel derived from the mass (``params.tip_mass``, the cached ``_tip_mass`` used for the
    configurational force, and the mass-proportional tip damping A m).
    """
    m = arm.model
    body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "tip")
    old = float(m.body_mass[body])
    mass = float(mass)
    m.body_mass[body] = mass
    m.body_inertia[body] *= mass / old
    arm.params = arm.params.replace(tip_mass=mass)
    if hasattr(arm, "_tip_mass"):
        arm._tip_mass = mass
    if hasattr(arm, "_tip_base_damping"):
        arm._tip_base_damping = arm.params.damping.rayleigh_mass * mass


class BranchTable:
    r"""Quasi-static tip of the clamped elastica at one load ratio, tabulated over the clamp angle.

    Built once per load ratio (one vectorised call of the fast path ``stable_branch_state`` on
    ``n`` nodes, ~3 ms) and evaluated by linear interpolation in a coordinate in which the tip is
    smooth: c = 1 - sqrt(1 - |a|/alpha_s) for P > Pcr (the tip has a square-root singularity at
    the fold) and c = 1 - (1 - |a|/pi)^(1/3) for P <= Pcr (cube root at a = pi when P = Pcr), the
    same coordinates as the tables of ``clamp_fast``. With n = 2049 the error is below 1e-5 l
    (checked in tests/test_envs.py); a query costs about a microsecond. Branches: k = 0 is the
    primary branch, k the primary shifted by 2 pi k (see :func:`branch_prediction`).
    """

    def __init__(self, load_ratio, n=2049):
        self.load_ratio = r = float(load_ratio)
        self.high = r > 1.0
        self.alpha_s = float(snap_angle_fast(r)) if self.high else math.pi
        c = np.linspace(0.0, 1.0, n)
        if self.high:
            a = self.alpha_s * (1.0 - (1.0 - c) ** 2)
        else:
            a = math.pi * (1.0 - (1.0 - c) ** 3)
        st = stable_branch_state(np.full(n, r), np.minimum(a, self.alpha_s))
        self._x = st.x.tolist()
        self._y = st.y.tolist()
        self._n1 = n - 1

    def _primary(self, a):
        """Tip (x/l, y/l) on the primary branch at |a| <= alpha_s (P > Pcr) or any a (P <= Pcr)."""
        if not self.high:
            a = math.remainder(a, TWO_PI)  # 2 pi periodic branch, reduced to [-pi, pi]
        sign = -1.0 if a < 0.0 else 1.0
        u = min(abs(a) / self.alpha_s, 1.0)
        c = 1.0 - (math.sqrt(1.0 - u) if self.high else (1.0 - u) ** (1.0 / 3.0))
        pos = c * self._n1
        i = min(int(pos), self._n1 - 1)
        f = pos - i
        x = self._x[i] + f * (self._x[i + 1] - self._x[i])
        y = self._y[i] + f * (self._y[i + 1] - self._y[i])
        return sign * x, y

    def predict(self, alpha, tip_xy_over_l=None, prefer=None, accept=0.25):
        """Same contract as :func:`branch_prediction`, from the table."""
        a = float(alpha)
        if not self.high:
            x, y = self._primary(a)
            return x, y, 0
        a_s = self.alpha_s
        found = _select_branch(
            a, lambda ak: None if abs(ak) > a_s else self._primary(ak), tip_xy_over_l, prefer, accept
        )
        if found is None:  # alpha_s is exceeded by rounding only
            k0 = math.floor(a / TWO_PI + 0.5)
            x, y = self._primary(math.copysign(a_s, a - TWO_PI * k0))
            return x, y, k0
        return found


_BRANCH_TABLES: dict = {}


def branch_table(load_ratio):
    """Cached :class:`BranchTable` for ``load_ratio`` (at most 64 kept)."""
    key = float(load_ratio)
    t = _BRANCH_TABLES.get(key)
    if t is None:
        if len(_BRANCH_TABLES) >= 64:
            _BRANCH_TABLES.clear()
        t = _BRANCH_TABLES[key] = BranchTable(key)
    return t


class SnapAngleTable:
    r"""alpha_s(P/Pcr) [rad] for the observations, interpolated linearly in sigma = sqrt(P/Pcr - 1).

    Built once from the vectorised ``snap_angle_fast`` on 1025 nodes of sigma in
    [0, sqrt(r_max - 1)]; alpha_s is smooth in sigma (it starts like pi + c sigma), so the linear
    interpolation error is below 1e-5 rad. A scalar query costs well under a microsecond-scale
    numpy call. Returns inf for P/Pcr <= 1 (no fold).
    """

    def __init__(self, r_max=MAX_LOAD_RATIO, n=1025):
        self._smax = math.sqrt(max(float(r_max), 1.0 + 1e-6) - 1.0)
        sig = np.linspace(0.0, self._smax, n)
        vals = np.asarray(snap_angle_fast(1.0 + np.maximum(sig, 1e-9) ** 2), float)
        vals[0] = math.pi
        self._vals = vals.tolist()
        self._scale = (n - 1) / self._smax
        self._n = n

    def __call__(self, r):
        if r <= 1.0:
            return math.inf
        pos = min(math.sqrt(r - 1.0) * self._scale, self._n - 1.000001)
        i = int(pos)
        f = pos - i
        return self._vals[i] * (1.0 - f) + self._vals[i + 1] * f


def ballistic_landing(x, y, vx, vy, ground_y, gravity):
    r"""Horizontal position [m] where a point mass released at (x, y) with (vx, vy) meets y = ground_y.

    Free flight without drag: y + vy t - g t^2 / 2 = ground_y, the positive root
    t = (vy + sqrt(vy^2 + 2 g (y - ground_y))) / g, then x + vx t. Needs y >= ground_y (else the
    time is taken as 0).
    """
    h = max(y - ground_y, 0.0)
    t = (vy + math.sqrt(vy * vy + 2.0 * gravity * h)) / gravity
    return x + vx * t


# ------------------------------------------------------------------------------------------------
class SoftArmEnv(MujocoEnv, utils.EzPickle):
    """Common base of SoftArmReach, SoftArmCatapult and SoftArmSleeve (not registered itself).

    Subclasses build ``self.arm`` (an ``ArmModel``) before calling :meth:`_init_base`, and implement
    ``_apply_action(action)``, ``_observe()``, ``_task_step(action) -> (reward, terminated,
    info)``, ``_reset_task() -> None`` and ``_reset_info()``.
    """

    metadata = {"render_modes": list(RENDER_MODES)}

    def _init_base(self, *, n_actions, obs_structure, frame_skip, render_mode, width, height, camera_name):
        self.frame_skip = check_int("frame_skip", frame_skip, 1, 10_000)
        if render_mode is not None:
            check_choice("render_mode", render_mode, RENDER_MODES)
        check_int("width", width, 16, 8192)
        check_int("height", height, 16, 8192)
        m = self.arm.model
        if camera_name is not None and mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, camera_name) < 0:
            names = [m.camera(i).name for i in range(m.ncam)]
            raise ValueError(f"camera_name must be one of {names} or None, got {camera_name!r}")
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
        MujocoEnv.__init__(
            self,
            _arm_xml_path(),
            self.frame_skip,
            observation_space=obs_space,
            render_mode=render_mode,
            width=width,
            height=height,
            camera_name=camera_name,
        )
        self.metadata = {"render_modes": list(RENDER_MODES), "render_fps": int(np.round(1.0 / self.dt))}

    # --- MujocoEnv hooks -------------------------------------------------------------------------
    def _initialize_simulation(self):
        m = self.arm.model
        m.vis.global_.offwidth = max(m.vis.global_.offwidth, self.width)
        m.vis.global_.offheight = max(m.vis.global_.offheight, self.height)
        return m, self.arm.data

    def _set_action_space(self):
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self._n_actions,), dtype=np.float32)
        return self.action_space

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
            if not math.isfinite(v):
                raise ValueError(f"action must be finite (no NaN or inf), got {np.asarray(action, dtype=np.float64)!r}")
            out.append(-1.0 if v < -1.0 else (1.0 if v > 1.0 else v))
        return tuple(out)

    def _diverged(self):
        """Non-finite state or one of MuJoCo's bad qpos/qvel/qacc warnings (``ArmModel.is_unstable``).

        MuJoCo resets the state itself after those warnings, so the counters are what is left to
        see; ``is_unstable`` reads them and the sums of qpos and qvel through views cached once
        (``d.warning[...]`` builds new wrapper objects on every access, ~20 us per step).
        """
        return self.arm.is_unstable()

    def step(self, action):
        a = self._check_action(action)
        self._apply_action(a)
        self.arm.step(self.frame_skip)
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
                raise RuntimeError(f"rendering with render_mode={self.render_mode!r} failed ({err}): {OSMESA_HINT}") from err
            raise

    # --- helpers for subclasses --------------------------------------------------------------------
    @staticmethod
    def _snap_angle(load_ratio):
        """alpha_s [rad] for P/Pcr > 1, +inf otherwise (no snap-back)."""
        return float(snap_angle_fast(load_ratio)) if load_ratio > 1.0 else math.inf


def check_load_ratio_value(name, value):
    return check_number(name, value, 0.0, MAX_LOAD_RATIO, low_open=True)
