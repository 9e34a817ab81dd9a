"""Obstacle layer: marks laser returns as lethal and clears the cells the beams pass through."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cogarch.kernels import njit
from cogarch.errors import ConfigError
from cogarch.robot import LaserScan
from cogarch.tier4_skills.navigation.costmap import (
    FREE_SPACE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    Bounds,
    CellWindow,
    CombineRule,
    Costmap2D,
    LayeredCostmap,
    Layer,
)


@dataclass(frozen=True)
class _PendingScan:
    scan: LaserScan
    x: float
    y: float
    yaw: float


class ObstacleLayer(Layer):
    """Nav2's ObstacleLayer for a 2D laser: raytrace clearing, then marking.

    Marks persist until a later beam passes through them. The layer keeps its own grid with
    the master's geometry; unobserved cells are NO_INFORMATION so they do not overwrite others.

    Args:
        obstacle_max_range: returns farther than this are not marked (m).
        obstacle_min_range: returns nearer than this are not marked (m).
        raytrace_max_range: beams clear free space up to this distance (m).
        raytrace_min_range: beams clear from this distance on (m).
        marking: mark returns as obstacles.
        clearing: clear free space along beams.
    """

    combine_rule = CombineRule.MAX

    def __init__(self, name: str = "obstacle_layer", *, obstacle_max_range: float = 2.5,
                 obstacle_min_range: float = 0.0, raytrace_max_range: float = 3.0,
                 raytrace_min_range: float = 0.0, marking: bool = True, clearing: bool = True,
                 **kwargs: object) -> None:
        super().__init__(name, **kwargs)  # type: ignore[arg-type]
        for key, value in (("obstacle_max_range", obstacle_max_range),
                           ("obstacle_min_range", obstacle_min_range),
                           ("raytrace_max_range", raytrace_max_range),
                           ("raytrace_min_range", raytrace_min_range)):
            if not (isinstance(value, (int, float)) and value >= 0):
                raise ConfigError(f"must be a distance >= 0, got {value!r}", key=f"{name}.{key}")
        self.obstacle_max_range = float(obstacle_max_range)
        self.obstacle_min_range = float(obstacle_min_range)
        self.raytrace_max_range = float(raytrace_max_range)
        self.raytrace_min_range = float(raytrace_min_range)
        self.marking = bool(marking)
        self.clearing = bool(clearing)
        self.grid: Costmap2D | None = None
        self._pending: list[_PendingScan] = []

    def initialize(self, costmap: LayeredCostmap) -> None:
        super().initialize(costmap)
        m = costmap.master
        self.grid = Costmap2D(m.width, m.height, m.resolution, m.origin_x, m.origin_y,
                              default_value=NO_INFORMATION)

    def add_scan(self, scan: LaserScan, sensor_x: float, sensor_y: float,
                 sensor_yaw: float) -> None:
        """Keep a scan taken from the sensor pose (map frame) for the next update.

        Only the newest scan is applied (Nav2's observation_persistence 0): marks already made
        persist, and a costmap updating slower than the laser would only redo the same rays.
        """
        self._pending = []
        self._pending.append(_PendingScan(scan, float(sensor_x), float(sensor_y),
                                          float(sensor_yaw)))

    def on_origin_moved(self) -> None:
        if self.grid is not None and self.costmap is not None:
            m = self.costmap.master
            self.grid.move_origin(m.origin_x, m.origin_y)

    def reset(self) -> None:
        if self.grid is not None:
            self.grid.reset()
        self._pending.clear()

    def update_bounds(self, robot_x: float, robot_y: float, robot_yaw: float,
                      bounds: Bounds) -> None:
        if self.grid is None:
            return
        for pending in self._pending:
            self._apply(pending, bounds)
        self._pending.clear()

    def update_costs(self, master: Costmap2D, window: CellWindow) -> None:
        if self.grid is None or window.empty:
            return
        self.write(master, window, self.grid.grid[window.slices])

    def _apply(self, pending: _PendingScan, bounds: Bounds) -> None:
        grid = self.grid
        assert grid is not None
        scan = pending.scan
        ranges = np.asarray(scan.ranges, dtype=np.float64)
        angles = pending.yaw + scan.angles()
        cos, sin = np.cos(angles), np.sin(angles)
        finite = np.isfinite(ranges)
        reach = max(self.raytrace_max_range, self.obstacle_max_range)
        bounds.include_circle(pending.x, pending.y, reach + grid.resolution)
        length = np.zeros(0)
        t = np.zeros(0)
        if self.clearing:
            # Beams without a return clear up to their maximum range.
            length = np.where(finite, ranges, min(scan.range_max, self.raytrace_max_range))
            length = np.minimum(length, self.raytrace_max_range)
            step = grid.resolution / 2.0
            t = np.arange(self.raytrace_min_range, max(float(length.max(initial=0.0)), 0.0), step)
        hit = np.zeros(0, dtype=np.bool_)
        if self.marking:
            hit = finite & (ranges >= max(scan.range_min, self.obstacle_min_range)) \
                & (ranges <= min(self.obstacle_max_range, scan.range_max))
        # Compiled: clearing visits every sample of every beam (~100 x 300), which as numpy
        # arrays cost more than the rest of the costmap update.
        _raytrace(grid.grid, grid.origin_x, grid.origin_y, grid.resolution, pending.x, pending.y,
                  cos, sin, ranges, length, t, hit)


@njit(cache=True)
def _raytrace(grid: np.ndarray, origin_x: float, origin_y: float, resolution: float,
              x: float, y: float, cos: np.ndarray, sin: np.ndarray, ranges: np.ndarray,
              length: np.ndarray, t: np.ndarray, hit: np.ndarray) -> None:  # pragma: no cover
    """Clear the samples ``t`` of each beam short of its ``length`` (less one cell), then
    mark the returns flagged in ``hit``; samples outside the grid are skipped."""
    height, width = grid.shape
    for b in range(len(length)):
        # Stop one cell short of the return so the hit cell itself is not cleared.
        stop = length[b] - resolution
        for i in range(len(t)):
            if not t[i] < stop:
                break  # the samples ascend: the rest of this beam lies beyond its stop too
            col = int(np.floor((x + cos[b] * t[i] - origin_x) / resolution))
            row = int(np.floor((y + sin[b] * t[i] - origin_y) / resolution))
            if 0 <= col < width and 0 <= row < height:
                grid[row, col] = FREE_SPACE
    for b in range(len(hit)):
        if hit[b]:
            col = int(np.floor((x + cos[b] * ranges[b] - origin_x) / resolution))
            row = int(np.floor((y + sin[b] * ranges[b] - origin_y) / resolution))
            if 0 <= col < width and 0 <= row < height:
                grid[row, col] = LETHAL_OBSTACLE
