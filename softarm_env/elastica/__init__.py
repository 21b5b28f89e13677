"""Analytical elastica of the soft arm (pure numpy/scipy; never imports mujoco or gymnasium)."""
