"""Scripted MuJoCo experiments mirroring the thesis: rotating clamp (statics, rotation, snap-back)
and sliding sleeve (hold by the feed motor, sudden release)."""

from .clamp import RotationResult, StaticResult, detect_snap, make_clamp_arm, rotate_clamp, static_equilibrium
from .sleeve import (
    HoldResult,
    ReleaseResult,
    hold_in_sleeve,
    predicted_feed_force,
    release_in_sleeve,
    simulated_transition_load,
)

__all__ = [
    "StaticResult",
    "RotationResult",
    "static_equilibrium",
    "rotate_clamp",
    "detect_snap",
    "make_clamp_arm",
    "HoldResult",
    "ReleaseResult",
    "hold_in_sleeve",
    "release_in_sleeve",
    "predicted_feed_force",
    "simulated_transition_load",
]
