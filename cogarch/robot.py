"""The robot adapter: what skills need from a robot, simulated or real.

The simulator (``cogarch.sim``) implements it; a real-robot adapter implements the same
methods on top of its drivers, so the same mission runs on either without change. The robot's
pose is not part of the adapter: the adapter keeps the transform arcs ``map -> odom ->
base_link`` of the knowledge graph up to date, and skills read poses from the graph.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

from cogarch.observations import PersonObservation


@dataclass(frozen=True)
class LaserScan:
    """A planar laser scan in the ``frame`` frame (ROS sensor_msgs/LaserScan semantics).

    ``ranges[i]`` is the distance along ``angle_min + i * angle_increment``; ``inf`` means no
    return within ``range_max``.
    """

    ranges: np.ndarray
    angle_min: float
    angle_increment: float
    range_min: float
    range_max: float
    stamp: float
    frame: str = "base_link"

    def angles(self) -> np.ndarray:
        """The beams' angles (read-only: worked out once per scan, which several skills and
        actions read each cycle)."""
        cached = self.__dict__.get("_angles")
        if cached is None:
            cached = self.angle_min + self.angle_increment * np.arange(len(self.ranges))
            cached.flags.writeable = False
            object.__setattr__(self, "_angles", cached)  # a cache, not a field of the scan
        return cached


@dataclass(frozen=True)
class Utterance:
    """Something said near the robot and heard by it."""

    speaker: str
    text: str
    stamp: float


@runtime_checkable
class RobotAdapter(Protocol):
    """What the skills call on a robot."""

    base_frame: str
    radius: float

    def send_velocity(self, linear: float, angular: float) -> None:
        """Command the base: forward speed (m/s) and turn rate (rad/s), held until the next command."""

    def laser_scan(self) -> LaserScan | None:
        """The latest scan, or None before the first."""

    def people_observations(self) -> list[PersonObservation]:
        """People seen since the last call (by the camera pipeline or the simulated sensor)."""

    def say(self, text: str, to: str | None = None) -> None:
        """Speak ``text`` (optionally addressed to a person id)."""

    def heard(self) -> list[Utterance]:
        """Utterances heard since the last call."""
