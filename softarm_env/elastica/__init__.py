"""Analytical elastica of the soft arm (pure numpy/scipy; never imports mujoco or gymnasium)."""

from .clamp import (
    Equilibrium,
    Trajectory,
    compass_trajectory,
    energy_difference,
    energy_release,
    equilibria,
    self_intersection_load_ratio,
    snap_angle,
    snap_configuration,
    snap_destination,
    stable_equilibrium,
)
from .clamp_fast import BranchState, stable_branch_state
from .reach import (
    OptimalArm,
    RadialReach,
    ReachExtrema,
    ReachingArm,
    optimal_arm,
    phi_max,
    phi_snap,
    radial_reach,
    reach_extrema,
    reaching_arm,
)
from .sleeve import configurational_force, sleeve_equilibrium_load, simulate_release, simulate_release_physical, transition_load, transition_loads, lowest_ejecting_load, release_map, ReleaseResult  # noqa: E501
