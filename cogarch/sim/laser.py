"""The simulated planar laser: rays cast against the floor plan and people's bodies."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cogarch.kernels import njit
from cogarch.robot import LaserScan
from cogarch.sim.floor_plan import FloorPlan


@dataclass(frozen=True)
class LaserSpec:
    """A planar laser mounted on the robot base (TIAGo-like defaults).

    Attributes:
        fov: total field of view (rad), centred on the robot's heading.
        beams: number of rays.
        range_min: returns closer than this are reported as ``inf`` (sensor blind zone).
        range_max: returns farther than this are reported as ``inf``.
        noise: standard deviation (m) of Gaussian range noise; 0 is exact.
        offset_x: forward mounting offset (m) of the laser from base_link.
    """

    fov: float = math.radians(190.0)
    beams: int = 191
    range_min: float = 0.05
    range_max: float = 10.0
    noise: float = 0.0
    offset_x: float = 0.0

    @property
    def angle_min(self) -> float:
        return -0.5 * self.fov

    @property
    def angle_increment(self) -> float:
        return self.fov / (self.beams - 1) if self.beams > 1 else 0.0

    def angles(self) -> np.ndarray:
        return self.angle_min + self.angle_increment * np.arange(self.beams)


def rays_to_circles(x: float, y: float, angles: np.ndarray, cx: np.ndarray, cy: np.ndarray,
                    radius: np.ndarray) -> np.ndarray:
    """Distance along each ray to the nearest circle it hits (``inf`` for none)."""
    return _rays_to_circles(float(x), float(y), np.ascontiguousarray(angles, dtype=np.float64),
                            np.ascontiguousarray(cx, dtype=np.float64),
                            np.ascontiguousarray(cy, dtype=np.float64),
                            np.ascontiguousarray(radius, dtype=np.float64))


@njit(cache=True)
def _rays_to_circles(x: float, y: float, angles: np.ndarray, cx: np.ndarray, cy: np.ndarray,
                     radius: np.ndarray) -> np.ndarray:  # pragma: no cover
    out = np.full(len(angles), np.inf)
    for i in range(len(angles)):
        dx = np.cos(angles[i])
        dy = np.sin(angles[i])
        for j in range(len(cx)):
            ox = cx[j] - x
            oy = cy[j] - y
            along = ox * dx + oy * dy          # projection of the centre on the ray
            if along <= 0.0:
                continue
            half_chord2 = radius[j] * radius[j] - (ox * ox + oy * oy - along * along)
            if half_chord2 < 0.0:
                continue
            d = max(along - np.sqrt(half_chord2), 0.0)   # 0 for a ray starting inside a body
            if d < out[i]:
                out[i] = d
    return out


class Laser:
    """Produces LaserScans for a robot pose.

    Args:
        spec: the laser's geometry and noise.
        rng: the world's random generator (range noise).
    """

    def __init__(self, spec: LaserSpec, rng: np.random.Generator) -> None:
        self.spec = spec
        self.rng = rng
        self._angles = spec.angles()

    def scan(self, plan: FloorPlan, pose: tuple[float, float, float], stamp: float,
             bodies: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
             frame: str = "base_link") -> LaserScan:
        """Cast every beam from ``pose`` (x, y, yaw in the map) against walls and ``bodies``.

        Args:
            plan: the floor plan of the robot's floor (closed doors included).
            pose: the laser's pose in the map frame.
            stamp: the scan time.
            bodies: (x, y, radius) arrays of people's bodies on the same floor.
            frame: the frame the scan is reported in.
        """
        spec = self.spec
        x, y, yaw = pose
        if spec.offset_x:
            x += spec.offset_x * math.cos(yaw)
            y += spec.offset_x * math.sin(yaw)
        world_angles = self._angles + yaw
        ranges = plan.cast(x, y, world_angles, spec.range_max)
        if bodies is not None and len(bodies[0]):
            ranges = np.minimum(ranges, rays_to_circles(x, y, world_angles, *bodies))
        if spec.noise > 0.0:
            finite = np.isfinite(ranges)
            ranges = ranges + np.where(finite, self.rng.normal(0.0, spec.noise, len(ranges)), 0.0)
        ranges = np.where((ranges < spec.range_min) | (ranges > spec.range_max), np.inf, ranges)
        return LaserScan(ranges=ranges, angle_min=spec.angle_min,
                         angle_increment=spec.angle_increment, range_min=spec.range_min,
                         range_max=spec.range_max, stamp=stamp, frame=frame)
