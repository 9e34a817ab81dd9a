"""The simulated floor plan: a ground-truth occupancy grid with a cached distance field."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from cogarch.kernels import njit
#: A wall segment (x1, y1, x2, y2, thickness) in metres.
Wall = tuple[float, float, float, float, float]
#: A filled box (xmin, ymin, xmax, ymax) in metres.
Box = tuple[float, float, float, float]


def distance_transform(occupied: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact Euclidean distance (in cells) from every cell centre to the nearest occupied cell
    centre, and that cell's (row, col)."""
    from scipy.ndimage import distance_transform_edt

    distance, (nearest_r, nearest_c) = distance_transform_edt(~occupied, return_indices=True)
    return distance, nearest_r, nearest_c


class FloorPlan:
    """What is solid on one floor: a boolean grid plus the lookups the simulator needs.

    ``occupied[row, col]`` covers the cell whose lower-left corner is
    ``(origin_x + col * resolution, origin_y + row * resolution)``: row 0 is the bottom row,
    as in a ROS OccupancyGrid. The outermost ring of cells is always solid so rays and
    people never leave the grid. The distance field is computed on first use and cached.

    Args:
        occupied: boolean grid, True where solid.
        resolution: cell size in metres.
        origin: map coordinates (x, y) of the lower-left corner of cell (0, 0).
    """

    def __init__(self, occupied: np.ndarray, resolution: float,
                 origin: tuple[float, float] = (0.0, 0.0)) -> None:
        grid = np.array(occupied, dtype=bool)
        if grid.ndim != 2 or min(grid.shape) < 3:
            raise ValueError(f"floor plan grid must be 2-D and at least 3x3, got {grid.shape}")
        if resolution <= 0:
            raise ValueError(f"resolution must be > 0, got {resolution}")
        grid[0, :] = grid[-1, :] = True
        grid[:, 0] = grid[:, -1] = True
        self.occupied = grid
        self.resolution = float(resolution)
        self.origin = (float(origin[0]), float(origin[1]))
        self._distance: np.ndarray | None = None
        self._nearest: tuple[np.ndarray, np.ndarray] | None = None
        self._distance_cells: np.ndarray | None = None

    # ------------------------------------------------------------------------ construction
    @classmethod
    def from_geometry(cls, bounds: Box, resolution: float, walls: Sequence[Wall] = (),
                      boxes: Sequence[Box] = ()) -> FloorPlan:
        """Rasterise wall segments and filled boxes into a grid covering ``bounds``.

        A wall is at least ~1.5 cells thick so that no ray slips diagonally through it.
        """
        xmin, ymin, xmax, ymax = bounds
        cols = int(math.ceil((xmax - xmin) / resolution - 1e-9))
        rows = int(math.ceil((ymax - ymin) / resolution - 1e-9))
        grid = np.zeros((rows, cols), dtype=bool)
        plan = cls(grid, resolution, (xmin, ymin))
        plan.occupied[:] = False
        for wall in walls:
            plan.occupied |= plan.segment_mask(wall)
        for box in boxes:
            plan.occupied |= plan.box_mask(box)
        plan.occupied[0, :] = plan.occupied[-1, :] = True
        plan.occupied[:, 0] = plan.occupied[:, -1] = True
        return plan

    def segment_mask(self, wall: Wall) -> np.ndarray:
        """Cells covered by a thick segment (x1, y1, x2, y2, thickness)."""
        x1, y1, x2, y2, thickness = wall
        half = max(thickness / 2.0, 0.72 * self.resolution)
        xs, ys = self.cell_centres()
        dx, dy = x2 - x1, y2 - y1
        length2 = dx * dx + dy * dy
        if length2 == 0.0:
            t = np.zeros_like(xs)
        else:
            t = np.clip(((xs - x1) * dx + (ys - y1) * dy) / length2, 0.0, 1.0)
        d2 = (xs - (x1 + t * dx)) ** 2 + (ys - (y1 + t * dy)) ** 2
        return d2 <= half * half

    def box_mask(self, box: Box) -> np.ndarray:
        """Cells whose centre lies inside the box (xmin, ymin, xmax, ymax)."""
        xmin, ymin, xmax, ymax = box
        xs, ys = self.cell_centres()
        return (xs >= xmin) & (xs <= xmax) & (ys >= ymin) & (ys <= ymax)

    def cell_centres(self) -> tuple[np.ndarray, np.ndarray]:
        rows, cols = self.occupied.shape
        res = self.resolution
        xs = self.origin[0] + (np.arange(cols) + 0.5) * res
        ys = self.origin[1] + (np.arange(rows) + 0.5) * res
        return np.broadcast_to(xs[None, :], (rows, cols)), np.broadcast_to(ys[:, None], (rows, cols))

    def with_solid(self, mask: np.ndarray) -> FloorPlan:
        """A copy with ``mask`` cells made solid (closed doors); the distance field is recomputed."""
        return FloorPlan(self.occupied | mask, self.resolution, self.origin)

    # ---------------------------------------------------------------------------- geometry
    @property
    def shape(self) -> tuple[int, int]:
        return self.occupied.shape  # type: ignore[return-value]

    @property
    def bounds(self) -> Box:
        rows, cols = self.occupied.shape
        x0, y0 = self.origin
        return (x0, y0, x0 + cols * self.resolution, y0 + rows * self.resolution)

    def cells(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(row, col) of points, clipped to the grid (the solid border catches what is outside)."""
        rows, cols = self.occupied.shape
        inv = 1.0 / self.resolution
        # maximum/minimum rather than np.clip: the same result at a third of the overhead.
        c = np.minimum(np.maximum(((np.asarray(xs) - self.origin[0]) * inv).astype(np.int64), 0),
                       cols - 1)
        r = np.minimum(np.maximum(((np.asarray(ys) - self.origin[1]) * inv).astype(np.int64), 0),
                       rows - 1)
        return r, c

    def is_occupied(self, xs: np.ndarray | float, ys: np.ndarray | float) -> np.ndarray:
        r, c = self.cells(np.asarray(xs, dtype=float), np.asarray(ys, dtype=float))
        return self.occupied[r, c]

    @property
    def distance(self) -> np.ndarray:
        """Distance (m) from each cell centre to the nearest solid cell centre."""
        if self._distance is None:
            d, nr, nc = distance_transform(self.occupied)
            self._distance = d * self.resolution
            self._nearest = (nr, nc)
        return self._distance

    def clearance(self, xs: np.ndarray | float, ys: np.ndarray | float) -> np.ndarray:
        """Approximate distance (m) from points to the nearest solid surface (0 inside solid)."""
        xs = np.asarray(xs, dtype=float)
        ys = np.asarray(ys, dtype=float)
        if xs.ndim == 1 and xs.shape == ys.shape:
            # A few points (the people each step): one compiled lookup, same cells as cells().
            return _lookup(self.distance, None, None, self.origin[0], self.origin[1],
                           self.resolution, xs, ys)[0]
        r, c = self.cells(xs, ys)
        # Cell-centre distance minus half a cell: the surface of the solid cell is that much closer.
        return np.maximum(self.distance[r, c] - 0.5 * self.resolution, 0.0)

    def clearance_at(self, x: float, y: float) -> float:
        """``clearance`` of one point, without array overhead (the robot's footprint check)."""
        rows, cols = self.occupied.shape
        c = min(max(int((x - self.origin[0]) / self.resolution), 0), cols - 1)
        r = min(max(int((y - self.origin[1]) / self.resolution), 0), rows - 1)
        return max(float(self.distance[r, c]) - 0.5 * self.resolution, 0.0)

    def wall_lookup(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(clearance, nearest solid x, nearest solid y) of points in one grid lookup."""
        _ = self.distance
        assert self._nearest is not None
        nr, nc = self._nearest
        xs = np.asarray(xs, dtype=float)
        ys = np.asarray(ys, dtype=float)
        if xs.ndim == 1 and xs.shape == ys.shape:
            return _lookup(self.distance, nr, nc, self.origin[0], self.origin[1],
                           self.resolution, xs, ys)
        r, c = self.cells(xs, ys)
        res = self.resolution
        return (np.maximum(self.distance[r, c] - 0.5 * res, 0.0),
                self.origin[0] + (nc[r, c] + 0.5) * res, self.origin[1] + (nr[r, c] + 0.5) * res)

    def nearest_solid(self, xs: np.ndarray, ys: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Map coordinates of the nearest solid cell centre to each point."""
        _ = self.distance
        assert self._nearest is not None
        r, c = self.cells(xs, ys)
        nr, nc = self._nearest
        res = self.resolution
        return (self.origin[0] + (nc[r, c] + 0.5) * res, self.origin[1] + (nr[r, c] + 0.5) * res)

    # --------------------------------------------------------------------------- ray casting
    def _cell_distance(self) -> np.ndarray:
        if self._distance_cells is None:
            self._distance_cells = np.ascontiguousarray(self.distance / self.resolution)
        return self._distance_cells

    def cast(self, x: float, y: float, angles: np.ndarray, range_max: float) -> np.ndarray:
        """Exact distance along each ray from (x, y) to the first solid cell; ``inf`` beyond
        ``range_max``.

        A compiled loop per ray: jumps through open space by the distance field, then a grid
        traversal (Amanatides & Woo) near walls, so the hit is exactly where the ray enters the
        first solid cell.
        """
        angles = np.ascontiguousarray(angles, dtype=np.float64)
        limits = np.full(len(angles), float(range_max))
        return _traverse(self.occupied, self._cell_distance(), self.origin[0], self.origin[1],
                         self.resolution, float(x), float(y), angles, limits)

    def line_of_sight(self, x: float, y: float, xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
        """Whether the straight line from (x, y) to each target crosses no solid cell."""
        xs = np.asarray(xs, dtype=float)
        ys = np.asarray(ys, dtype=float)
        if xs.size == 0:
            return np.zeros(0, dtype=bool)
        dist = np.hypot(xs - x, ys - y)
        angles = np.arctan2(ys - y, xs - x)
        hits = _traverse(self.occupied, self._cell_distance(), self.origin[0], self.origin[1],
                         self.resolution, float(x), float(y), angles, dist)
        return np.isinf(hits)


@njit(cache=True)
def _traverse(solid: np.ndarray, distance: np.ndarray, origin_x: float, origin_y: float,
              resolution: float, x: float, y: float, angles: np.ndarray,
              limits: np.ndarray) -> np.ndarray:  # pragma: no cover
    """Per ray: distance to the first solid cell (``inf`` when none within its limit).

    Far from walls a ray jumps by the free distance around it (the distance field, in cells,
    minus a margin covering the offsets inside both cells); within two cells of a wall it walks
    cell by cell (Amanatides & Woo) so the hit is exactly where it enters the solid cell.
    """
    rows, cols = solid.shape
    out = np.full(len(angles), np.inf)
    gx = (x - origin_x) / resolution
    gy = (y - origin_y) / resolution
    if gx < 0.0 or gy < 0.0 or gx >= cols or gy >= rows:
        return out
    if solid[int(gy), int(gx)]:
        out[:] = 0.0
        return out
    for i in range(len(angles)):
        dx = np.cos(angles[i])
        dy = np.sin(angles[i])
        limit = limits[i] / resolution
        # Jump through open space.
        t = 0.0
        while True:
            c = int(gx + dx * t)
            r = int(gy + dy * t)
            jump = distance[r, c] - 1.5
            if jump < 2.0:
                break
            t += jump
            if t > limit:
                break
        if t > limit:
            continue
        px = gx + dx * t
        py = gy + dy * t
        c = int(px)
        r = int(py)
        if dx > 0.0:
            step_c, t_c, dt_c = 1, t + (c + 1 - px) / dx, 1.0 / dx
        elif dx < 0.0:
            step_c, t_c, dt_c = -1, t + (c - px) / dx, -1.0 / dx
        else:
            step_c, t_c, dt_c = 0, np.inf, np.inf
        if dy > 0.0:
            step_r, t_r, dt_r = 1, t + (r + 1 - py) / dy, 1.0 / dy
        elif dy < 0.0:
            step_r, t_r, dt_r = -1, t + (r - py) / dy, -1.0 / dy
        else:
            step_r, t_r, dt_r = 0, np.inf, np.inf
        while True:
            if t_c < t_r:
                t = t_c
                c += step_c
                t_c += dt_c
            else:
                t = t_r
                r += step_r
                t_r += dt_r
            if t > limit or c < 0 or r < 0 or c >= cols or r >= rows:
                break
            if solid[r, c]:
                out[i] = t * resolution
                break
            # Back in open space (the ray grazed a corner): jump again.
            jump = distance[r, c] - 1.5
            if jump >= 4.0:
                t += jump
                if t > limit:
                    break
                px = gx + dx * t
                py = gy + dy * t
                c = int(px)
                r = int(py)
                if dx > 0.0:
                    t_c = t + (c + 1 - px) / dx
                elif dx < 0.0:
                    t_c = t + (c - px) / dx
                if dy > 0.0:
                    t_r = t + (r + 1 - py) / dy
                elif dy < 0.0:
                    t_r = t + (r - py) / dy
    return out


@njit(cache=True)
def _lookup(distance: np.ndarray, nearest_r: np.ndarray | None, nearest_c: np.ndarray | None,
            origin_x: float, origin_y: float, resolution: float, xs: np.ndarray,
            ys: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover
    """Clearance of points and, when the nearest-cell grids are given, the centre of their
    nearest solid cell: :meth:`FloorPlan.wall_lookup` with :meth:`FloorPlan.cells`' rounding."""
    rows, cols = distance.shape
    inv = 1.0 / resolution
    n = len(xs)
    clearance = np.empty(n)
    wall_x = np.empty(n if nearest_c is not None else 0)
    wall_y = np.empty(n if nearest_r is not None else 0)
    for i in range(n):
        c = min(max(int((xs[i] - origin_x) * inv), 0), cols - 1)
        r = min(max(int((ys[i] - origin_y) * inv), 0), rows - 1)
        clearance[i] = max(distance[r, c] - 0.5 * resolution, 0.0)
        if nearest_c is not None and nearest_r is not None:
            wall_x[i] = origin_x + (nearest_c[r, c] + 0.5) * resolution
            wall_y[i] = origin_y + (nearest_r[r, c] + 0.5) * resolution
    return clearance, wall_x, wall_y
