"""Navigation: social layer update, global plans (a house map, 1-2 M cell floors) and a DWA step.

The house is small_house from the reference corpus ../shared/data where it is present (as for
developers and CI), else the project's own tests/data/maps/house.yaml (a fresh clone); the row
names the map it measured.

Global plans are timed in CPU time (the machine is shared; wall time is in the reference).
References are measured in the same run: Lu & Smart's layer for the social layer, scikit-image's
MCP (an exact Cython Dijkstra with the same edge costs) for path cost and time, and
networkx.astar_path on the same grid graph.

Large floors (issue 21: Nav2's NavFn plans Nav2's 1006 x 1674 warehouse in 9-23 ms with A*):
a generated 1000 x 1700 office floor, and Nav2's warehouse map where ../shared/data (or
COGARCH_SHARED_DATA) holds maps/warehouse.yaml, each as NavFn was measured (static layer only,
unknown blocked: every enterable cell costs the same, so the planner runs jump point search).
Per start/goal pair the planner and the project's exact A* (the same planner with no cell limit
and no jump point search) are timed in the same run (CPU, and wall with the load average), with
cells expanded, path length and cost; the length is compared with a lazy Theta* path (Nash, Koenig & Tovey 2010: any-angle A* on the same cells
and the same line-of-sight rule), the stand-in here for the shortest any-angle path.
"""

from __future__ import annotations

import math
import statistics
import time
from pathlib import Path

import os

import numpy as np
from numba import njit

from cogarch.tier4_skills.navigation.config import default_config
from cogarch.tier4_skills.navigation.costmap import (
    Bounds,
    INSCRIBED_INFLATED_OBSTACLE,
    NO_INFORMATION,
    Costmap2D,
    LayeredCostmap,
)
from cogarch.tier4_skills.navigation.global_planner import GlobalPlanner
from cogarch.tier4_skills.navigation.inflation_layer import InflationLayer
from cogarch.tier4_skills.navigation.local_planner import DWAPlanner
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap, load_map
from cogarch.tier4_skills.navigation.people import Person
from cogarch.tier4_skills.navigation.people_layer import PeopleLayer
from cogarch.tier4_skills.navigation.proxemic_layer import ProxemicLayer
from cogarch.tier4_skills.navigation.social_layer import SocialLayer
from cogarch.tier4_skills.navigation.static_layer import StaticLayer

MOODS = ("positive", "neutral", "negative")


def _median_ms(samples: list[float]) -> float:
    return statistics.median(samples) * 1000.0


def _layer_update(layer, people_per_round: list[list[Person]]) -> tuple[float, float]:
    """(CPU-time median, wall-time median) in ms of one update per round of people.

    CPU time is what a 0.1 ms figure can be judged by on a shared machine: with the load
    average at 10+ on two cores the wall-time median of the same code doubles or triples.
    """
    costmap = LayeredCostmap(Costmap2D(200, 200, 0.05, -5.0, -5.0))
    costmap.add_layer(layer)
    cpu, wall = [], []
    for people in people_per_round:
        window = costmap.master.full_window()
        started, started_cpu = time.perf_counter(), time.process_time()
        layer.set_people(people)
        bounds = Bounds()
        layer.update_bounds(0.0, 0.0, 0.0, bounds)
        layer.update_costs(costmap.master, window)
        cpu.append(time.process_time() - started_cpu)
        wall.append(time.perf_counter() - started)
    return _median_ms(cpu), _median_ms(wall)


class _StampEachPerson(SocialLayer):
    """The reference for the social layer: the same kernels, stamped person by person with
    np.maximum (the layer's implementation before the compiled pass), the keep-out record
    taken over the whole window."""

    def update_bounds(self, robot_x, robot_y, robot_yaw, bounds) -> None:  # type: ignore[no-untyped-def]
        PeopleLayer.update_bounds(self, robot_x, robot_y, robot_yaw, bounds)

    def update_costs(self, master, window) -> None:  # type: ignore[no-untyped-def]
        grid, res = master.grid, master.resolution
        self.keep_out.before(master, window)
        for person, key in zip(self.people, self._keys(self.people, res)):
            kernel, centre_row, centre_col = self._kernel(key)
            col = int(math.floor((person.x - master.origin_x) / res)) - centre_col
            row = int(math.floor((person.y - master.origin_y) / res)) - centre_row
            r0, r1 = max(window.row0, row), min(window.row1, row + kernel.shape[0])
            c0, c1 = max(window.col0, col), min(window.col1, col + kernel.shape[1])
            if r0 < r1 and c0 < c1:
                target = grid[r0:r1, c0:c1]
                np.maximum(target, kernel[r0 - row:r1 - row, c0 - col:c1 - col], out=target)
        self.keep_out.after(master, window)


def _written_grids_identical(people_per_round: list[list[Person]]) -> bool:
    """Whether the layer and the reference write the same costs and keep-out record, round
    by round (a faster figure for different costs would compare nothing)."""
    layers = (SocialLayer(), _StampEachPerson())
    # Costs already there (walls' inflation, some cells lethal) for the keep-out record.
    background = np.random.default_rng(2).choice(
        np.array([0, 0, 0, 40, 120, 253, 254], dtype=np.uint8), size=(200, 200))
    costmaps = []
    for layer in layers:
        costmap = LayeredCostmap(Costmap2D(200, 200, 0.05, -5.0, -5.0))
        costmap.add_layer(layer)
        costmaps.append(costmap)
    for people in people_per_round:
        for layer, costmap in zip(layers, costmaps):
            costmap.master.grid[...] = background
            layer.set_people(people)
            layer.update_bounds(0.0, 0.0, 0.0, Bounds())
            layer.update_costs(costmap.master, costmap.master.full_window())
        (a, b), (ra, rb) = [c.master.grid for c in costmaps], [x.keep_out for x in layers]
        if not (np.array_equal(a, b) and np.array_equal(ra.mask, rb.mask)
                and np.array_equal(ra.below[ra.mask], rb.below[rb.mask])):
            return False
    return True


def _social_layer_rows(quick: bool) -> list[dict]:
    rng = np.random.default_rng(0)
    rounds = 50 if quick else 300
    people_per_round = []
    for _ in range(rounds):
        xy = rng.uniform(-4.5, 4.5, size=(20, 2))
        people_per_round.append([Person(f"p{i}", float(x), float(y), vx=0.5, vy=0.2,
                                        mood=MOODS[i % 3]) for i, (x, y) in enumerate(xy)])
    _layer_update(SocialLayer(), people_per_round[:3])  # load the compiled code once
    social, social_wall = _layer_update(SocialLayer(), people_per_round)
    each, each_wall = _layer_update(_StampEachPerson(), people_per_round)
    proxemic, _ = _layer_update(ProxemicLayer(), people_per_round)
    same = _written_grids_identical(people_per_round[:10])
    return [{"benchmark": "social layer update, 20 people, 200x200 local costmap",
             "measured": social, "unit": "ms CPU (median)", "target": "<= 0.1 ms",
             "passed": social <= 0.1 and same,
             "reference": f"same kernels stamped person by person with np.maximum (the "
                          f"previous implementation) {each:.3g} ms CPU ({each / social:.1f}x, "
                          f"{'identical grids' if same else 'DIFFERENT GRIDS'}); wall-time "
                          f"medians {social_wall:.3g} / {each_wall:.3g} ms; Lu & Smart "
                          f"proxemic layer, same people: {proxemic:.3g} ms CPU"}]


def _office_floor() -> Costmap2D:
    """The office floor of :func:`_office_occupancy`, inflated."""
    floor = _office_occupancy()
    h, w = floor.height, floor.width
    costmap = LayeredCostmap(Costmap2D(w, h, 0.05), robot_radius=0.27)
    costmap.add_layer(StaticLayer(occupancy_map=floor))
    costmap.add_layer(InflationLayer(inflation_radius=0.55, cost_scaling_factor=3.0))
    costmap.update(0.0, 0.0)
    return costmap.master


def _mcp(grid: np.ndarray, start, goal) -> tuple[float, float]:
    from skimage.graph import MCP_Geometric

    started = time.process_time()
    cell_cost = np.where(grid < INSCRIBED_INFLATED_OBSTACLE, 50.0 + 3.0 * grid, np.inf)
    mcp = MCP_Geometric(cell_cost, fully_connected=True)
    cumulative, _ = mcp.find_costs([start], [goal])
    return float(cumulative[goal]), time.process_time() - started


def _networkx_astar(grid: np.ndarray, start, goal) -> tuple[float, float]:
    import networkx as nx

    ok = grid < INSCRIBED_INFLATED_OBSTACLE
    cost = 50.0 + 3.0 * grid.astype(np.float64)
    graph = nx.Graph()
    h, w = grid.shape
    for dr, dc, step in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))):
        r0, r1 = 0, h - dr
        c0, c1 = max(0, -dc), w - max(0, dc)
        a = ok[r0:r1, c0:c1] & ok[r0 + dr:r1 + dr, c0 + dc:c1 + dc]
        rows, cols = np.nonzero(a)
        rows, cols = rows + r0, cols + c0
        weights = step * 0.5 * (cost[rows, cols] + cost[rows + dr, cols + dc])
        graph.add_weighted_edges_from(zip(zip(rows.tolist(), cols.tolist()),
                                          zip((rows + dr).tolist(), (cols + dc).tolist()),
                                          weights.tolist()))
    built = time.process_time()

    def octile(a, b):
        dr, dc = abs(a[0] - b[0]), abs(a[1] - b[1])
        return 50.0 * (max(dr, dc) + (math.sqrt(2) - 1) * min(dr, dc))

    path = nx.astar_path(graph, start, goal, heuristic=octile, weight="weight")
    searched = time.process_time()
    total = sum(graph[a][b]["weight"] for a, b in zip(path, path[1:]))
    return total, searched - built


def _query_pairs(grid: np.ndarray, count: int, seed: int) -> list[tuple[tuple, tuple]]:
    """The corner-to-corner pair, then random free pairs at least half the diagonal apart."""
    free = np.argwhere(grid == 0)
    pairs = [(tuple(free[0]), tuple(free[-1]))]
    rng = np.random.default_rng(seed)
    diagonal = math.hypot(*grid.shape)
    while len(pairs) < count:
        a, b = free[rng.integers(len(free), size=2)]
        if math.hypot(*(a - b)) >= diagonal / 2:
            pairs.append((tuple(a), tuple(b)))
    return pairs


def _plan_rows(name: str, costmap: Costmap2D, target_ms: float, pairs: int, repeats: int,
               with_networkx: bool) -> list[dict]:
    planner = GlobalPlanner()
    grid = costmap.grid
    samples, wall, errors, mcp_times, expanded = [], [], [], [], []
    for start, goal in _query_pairs(grid, pairs, seed=2):
        start_xy = costmap.map_to_world(start[1], start[0])
        goal_xy = costmap.map_to_world(goal[1], goal[0])
        planner.plan(costmap, start_xy, goal_xy)  # load the numba cache once
        for _ in range(repeats):
            started, cpu = time.perf_counter(), time.process_time()
            result = planner.plan(costmap, start_xy, goal_xy)
            samples.append(time.process_time() - cpu)
            wall.append(time.perf_counter() - started)
        exact, mcp_s = _mcp(grid, start, goal)
        errors.append(abs(result.cost - exact) / exact * 100.0)
        mcp_times.append(mcp_s)
        expanded.append(result.expanded)
    ms = _median_ms(samples)
    error = max(errors)
    rows = [
        {"benchmark": f"global plan across {name}", "measured": ms,
         "unit": "ms CPU (median)", "target": f"<= {target_ms:g} ms", "passed": ms <= target_ms,
         "reference": f"wall {_median_ms(wall):.0f} ms on this shared machine; {pairs} "
                      f"start/goal pairs; skimage MCP_Geometric (exact Dijkstra) "
                      f"{_median_ms(mcp_times):.0f} ms; {int(np.median(expanded))} of "
                      f"{grid.size} cells expanded"},
        {"benchmark": f"global path cost vs exact Dijkstra, {name}", "measured": error,
         "unit": "% above (worst pair)", "target": "<= 1 %", "passed": error <= 1.0,
         "reference": "skimage MCP_Geometric with the same edge costs"},
    ]
    if with_networkx:
        start, goal = _query_pairs(grid, 1, seed=2)[0]
        nx_cost, nx_s = _networkx_astar(grid, start, goal)
        speedup = nx_s / (ms / 1000.0)
        rows.append({"benchmark": f"global plan speed-up over networkx.astar_path, {name}",
                     "measured": speedup, "unit": "x", "target": ">= 20 x",
                     "passed": speedup >= 20.0,
                     "reference": f"networkx A* search {nx_s * 1000:.0f} ms CPU (graph "
                                  f"build excluded), cost {nx_cost:.1f}"})
    return rows


# A binary heap with lazy duplicates, for the lazy Theta* reference.
@njit(cache=True)
def _heap_push(keys: np.ndarray, items: np.ndarray, size: int, key: float, item: int) -> int:
    i = size
    keys[i] = key
    items[i] = item
    while i > 0:
        parent = (i - 1) >> 1
        if keys[parent] <= key:
            break
        keys[i] = keys[parent]
        items[i] = items[parent]
        i = parent
    keys[i] = key
    items[i] = item
    return size + 1


@njit(cache=True)
def _heap_pop(keys: np.ndarray, items: np.ndarray, size: int) -> tuple[int, int]:
    top = items[0]
    size -= 1
    key = keys[size]
    item = items[size]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] < keys[child]:
            child += 1
        if keys[child] >= key:
            break
        keys[i] = keys[child]
        items[i] = items[child]
        i = child
    if size > 0:
        keys[i] = key
        items[i] = item
    return top, size


@njit(cache=True)
def _sight(free: np.ndarray, ar: int, ac: int, br: int, bc: int) -> bool:
    """Whether the segment between two cell centres crosses only free cells (the planner's
    rule, global_planner._segment_cost: through an exact corner one of the two cells beside
    it must be free too; it may touch an obstacle's corner, never squeeze between two)."""
    dr, dc = br - ar, bc - ac
    step_r = 1 if dr > 0 else -1
    step_c = 1 if dc > 0 else -1
    delta_r = 1.0 / abs(dr) if dr != 0 else np.inf
    delta_c = 1.0 / abs(dc) if dc != 0 else np.inf
    next_r, next_c = 0.5 * delta_r, 0.5 * delta_c
    r, c = ar, ac
    while True:
        if not free[r, c]:
            return False
        if min(next_r, next_c) >= 1.0:
            return True
        if next_r < next_c:
            r += step_r
            next_r += delta_r
        elif next_c < next_r:
            c += step_c
            next_c += delta_c
        else:
            if not free[r + step_r, c] and not free[r, c + step_c]:
                return False
            r += step_r
            c += step_c
            next_r += delta_r
            next_c += delta_c


@njit(cache=True)
def _lazy_theta(free: np.ndarray, start: int, goal: int) -> tuple[float, int]:
    """Lazy Theta* on cell centres (8 neighbours, Euclidean heuristic): (length in cells,
    expanded); inf when the goal is cut off."""
    h, w = free.shape
    n = h * w
    g = np.full(n, np.inf)
    parent = np.full(n, -1, dtype=np.int64)
    closed = np.zeros(n, dtype=np.bool_)
    drs = np.array([-1, -1, -1, 0, 0, 1, 1, 1])
    dcs = np.array([-1, 0, 1, -1, 1, -1, 0, 1])
    gr, gc = goal // w, goal % w
    keys = np.empty(1 << 16)
    items = np.empty(1 << 16, dtype=np.int64)
    g[start] = 0.0
    parent[start] = start
    size = _heap_push(keys, items, 0, 0.0, start)
    expanded = 0
    while size > 0:
        s, size = _heap_pop(keys, items, size)
        if closed[s]:
            continue
        sr, sc = s // w, s % w
        p = parent[s]
        pr, pc = p // w, p % w
        if not _sight(free, pr, pc, sr, sc):  # lazy: the assumed parent is not in sight
            best, best_parent = np.inf, -1
            for k in range(8):
                qr, qc = sr + drs[k], sc + dcs[k]
                if 0 <= qr < h and 0 <= qc < w and closed[qr * w + qc]:
                    d = g[qr * w + qc] + math.hypot(drs[k], dcs[k])
                    if d < best:
                        best, best_parent = d, qr * w + qc
            g[s], parent[s] = best, best_parent
            p = best_parent
            pr, pc = p // w, p % w
        closed[s] = True
        expanded += 1
        if s == goal:
            return g[s], expanded
        for k in range(8):
            vr, vc = sr + drs[k], sc + dcs[k]
            if vr < 0 or vr >= h or vc < 0 or vc >= w or not free[vr, vc]:
                continue
            v = vr * w + vc
            if closed[v]:
                continue
            d = g[p] + math.hypot(vr - pr, vc - pc)
            if d < g[v]:
                g[v] = d
                parent[v] = p
                if size == keys.size:
                    grown_keys = np.empty(2 * size)
                    grown_items = np.empty(2 * size, dtype=np.int64)
                    grown_keys[:size] = keys[:size]
                    grown_items[:size] = items[:size]
                    keys, items = grown_keys, grown_items
                size = _heap_push(keys, items, size, d + math.hypot(vr - gr, vc - gc), v)
    return np.inf, expanded


def _static_costmap(occupancy: OccupancyMap) -> Costmap2D:
    """The costmap NavFn was measured on: static layer only, unknown cells blocked."""
    costmap = LayeredCostmap(Costmap2D(occupancy.width, occupancy.height, occupancy.resolution,
                                       occupancy.origin[0], occupancy.origin[1],
                                       default_value=NO_INFORMATION))
    costmap.add_layer(StaticLayer(occupancy_map=occupancy))
    costmap.update(0.0, 0.0)
    return costmap.master


def _office_occupancy() -> OccupancyMap:
    """A 1000 x 1700 cell (50 x 85 m) floor: 10 x 11 rooms with doors, furniture."""
    rng = np.random.default_rng(1)
    h, w = 1000, 1700
    occupied = np.zeros((h, w), dtype=bool)
    occupied[::100, :] = True
    occupied[:, ::155] = True
    occupied[-1, :] = occupied[:, -1] = True
    for row in range(0, h - 1, 100):
        for col in range(0, w - 1, 155):
            door_r = row + int(rng.integers(20, 70))
            door_c = col + int(rng.integers(20, 120))
            occupied[door_r:door_r + 20, col] = False  # a door in the west wall
            if row > 0:
                occupied[row, door_c:door_c + 20] = False  # and one in the south wall
            for _ in range(3):  # furniture
                r, c = row + int(rng.integers(15, 75)), col + int(rng.integers(15, 125))
                occupied[r:r + 10, c:c + 16] = True
    occupied[0, :] = occupied[:, 0] = True
    return OccupancyMap(np.where(occupied, 100, 0).astype(np.int8), 0.05)


def _far_pairs(grid: np.ndarray, count: int, seed: int) -> list[tuple[tuple, tuple]]:
    """Free cells of the largest connected floor area, at least half the diagonal apart."""
    from scipy import ndimage

    labels, _ = ndimage.label(grid < INSCRIBED_INFLATED_OBSTACLE, np.ones((3, 3)))
    largest = int(np.argmax(np.bincount(labels.ravel())[1:])) + 1
    free = np.argwhere((labels == largest) & (grid == 0))
    rng = np.random.default_rng(seed)
    diagonal = math.hypot(*grid.shape)
    pairs = []
    while len(pairs) < count:
        a, b = free[rng.integers(len(free), size=2)]
        if math.hypot(*(a - b)) >= diagonal / 2:
            pairs.append((tuple(int(x) for x in a), tuple(int(x) for x in b)))
    return pairs


def _zigzags(path: np.ndarray) -> int:
    """Turns of opposite sign less than two cells apart (a staircase), in cell units."""
    seg = np.diff(path, axis=0)
    seg = seg[np.hypot(seg[:, 0], seg[:, 1]) > 1e-9]
    if len(seg) < 3:
        return 0
    cross = seg[:-1, 0] * seg[1:, 1] - seg[:-1, 1] * seg[1:, 0]
    turns = np.nonzero(np.abs(cross) > 1e-9)[0]  # turn at the start of segment i + 1
    count = 0
    for a, b in zip(turns[:-1], turns[1:]):
        between = np.hypot(*seg[a + 1:b + 1].T).sum()
        if np.sign(cross[a]) != np.sign(cross[b]) and between < 2.0:
            count += 1
    return count


def _large_floor_rows(name: str, costmap: Costmap2D, pairs: int, repeats: int) -> list[dict]:
    """Per pair: the planner (jump point search on these uniform-cost grids) and the exact A*
    (time, cells expanded, length, cost), lazy Theta*. The planner straightens its paths here
    (``smooth_path``, off by default: see navigation.yaml), since length is what is measured."""
    planner = GlobalPlanner(smooth_path=True)
    exact = GlobalPlanner(exact_search_max_cells=costmap.grid.size, jump_points=False)
    grid = np.ascontiguousarray(costmap.grid)
    free = grid < INSCRIBED_INFLATED_OBSTACLE
    res = costmap.resolution
    worst_ms, worst_ratio, worst_length, zigzags, worst_first = 0.0, 0.0, -math.inf, 0, 0.0
    notes = []
    for start, goal in _far_pairs(grid, pairs, seed=2):
        start_xy = costmap.map_to_world(start[1], start[0])
        goal_xy = costmap.map_to_world(goal[1], goal[0])
        figures = []
        for who in (planner, exact):
            result = who.plan(costmap, start_xy, goal_xy)  # load the numba cache once
            samples, walls = [], []
            for _ in range(repeats):
                cpu, wall = time.process_time(), time.perf_counter()
                result = who.plan(costmap, start_xy, goal_xy)
                samples.append(time.process_time() - cpu)
                walls.append(time.perf_counter() - wall)
            points = (np.asarray(result.path) - [costmap.origin_x, costmap.origin_y]) / res
            length = float(np.hypot(*np.diff(points, axis=0).T).sum()) * res
            figures.append((_median_ms(samples), result, length, points, _median_ms(walls)))
        (ms, result, length, points, wall_ms), (exact_ms, exact_result, exact_length, _,
                                                exact_wall_ms) = figures
        # A robot replans on one static map, so the planner keeps its padded grids and search
        # arrays from one plan to the next (the times above); a new planner's first plan on a
        # map builds and allocates them.
        first = GlobalPlanner(smooth_path=True)
        cpu = time.process_time()
        first.plan(costmap, start_xy, goal_xy)
        first_ms = (time.process_time() - cpu) * 1000.0
        worst_first = max(worst_first, first_ms)
        theta_cells, theta_expanded = _lazy_theta(free, start[0] * grid.shape[1] + start[1],
                                                  goal[0] * grid.shape[1] + goal[1])
        theta = theta_cells * res
        over = (length - theta) / theta * 100.0
        worst_ms = max(worst_ms, ms)
        worst_ratio = max(worst_ratio, ms / exact_ms)
        worst_length = max(worst_length, over)
        zigzags += _zigzags(points)
        vertices = len(_vertices(points))
        notes.append(f"{start}->{goal}: {ms:.0f} ms ({wall_ms:.0f} wall, first plan on the map "
                     f"{first_ms:.0f}), "
                     f"{result.expanded} cells ({result.search}), {length:.2f} m "
                     f"({over:+.2f} %, {vertices} vertices), "
                     f"cost {(result.cost / exact_result.cost - 1) * 100:+.2f} % | exact A* "
                     f"{exact_ms:.0f} ms ({exact_wall_ms:.0f} wall), "
                     f"{exact_result.expanded} cells, {exact_length:.2f} m "
                     f"(8-connected {_cell_length(exact_result.search_cells) * res:.2f} m) | "
                     f"lazy Theta* {theta:.2f} m, {theta_expanded} cells")
    per_pair = "; ".join(notes)
    return [
        {"benchmark": f"global plan across {name}, slowest of {pairs} far pairs",
         "measured": worst_ms, "unit": "ms CPU", "target": "<= 20 ms (NavFn A*) and <= exact",
         "passed": worst_ms <= 20.0 and worst_ratio <= 1.0,
         "reference": f"worst time / exact A*'s in the same run: {worst_ratio:.2f}; a new "
                      f"planner's first plan on the map (its padded grids built, its search "
                      f"arrays allocated): worst "
                      f"{worst_first:.0f} ms; "
                      f"load {os.getloadavg()[0]:.1f}; per pair (planner | exact A* | lazy "
                      f"Theta*): {per_pair}"},
        {"benchmark": f"global path length over lazy Theta*, {name}", "measured": worst_length,
         "unit": "% (worst pair)", "target": "<= 1 %, no zig-zag",
         "passed": worst_length <= 1.0 and zigzags == 0,
         "reference": f"{zigzags} zig-zags (opposite turns < 2 cells apart) over all pairs; "
                      f"lazy Theta* on the same cells and line-of-sight rule"},
    ]


def _vertices(points: np.ndarray) -> np.ndarray:
    """The corners of a polyline given by dense points (collinear points dropped)."""
    seg = np.diff(points, axis=0)
    cross = seg[:-1, 0] * seg[1:, 1] - seg[:-1, 1] * seg[1:, 0]
    return np.concatenate([[0], np.nonzero(np.abs(cross) > 1e-9)[0] + 1, [len(points) - 1]])


def _cell_length(cells: np.ndarray) -> float:
    steps = np.abs(np.diff(cells, axis=0)).sum(axis=1)
    return float(np.where(steps == 2, math.sqrt(2.0), 1.0).sum())


def warehouse_map() -> OccupancyMap | None:
    """Nav2's warehouse map from the reference corpus, or None (with one line) without it."""
    repo = Path(__file__).resolve().parents[1]
    corpus = Path(os.environ.get("COGARCH_SHARED_DATA") or repo.parent / "shared" / "data")
    path = corpus / "maps" / "warehouse.yaml"
    if not path.is_file():
        print(f"   skipped: Nav2's warehouse map, not found at {path}")
        return None
    return load_map(path)


def house_map() -> OccupancyMap:
    """small_house from ../shared/data beside the checkout, else the project's own house."""
    repo = Path(__file__).resolve().parents[1]
    shared = repo.parent / "shared" / "data" / "maps" / "small_house.yaml"
    return load_map(shared if shared.is_file() else repo / "tests" / "data" / "maps" / "house.yaml")


def _local_planner_row(quick: bool) -> dict:
    config = default_config()
    m = house_map()
    local = config.make_costmap("local_costmap", m)
    local.update(0.5, 0.5, 0.0)
    planner = DWAPlanner()
    xs = np.linspace(0.5, 4.0, 70)
    path = np.stack([xs, np.full_like(xs, 0.5)], axis=1)
    samples = []
    for i in range(50 if quick else 300):
        started = time.perf_counter()
        planner.compute_velocity((0.5, 0.5, 0.1 * (i % 5)), (0.2, 0.1), path, local.master)
        samples.append(time.perf_counter() - started)
    ms = _median_ms(samples)
    window = planner.dynamic_window(0.2, 0.1)
    return {"benchmark": "local planner (DWA) step", "measured": ms, "unit": "ms (median)",
            "target": "<= 5 ms", "passed": ms <= 5.0,
            "reference": f"{len(window[0]) * len(window[1])} trajectories x "
                         f"{int(round(planner.sim_time / planner.sim_granularity))} steps"}


def run(quick: bool) -> list[dict]:
    rows = _social_layer_rows(quick)
    house_grid = house_map()
    house = default_config().make_costmap("global_costmap", house_grid)
    house.update(0.0, 0.0)
    name = f"{Path(house_grid.source).stem} ({house_grid.width}x{house_grid.height})"
    rows += _plan_rows(name, house.master, 30.0, 2 if quick else 4,
                       5 if quick else 10, True)
    rows += _plan_rows("a 1000x1700 office floor", _office_floor(), 250.0, 2 if quick else 4,
                       3 if quick else 5, False)
    pairs, repeats = (2, 1) if quick else (4, 3)
    rows += _large_floor_rows("the office floor (static layer only)",
                              _static_costmap(_office_occupancy()), pairs, repeats)
    warehouse = warehouse_map()
    if warehouse is not None:
        rows += _large_floor_rows(f"Nav2's warehouse ({warehouse.width}x{warehouse.height}, "
                                  f"static layer only)", _static_costmap(warehouse), pairs,
                                  repeats)
    rows.append(_local_planner_row(quick))
    return rows
