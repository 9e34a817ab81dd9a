"""Global planner: optimal cost-aware paths, no saturation, goal tolerance, social zones respected."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.tier4_skills.navigation.config import default_config
from cogarch.tier4_skills.navigation.costmap import LETHAL_OBSTACLE, Costmap2D
from cogarch.tier4_skills.navigation.global_planner import GlobalPlanner, path_cost
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap, load_map
from cogarch.tier4_skills.navigation.people import Person



def open_room(width_m: float = 10.0, height_m: float = 6.0, res: float = 0.05) -> OccupancyMap:
    h, w = int(round(height_m / res)), int(round(width_m / res))
    data = np.zeros((h, w), dtype=np.int8)
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    return OccupancyMap(data, res)


@pytest.mark.parametrize("where, name", [("project", "maps/house.yaml"),
                                         ("shared", "maps/small_house.yaml")])
def test_path_cost_equals_an_exact_dijkstra_on_a_real_map(corpus, where, name) -> None:
    skimage_graph = pytest.importorskip("skimage.graph")
    config = default_config()
    costmap = config.make_costmap("global_costmap", load_map(corpus(where) / name))
    costmap.update(0.0, 0.0)
    planner = GlobalPlanner()
    grid = costmap.master.grid
    free = np.argwhere(grid == 0)
    start, goal = free[0], free[-1]
    result = planner.plan(costmap.master, costmap.master.map_to_world(start[1], start[0]),
                          costmap.master.map_to_world(goal[1], goal[0]))
    assert result.ok, result.reason
    # MCP_Geometric's edge cost is the same: step length times the mean of the two cells.
    cell_cost = np.where(grid < 253, 50.0 + 3.0 * grid, np.inf)
    mcp = skimage_graph.MCP_Geometric(cell_cost, fully_connected=True)
    cumulative, _ = mcp.find_costs([tuple(start)], [tuple(goal)])
    assert result.cost == pytest.approx(cumulative[tuple(goal)], rel=1e-9)
    assert path_cost(costmap.master, result.search_cells, planner) == pytest.approx(result.cost)
    assert (grid[result.cells[:, 0], result.cells[:, 1]] < 253).all()


def test_cell_costs_are_never_saturated() -> None:
    planner = GlobalPlanner()
    assert planner.cell_cost(68) < planner.cell_cost(77) < planner.cell_cost(200)
    # A band of cost 80 and a band of cost 250 of equal length: global_planner's clamp would
    # make them equal; here the cheaper one is taken.
    costmap = Costmap2D(60, 41, 0.05)
    costmap.grid[:, 20:40] = LETHAL_OBSTACLE
    costmap.grid[5:8, 20:40] = 80   # a gap near the bottom...
    costmap.grid[33:36, 20:40] = 250  # ...and one near the top
    start, goal = costmap.map_to_world(5, 34), costmap.map_to_world(55, 34)
    result = planner.plan(costmap, start, goal)
    assert result.ok
    rows_in_gap = result.cells[(result.cells[:, 1] >= 20) & (result.cells[:, 1] < 40), 0]
    assert rows_in_gap.max() < 10  # took the long way through the 80 band


def test_goal_on_an_obstacle_moves_to_the_nearest_free_cell_within_tolerance() -> None:
    costmap = Costmap2D(100, 100, 0.05)
    costmap.grid[40:60, 40:60] = LETHAL_OBSTACLE
    planner = GlobalPlanner(tolerance=0.3)
    result = planner.plan(costmap, (0.5, 2.5), (2.1, 2.5))  # 0.1 m inside the block's left face
    assert result.ok
    gx, gy = result.path[-1]
    assert gx == pytest.approx(1.975) and gy == pytest.approx(2.475)
    deep = planner.plan(costmap, (0.5, 2.5), (2.5, 2.5))  # 0.5 m inside: beyond the tolerance
    assert not deep.ok and "obstacle" in deep.reason and "0.30 m" in deep.reason
    assert planner.plan(costmap, (0.5, 2.5), (2.5, 2.5), tolerance=0.6).ok


def test_unreachable_goals_and_outside_points_fail_with_a_reason() -> None:
    costmap = Costmap2D(100, 100, 0.05)
    costmap.grid[:, 50] = LETHAL_OBSTACLE
    planner = GlobalPlanner()
    result = planner.plan(costmap, (0.5, 2.5), (4.5, 2.5))
    assert not result.ok and "no path" in result.reason and result.path == []
    assert "outside the costmap" in planner.plan(costmap, (-1.0, 0.0), (1.0, 1.0)).reason
    assert "goal" in planner.plan(costmap, (1.0, 1.0), (9.0, 9.0)).reason


def test_a_start_inside_a_personal_zone_plans_its_way_out() -> None:
    costmap = Costmap2D(100, 100, 0.05)
    costmap.grid[30:70, 30:70] = 253
    result = GlobalPlanner().plan(costmap, (2.5, 2.5), (0.3, 0.3))
    assert result.ok and result.path[-1] == pytest.approx((0.275, 0.275))


def plan_past_a_person(mode: str) -> tuple[list[tuple[float, float]], Person]:
    m = open_room()
    config = default_config()
    costmap = config.make_costmap("global_costmap", m)
    person = Person("p", 5.0, 3.0, mood="negative")
    for layer in costmap.layers:
        if layer.name == "social_layer":
            layer.enabled = mode == "mood"
            layer.set_people([person])
        if layer.name == "proxemic_layer":
            layer.enabled = mode == "lu_smart"
            layer.set_people([person])
    costmap.update(1.0, 3.0)
    result = config.make_global_planner().plan(costmap.master, (1.0, 3.2), (9.0, 3.2))
    assert result.ok, result.reason
    return result.path, person


def closest_approach(path: list[tuple[float, float]], person: Person) -> float:
    p = np.asarray(path)
    return float(np.hypot(p[:, 0] - person.x, p[:, 1] - person.y).min())


def test_without_the_social_layer_the_path_cuts_through_a_negative_persons_zone() -> None:
    path, person = plan_past_a_person("default")
    assert closest_approach(path, person) < 1.6


def test_with_the_social_layer_the_path_keeps_out_of_the_negative_zone() -> None:
    path, person = plan_past_a_person("mood")
    assert closest_approach(path, person) >= 1.6
    # It goes round and still arrives.
    assert math.hypot(path[-1][0] - 9.0, path[-1][1] - 3.2) < 0.05


@pytest.mark.parametrize("where, name", [("project", "maps/house.yaml"),
                                         ("shared", "maps/small_house.yaml")])
def test_coarse_to_fine_search_on_large_grids_stays_within_one_percent(corpus, where,
                                                                       name) -> None:
    skimage_graph = pytest.importorskip("skimage.graph")
    costmap = default_config().make_costmap("global_costmap", load_map(corpus(where) / name))
    costmap.update(0.0, 0.0)
    grid = costmap.master.grid
    free = np.argwhere(grid == 0)
    start, goal = free[0], free[-1]
    coarse_to_fine = GlobalPlanner(exact_search_max_cells=0)  # every grid counts as large
    result = coarse_to_fine.plan(costmap.master, costmap.master.map_to_world(start[1], start[0]),
                                 costmap.master.map_to_world(goal[1], goal[0]))
    # Corner to corner through the house's rooms overruns the exact search's budget.
    assert result.ok and result.search == "coarse-to-fine"
    cell_cost = np.where(grid < 253, 50.0 + 3.0 * grid, np.inf)
    cumulative, _ = skimage_graph.MCP_Geometric(cell_cost, fully_connected=True).find_costs(
        [tuple(start)], [tuple(goal)])
    assert cumulative[tuple(goal)] <= result.cost <= 1.01 * cumulative[tuple(goal)]
    assert (grid[result.cells[:, 0], result.cells[:, 1]] < 253).all()
    steps = np.abs(np.diff(result.search_cells, axis=0)).max(axis=1)
    assert (steps == 1).all()  # a connected 8-neighbour chain


def test_random_grids_match_an_exact_dijkstra_or_fail_when_it_finds_no_path() -> None:
    skimage_graph = pytest.importorskip("skimage.graph")
    rng = np.random.default_rng(7)
    planner = GlobalPlanner()
    for _ in range(25):
        grid = rng.integers(0, 253, size=(40, 40)).astype(np.uint8)
        grid[rng.random((40, 40)) < 0.3] = LETHAL_OBSTACLE
        free = np.argwhere(grid < 253)
        start, goal = free[rng.integers(len(free), size=2)]
        costmap = Costmap2D(40, 40, 0.05)
        costmap.grid[:] = grid
        result = planner.plan(costmap, costmap.map_to_world(start[1], start[0]),
                              costmap.map_to_world(goal[1], goal[0]), tolerance=0.0)
        cell_cost = np.where(grid < 253, 50.0 + 3.0 * grid, np.inf)
        cumulative, _ = skimage_graph.MCP_Geometric(cell_cost, fully_connected=True).find_costs(
            [tuple(start)], [tuple(goal)])
        exact = cumulative[tuple(goal)]
        if np.isfinite(exact):
            assert result.ok and result.cost == pytest.approx(exact, rel=1e-5)
        else:
            assert not result.ok and "no path" in result.reason


def _length(path) -> float:
    p = np.asarray(path)
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


def test_a_path_across_open_floor_is_one_straight_segment() -> None:
    costmap = Costmap2D(200, 120, 0.05)  # 10 x 6 m, all free
    start, goal = (0.525, 0.525), (8.025, 4.025)  # cell centres, 150 x 70 cells apart
    planner = GlobalPlanner(smooth_path=True)
    result = planner.plan(costmap, start, goal)
    assert result.ok
    assert _length(result.path) == pytest.approx(math.hypot(7.5, 3.5), rel=1e-9)
    p = np.asarray(result.path)
    normal = np.array([-3.5, 7.5]) / math.hypot(7.5, 3.5)
    assert np.abs((p - start) @ normal).max() < 1e-9  # every point on the line: no zig-zag
    assert np.hypot(*np.diff(p, axis=0).T).max() <= 0.05 + 1e-9  # as dense as cells
    # The 8-connected cell path the search found is longer (its cost is the exact optimum).
    cells_length = 0.05 * (70 * math.sqrt(2) + 80)
    assert result.cost == pytest.approx(50.0 * cells_length / 0.05)
    raw = GlobalPlanner().plan(costmap, start, goal)  # the default: the cell path
    assert _length(raw.path) == pytest.approx(cells_length)
    assert (raw.cells == raw.search_cells).all()


def _line_cost(costmap: Costmap2D, path, planner: GlobalPlanner, samples: int = 20) -> float:
    """The line integral of the cell cost along ``path`` (cell lengths), sampled finely."""
    p = (np.asarray(path) - [costmap.origin_x, costmap.origin_y]) / costmap.resolution
    total = 0.0
    for a, b in zip(p[:-1], p[1:]):
        t = (np.arange(samples) + 0.5) / samples
        q = a + (b - a) * t[:, None]
        values = costmap.grid[np.floor(q[:, 1]).astype(int), np.floor(q[:, 0]).astype(int)]
        total += float(np.linalg.norm(b - a)) * float(planner.cell_cost(values).mean())
    return total


def test_straightened_paths_avoid_obstacles_and_cost_no_more_than_the_cell_path() -> None:
    rng = np.random.default_rng(3)
    planner = GlobalPlanner(smooth_path=True)
    for _ in range(15):
        costmap = Costmap2D(80, 60, 0.05)
        grid = costmap.grid
        grid[:] = rng.integers(0, 120, size=grid.shape)  # costs everywhere, never saturated
        for _ in range(12):  # thin walls and blocks
            r, c = rng.integers(0, 60), rng.integers(0, 80)
            grid[r:r + rng.integers(1, 15), c:c + rng.integers(1, 4)] = LETHAL_OBSTACLE
        free = np.argwhere(grid < 253)
        start, goal = free[rng.integers(len(free), size=2)]
        result = planner.plan(costmap, costmap.map_to_world(start[1], start[0]),
                              costmap.map_to_world(goal[1], goal[0]), tolerance=0.0)
        if not result.ok:
            continue
        p = np.asarray(result.path)
        assert np.hypot(*np.diff(p, axis=0).T).max() <= 0.05 + 1e-9
        assert len(result.cells) == len(result.path)
        assert (grid[result.cells[:, 0], result.cells[:, 1]] < 253).all()
        # Every point of the path lies in a free cell or on the edge or corner of one.
        q = (p - [costmap.origin_x, costmap.origin_y]) / costmap.resolution
        any_free = np.zeros(len(q), dtype=bool)
        for dx in (-1e-6, 1e-6):
            for dy in (-1e-6, 1e-6):
                rows = np.floor(q[:, 1] + dy).astype(int).clip(0, 59)
                cols = np.floor(q[:, 0] + dx).astype(int).clip(0, 79)
                any_free |= grid[rows, cols] < 253
        assert any_free.all()
        assert path_cost(costmap, result.search_cells, planner) == pytest.approx(result.cost)
        # Straightening never makes the way dearer (up to the sampling of the integral).
        assert _line_cost(costmap, result.path, planner) <= result.cost * 1.01
        assert _length(result.path) <= 0.05 * float(np.where(
            np.abs(np.diff(result.search_cells, axis=0)).sum(axis=1) == 2, math.sqrt(2),
            1.0).sum()) + 1e-9


def test_uniform_cost_grids_are_jump_point_searched_at_the_exact_dijkstra_cost() -> None:
    # A static layer alone: every enterable cell costs the same, so the planner uses jump point
    # search. Its cost must still be the exact Dijkstra's on the cell graph (the same graph:
    # a diagonal move needs only its target cell), its cells a chain of enterable cells.
    skimage_graph = pytest.importorskip("skimage.graph")
    rng = np.random.default_rng(3)
    planner, astar = GlobalPlanner(), GlobalPlanner(jump_points=False)
    searched = 0
    for trial in range(120):
        h, w = (int(x) for x in rng.integers(5, 60, 2))
        grid = np.where(rng.random((h, w)) < rng.uniform(0.0, 0.45), LETHAL_OBSTACLE,
                        0).astype(np.uint8)
        if trial % 3 == 0:
            grid[rng.random((h, w)) < 0.05] = 255  # unknown: never entered
        free = np.argwhere(grid == 0)
        if len(free) < 2:
            continue
        start, goal = free[rng.integers(len(free), size=2)]
        costmap = Costmap2D(w, h, 0.05)
        costmap.grid[:] = grid
        where = (costmap.map_to_world(start[1], start[0]), costmap.map_to_world(goal[1], goal[0]))
        result = planner.plan(costmap, *where, tolerance=0.0)
        cell_cost = np.where(grid < 253, 50.0, np.inf)
        cumulative, _ = skimage_graph.MCP_Geometric(cell_cost, fully_connected=True).find_costs(
            [tuple(start)], [tuple(goal)])
        exact = cumulative[tuple(goal)]
        if not np.isfinite(exact):
            assert not result.ok and "no path" in result.reason
            continue
        searched += 1
        assert result.ok and result.search == "jump point"
        assert result.cost == pytest.approx(exact, rel=1e-9)
        assert result.cost == pytest.approx(astar.plan(costmap, *where, tolerance=0.0).cost)
        assert path_cost(costmap, result.search_cells, planner) == pytest.approx(result.cost)
        cells = result.search_cells
        assert (cells[0] == start).all() and (cells[-1] == goal).all()
        assert (np.abs(np.diff(cells, axis=0)).max(axis=1) == 1).all()
        assert (grid[cells[:, 0], cells[:, 1]] == 0).all()
    assert searched > 60


def test_replanning_follows_a_costmap_changed_in_place() -> None:
    # The padded grids of jump point search are kept for the next plan on the same grid; a
    # costmap changed in place (a wall drawn, a door closed, a cost added) must not reuse them.
    costmap = Costmap2D(60, 40, 0.05)
    planner = GlobalPlanner()
    start, goal = (0.1, 1.0), (2.9, 1.0)
    open_floor = planner.plan(costmap, start, goal)
    assert open_floor.ok and open_floor.search == "jump point"
    assert planner.plan(costmap, start, goal).cost == open_floor.cost  # the kept grids
    costmap.grid[0:35, 30] = LETHAL_OBSTACLE  # a wall across, a gap at the top
    walled = planner.plan(costmap, start, goal)
    assert walled.ok and walled.search == "jump point"
    assert walled.cost > open_floor.cost
    assert (costmap.grid[walled.search_cells[:, 0], walled.search_cells[:, 1]] == 0).all()
    assert walled.cost == pytest.approx(GlobalPlanner(jump_points=False).plan(
        costmap, start, goal).cost)
    costmap.grid[35:, 30] = LETHAL_OBSTACLE  # the gap closed too
    assert not planner.plan(costmap, start, goal).ok
    costmap.grid[:, 30] = 0
    costmap.grid[5, 5] = 1  # one dearer cell: no longer uniform, so the exact search
    assert planner.plan(costmap, start, goal).search == "exact"


def test_a_costmap_with_costs_is_not_jump_point_searched() -> None:
    costmap = Costmap2D(40, 40, 0.05)
    costmap.grid[10, 10] = 1  # one cell dearer than the others
    result = GlobalPlanner().plan(costmap, (0.1, 0.1), (1.9, 1.9))
    assert result.ok and result.search == "exact"
