r"""LEGACY: the frozen ``-v0`` environments, kept bit for bit as their agents were trained and their
rollouts recorded (tests/test_envs_digests.py, tests/test_training_shipped.py).

Gymnasium's way (``hopper_v4.py`` beside ``hopper_v5.py``): the current environments are the plain
classes of ``reach``, ``catapult`` and ``sleeve``, and this module is the one place of the old
version. Nothing current imports it; only the ``-v0`` registrations point here. Each class has
the name of the current one, subclasses it and changes only what ``-v0`` did differently:

* the rod: ``backend=None``, the flex rod (cable on MuJoCo 3) with its own resolution, sliding
  in the transverse-spring channel ``models.spring_channel.SpringChannel`` (``sleeve=None``),
  whose exit profile was tuned in Python and whose exit force comes from the tip's equation of
  motion; the tip-mass arithmetic of that rod (``ArmModel.set_tip_mass(..., legacy=True)``);
* the readings lag: the tip position and velocity are the sensors ``mj_step`` evaluated before
  its last integration (the current classes read them at the final state);
* the features are computed by the exact code: elastica solves instead of tables, numpy's
  ``hypot`` and ``exp`` (their last bit may differ from ``math``'s), the landing prediction as a
  numpy float, the divergence test ``ArmModel.is_unstable``;
* the task defaults the ``-v0`` ids were registered with.

The constructors take the current classes' keywords, with the ``-v0`` defaults; the docstrings
are the current ones with those defaults in the Arguments tables.
"""

from __future__ import annotations

import inspect
import math
import re

import numpy as np

from ..elastica.sleeve_static import sleeve_equilibrium_load
from ..elastica.tables import branch_prediction
from ..models.backends import resolve_backend, resolve_elements
from ..models.params import PRESETS
from . import catapult, reach, sleeve
from .base import SHARED_PARAMS
from .sleeve import transition_load_table
from .validation import check_choice

__all__ = ["SoftArmReachEnv", "SoftArmCatapultEnv", "SoftArmSleeveEnv"]


def _np_hypot(x, y):
    """The -v0 distance: numpy's hypot, whose last bit may differ from math.hypot's."""
    return float(np.hypot(x, y))


def _exact_equilibrium_load(a):
    """p_eq(alpha) solved exactly (0 outside [0, pi/2]), as the -v0 Sleeve observed it."""
    return sleeve_equilibrium_load(a) if 0.0 <= a <= 0.5 * math.pi else 0.0


def _check_v0_rod(kwargs):
    """The rod's arguments of the -v0 classes: as the current ones, with None allowed for backend and
    sleeve (the -v0 rod and its channel); returns the resolved number of elements."""
    check_choice("preset", kwargs["preset"], sorted(PRESETS))
    n = resolve_elements(kwargs["n_elements"], resolve_backend(kwargs["backend"]))
    SHARED_PARAMS["timestep"].validate(kwargs["timestep"])
    if kwargs.get("sleeve") is not None:
        SHARED_PARAMS["sleeve"].validate(kwargs["sleeve"])
    return n


class _Frozen:
    """What every -v0 class does differently from its current parent (see the module docstring)."""

    _hypot = staticmethod(_np_hypot)
    _check_rod = staticmethod(_check_v0_rod)

    def _advance(self, n):
        """``n`` physics steps; the readings stay those ``mj_step`` evaluated before its integration."""
        self.arm.step(n)

    def _diverged(self):
        return self.arm.is_unstable()

    def _set_tip_mass(self, mass):
        # The flex and cable rods keep the tip-mass arithmetic they were recorded with.
        self.arm.set_tip_mass(mass, legacy=self.arm.backend in ("flex", "cable"))


def _constructor_kwargs(local_vars):
    return {k: v for k, v in local_vars.items() if k not in ("self", "__class__")}


class SoftArmReachEnv(_Frozen, reach.SoftArmReachEnv):
    _predict = staticmethod(branch_prediction)

    def __init__(
        self,
        preset: str = "catapult_short",
        backend: str | None = None,
        n_elements: int | None = 10,
        sleeve: str | None = None,
        load_length: float = 0.1,
        load_length_range: tuple | None = None,
        length_range: tuple = (0.2, 0.42),
        target_mode: str = "workspace",
        optimal_phi_range: tuple = (0.7853981633974483, 2.356194490192345),
        optimal_margin: float = 0.02,
        success_tolerance: float = 0.01,
        success_speed: float = 0.05,
        terminate_on_success: bool = True,
        max_clamp_speed: float = 2.0,
        max_feed_speed: float = 0.2,
        action_mode: str = "velocity",
        setpoint_gains: tuple = (3.0, 20.0),
        tip_damping_ratio: float = 0.5,
        frame_skip: int = 10,
        timestep: float = 0.002,
        distance_weight: float = 1.0,
        shaping_weight: float = 1.0,
        proximity_weight: float = 5.0,
        proximity_scale: float = 0.02,
        proximity_speed_scale: float = 0.1,
        settle_weight: float = 0.1,
        length_weight: float = 0.0,
        reaching_arm_observation: bool = False,
        precision_observation: bool = False,
        optimal_length_tolerance: float | None = None,
        optimal_length_observation: bool = False,
        shaping_gamma: float = 0.99,
        ctrl_cost_weight: float = 0.01,
        success_bonus: float = 10.0,
        reset_noise_scale: float = 0.05,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera_name: str | None = "side",
        camera_id: int | None = None,
        default_camera_config: dict | None = None,
        max_geom: int = 1000,
        visual_options: dict | None = None,
    ):
        super().__init__(**_constructor_kwargs(locals()))


class SoftArmCatapultEnv(_Frozen, catapult.SoftArmCatapultEnv):
    def __init__(
        self,
        preset: str = "catapult_short",
        backend: str | None = None,
        n_elements: int | None = 12,
        load_ratio_range: tuple = (3.0, 3.0),
        max_clamp_speed: float = 2.0,
        release_threshold: float = 0.9,
        release_hold_steps: int = 2,
        ground_depth: float = 2.0,
        frame_skip: int = 10,
        timestep: float = 0.002,
        distance_weight: float = 1.0,
        landing_shaping_weight: float = 0.0,
        snap_shaping_weight: float = 0.0,
        energy_shaping_weight: float = 0.0,
        shaping_gamma: float = 0.99,
        ctrl_cost_weight: float = 0.001,
        reset_noise_scale: float = 0.05,
        start_wind_up: float = 0.0,
        fast_flight: bool = False,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera_name: str | None = "side",
        camera_id: int | None = None,
        default_camera_config: dict | None = None,
        max_geom: int = 1000,
        visual_options: dict | None = None,
    ):
        super().__init__(**_constructor_kwargs(locals()))

    def _update_features(self):
        super()._update_features()
        self._land_pred = np.float64(self._land_pred)  # -v0 handed the landing prediction out as numpy's


class SoftArmSleeveEnv(_Frozen, sleeve.SoftArmSleeveEnv):
    _predict = staticmethod(branch_prediction)

    def __init__(
        self,
        preset: str = "sleeve_pc_550",
        backend: str | None = None,
        n_elements: int | None = 8,
        sleeve: str | None = None,
        p_range: tuple = (1.0, 3.0),
        alpha_range: tuple = (0.5235987755982988, 1.0471975511965976),
        target_length_ratio: float = 1.0,
        length_limits: tuple = (0.2, 1.8),
        max_sleeve_speed: float = 3.0,
        frame_skip: int = 10,
        timestep: float = 0.002,
        hold_reward: float = 1.0,
        length_weight: float = 1.0,
        ctrl_cost_weight: float = 0.01,
        termination_penalty: float = 10.0,
        render_mode: str | None = None,
        width: int = 480,
        height: int = 480,
        camera_name: str | None = "side",
        camera_id: int | None = None,
        default_camera_config: dict | None = None,
        max_geom: int = 1000,
        visual_options: dict | None = None,
    ):
        super().__init__(**_constructor_kwargs(locals()))
        self._p_tr = transition_load_table(*self._alpha_range)  # p_tr with numpy's exp
        self._equilibrium_load = _exact_equilibrium_load


_INTRO = """
    LEGACY: {id}, frozen (``softarm_env.envs.legacy_v0``). The current task is {id1},
    ``{current}``; this class is that class with the -v0 rod (``backend=None``: flex on
    MuJoCo 4, cable on MuJoCo 3{sleeve_note}), the readings of the state before the last physics
    step, the exact feature code and the -v0 defaults below. The rest of this text is the
    current class's.
"""


def _v0_doc(cls, current, env_id):
    """The docstring of ``current`` with the defaults of ``cls`` in its Arguments table, after a legacy note."""
    doc = current.__doc__
    params = inspect.signature(cls.__init__).parameters
    for name, p in params.items():
        if name == "self":
            continue
        value = f'"{p.default}"' if isinstance(p.default, str) else repr(p.default)
        row = re.compile(rf"(\|\s*`{name}`\s*\|[^|]*\|\s*)`[^`]*`")
        doc = row.sub(lambda m, value=value: f"{m.group(1)}`{value}`", doc, count=1)
    sleeve_note = "; ``sleeve=None``: its spring channel" if "sleeve" in params else ""
    intro = _INTRO.format(
        id=env_id, current=f"{current.__module__}.{current.__name__}", id1=env_id[:-1] + "1", sleeve_note=sleeve_note
    )
    return intro + doc


SoftArmReachEnv.__doc__ = _v0_doc(SoftArmReachEnv, reach.SoftArmReachEnv, "SoftArmReach-v0")
SoftArmCatapultEnv.__doc__ = _v0_doc(SoftArmCatapultEnv, catapult.SoftArmCatapultEnv, "SoftArmCatapult-v0")
SoftArmSleeveEnv.__doc__ = _v0_doc(SoftArmSleeveEnv, sleeve.SoftArmSleeveEnv, "SoftArmSleeve-v0")
