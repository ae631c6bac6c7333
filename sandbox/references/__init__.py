"""Payload reference trajectories (position to jerk, attitude to angular acceleration)."""

from sandbox.references.trajectories import Reference, Trajectory, build_trajectory

__all__ = ["Reference", "Trajectory", "build_trajectory"]
