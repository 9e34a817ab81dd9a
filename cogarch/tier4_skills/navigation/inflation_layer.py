"""Inflation layer: Nav2's exponential cost decay around lethal cells."""

from __future__ import annotations

import math

import numpy as np

from cogarch.kernels import njit
from cogarch.errors import ConfigError
from cogarch.tier4_skills.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    MAX_NON_OBSTACLE,
    NO_INFORMATION,
    Bounds,
    CellWindow,
    CombineRule,
    Costmap2D,
    Layer,
)


def inflation_cost(distance_m: np.ndarray | float, inscribed_radius: float,
                   cost_scaling_factor: float, inflation_radius: float) -> np.ndarray:
    """Nav2's inflation cost at a distance (m) from the nearest lethal cell.

    0 -> LETHAL; up to the inscribed radius -> INSCRIBED; then
    ``252 * exp(-cost_scaling_factor * (d - inscribed_radius))`` truncated to an integer;
    beyond ``inflation_radius`` -> 0.
    """
    d = np.asarray(distance_m, dtype=np.float64)
    decay = MAX_NON_OBSTACLE * np.exp(-cost_scaling_factor * (d - inscribed_radius))
    cost = np.where(d <= inscribed_radius, INSCRIBED_INFLATED_OBSTACLE,
                    np.floor(np.minimum(decay, MAX_NON_OBSTACLE)))
    cost = np.where(d > inflation_radius, 0, cost)
    return np.where(d == 0, LETHAL_OBSTACLE, cost).astype(np.uint8)


class InflationLayer(Layer):
    """Inflates every LETHAL cell of the master grid written by the layers before it.

    Args:
        inflation_radius: distance (m) up to which costs decay around obstacles.
        cost_scaling_factor: the decay rate k of ``252 * exp(-k * (d - r_inscribed))``.
        inscribed_radius: overrides the radius taken from the costmap's footprint.
    """

    combine_rule = CombineRule.MAX

    def __init__(self, name: str = "inflation_layer", *, inflation_radius: float = 0.55,
                 cost_scaling_factor: float = 3.0, inscribed_radius: float | None = None,
                 **kwargs: object) -> None:
        super().__init__(name, **kwargs)  # type: ignore[arg-type]
        if not (isinstance(inflation_radius, (int, float)) and inflation_radius >= 0):
            raise ConfigError(f"must be >= 0 (m), got {inflation_radius!r}",
                              key=f"{name}.inflation_radius")
        if not (isinstance(cost_scaling_factor, (int, float)) and cost_scaling_factor > 0):
            raise ConfigError(f"must be > 0, got {cost_scaling_factor!r}",
                              key=f"{name}.cost_scaling_factor")
        self.inflation_radius = float(inflation_radius)
        self.cost_scaling_factor = float(cost_scaling_factor)
        self._inscribed_override = inscribed_radius
        # LETHAL cells as the layers before this one left them. Cells outside an update's
        # window keep the value of their last update, so the layers after this one (a person's
        # lethal core) are never inflated.
        self._sources = np.zeros((0, 0), dtype=bool)
        self._table_key: tuple[float, float, float, float] | None = None
        self._table = np.zeros(0, dtype=np.uint8)

    @property
    def inscribed_radius(self) -> float:
        if self._inscribed_override is not None:
            return float(self._inscribed_override)
        return self.costmap.inscribed_radius if self.costmap is not None else 0.0

    def update_bounds(self, robot_x: float, robot_y: float, robot_yaw: float,
                      bounds: Bounds) -> None:
        # Obstacles changed by earlier layers spread up to the inflation radius.
        grown = bounds.grown(self.inflation_radius)
        bounds.include_bounds(grown)

    def update_costs(self, master: Costmap2D, window: CellWindow) -> None:
        if window.empty:
            return
        margin = int(math.ceil(self.inflation_radius / master.resolution)) + 1
        outer = CellWindow(max(0, window.row0 - margin), min(master.height, window.row1 + margin),
                           max(0, window.col0 - margin), min(master.width, window.col1 + margin))
        if self._sources.shape != master.grid.shape or (self.costmap is not None
                                                        and self.costmap.rolling_window):
            self._sources = master.grid == LETHAL_OBSTACLE
        else:
            self._sources[window.slices] = master.grid[window.slices] == LETHAL_OBSTACLE
        lethal = self._sources[outer.slices]
        if not lethal.any():
            return
        row0, col0 = window.row0 - outer.row0, window.col0 - outer.col0
        # The cost by squared cell distance to the nearest lethal cell, tabulated with
        # inflation_cost itself: the compiled exact distance transform below then gives the
        # costs scipy's EDT did, without its float distance grid and the passes over it.
        _inflate(lethal, row0, row0 + window.row1 - window.row0, col0,
                 col0 + window.col1 - window.col0, self._cost_table(master.resolution, margin),
                 master.grid[window.slices])

    def _cost_table(self, resolution: float, margin: int) -> np.ndarray:
        key = (resolution, self.inscribed_radius, self.cost_scaling_factor,
               self.inflation_radius)
        if key != self._table_key or len(self._table) < 2 * margin * margin + 1:
            squared = np.arange(2 * margin * margin + 1, dtype=np.float64)
            self._table = inflation_cost(np.sqrt(squared) * resolution, self.inscribed_radius,
                                         self.cost_scaling_factor, self.inflation_radius)
            self._table_key = key
        return self._table


@njit(cache=True)
def _inflate(lethal: np.ndarray, row0: int, row1: int, col0: int, col1: int, table: np.ndarray,
             target: np.ndarray) -> None:  # pragma: no cover - compiled
    """Write the inflation of ``lethal``'s cells into ``target`` (its ``[row0:row1, col0:col1]``).

    Exact squared Euclidean distances (Felzenszwalb & Huttenlocher's two 1D passes) looked up
    in ``table`` (cost by squared cell distance, 0 beyond it). Nav2's rule on the master: an
    unknown cell only takes an inscribed or lethal cost; a known one the larger cost.
    """
    rows, cols = lethal.shape
    far = rows + cols + 1
    # Pass 1: distance (cells) to the nearest lethal cell in the same column.
    column = np.empty((rows, cols), dtype=np.int64)
    for c in range(cols):
        d = far
        for r in range(rows):
            d = 0 if lethal[r, c] else min(d + 1, far)
            column[r, c] = d
        d = far
        for r in range(rows - 1, -1, -1):
            d = 0 if lethal[r, c] else min(d + 1, far)
            if d < column[r, c]:
                column[r, c] = d
    # Pass 2: per row, the lower envelope of the parabolas (c - q)^2 + column[r, q]^2.
    sites = np.empty(cols, dtype=np.int64)
    bounds = np.empty(cols + 1, dtype=np.float64)
    n_table = len(table)
    for r in range(row0, row1):
        k = -1
        for q in range(cols):
            if column[r, q] >= far:
                continue
            fq = column[r, q] * column[r, q]
            s = -np.inf
            while k >= 0:
                p = sites[k]
                fp = column[r, p] * column[r, p]
                s = ((fq + q * q) - (fp + p * p)) / (2.0 * (q - p))
                if s <= bounds[k]:
                    k -= 1
                else:
                    break
            k += 1
            sites[k] = q
            bounds[k] = -np.inf if k == 0 else s
            bounds[k + 1] = np.inf
        if k < 0:
            continue  # no lethal cell in reach of this row: cost 0 everywhere
        j = 0
        for c in range(col0, col1):
            while bounds[j + 1] < c:
                j += 1
            p = sites[j]
            d2 = (c - p) * (c - p) + column[r, p] * column[r, p]
            cost = table[d2] if d2 < n_table else 0
            old = target[r - row0, c - col0]
            if old == NO_INFORMATION:
                if cost >= INSCRIBED_INFLATED_OBSTACLE:
                    target[r - row0, c - col0] = cost
            elif cost > old:
                target[r - row0, c - col0] = cost
