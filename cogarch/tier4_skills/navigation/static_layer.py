"""Static layer: the costs of the loaded map (Nav2 StaticLayer's value interpretation)."""

from __future__ import annotations

import numpy as np

from cogarch.errors import ConfigError
from cogarch.tier4_skills.navigation.costmap import (
    FREE_SPACE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    Bounds,
    CellWindow,
    CombineRule,
    Costmap2D,
    Layer,
)
from cogarch.tier4_skills.navigation.occupancy_map import UNKNOWN, OccupancyMap


class StaticLayer(Layer):
    """Writes the map: occupied cells LETHAL, free cells FREE, unknown cells NO_INFORMATION.

    Args:
        occupancy_map: the map (set later with :meth:`set_map` when not known yet).
        track_unknown_space: unknown map cells become NO_INFORMATION (else FREE).
        lethal_cost_threshold: occupancy at or above which a cell is lethal.
        trinary_costmap: below the threshold a cell is free; otherwise its occupancy is scaled.
    """

    combine_rule = CombineRule.TRUE_OVERWRITE

    def __init__(self, name: str = "static_layer", *, occupancy_map: OccupancyMap | None = None,
                 track_unknown_space: bool = True, lethal_cost_threshold: int = 100,
                 trinary_costmap: bool = True, **kwargs: object) -> None:
        super().__init__(name, **kwargs)  # type: ignore[arg-type]
        if not 1 <= int(lethal_cost_threshold) <= 100:
            raise ConfigError(f"must be in 1..100, got {lethal_cost_threshold}",
                              key=f"{name}.lethal_cost_threshold")
        self.track_unknown_space = bool(track_unknown_space)
        self.lethal_cost_threshold = int(lethal_cost_threshold)
        self.trinary_costmap = bool(trinary_costmap)
        self.map: OccupancyMap | None = None
        self._costs: np.ndarray | None = None
        self._dirty = True
        if occupancy_map is not None:
            self.set_map(occupancy_map)

    def set_map(self, occupancy_map: OccupancyMap) -> None:
        """Use a (new) map; it is redrawn at the next update."""
        occupancy_map.require_axis_aligned("the costmap")
        self.map = occupancy_map
        self._costs = self.interpret(occupancy_map.data)
        self._dirty = True

    def interpret(self, data: np.ndarray) -> np.ndarray:
        """Occupancy values (-1, 0..100) -> costs."""
        data = data.astype(np.int16)
        unknown_cost = NO_INFORMATION if self.track_unknown_space else FREE_SPACE
        if self.trinary_costmap:
            costs = np.full(data.shape, FREE_SPACE, dtype=np.uint8)
        else:
            scaled = np.clip(data, 0, 100) / self.lethal_cost_threshold * LETHAL_OBSTACLE
            costs = np.minimum(scaled, LETHAL_OBSTACLE - 1).astype(np.uint8)
        costs[data >= self.lethal_cost_threshold] = LETHAL_OBSTACLE
        costs[data == UNKNOWN] = unknown_cost
        return costs

    def on_origin_moved(self) -> None:
        self._dirty = True

    def reset(self) -> None:
        self._dirty = True

    def update_bounds(self, robot_x: float, robot_y: float, robot_yaw: float,
                      bounds: Bounds) -> None:
        if self.map is None or not self._dirty:
            return
        master = self.costmap.master if self.costmap else None
        if master is not None and self.costmap is not None and self.costmap.rolling_window:
            w, h = master.size_m
            bounds.include(master.origin_x, master.origin_y, master.origin_x + w,
                           master.origin_y + h)
        else:
            w, h = self.map.size_m
            bounds.include(self.map.origin[0], self.map.origin[1], self.map.origin[0] + w,
                           self.map.origin[1] + h)
        self._dirty = False

    def update_costs(self, master: Costmap2D, window: CellWindow) -> None:
        if self.map is None or self._costs is None or window.empty:
            return
        self.write(master, window, self.window_costs(master, window))

    def window_costs(self, master: Costmap2D, window: CellWindow) -> np.ndarray:
        """The map's costs sampled at the centres of the window's cells (NO_INFORMATION outside)."""
        assert self._costs is not None and self.map is not None
        m = self.map
        xs, ys = master.cell_centres(window)
        cols = np.floor((xs - m.origin[0]) / m.resolution).astype(np.int64)
        rows = np.floor((ys - m.origin[1]) / m.resolution).astype(np.int64)
        col_in = (cols >= 0) & (cols < m.width)
        row_in = (rows >= 0) & (rows < m.height)
        out = np.full((len(ys), len(xs)), NO_INFORMATION, dtype=np.uint8)
        if col_in.any() and row_in.any():
            picked_rows, picked_cols = rows[row_in], cols[col_in]
            # Cell centres increase, so the indices do too; with the map's resolution they are
            # usually consecutive and a slice copies the same cells as the gather, far faster.
            if picked_rows[-1] - picked_rows[0] == len(picked_rows) - 1 \
                    and picked_cols[-1] - picked_cols[0] == len(picked_cols) - 1:
                r0, c0 = int(np.argmax(row_in)), int(np.argmax(col_in))
                out[r0:r0 + len(picked_rows), c0:c0 + len(picked_cols)] = self._costs[
                    picked_rows[0]:picked_rows[-1] + 1, picked_cols[0]:picked_cols[-1] + 1]
            else:
                out[np.ix_(row_in, col_in)] = self._costs[np.ix_(picked_rows, picked_cols)]
        return out
