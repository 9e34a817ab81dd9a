"""Layered costmap: combine rules, bounds, rolling window, static / obstacle / inflation layers, config."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cogarch.errors import ConfigError, WiringError
from cogarch.robot import LaserScan
from cogarch.tier4_skills.navigation.config import NavigationConfig, load_config
from cogarch.tier4_skills.navigation.costmap import (
    FREE_SPACE,
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    Bounds,
    CombineRule,
    Costmap2D,
    Layer,
    LayeredCostmap,
    combine,
    inscribed_radius,
)
from cogarch.tier4_skills.navigation.inflation_layer import InflationLayer, inflation_cost
from cogarch.tier4_skills.navigation.layer_registry import COSTMAP_LAYERS, resolve_layer
from cogarch.tier4_skills.navigation.obstacle_layer import ObstacleLayer
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap, load_map
from cogarch.tier4_skills.navigation.static_layer import StaticLayer



def test_cost_constants_are_nav2s() -> None:
    assert (FREE_SPACE, INSCRIBED_INFLATED_OBSTACLE, LETHAL_OBSTACLE, NO_INFORMATION) == \
        (0, 253, 254, 255)


@pytest.mark.parametrize("rule, expected", [
    (CombineRule.MAX, [50, 200, 254, 10, 30]),
    (CombineRule.OVERWRITE, [10, 200, 100, 10, 30]),
    (CombineRule.TRUE_OVERWRITE, [10, 200, 100, 10, 255]),
    (CombineRule.ADD, [60, 252, 254, 10, 30]),
])
def test_combine_rules(rule: CombineRule, expected: list[int]) -> None:
    master = np.array([50, 100, 254, 255, 30], dtype=np.uint8)
    layer = np.array([10, 200, 100, 10, 255], dtype=np.uint8)
    combine(master, layer, rule)
    assert master.tolist() == expected


def test_add_clamps_below_the_obstacle_values() -> None:
    master = np.array([200, 0], dtype=np.uint8)
    combine(master, np.array([200, 253], dtype=np.uint8), CombineRule.ADD)
    assert master.tolist() == [252, 253]


def test_combine_rule_parse_rejects_unknown_names() -> None:
    with pytest.raises(ConfigError, match="max, overwrite"):
        CombineRule.parse("maximum")


class Square(Layer):
    """Writes a constant value over a fixed square (a custom layer for the tests)."""

    def __init__(self, name: str, *, value: int = 100, box: tuple[float, ...] = (1, 1, 2, 2),
                 **kwargs: object) -> None:
        super().__init__(name, **kwargs)  # type: ignore[arg-type]
        self.value = value
        self.box = box
        self.calls = 0

    def update_bounds(self, robot_x, robot_y, robot_yaw, bounds: Bounds) -> None:
        bounds.include(*self.box)

    def update_costs(self, master, window) -> None:
        self.calls += 1
        sub = master.window(Bounds(*self.box))
        values = np.full((sub.row1 - sub.row0, sub.col1 - sub.col0), self.value, np.uint8)
        combine(master.grid[sub.slices], values, self.combine_rule)


def test_layers_write_in_order_with_their_rule_inside_the_bounds() -> None:
    costmap = LayeredCostmap(Costmap2D(60, 60, 0.05))
    costmap.add_layer(Square("a", value=100))
    costmap.add_layer(Square("b", value=50, combination_method="max"))
    costmap.update(0, 0)
    assert costmap.master.cost_at(1.5, 1.5) == 100
    costmap.add_layer(Square("c", value=20, combination_method="overwrite"))
    costmap.update(0, 0)
    assert costmap.master.cost_at(1.5, 1.5) == 20
    assert costmap.master.cost_at(0.5, 0.5) == FREE_SPACE
    with pytest.raises(ConfigError, match="duplicate layer"):
        costmap.add_layer(Square("a"))


def test_a_custom_layer_plugs_in_by_name_through_the_registry() -> None:
    COSTMAP_LAYERS.register("SquareLayer", Square, replace=True)
    assert resolve_layer("my_pkg::SquareLayer") is Square
    config = NavigationConfig.from_dict({"local_costmap": {
        "plugins": ["square"], "square": {"plugin": "SquareLayer", "value": 77,
                                          "box": [0.0, 0.0, 0.5, 0.5]}}})
    costmap = config.make_costmap("local_costmap", None)
    costmap.update(0.0, 0.0)
    assert costmap.master.cost_at(0.25, 0.25) == 77
    with pytest.raises(WiringError, match="unknown costmap layer 'NoSuchLayer'"):
        resolve_layer("NoSuchLayer")


def test_rolling_window_follows_the_robot_and_keeps_the_overlap() -> None:
    costmap = LayeredCostmap(Costmap2D(40, 40, 0.05, default_value=NO_INFORMATION),
                             rolling_window=True)
    obstacle = costmap.add_layer(ObstacleLayer())
    scan = LaserScan(np.array([0.5]), 0.0, 0.0, 0.0, 5.0, 0.0)
    obstacle.add_scan(scan, 0.0, 0.0, 0.0)
    costmap.update(0.0, 0.0)
    assert (costmap.master.origin_x, costmap.master.origin_y) == (-1.0, -1.0)
    assert costmap.master.cost_at(0.52, 0.0) == LETHAL_OBSTACLE
    costmap.update(0.3, 0.1)
    assert costmap.master.origin_x == pytest.approx(-0.7)
    assert costmap.master.origin_y == pytest.approx(-0.9)
    assert costmap.master.cost_at(0.52, 0.0) == LETHAL_OBSTACLE  # the mark moved with the map


def test_static_layer_interprets_the_map_like_nav2() -> None:
    data = np.array([[0, 100, -1, 50]], dtype=np.int8)
    m = OccupancyMap(data, 1.0)
    layer = StaticLayer(occupancy_map=m)
    assert layer.interpret(data).tolist() == [[0, 254, 255, 0]]
    untracked = StaticLayer(occupancy_map=m, track_unknown_space=False, trinary_costmap=False)
    assert untracked.interpret(data).tolist() == [[0, 254, 0, 127]]
    with pytest.raises(ConfigError, match="yaw"):
        StaticLayer(occupancy_map=OccupancyMap(data, 1.0, origin=(0, 0, 0.5)))


@pytest.mark.parametrize("where, name", [("project", "maps/house.yaml"),
                                         ("shared", "maps/small_house.yaml")])
def test_static_layer_on_a_real_map_marks_walls_lethal(corpus, where, name) -> None:
    m = load_map(corpus(where) / name)
    costmap = LayeredCostmap(Costmap2D(m.width, m.height, m.resolution, *m.origin[:2],
                                       default_value=NO_INFORMATION))
    costmap.add_layer(StaticLayer(occupancy_map=m))
    costmap.update(0, 0)
    grid = costmap.master.grid
    assert np.array_equal(grid == LETHAL_OBSTACLE, m.data == 100)
    assert np.array_equal(grid == NO_INFORMATION, m.data == -1)


def test_obstacle_layer_marks_returns_and_clears_along_beams() -> None:
    costmap = LayeredCostmap(Costmap2D(100, 100, 0.05, -2.5, -2.5, default_value=NO_INFORMATION))
    obstacle = costmap.add_layer(ObstacleLayer(obstacle_max_range=2.0, raytrace_max_range=2.0))
    ranges = np.array([1.0, np.inf, 3.0])
    scan = LaserScan(ranges, -math.pi / 2, math.pi / 2, 0.05, 4.0, 0.0)
    obstacle.add_scan(scan, 0.0, 0.0, 0.0)
    costmap.update(0.0, 0.0)
    grid = costmap.master
    assert grid.cost_at(0.0, -1.0) == LETHAL_OBSTACLE  # beam at -90 deg, 1 m
    assert grid.cost_at(0.0, -0.5) == FREE_SPACE  # cleared on the way
    assert grid.cost_at(1.5, 0.0) == FREE_SPACE  # no return: cleared to raytrace_max_range
    # A 3 m return, beyond obstacle_max_range: cleared up to raytrace_max_range, not marked.
    assert grid.cost_at(0.0, 1.5) == FREE_SPACE
    assert grid.cost_at(0.0, 2.99) == NO_INFORMATION
    assert grid.cost_at(-1.0, 0.0) == NO_INFORMATION  # never seen
    # The obstacle moves away: the next scan through its cell clears it.
    obstacle.add_scan(LaserScan(np.array([2.0]), -math.pi / 2, 0.0, 0.05, 4.0, 1.0), 0, 0, 0)
    costmap.update(0.0, 0.0)
    assert grid.cost_at(0.0, -1.0) == FREE_SPACE


def test_inflation_values_equal_nav2s_formula() -> None:
    res, r_in, k, radius = 0.05, 0.22, 3.0, 0.55
    costmap = LayeredCostmap(Costmap2D(81, 81, res), robot_radius=r_in)
    costmap.add_layer(Square("wall", value=LETHAL_OBSTACLE, box=(2.0, 2.0, 2.0, 2.0)))
    inflation = costmap.add_layer(InflationLayer(inflation_radius=radius, cost_scaling_factor=k))
    assert inflation.inscribed_radius == r_in
    costmap.update(0, 0)
    grid = costmap.master.grid
    rows, cols = np.indices(grid.shape)
    distance = np.hypot(rows - 40, cols - 40) * res
    expected = np.zeros(grid.shape, dtype=np.int64)
    for (r, c), d in np.ndenumerate(distance):
        if d == 0:
            expected[r, c] = 254
        elif d <= r_in:
            expected[r, c] = 253
        elif d <= radius:
            expected[r, c] = int(252 * math.exp(-k * (d - r_in)))
    assert np.array_equal(grid, expected)
    assert inflation_cost(0.3, r_in, k, radius) == int(252 * math.exp(-k * 0.08))


def test_inscribed_radius_comes_from_the_footprint() -> None:
    square = [(0.3, 0.2), (0.3, -0.2), (-0.3, -0.2), (-0.3, 0.2)]
    assert inscribed_radius(square) == pytest.approx(0.2)
    costmap = LayeredCostmap(Costmap2D(10, 10, 0.05), footprint=square)
    assert costmap.inscribed_radius == pytest.approx(0.2)


@pytest.mark.parametrize("where, name, shape", [("project", "maps/warehouse.yaml", (300, 600)),
                                                ("shared", "maps/tb3_sandbox.yaml", (384, 384))])
def test_global_and_local_costmaps_from_the_default_config(corpus, where, name, shape) -> None:
    m = load_map(corpus(where) / name)
    config = load_config()
    global_costmap = config.make_costmap("global_costmap", m)
    local = config.make_costmap("local_costmap", m)
    assert global_costmap.master.grid.shape == shape
    assert not global_costmap.rolling_window
    assert local.rolling_window and local.master.grid.shape == (200, 200)
    assert [layer.name for layer in local.layers] == [
        "static_layer", "obstacle_layer", "inflation_layer", "social_layer", "proxemic_layer"]
    inflation = global_costmap.layer("inflation_layer")
    assert (inflation.inflation_radius, inflation.cost_scaling_factor) == (0.55, 3.0)


def test_config_errors_name_the_file_line_and_key(tmp_path: Path) -> None:
    path = tmp_path / "nav.yaml"
    path.write_text("local_costmap:\n  width: 6\n  inflation_layer:\n"
                    "    plugin: InflationLayer\n    inflation_radus: 0.5\n")
    with pytest.raises(ConfigError, match="did you mean 'inflation_radius'") as info:
        load_config(path)
    assert info.value.file == str(path) and info.value.line == 5
    assert info.value.key == "local_costmap.inflation_layer.inflation_radus"
    path.write_text("planner_server:\n  neutral_cost: fast\n")
    with pytest.raises(ConfigError, match="expected a number") as info:
        load_config(path)
    assert info.value.line == 2
    path.write_text("social_mode: moody\n")
    with pytest.raises(ConfigError, match="did you mean 'mood'"):
        load_config(path)
    path.write_text("local_costmap:\n  inflation_layer: {plugin: InflationLayer, "
                    "cost_scaling_factor: -1}\n")
    with pytest.raises(ConfigError, match="cost_scaling_factor"):
        load_config(path).make_costmap("local_costmap", None)


def test_overrides_merge_onto_the_defaults() -> None:
    config = NavigationConfig.from_dict({"controller_server": {"FollowPath": {"max_vel_x": 0.5}}})
    assert config.max_vel_x == 0.5
    assert config.make_local_planner().max_vel_x == 0.5
    assert config.section("controller_server")["FollowPath"]["sim_time"] == 1.5


def test_robot_geometry_is_validated() -> None:
    with pytest.raises(ConfigError, match="footprint"):
        NavigationConfig.from_dict({"footprint": [[0.3, 0.2], [0.3]]})
    with pytest.raises(ConfigError, match="robot_radius"):
        NavigationConfig.from_dict({"robot_radius": 0})
    square = [[0.3, 0.2], [0.3, -0.2], [-0.3, -0.2], [-0.3, 0.2]]
    costmap = NavigationConfig.from_dict({"footprint": square}).make_costmap("local_costmap", None)
    assert costmap.inscribed_radius == pytest.approx(0.2)


@pytest.mark.parametrize("where, name", [("project", "maps/house.yaml"),
                                         ("shared", "maps/small_house.yaml")])
def test_cogarch_costmap_draws_a_map_with_people_and_a_plan(corpus, where, name, tmp_path: Path,
                                                            capsys) -> None:
    from cogarch.cli import main

    out = tmp_path / "costmap.png"
    code = main(["costmap", str(corpus(where) / name), "--person", "0", "0", "negative",
                 "--plan", "-2", "-1", "3", "2", "--out", str(out)])
    printed = capsys.readouterr().out
    assert code == 0 and out.stat().st_size > 0
    assert "closest approach" in printed
    closest = float(printed.split("closest approach ")[1].split(" m")[0])
    assert closest >= 1.6
    assert main(["costmap", str(corpus(where) / name), "--person", "0", "0", "grumpy",
                 "--out", str(out)]) == 2
    assert "unknown mood 'grumpy'" in capsys.readouterr().err
    assert main(["costmap", str(corpus(where) / name), "--person", "inf", "0", "negative",
                 "--out", str(out)]) == 2
    assert "X and Y must be finite numbers, got 'inf' '0'" in capsys.readouterr().err
