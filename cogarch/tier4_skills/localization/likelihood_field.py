"""The likelihood field of a map: how far every cell is from the nearest wall (AMCL's model)."""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import distance_transform_edt

from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap

#: Cells at or above this occupancy are walls (map_server's occupied_thresh of 0.65 gives
#: 65; cogarch's rasterised walls are 100).
WALL = 50
#: The field's cells are at most this big (m): a beam end is scored against the wall's
#: surface to within half of it.
FIELD_CELL = 0.0125


class LikelihoodField:
    """Distance (m) from each point of a map to the nearest wall surface, capped.

    A laser beam that ends ``d`` metres from every wall of the map is unlikely from that pose;
    precomputing ``d`` for the whole map once makes scoring a pose a table lookup per beam.
    Cells outside the map and unknown cells are as far as ``max_dist`` (no wall known there).

    Args:
        occupancy_map: the map (axis-aligned: origin yaw 0).
        max_dist: distances are capped here (AMCL's ``laser_likelihood_max_dist``).
        reachable_from: a free point (x, y) of the robot's space: free cells the robot
            cannot reach from it (outside the building, on a rasterised map whose outside
            is free) count as unknown, so that the outer side of a wall is no surface.
    """

    def __init__(self, occupancy_map: OccupancyMap, max_dist: float = 2.0,
                 reachable_from: tuple[float, float] | None = None) -> None:
        occupancy_map.require_axis_aligned("the localisation skill")
        self.map = occupancy_map
        self.max_dist = float(max_dist)
        self.resolution = occupancy_map.resolution
        self.origin = (occupancy_map.origin[0], occupancy_map.origin[1])
        free = (occupancy_map.data >= 0) & (occupancy_map.data < WALL)
        if reachable_from is not None:
            free = _reachable(free, occupancy_map, reachable_from)
        # A beam ends where it enters a wall cell, on the cell's edge; distances between cell
        # centres would put the best fit half a map cell into every wall seen (the estimate
        # pushed that far towards what the robot faces). On a finer grid, less the half
        # cell, the distance is to the surface within FIELD_CELL / 2. Inside a wall it is the
        # distance to the robot's side of it: a beam cannot pass through a surface, so an end
        # deep in a wall, or behind a thin one, is as wrong as one in the open (AMCL scores
        # a wall's inside 0, which lets the estimate slide into the walls ahead by their
        # thickness when the far side of a wall is free space that no robot can reach).
        factor = max(1, math.ceil(self.resolution / FIELD_CELL - 1e-9))
        self.cell = self.resolution / factor
        data = np.repeat(np.repeat(occupancy_map.data, factor, axis=0), factor, axis=1)
        free = np.repeat(np.repeat(free, factor, axis=0), factor, axis=1)
        walls = data >= WALL
        distance = np.full(walls.shape, self.max_dist)
        if walls.any() and free.any():
            to_wall = distance_transform_edt(~walls) * self.cell
            to_free = distance_transform_edt(~free) * self.cell
            distance = np.where(free, to_wall, np.where(walls, to_free, self.max_dist))
            distance = np.maximum(distance - 0.5 * self.cell, 0.0)
        distance = np.minimum(distance, self.max_dist).astype(np.float32)
        # One cell of margin all round, at max_dist, so that any index clipped to the
        # border reads "far from everything" for points outside the map.
        self.distance = np.pad(distance, 1, constant_values=self.max_dist)

    def lookup(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """Distance to the nearest wall at map points (x, y), any shape."""
        rows, cols = self.distance.shape
        col = np.floor((x - self.origin[0]) / self.cell).astype(np.int64) + 1
        row = np.floor((y - self.origin[1]) / self.cell).astype(np.int64) + 1
        np.clip(col, 0, cols - 1, out=col)
        np.clip(row, 0, rows - 1, out=row)
        return self.distance[row, col]


def _reachable(free: np.ndarray, occupancy_map: OccupancyMap,
               point: tuple[float, float]) -> np.ndarray:
    """The free cells connected to ``point`` (all free cells when it is not on one)."""
    from scipy.ndimage import label

    col, row = occupancy_map.world_to_cell(*point)
    if not (0 <= row < free.shape[0] and 0 <= col < free.shape[1]) or not free[row, col]:
        return free
    labels, _ = label(free)
    return labels == labels[row, col]
