"""Global planner: cost-aware A* on the costmap with navfn's cell cost and no saturation.

Moving between 8-connected cells u -> v costs ``step * (c(u) + c(v)) / 2`` with the navfn cell
cost ``c = neutral_cost + cost_factor * cost`` and ``step`` 1 or sqrt(2) cells. Unlike ROS
global_planner (``cost * 3 + 50`` clamped to 252, so every cost >= 68 looks the same and a
proxemic peak of 77 is flat), the cell cost is never clamped: higher cost is always worse.
Cells >= INSCRIBED (253) are not entered; unknown cells only with ``allow_unknown``.

A* with the octile distance times ``neutral_cost`` as heuristic (consistent, so the path is
optimal: its cost equals an exact Dijkstra's, up to a 1e-6 tie-breaking weight) runs in a
numba-compiled loop with an array binary heap holding each open cell once (decrease-key),
with every array kept across searches (no per-search allocation of grid-sized arrays), because a
Python heap over a 500 x 500 grid takes seconds and scipy's Dijkstra cannot stop at the goal
(see benchmarks/bench_navigation.py for the figures).

The robot does not follow the 8-connected cells (up to 8 % longer than a straight line, in
a staircase): :func:`_taut` pulls them straight wherever a straight segment costs no more,
which gives any-angle paths on open floor and keeps every detour the costs ask for. A costmap
whose enterable cells all cost the same (a static layer alone) is searched with jump point
search (:mod:`cogarch.tier4_skills.navigation.jump_point`: the same optimum, ~10x faster on
1-2 M cells). Other grids over ``exact_search_max_cells`` are searched exactly only while that
is quick, then coarse-to-fine (:meth:`GlobalPlanner._corridor`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from cogarch.kernels import njit
from scipy import ndimage

from cogarch.errors import ConfigError
from cogarch.tier4_skills.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    MAX_NON_OBSTACLE,
    NO_INFORMATION,
    Costmap2D,
)
from cogarch.tier4_skills.navigation.jump_point import free_grids, jump_point_search
from cogarch.tier4_skills.navigation.search_heap import _pop_min, _sift_up

_SQRT2 = math.sqrt(2.0)
_CHEAP_JOIN = 0.97
_EVERYWHERE = np.ones((1, 1), dtype=np.bool_)  # the corridor of an unrestricted search


def _resample(vertices: np.ndarray) -> np.ndarray:
    """Points along the polyline through ``vertices`` (cell units), at most one cell apart,
    so that the controller (which measures its distance to the path's points) and the
    costs along the path see it as densely as a cell path."""
    seg = np.diff(vertices, axis=0)
    counts = np.maximum(1, np.ceil(np.hypot(seg[:, 0], seg[:, 1]) - 1e-9)).astype(np.int64)
    which = np.repeat(np.arange(len(seg)), counts)
    first = np.cumsum(counts) - counts
    t = (np.arange(counts.sum()) - first[which]) / counts[which]
    points = vertices[which] + seg[which] * t[:, None]
    return np.vstack([points, vertices[-1:]])


@dataclass
class PlanResult:
    """The outcome of one planning request.

    Attributes:
        path: (x, y) points in the map frame from start to goal, at most one cell apart (the
            straightened path, or the cell centres when smoothing is off); empty on failure.
        cost: the cost of the search's cell path (``search_cells``) in the planner's units,
            as an exact Dijkstra on the cell graph would give it (inf on failure).
        cells: (row, col) of the cell under each point of ``path``.
        search_cells: (row, col) of the 8-connected cell path the search found.
        goal_cell: the cell actually planned to (it differs when the goal was moved off an
            obstacle).
        reason: why planning failed, or "" on success.
        expanded: cells the search expanded (coarse and fine ones together).
        search: "exact" (A* over the whole grid: the optimum), "jump point" (jump point
            search on a grid whose enterable cells all cost the same: the optimum too) or
            "coarse-to-fine".
        recoverable: false when no recovery can help (a start or goal off the costmap).
    """

    path: list[tuple[float, float]] = field(default_factory=list)
    cost: float = math.inf
    cells: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    search_cells: np.ndarray = field(
        default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    goal_cell: tuple[int, int] | None = None
    reason: str = ""
    expanded: int = 0
    search: str = "exact"
    recoverable: bool = True

    @property
    def ok(self) -> bool:
        return not self.reason


@njit(cache=True)
def _astar(costs: np.ndarray, start: int, goal: int, neutral: float, factor: float,
           allow_unknown: bool, escape_penalty: float, g: np.ndarray, parent: np.ndarray,
           state: np.ndarray, keys: np.ndarray, items: np.ndarray, search: int,
           corridor: np.ndarray, row_block: np.ndarray, col_block: np.ndarray,
           budget: int, inflation: float) -> tuple[np.ndarray, float, int, int]:
    # g, parent and state are a workspace reused across searches, never reset: a cell is
    # open in this search when state[v] >> 32 == 2 * search (the low bits are its place in
    # the heap), closed when it is 2 * search + 1, and unseen otherwise. The heap holds each
    # open cell once (decrease-key, not lazy duplicates), so it stays as small as the
    # frontier and in cache: a heap of every push grew to ~1 M entries (16 MB) on a 1.7 M
    # cell map and missed the cache at every level (~1 us per expansion, half of it the heap).
    # Only cells whose block (row_block[row], col_block[col]) is set in ``corridor`` are
    # entered (a (1, 1) mask and zero blocks: everywhere). Past ``budget`` expansions the
    # search gives up with cost -1. Returns (path, cost, expanded, heap size needed); cost -2
    # when the frontier outgrew the heap (the caller grows it and searches again).
    height, width = costs.shape
    flat = costs.ravel()
    base = (2 * search) << 32
    closed = (2 * search + 1) << 32
    capacity = keys.size
    restricted = corridor.size > 1
    # Cell cost by costmap value; inf is never entered.
    lut = np.empty(256)
    for c in range(253):
        lut[c] = neutral + factor * c
    lut[253] = np.inf
    lut[254] = np.inf
    lut[255] = neutral if allow_unknown else np.inf
    # A robot starting inside an inscribed or personal zone may leave it, at a price.
    if flat[start] == 253 or flat[start] == 254:
        lut[253] = neutral + factor * 253.0 + escape_penalty
    start_cost = lut[flat[start]]
    if start_cost == np.inf:  # the start cell itself is always left
        start_cost = neutral + factor * 253.0 + escape_penalty
    half = 0.5 * lut  # an edge u -> v costs step * (half[u] + half[v])
    goal_row, goal_col = goal // width, goal % width
    drows = np.array([-1, -1, -1, 0, 0, 1, 1, 1])
    dcols = np.array([-1, 0, 1, -1, 1, -1, 0, 1])
    steps = np.array([1.4142135623730951, 1.0, 1.4142135623730951, 1.0, 1.0,
                      1.4142135623730951, 1.0, 1.4142135623730951])
    # Breaking ties of f towards the goal (a heuristic weight of 1 + 1e-6) spares most of the
    # expansions across open floor; the path cost stays within 1e-6 of the optimum.
    weight = neutral * inflation
    diagonal = weight * (1.4142135623730951 - 1.0)
    g[start] = 0.0
    parent[start] = -1
    keys[0] = 0.0
    items[0] = start
    state[start] = base
    size = 1
    largest = 1
    expanded = 0
    found = False
    while size > 0:
        u = _pop_min(keys, items, state, base, size)
        size -= 1
        state[u] = closed
        expanded += 1
        if u == goal:
            found = True
            break
        if expanded >= budget:
            return np.zeros(0, dtype=np.int64), -1.0, expanded, largest
        ur = u // width
        uc = u - ur * width
        gu = g[u]
        half_u = half[flat[u]] if u != start else 0.5 * start_cost
        interior = 0 < ur < height - 1 and 0 < uc < width - 1
        for k in range(8):
            vr = ur + drows[k]
            vc = uc + dcols[k]
            if not interior and (vr < 0 or vr >= height or vc < 0 or vc >= width):
                continue
            v = vr * width + vc
            s = state[v]
            if s == closed:
                continue
            half_v = half[flat[v]]
            if half_v == np.inf or (restricted and not corridor[row_block[vr], col_block[vc]]):
                continue
            tentative = gu + steps[k] * (half_u + half_v)
            if s < base or s >= closed:  # unseen in this search: open it
                if size == capacity:
                    return np.zeros(0, dtype=np.int64), -2.0, expanded, size + 1
                dr = abs(vr - goal_row)
                dc = abs(vc - goal_col)
                h = weight * dr + diagonal * dc if dr > dc else weight * dc + diagonal * dr
                g[v] = tentative
                parent[v] = u
                keys[size] = tentative + h
                items[size] = v
                _sift_up(keys, items, state, base, size)
                size += 1
                if size > largest:
                    largest = size
            elif tentative < g[v]:  # open: a cheaper way in lowers its key by as much
                i = s - base
                keys[i] += tentative - g[v]
                g[v] = tentative
                parent[v] = u
                _sift_up(keys, items, state, base, i)
    if not found:
        return np.zeros(0, dtype=np.int64), np.inf, expanded, largest
    length = 1
    node = goal
    while node != start:
        node = parent[node]
        length += 1
    path = np.empty(length, dtype=np.int64)
    node = goal
    for i in range(length - 1, -1, -1):
        path[i] = node
        node = parent[node]
    return path, g[goal], expanded, largest


@njit(cache=True)
def _taut(costs: np.ndarray, cells: np.ndarray, neutral: float, factor: float,
          allow_unknown: bool) -> np.ndarray:
    """Indices into ``cells`` (a flat-index cell path) of the vertices of its cost-aware
    string-pulled version.

    From each vertex the next is the farthest path cell, found by doubling then bisecting,
    whose straight segment (centre to centre) crosses only enterable cells and costs no more
    than the path it replaces: the segment's cost is the exact line integral of the cell cost
    (length inside each cell times ``neutral + factor * cost``), the path's is its cell-graph
    cost. On open floor every visible cell qualifies, so the zig-zag of 8-connected moves
    becomes one straight segment; near costs the path is only straightened where that is no
    dearer.
    """
    width = costs.shape[1]
    flat = costs.ravel()
    lut = np.empty(256)
    for c in range(253):
        lut[c] = neutral + factor * c
    lut[253] = np.inf
    lut[254] = np.inf
    lut[255] = neutral if allow_unknown else np.inf
    n = cells.size
    # The cell-graph cost along the path (escape cells count as dear; no segment touches
    # them, since a segment may only cross enterable cells).
    cum = np.zeros(n)
    dear = neutral + factor * 253.0
    for i in range(1, n):
        a, b = cells[i - 1], cells[i]
        ca, cb = min(lut[flat[a]], dear), min(lut[flat[b]], dear)
        step = 1.4142135623730951 if (a // width != b // width and a % width != b % width) \
            else 1.0
        cum[i] = cum[i - 1] + step * 0.5 * (ca + cb)
    vertices = np.empty(n, dtype=np.int64)
    vertices[0] = 0
    count = 1
    a = 0
    while a < n - 1:
        best = a + 1
        bad = -1
        j = a + 2
        while True:  # double the reach while the segment qualifies...
            if j > n - 1:
                j = n - 1
            if j <= best:
                break
            if _segment_cost(flat, width, lut, cells[a], cells[j]) <= \
                    (cum[j] - cum[a]) * (1.0 + 1e-9) + 1e-9:
                best = j
                j = a + 2 * (j - a)
            else:
                bad = j
                break
        if bad > 0:  # ...then bisect between the last that did and the first that did not
            while bad - best > 1:
                mid = (best + bad) // 2
                if _segment_cost(flat, width, lut, cells[a], cells[mid]) <= \
                        (cum[mid] - cum[a]) * (1.0 + 1e-9) + 1e-9:
                    best = mid
                else:
                    bad = mid
        vertices[count] = best
        count += 1
        a = best
    return vertices[:count]


@njit(cache=True)
def _segment_cost(flat: np.ndarray, width: int, lut: np.ndarray, a: int, b: int) -> float:
    """Line integral of the cell cost from the centre of cell ``a`` to that of ``b`` (flat
    indices), in cell lengths; inf when it crosses a cell that is not entered. The cells are
    walked in order (Amanatides & Woo); where the line passes exactly through a corner, one of
    the two cells beside it must be enterable too: a segment may touch an obstacle's corner (as
    a diagonal move of the search does), never squeeze between two obstacles."""
    ar, ac = a // width, a % width
    br, bc = b // width, b % width
    dr, dc = br - ar, bc - ac
    length = math.sqrt(dr * dr + dc * dc)
    step_r = 1 if dr > 0 else -1
    step_c = 1 if dc > 0 else -1
    delta_r = 1.0 / abs(dr) if dr != 0 else np.inf
    delta_c = 1.0 / abs(dc) if dc != 0 else np.inf
    next_r = 0.5 * delta_r
    next_c = 0.5 * delta_c
    r, c = ar, ac
    t = 0.0
    total = 0.0
    while True:
        cost = lut[flat[r * width + c]]
        if cost == np.inf:
            return np.inf
        t_next = min(next_r, next_c, 1.0)
        total += (t_next - t) * cost
        if t_next >= 1.0:
            break
        t = t_next
        if next_r < next_c:
            r += step_r
            next_r += delta_r
        elif next_c < next_r:
            c += step_c
            next_c += delta_c
        else:
            if lut[flat[(r + step_r) * width + c]] == np.inf and \
                    lut[flat[r * width + c + step_c]] == np.inf:
                return np.inf
            r += step_r
            c += step_c
            next_r += delta_r
            next_c += delta_c
    return total * length


@njit(cache=True)
def _coarsen(grid: np.ndarray, k: int, allow_unknown: bool) -> tuple[np.ndarray, np.ndarray]:
    """Two copies of ``grid`` with k x k cells per cell: the dearest cost of each block
    (LETHAL when any of its cells is not entered) and the cheapest (LETHAL when none is).
    Cells past the grid's edge are left out; unknown cells cost 0 when entered."""
    h, w = grid.shape
    hc, wc = (h + k - 1) // k, (w + k - 1) // k
    dear = np.zeros((hc, wc), dtype=np.uint8)
    cheap = np.full((hc, wc), 254, dtype=np.uint8)
    for r in range(h):
        rc = r // k
        cc = 0
        within = 0  # a counter, not a division per cell
        for c in range(w):
            v = grid[r, c]
            if v == 255 and allow_unknown:
                v = 0
            if v >= 253:
                dear[rc, cc] = 254
            else:
                if v > dear[rc, cc]:
                    dear[rc, cc] = v
                if v < cheap[rc, cc]:
                    cheap[rc, cc] = v
            within += 1
            if within == k:
                within = 0
                cc += 1
    return dear, cheap


class GlobalPlanner:
    """Plans a path on a costmap from the robot to a goal.

    Args:
        neutral_cost: cost of crossing a free cell (navfn's 50).
        cost_factor: weight of the costmap value (navfn's 0.8 for 50 + 0.8 c; 3.0 default here
            as in global_planner, without its clamp).
        allow_unknown: plan through NO_INFORMATION cells.
        tolerance: how far (m) the goal may be moved to the nearest free cell when it lies on
            an obstacle or in a personal zone.
        escape_penalty: extra cost per cell when the start is inside an inscribed or personal
            zone and the path has to leave it.
        exact_search_max_cells: grids up to this size get an exact A* over the whole grid;
            on larger ones the exact A* gets a budget of expansions (a few times the octile
            distance) and, past it, the search goes coarse-to-fine (see :meth:`_corridor`).
        coarse_factor: fine cells per coarse cell side for the coarse-to-fine search.
        corridor_margin: coarse cells either side of the coarse path searched at full
            resolution.
        smooth_path: straighten the cell path where that costs no more (see :func:`_taut`);
            false returns the 8-connected cell path itself.
        jump_points: search a costmap whose enterable cells all cost the same with jump
            point search (:mod:`jump_point`: the same optimal cost, a fraction of the time on
            large grids); false always uses the A*.
    """

    def __init__(self, *, neutral_cost: float = 50.0, cost_factor: float = 3.0,
                 allow_unknown: bool = False, tolerance: float = 0.5,
                 escape_penalty: float = 1000.0, exact_search_max_cells: int = 600_000,
                 coarse_factor: int = 4, corridor_margin: int = 1,
                 smooth_path: bool = False, jump_points: bool = True) -> None:
        if not neutral_cost > 0:
            raise ConfigError(f"must be > 0, got {neutral_cost}", key="neutral_cost")
        if not cost_factor >= 0:
            raise ConfigError(f"must be >= 0, got {cost_factor}", key="cost_factor")
        if not tolerance >= 0:
            raise ConfigError(f"must be >= 0 (m), got {tolerance}", key="tolerance")
        self.neutral_cost = float(neutral_cost)
        self.cost_factor = float(cost_factor)
        self.allow_unknown = bool(allow_unknown)
        self.tolerance = float(tolerance)
        self.escape_penalty = float(escape_penalty)
        if coarse_factor < 2 or corridor_margin < 1 or exact_search_max_cells < 0:
            raise ConfigError("need coarse_factor >= 2, corridor_margin >= 1 and "
                              "exact_search_max_cells >= 0", key="coarse_factor")
        self.exact_search_max_cells = int(exact_search_max_cells)
        self.coarse_factor = int(coarse_factor)
        self.corridor_margin = int(corridor_margin)
        self.smooth_path = bool(smooth_path)
        self.jump_points = bool(jump_points)
        self._workspaces: dict[int, list] = {}
        # The A* heap, kept across searches (it holds the frontier: a few thousand cells).
        self._heap_keys = np.empty(1 << 14)
        self._heap_items = np.empty(1 << 14, dtype=np.int64)
        self._blocks: dict[tuple[int, int, int], tuple[np.ndarray, np.ndarray]] = {}
        #: The last uniform-cost grid jump point search ran on and its padded grids: a robot
        #: replans on the same static map again and again, and building them is a pass over
        #: every cell (~8 ms on 1.7 M cells) where comparing is a cheaper one.
        self._free_cache: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float] | None \
            = None

    def _search(self, costs: np.ndarray, start: int, goal: int, neutral: float,
                factor: float, corridor: np.ndarray | None = None, block: int = 1,
                budget: int = 2**62, inflation: float = 1.0 + 1e-6
                ) -> tuple[np.ndarray, float, int]:
        """One A* search, with a workspace kept per grid size (no per-search allocation);
        within ``corridor`` (blocks of ``block`` cells) when given; cost -1 past ``budget``."""
        n = costs.size
        space = self._workspaces.get(n)
        if space is None or space[0] >= 2**29:
            space = [0, np.empty(n), np.empty(n, dtype=np.int32), np.zeros(n, dtype=np.int64)]
            self._workspaces[n] = space
        h, w = costs.shape
        if corridor is None:
            corridor, block = _EVERYWHERE, max(h, w)
        key = (h, w, block)
        blocks = self._blocks.get(key)
        if blocks is None:
            blocks = (np.arange(h) // block, np.arange(w) // block)
            self._blocks[key] = blocks
        while True:
            space[0] += 1
            path, cost, expanded, largest = _astar(
                costs, start, goal, neutral, factor, self.allow_unknown, self.escape_penalty,
                space[1], space[2], space[3], self._heap_keys, self._heap_items,
                space[0], corridor, blocks[0], blocks[1], budget, inflation)
            if cost != -2.0:
                return path, cost, expanded
            # The frontier outgrew the heap (kept across searches): grow it, search again.
            self._heap_keys = np.empty(2 * largest)
            self._heap_items = np.empty(2 * largest, dtype=np.int64)

    def _lut(self) -> np.ndarray:
        """Cell cost by costmap value (inf: never entered), as the A* computes it."""
        lut = self.neutral_cost + self.cost_factor * np.arange(256, dtype=np.float64)
        lut[INSCRIBED_INFLATED_OBSTACLE:] = np.inf
        lut[NO_INFORMATION] = self.neutral_cost if self.allow_unknown else np.inf
        return lut

    def _jump(self, free: np.ndarray, free_t: np.ndarray, start: int, goal: int,
              cell_cost: float) -> tuple[np.ndarray, float, int]:
        """Jump point search on a uniform-cost grid, in the A*'s workspace and heap."""
        h, w = free.shape[0] - 2, free.shape[1] - 2
        n = h * w
        space = self._workspaces.get(n)
        if space is None or space[0] >= 2**29:
            space = [0, np.empty(n), np.empty(n, dtype=np.int32), np.zeros(n, dtype=np.int64)]
            self._workspaces[n] = space
        while True:
            space[0] += 1
            path, cost, expanded, _, largest = jump_point_search(
                free, free_t, w, cell_cost, start, goal, space[1], space[2], space[3],
                self._heap_keys, self._heap_items, space[0])
            if cost != -2.0:
                return path, cost, expanded
            self._heap_keys = np.empty(2 * largest)
            self._heap_items = np.empty(2 * largest, dtype=np.int64)

    def cell_cost(self, cost: int) -> float:
        """The navfn-style cost of crossing one cell of costmap value ``cost``."""
        return self.neutral_cost + self.cost_factor * cost

    def _free_grids(self, grid: np.ndarray, lut: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, float]:
        """:func:`free_grids` of a C-contiguous ``grid``, from the cache when the grid and the
        cost table are the last uniform ones (compared cell by cell: costmaps change in
        place)."""
        cached = self._free_cache
        if cached is not None and cached[0].shape == grid.shape \
                and np.array_equal(cached[1], lut) and np.array_equal(cached[0], grid):
            return cached[2], cached[3], cached[4]
        free, free_t, uniform = free_grids(grid.ravel(), grid.shape[0], grid.shape[1], lut)
        if uniform > 0:
            self._free_cache = (grid.copy(), lut.copy(), free, free_t, uniform)
        return free, free_t, uniform

    def plan(self, costmap: Costmap2D, start: tuple[float, float], goal: tuple[float, float],
             tolerance: float | None = None) -> PlanResult:
        """Plan from ``start`` to ``goal`` (map-frame metres).

        A goal on an obstacle or in a personal zone is moved to the nearest plannable cell within
        ``tolerance`` (the planner's default when None). Failure is reported in the result's
        ``reason``, never raised.
        """
        start_cell = costmap.world_to_map(*start)
        if start_cell is None:
            return PlanResult(reason=f"start ({start[0]:.2f}, {start[1]:.2f}) is outside the "
                                     f"costmap", recoverable=False)
        goal_cell = costmap.world_to_map(*goal)
        if goal_cell is None:
            return PlanResult(reason=f"goal ({goal[0]:.2f}, {goal[1]:.2f}) is outside the costmap",
                              recoverable=False)
        tol = self.tolerance if tolerance is None else float(tolerance)
        grid = costmap.grid
        gc, gr = goal_cell
        if not self._enterable(int(grid[gr, gc])):
            moved = self.nearest_free_cell(costmap, goal, tol)
            if moved is None:
                what = "an obstacle" if grid[gr, gc] == LETHAL_OBSTACLE else (
                    "unknown space" if grid[gr, gc] == NO_INFORMATION
                    else "an inflated or personal zone")
                return PlanResult(reason=f"goal ({goal[0]:.2f}, {goal[1]:.2f}) is in {what} "
                                         f"(cost {grid[gr, gc]}) with no free cell within "
                                         f"{tol:.2f} m")
            gc, gr = moved
        sc, sr = start_cell
        width = costmap.width
        start_index, goal_index = sr * width + sc, gr * width + gc
        grid = np.ascontiguousarray(grid)
        cells = np.zeros(0, dtype=np.int64)
        expanded = 0
        search = "exact"
        lut = self._lut()
        free, free_t, uniform = self._free_grids(grid, lut) if self.jump_points \
            else (None, None, -1.0)
        if uniform > 0 and lut[grid.flat[start_index]] == uniform:
            # Every enterable cell costs the same (a static layer alone): jump point search
            # finds a path of the optimal cost expanding only where it may turn.
            cells, cost, expanded = self._jump(free, free_t, start_index, goal_index, uniform)
            search = "jump point"
        elif grid.size > self.exact_search_max_cells:
            # Exact while it is quick: a path across open floor expands about its octile
            # length in cells, and coarse-to-fine costs about as much as expanding 1/64 of
            # the grid (two coarse searches, a coarsening pass, the fine corridor). Past the
            # larger of the two (a detour, a maze), coarse-to-fine.
            dr, dc = abs(sr - gr), abs(sc - gc)
            budget = max(int(4 * (max(dr, dc) + (_SQRT2 - 1.0) * min(dr, dc))) + 1000,
                         grid.size // 64)
            cells, cost, expanded = self._search(grid, start_index, goal_index,
                                                 self.neutral_cost, self.cost_factor,
                                                 budget=budget)
            if cost < 0:
                corridor, coarse = self._corridor(grid, (sr, sc), (gr, gc))
                expanded += coarse
                if corridor is not None:
                    cells, cost, fine = self._search(grid, start_index, goal_index,
                                                     self.neutral_cost, self.cost_factor,
                                                     corridor, self.coarse_factor)
                    expanded += fine
                    search = "coarse-to-fine"
        if cells.size == 0 and search != "jump point":  # small grid, or the corridor missed
            cells, cost, more = self._search(grid, start_index, goal_index, self.neutral_cost,
                                             self.cost_factor)
            expanded += more
            search = "exact"
        if cells.size == 0:
            return PlanResult(goal_cell=(gr, gc), expanded=int(expanded),
                              reason=f"no path from ({start[0]:.2f}, {start[1]:.2f}) to "
                                     f"({goal[0]:.2f}, {goal[1]:.2f}): the goal is cut off by "
                                     f"obstacles or personal zones")
        rows, cols = np.divmod(cells, width)
        search_cells = np.stack([rows, cols], axis=1)
        if self.smooth_path and cells.size > 2:
            points, point_cells = self._straighten(grid, search_cells)
        else:
            points = search_cells + 0.5
            point_cells = search_cells
        res = costmap.resolution
        xs = costmap.origin_x + points[:, 1] * res
        ys = costmap.origin_y + points[:, 0] * res
        return PlanResult(path=list(zip(xs.tolist(), ys.tolist())), cost=float(cost),
                          cells=point_cells, search_cells=search_cells,
                          goal_cell=(int(gr), int(gc)), expanded=int(expanded), search=search)

    def _straighten(self, grid: np.ndarray,
                    cells: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Points (cell units, at most one cell apart) along the string-pulled ``cells``, and
        the cell under each. (Pulling the result's own cells a second time takes out a few
        more kinks but compares segments with a cell-graph cost the first pass already
        undercut, so it could make the way up to ~20 % dearer on noisy costs: one pass.)"""
        width = grid.shape[1]
        vertices = _taut(grid, cells[:, 0] * width + cells[:, 1], self.neutral_cost,
                         self.cost_factor, self.allow_unknown)
        points = _resample(cells[vertices].astype(np.float64) + 0.5)
        point_cells = np.floor(points).astype(np.int64)
        # A point exactly on a corner an obstacle touches may floor into that obstacle: its
        # cell is then the one before it (every cell a segment crosses is enterable; cell
        # centres are the search's own cells, which may be escape cells).
        values = grid[point_cells[:, 0], point_cells[:, 1]]
        blocked = values >= INSCRIBED_INFLATED_OBSTACLE
        if self.allow_unknown:
            blocked &= values != NO_INFORMATION
        blocked &= ~(np.abs(points - np.floor(points) - 0.5) < 1e-9).all(axis=1)
        blocked[0] = False
        for i in np.nonzero(blocked)[0]:
            point_cells[i] = point_cells[i - 1]
        return points, point_cells

    def _corridor(self, grid: np.ndarray, start: tuple[int, int],
                  goal: tuple[int, int]) -> tuple[np.ndarray | None, int]:
        """The coarse cells near A* paths on two coarse copies of the grid (None without
        either path), and the coarse cells expanded.

        On the dear copy a coarse cell is passable only when all of its fine cells are, at the
        dearest of their costs: its path never crosses a thin wall, so the fine search inside
        it always finds a way, but it misses passages narrower than about two coarse cells. On
        the cheap copy a coarse cell is passable when any fine cell is, at the cheapest cost:
        it keeps every passage but may lead through a thin wall. The fine search runs in the
        dear path widened by ``corridor_margin`` coarse cells, joined by the cheap one when
        that is more than 3 % cheaper (a narrower passage may pay off; otherwise the second
        corridor only doubles the fine search). On large grids this trades the guaranteed
        optimum for speed (measured in benchmarks/bench_navigation.py).
        """
        k = self.coarse_factor
        dear, cheap = _coarsen(grid, k, self.allow_unknown)
        hc, wc = dear.shape
        mask = np.zeros((hc, wc), dtype=bool)
        expanded = 0
        dear_cost = math.inf
        for coarse in (dear, cheap):
            for r, c in (start, goal):  # the endpoints' blocks stay open (escape, tolerance)
                coarse[r // k, c // k] = min(int(coarse[r // k, c // k]), MAX_NON_OBSTACLE)
            path, cost, more = self._search(coarse, (start[0] // k) * wc + start[1] // k,
                                            (goal[0] // k) * wc + goal[1] // k,
                                            self.neutral_cost * k, self.cost_factor * k)
            expanded += more
            if coarse is dear:
                dear_cost = cost
            if path.size and (coarse is dear or cost < _CHEAP_JOIN * dear_cost):
                mask[path // wc, path % wc] = True
        if not mask.any():
            return None, expanded
        mask = ndimage.binary_dilation(mask, np.ones((3, 3), dtype=bool),
                                       iterations=self.corridor_margin)
        return mask, expanded

    def _enterable(self, cost: int) -> bool:
        if cost == NO_INFORMATION:
            return self.allow_unknown
        return cost < INSCRIBED_INFLATED_OBSTACLE

    def nearest_free_cell(self, costmap: Costmap2D, point: tuple[float, float],
                          tolerance: float) -> tuple[int, int] | None:
        """(col, row) of the plannable cell nearest ``point`` within ``tolerance`` m, or None."""
        res = costmap.resolution
        reach = int(math.ceil(tolerance / res))
        col, row = costmap.world_to_map_unbounded(*point)
        r0, r1 = max(0, row - reach), min(costmap.height, row + reach + 1)
        c0, c1 = max(0, col - reach), min(costmap.width, col + reach + 1)
        if r0 >= r1 or c0 >= c1:
            return None
        window = costmap.grid[r0:r1, c0:c1]
        ok = window < INSCRIBED_INFLATED_OBSTACLE
        if self.allow_unknown:
            ok |= window == NO_INFORMATION
        xs = costmap.origin_x + (np.arange(c0, c1) + 0.5) * res - point[0]
        ys = costmap.origin_y + (np.arange(r0, r1) + 0.5) * res - point[1]
        distance = np.hypot(xs[None, :], ys[:, None])
        distance[~ok] = np.inf
        distance[distance > tolerance] = np.inf
        best = int(np.argmin(distance))
        if not np.isfinite(distance.ravel()[best]):
            return None
        br, bc = divmod(best, c1 - c0)
        return c0 + bc, r0 + br


def path_cost(costmap: Costmap2D, cells: np.ndarray, planner: GlobalPlanner) -> float:
    """The cost of a (row, col) cell path under ``planner``'s edge model (for comparisons)."""
    if len(cells) < 2:
        return 0.0
    values = costmap.grid[cells[:, 0], cells[:, 1]].astype(np.float64)
    values = np.minimum(values, INSCRIBED_INFLATED_OBSTACLE)
    cell_costs = planner.neutral_cost + planner.cost_factor * values
    steps = np.where(np.abs(np.diff(cells, axis=0)).sum(axis=1) == 2, _SQRT2, 1.0)
    return float((steps * 0.5 * (cell_costs[:-1] + cell_costs[1:])).sum())
