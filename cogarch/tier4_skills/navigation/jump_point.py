"""Jump point search (Harabor & Grastien 2011) for costmaps whose enterable cells all cost the same.

A costmap built from the static layer alone (no inflation, no people) has one cost on every
enterable cell, so the planner's 8-connected cell graph is a uniform grid: every edge costs
``step * c`` with one cell cost ``c``. There most cells lie on many equally cheap paths, and A*
expands all of them (about 150 k - 340 k cells a plan on Nav2's 1006 x 1674 warehouse). Jump
point search expands only the cells where an optimal path may turn (jump points: a goal, or a
cell beside an obstacle corner that forces a turn) and scans straight and diagonal lines
between them with no heap work, returning a path of the same, optimal cost.

The graph is the planner's own: a diagonal move needs only its target cell enterable (it may
pass between two obstacles that touch at a corner), which is the graph of the original
formulation and its pruning rules. Out-of-grid cells are not enterable. The heap and workspace
are the A*'s (:func:`cogarch.tier4_skills.navigation.global_planner._astar`): ``state`` marks open
and closed cells by search number.
"""

from __future__ import annotations

import numpy as np

from cogarch.kernels import njit
from cogarch.tier4_skills.navigation.search_heap import _pop_min, _sift_up

_START_DIRS = np.array([[-1, -1], [-1, 0], [-1, 1], [0, -1], [0, 1], [1, -1], [1, 0], [1, 1]])


@njit(cache=True)
def free_grids(flat: np.ndarray, height: int, width: int, lut: np.ndarray
               ) -> tuple[np.ndarray, np.ndarray, float]:
    """(the enterable cells as 1s with a border of 0s round the grid, the same transposed, the
    cost of every enterable cell when they all cost the same, else -1; then no grids). The
    transposed copy is what makes a vertical scan read memory in order (a scan down a column
    of the grid missed the cache at every cell: ~100 ns a cell on the warehouse)."""
    # One pass: stop at the first cost that differs (costmaps with costs stop early).
    free = np.zeros((height + 2, width + 2), dtype=np.uint8)
    first = np.inf
    for r in range(height):
        for c in range(width):
            cost = lut[flat[r * width + c]]
            if cost != np.inf:
                free[r + 1, c + 1] = 1
                if cost != first:
                    if first != np.inf:
                        return free[:0, :0], free[:0, :0], -1.0
                    first = cost
    free_t = np.zeros((width + 2, height + 2), dtype=np.uint8)
    tile = 64
    for r0 in range(0, height + 2, tile):
        for c0 in range(0, width + 2, tile):
            for r in range(r0, min(r0 + tile, height + 2)):
                for c in range(c0, min(c0 + tile, width + 2)):
                    free_t[c, r] = free[r, c]
    return free, free_t, first


@njit(cache=True)
def _free(free: np.ndarray, r: int, c: int) -> bool:
    return free[r + 1, c + 1] != 0


@njit(cache=True)
def _jump(free: np.ndarray, free_t: np.ndarray, width: int, r: int, c: int,
          dr: int, dc: int, goal_r: int, goal_c: int) -> tuple[int, int]:
    """The next jump point from (r, c) moving by (dr, dc): (-1, cells scanned) when the line
    runs into an obstacle or the grid's edge first, else (its flat index, cells scanned)."""
    if dr == 0 or dc == 0:
        return _jump_straight(free, free_t, width, r, c, dr, dc, goal_r, goal_c)
    scanned = 0
    while True:
        r += dr
        c += dc
        scanned += 1
        if not _free(free, r, c):
            return -1, scanned
        if r == goal_r and c == goal_c:
            return r * width + c, scanned
        # Forced: an obstacle beside the cell behind, with a free cell past it.
        if (not _free(free, r - dr, c) and _free(free, r - dr, c + dc)) or \
                (not _free(free, r, c - dc) and _free(free, r + dr, c - dc)):
            return r * width + c, scanned
        # A diagonal cell is a jump point when a straight line from it reaches one.
        found, more = _jump_straight(free, free_t, width, r, c, dr, 0, goal_r, goal_c)
        scanned += more
        if found >= 0:
            return r * width + c, scanned
        found, more = _jump_straight(free, free_t, width, r, c, 0, dc, goal_r, goal_c)
        scanned += more
        if found >= 0:
            return r * width + c, scanned


@njit(cache=True)
def _scan_row(free: np.ndarray, r: int, c: int, dc: int, goal_r: int, goal_c: int
              ) -> tuple[int, int]:
    """Along row ``r`` of a padded grid from column ``c`` by ``dc``: (the column of the next
    jump point -- the goal, or a cell with an obstacle beside it and a free cell diagonally
    ahead past it -- or -1 at an obstacle first, cells scanned)."""
    up = free[r]
    row = free[r + 1]
    down = free[r + 2]
    start = c
    while True:
        c += dc
        x = c + 1
        if row[x] == 0:
            return -1, abs(c - start)
        if (r == goal_r and c == goal_c) or (up[x] == 0 and up[x + dc] != 0) or \
                (down[x] == 0 and down[x + dc] != 0):
            return c, abs(c - start)


@njit(cache=True)
def _jump_straight(free: np.ndarray, free_t: np.ndarray, width: int, r: int, c: int,
                   dr: int, dc: int, goal_r: int, goal_c: int) -> tuple[int, int]:
    if dr == 0:
        x, scanned = _scan_row(free, r, c, dc, goal_r, goal_c)
        return (r * width + x if x >= 0 else -1), scanned
    x, scanned = _scan_row(free_t, c, r, dr, goal_c, goal_r)  # a column: a row of free_t
    return (x * width + c if x >= 0 else -1), scanned


@njit(cache=True)
def _sign(x: int) -> int:
    return (x > 0) - (x < 0)


@njit(cache=True)
def jump_point_search(free: np.ndarray, free_t: np.ndarray, width: int, cell_cost: float,
                      start: int, goal: int, g: np.ndarray, parent: np.ndarray,
                      state: np.ndarray, keys: np.ndarray, items: np.ndarray, search: int
                      ) -> tuple[np.ndarray, float, int, int, int]:
    """Jump point search from ``start`` to ``goal`` (flat indices) where every enterable cell
    (``free`` and ``free_t`` from :func:`free_grids`) costs ``cell_cost``.

    Returns (the 8-connected cell path, its cost, jump points expanded, cells scanned, heap
    size needed); cost -2 when the frontier outgrew the heap (the caller grows it and searches
    again). The cost is the planner's cell-graph cost (``step * cell_cost`` an edge); ties are
    broken towards the goal as in the A* (heuristic weight 1 + 1e-6).
    """
    base = (2 * search) << 32
    closed = (2 * search + 1) << 32
    capacity = keys.size
    goal_r, goal_c = goal // width, goal % width
    weight = cell_cost * (1.0 + 1e-6)
    diagonal = weight * (1.4142135623730951 - 1.0)
    g[start] = 0.0
    parent[start] = -1
    keys[0] = 0.0
    items[0] = start
    state[start] = base
    size = 1
    largest = 1
    expanded = 0
    scanned = 0
    found = False
    while size > 0:
        u = _pop_min(keys, items, state, base, size)
        size -= 1
        state[u] = closed
        expanded += 1
        if u == goal:
            found = True
            break
        ur, uc = u // width, u % width
        # The directions to jump in: all 8 from the start, else the natural and forced
        # neighbours of the move that reached u.
        dirs = np.zeros((5, 2), dtype=np.int64)
        count = 0
        if parent[u] < 0:
            count = 8
        else:
            pr, pc = parent[u] // width, parent[u] % width
            dr, dc = _sign(ur - pr), _sign(uc - pc)
            if dr != 0 and dc != 0:
                dirs[0, 0], dirs[0, 1] = dr, dc
                dirs[1, 0], dirs[1, 1] = dr, 0
                dirs[2, 0], dirs[2, 1] = 0, dc
                count = 3
                if not _free(free, ur - dr, uc) and \
                        _free(free, ur - dr, uc + dc):
                    dirs[count, 0], dirs[count, 1] = -dr, dc
                    count += 1
                if not _free(free, ur, uc - dc) and \
                        _free(free, ur + dr, uc - dc):
                    dirs[count, 0], dirs[count, 1] = dr, -dc
                    count += 1
            elif dr != 0:
                dirs[0, 0], dirs[0, 1] = dr, 0
                count = 1
                for side in (1, -1):
                    if not _free(free, ur, uc + side) and \
                            _free(free, ur + dr, uc + side):
                        dirs[count, 0], dirs[count, 1] = dr, side
                        count += 1
            else:
                dirs[0, 0], dirs[0, 1] = 0, dc
                count = 1
                for side in (1, -1):
                    if not _free(free, ur + side, uc) and \
                            _free(free, ur + side, uc + dc):
                        dirs[count, 0], dirs[count, 1] = side, dc
                        count += 1
        gu = g[u]
        for k in range(count):
            if parent[u] >= 0:
                dr, dc = dirs[k, 0], dirs[k, 1]
            else:
                dr, dc = _START_DIRS[k, 0], _START_DIRS[k, 1]
            v, more = _jump(free, free_t, width, ur, uc, dr, dc, goal_r, goal_c)
            scanned += more
            if v < 0:
                continue
            s = state[v]
            if s == closed:
                continue
            vr, vc = v // width, v % width
            ar, ac = abs(vr - ur), abs(vc - uc)
            step = max(ar, ac) + 0.4142135623730951 * min(ar, ac)
            tentative = gu + cell_cost * step
            if s < base or s >= closed:
                if size == capacity:
                    return np.zeros(0, dtype=np.int64), -2.0, expanded, scanned, size + 1
                hr, hc = abs(vr - goal_r), abs(vc - goal_c)
                h = weight * hr + diagonal * hc if hr > hc else weight * hc + diagonal * hr
                g[v] = tentative
                parent[v] = u
                keys[size] = tentative + h
                items[size] = v
                _sift_up(keys, items, state, base, size)
                size += 1
                if size > largest:
                    largest = size
            elif tentative < g[v]:
                i = s - base
                keys[i] += tentative - g[v]
                g[v] = tentative
                parent[v] = u
                _sift_up(keys, items, state, base, i)
    if not found:
        return np.zeros(0, dtype=np.int64), np.inf, expanded, scanned, largest
    # The jump points, goal to start, then the cells along each straight or diagonal leg.
    length = 1
    node = goal
    while node != start:
        pr, pc = parent[node] // width, parent[node] % width
        length += max(abs(node // width - pr), abs(node % width - pc))
        node = parent[node]
    path = np.empty(length, dtype=np.int64)
    i = length - 1
    node = goal
    path[i] = node
    while node != start:
        back = parent[node]
        r, c = node // width, node % width
        dr, dc = _sign(back // width - r), _sign(back % width - c)
        while r * width + c != back:
            r += dr
            c += dc
            i -= 1
            path[i] = r * width + c
        node = back
    return path, g[goal], expanded, scanned, largest

