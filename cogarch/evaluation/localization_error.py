"""How far the robot's own pose estimate was from the truth over a run (simulator side)."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from cogarch.components import Component
from cogarch.errors import CogarchError


class LocalizationErrorRecorder(Component):
    """Compares the graph's ``map -> base_link`` (what the robot believes) with the world's
    true pose at every tick; :meth:`summary` gives the figures of the run.

    It reads the simulator's truth, so it is evaluation, never robot-side code.

    Args:
        world: the simulated world.
        base_frame: the robot's frame in the graph.
        rate_hz: comparisons per simulated second.
    """

    name = "localization_recorder"
    rate_hz = 10.0

    def __init__(self, world: Any, name: str | None = None, base_frame: str = "base_link",
                 rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        self.world = world
        self.base_frame = base_frame
        #: (time, position error m, heading error rad) per comparison.
        self.samples: list[tuple[float, float, float]] = []

    def step(self) -> None:
        try:
            x, y, yaw = self.graph.pose2d(self.base_frame, "map")
        except CogarchError:
            return  # no estimate published yet
        truth = self.world.robot
        heading = abs(math.remainder(yaw - truth.yaw, 2.0 * math.pi))
        self.samples.append((self.now, math.hypot(x - truth.x, y - truth.y), heading))

    def summary(self) -> dict[str, Any]:
        """Mean, max and final position (m) and heading (deg) error, and the samples' count."""
        return localization_summary(self.samples)


def localization_summary(samples: list[tuple[float, float, float]]) -> dict[str, Any]:
    """The figures of (time, position error, heading error rad) samples (see the recorder)."""
    if not samples:
        return {"samples": 0}
    data = np.array(samples)
    position, heading = data[:, 1], np.degrees(data[:, 2])
    return {
        "samples": len(samples),
        "position_error_m": {"mean": round(float(position.mean()), 4),
                             "max": round(float(position.max()), 4),
                             "final": round(float(position[-1]), 4)},
        "heading_error_deg": {"mean": round(float(heading.mean()), 3),
                              "max": round(float(heading.max()), 3),
                              "final": round(float(heading[-1]), 3)},
    }
