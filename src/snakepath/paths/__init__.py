"""Planar paths parameterized by arc length, and projection of the robot's CM onto them."""

from .base import Path, Projection, StraightLine

__all__ = ["Path", "Projection", "StraightLine"]
