"""Mood-adaptive social layer and the Lu & Smart proxemic layer: radii, clearing, both costmaps."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from cogarch.errors import ConfigError
from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.knowledge_graph.transforms import Transform
from cogarch.tier4_skills.navigation.config import default_config
from cogarch.tier4_skills.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    Bounds,
    Costmap2D,
    LayeredCostmap,
)
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap
from cogarch.tier4_skills.navigation.people import Person, people_from_graph
from cogarch.tier4_skills.navigation.proxemic_layer import ProxemicLayer
from cogarch.tier4_skills.navigation.social_layer import SocialLayer

RES = 0.05


def costmap_with(layer, size: int = 200, rolling: bool = False) -> LayeredCostmap:
    costmap = LayeredCostmap(Costmap2D(size, size, RES, -size * RES / 2, -size * RES / 2),
                             rolling_window=rolling)
    costmap.add_layer(layer)
    return costmap


def distances(costmap: LayeredCostmap, x: float, y: float) -> np.ndarray:
    xs, ys = costmap.master.cell_centres(costmap.master.full_window())
    return np.hypot(xs[None, :] - x, ys[:, None] - y)


def documented_cost(d: np.ndarray, r: float) -> np.ndarray:
    """docs/social_layer.md: 252 exp(-d^2 / (2 sigma^2)), sigma = r / sqrt(2 ln(252 / 50)),
    written out to r + 0.25 m, the body (0.25 m) LETHAL and the robot's inscribed radius round
    it INSCRIBED."""
    sigma = r / math.sqrt(2.0 * math.log(252.0 / 50.0))
    cost = 252.0 * np.exp(-d ** 2 / (2.0 * sigma ** 2))
    return np.where(d > r + 0.25 + 1e-6, 0.0, cost)


@pytest.mark.parametrize("mood, personal", [("positive", 0.6), ("neutral", 0.9),
                                            ("negative", 1.6)])
@pytest.mark.parametrize("x, y", [(0.0, 0.0), (0.31, -0.17)])
def test_written_cost_is_the_documented_gaussian_and_the_radius_is_where_it_is_50(
        mood, personal, x, y) -> None:
    layer = SocialLayer()
    costmap = costmap_with(layer)
    layer.set_people([Person("p", x, y, mood=mood)])
    costmap.update(0, 0)
    grid = costmap.master.grid.astype(int)
    assert layer.radius(mood) == personal
    # Distances from the centre of the person's cell: kernels are stamped centred on it.
    cx = (math.floor(x / RES) + 0.5) * RES
    cy = (math.floor(y / RES) + 0.5) * RES
    d = distances(costmap, cx, cy)
    soft = d > 0.25 + costmap.inscribed_radius + 1e-9  # outside the body and its footprint
    expected = documented_cost(d, personal)
    assert np.abs(grid[soft] - expected[soft]).max() <= 1, mood
    # The radius: every cell nearer than r (less one cell) costs more than 50, none farther
    # (plus one cell) does.
    assert (grid[d <= personal - RES] > 50).all()
    assert not (grid[d > personal + RES] > 50).any()
    # No walls: nothing >= INSCRIBED outside the body's footprint.
    assert grid[soft].max() < INSCRIBED_INFLATED_OBSTACLE
    assert (grid[d <= 0.25 - RES] == LETHAL_OBSTACLE).all()
    # The zone is written out to r + 0.25 m and no farther.
    edge = layer.edge(mood)
    assert edge == pytest.approx(personal + 0.25)
    assert (grid[d <= edge - RES] > 0).all() and not grid[d > edge + RES].any()


def test_the_covariance_follows_the_mood() -> None:
    layer = SocialLayer()
    assert layer.sigma("positive") < layer.sigma("neutral") < layer.sigma("negative")
    assert layer.sigma("negative") / layer.sigma("positive") == pytest.approx(1.6 / 0.6)
    d = np.linspace(0.3, 1.8, 100)
    cost = layer.cost_at_distance(d, "negative").astype(int)
    assert (np.diff(cost) <= 0).all()


def test_a_walking_persons_zone_stretches_ahead_on_top_of_the_mood() -> None:
    layer = SocialLayer()
    costmap = costmap_with(layer, size=300)
    layer.set_people([Person("w", 0.0, 0.0, vx=0.5, mood="neutral")])
    costmap.update(0, 0)
    m = costmap.master
    still_edge = layer.edge("neutral")
    ahead = still_edge * math.sqrt(1 + 5 * 0.5)
    assert m.cost_at(ahead - 0.1, 0.0) >= layer.cutoff("neutral") - 1
    assert m.cost_at(ahead + 0.1, 0.0) == 0
    assert m.cost_at(-still_edge - 0.1, 0.0) == 0  # behind: the mood's Gaussian
    assert m.cost_at(0.0, still_edge + 0.1) == 0  # beside: the mood's Gaussian
    # Written cost matches cost_at (the kernel is binned by 0.05 m/s and 5 degrees).
    assert abs(int(m.cost_at(1.5 + RES / 2, RES / 2))
               - int(layer.cost_at(1.5, 0.0, "neutral", 0.5, 0.0))) <= 1


def test_the_mood_table_amplitude_and_cutoff_are_parameters() -> None:
    layer = SocialLayer(personal_zone_radius={"positive": 0.5, "neutral": 1.0, "negative": 2.0},
                        amplitude=200, radius_cost=40, edge_margin=0.5)
    assert layer.radius("neutral") == 1.0
    assert layer.cost_at_distance(1.0, "neutral") == 40
    assert layer.cost_at_distance(1.45, "neutral") > 0 and layer.cost_at_distance(1.55, "neutral") == 0
    with pytest.raises(ConfigError, match="negative"):
        SocialLayer(personal_zone_radius={"positive": 0.6, "neutral": 0.9})
    with pytest.raises(ConfigError, match="unknown mood 'angry'"):
        SocialLayer(personal_zone_radius={"positive": 0.6, "neutral": 0.9, "negative": 1.6,
                                          "angry": 2.0})
    with pytest.raises(ConfigError, match="edge_margin"):
        SocialLayer(edge_margin=-0.1)
    with pytest.raises(ConfigError, match="amplitude"):
        SocialLayer(amplitude=253)


def test_an_unknown_mood_counts_as_neutral() -> None:
    layer = SocialLayer()
    assert layer.radius("bored") == layer.radius("neutral")


def test_zones_of_people_who_left_are_cleared_and_others_redrawn() -> None:
    layer = SocialLayer()
    costmap = costmap_with(layer)
    layer.set_people([Person("a", -2.0, 0.0, mood="negative"), Person("b", 2.0, 0.0)])
    costmap.update(0, 0)
    assert costmap.master.cost_at(-2.0, 0.0) == LETHAL_OBSTACLE
    layer.set_people([Person("b", 2.5, 0.0)])
    costmap.update(0, 0)
    grid = costmap.master
    assert grid.cost_at(-2.0, 0.0) == 0
    assert grid.cost_at(-2.0, 1.0) == 0
    assert grid.cost_at(2.5, 0.0) == LETHAL_OBSTACLE
    # 0.9 m from b's old place (inside its 1.15 m zone), 1.4 m from the new one.
    assert grid.cost_at(1.1, 0.0) == 0
    layer.set_people([])
    costmap.update(0, 0)
    assert int(costmap.master.grid.max()) == 0


def test_unknown_cells_stay_unknown() -> None:
    layer = SocialLayer()
    costmap = LayeredCostmap(Costmap2D(100, 100, RES, -2.5, -2.5, default_value=NO_INFORMATION))
    costmap.add_layer(layer)
    layer.set_people([Person("p", 0.0, 0.0)])
    costmap.update(0, 0)
    assert int(costmap.master.grid.max()) == NO_INFORMATION
    assert costmap.master.cost_at(0.0, 0.0) == NO_INFORMATION


def test_the_social_layer_works_in_the_local_and_the_global_costmap() -> None:
    m = OccupancyMap(np.zeros((400, 400), dtype=np.int8), RES, origin=(-10.0, -10.0, 0.0))
    config = default_config()
    for name in ("global_costmap", "local_costmap"):
        costmap = config.make_costmap(name, m)
        social = costmap.layer("social_layer")
        social.set_people([Person("p", 1.0, 1.0, mood="negative")])
        costmap.update(0.0, 0.0)
        assert 50 < costmap.master.cost_at(1.0, 1.0 + 1.55) < INSCRIBED_INFLATED_OBSTACLE, name
        assert costmap.master.cost_at(1.0, 1.0 + 2.0) == 0, name
        social.set_people([])
        costmap.update(0.0, 0.0)
        assert costmap.master.cost_at(1.0, 1.0) == 0, name


def test_people_come_from_the_graph_with_pose_velocity_and_mood() -> None:
    graph = KnowledgeGraph()
    graph.add_node("person_1", "person", mood="negative", velocity=[0.5, 0.0])
    graph.set_transform("map", "person_1", Transform.from_2d(1.0, 2.0, 0.3))
    graph.add_node("person_2", "person")  # not localised yet: no zone
    graph.add_node("person_3", "person", mood=None)
    graph.set_transform("map", "person_3", Transform.from_2d(-1.0, 0.0, 0.0))
    people = people_from_graph(graph)
    assert [p.id for p in people] == ["person_1", "person_3"]
    assert people[0].x == pytest.approx(1.0) and people[0].y == pytest.approx(2.0)
    assert (people[0].vx, people[0].mood) == (0.5, "negative")
    assert people[1].mood == "neutral"  # no face seen: neutral, as in the paper


def test_lu_smart_defaults_give_a_still_person_a_1_01_m_radius() -> None:
    layer = ProxemicLayer()
    assert (layer.amplitude, layer.covariance, layer.cutoff, layer.factor) == (77, 0.25, 10, 5)
    still = Person("p", 0.0, 0.0)
    assert layer.radius(still) == pytest.approx(1.01, abs=0.005)
    costmap = costmap_with(layer)
    layer.set_people([still])
    costmap.update(0, 0)
    grid = costmap.master.grid
    d = distances(costmap, 0.0, 0.0)
    # The peak cell's centre is half a cell off the person in x and y; costs are truncated.
    assert grid.max() == int(77 * math.exp(-2 * 0.025 ** 2 / 0.5))
    assert (grid[d <= 1.01 - RES] >= 10).all() and not grid[d > 1.01 + RES].any()
    # The Gaussian itself, at 0.5 m.
    assert costmap.master.cost_at(0.5 + RES / 2, RES / 2) == pytest.approx(
        77 * math.exp(-(0.525 ** 2 + 0.025 ** 2) / 0.5), abs=1)


def test_lu_smart_zone_stretches_ahead_of_a_walking_person() -> None:
    layer = ProxemicLayer()
    walker = Person("p", 0.0, 0.0, vx=0.0, vy=1.0)
    assert layer.radius(walker) == pytest.approx(2.47, abs=0.01)
    costmap = costmap_with(layer)
    layer.set_people([walker])
    costmap.update(0, 0)
    m = costmap.master
    assert m.cost_at(0.0, 2.3) >= 10  # ahead, along +y
    assert m.cost_at(0.0, -1.2) == 0  # behind: isotropic 1.01 m
    assert m.cost_at(1.2, 0.0) == 0  # to the side: the lateral variance is unchanged


def test_the_zone_follows_the_trackers_mood_belief_when_there_is_one() -> None:
    """A person the tracker reads "positive 0.55, negative 0.40" gets the negative 1.6 m zone
    (zone_radius_of_belief: a wrong small zone intrudes); a sure belief its own mood's; no
    belief, the mood's table entry. The covariance follows the radius as it follows a mood."""
    layer = SocialLayer()
    costmap = costmap_with(layer)
    unsure = (("negative", 0.40), ("neutral", 0.05), ("positive", 0.55))
    sure = (("negative", 0.02), ("neutral", 0.03), ("positive", 0.95))
    assert layer.zone_radius(Person("a", 0.0, 0.0, mood="positive", mood_probabilities=unsure)) \
        == 1.6
    assert layer.zone_radius(Person("b", 0.0, 0.0, mood="positive", mood_probabilities=sure)) \
        == 0.6
    assert layer.zone_radius(Person("c", 0.0, 0.0, mood="positive")) == 0.6
    # Written: the unsure positive person's Gaussian is the negative one's.
    layer.set_people([Person("a", 0.0, 0.0, mood="positive", mood_probabilities=unsure)])
    costmap.update(0, 0)
    unsure_grid = costmap.master.grid.copy()
    layer.set_people([Person("a", 0.0, 0.0, mood="negative")])
    costmap.update(0, 0)
    assert np.array_equal(unsure_grid, costmap.master.grid)
    layer.set_people([Person("a", 0.0, 0.0, mood="positive", mood_probabilities=sure)])
    costmap.update(0, 0)
    d = distances(costmap, 0.5 * RES, 0.5 * RES)
    assert not (costmap.master.grid[d > 0.6 + 0.25 + RES] > 0).any()  # back to the 0.6 m zone


def test_the_belief_comes_from_the_graph_and_reaches_the_navigation_skill() -> None:
    from cogarch.tier4_skills.navigation.skill import NavigationSkill

    graph = KnowledgeGraph()
    graph.add_node("person_1", "person", mood="positive",
                   mood_probabilities={"positive": 0.55, "negative": 0.40, "neutral": 0.05})
    graph.set_transform("map", "person_1", Transform.from_2d(1.0, 2.0, 0.0))
    graph.add_node("person_2", "person", mood="neutral", mood_probabilities={"bored": 1.0})
    graph.set_transform("map", "person_2", Transform.from_2d(3.0, 2.0, 0.0))
    people = people_from_graph(graph)
    assert people[0].mood_probabilities == (("negative", 0.4), ("neutral", 0.05),
                                            ("positive", 0.55))
    assert people[1].mood_probabilities is None  # not a belief over the paper's moods
    nav = NavigationSkill()
    assert nav.zone_radius(people[0]) == 1.6 and nav.zone_radius(people[1]) == 0.9
    row = nav._social_layer().zone_row(people[0])
    assert row[5] == pytest.approx(nav._social_layer().sigma("negative") ** 2)


def test_belief_level_is_a_parameter() -> None:
    unsure = (("negative", 0.40), ("neutral", 0.05), ("positive", 0.55))
    assert SocialLayer(belief_level=0.5).zone_radius(
        Person("a", 0.0, 0.0, mood="positive", mood_probabilities=unsure)) == 0.6
    with pytest.raises(ConfigError, match="belief_level"):
        SocialLayer(belief_level=0.0)


def _stamped_person_by_person(layer: SocialLayer, master: Costmap2D, window) -> tuple:
    """What the layer must write: each person's kernel maxed into the window with
    np.maximum, and the keep-out record taken by comparing the window before and after
    (the layer's first implementation; its compiled pass must give the same bytes)."""
    grid, res = master.grid.copy(), master.resolution
    before = grid[window.slices].copy()
    for person, key in zip(layer.people, layer._keys(layer.people, res)):
        kernel, centre_row, centre_col = layer._kernel(key)
        col = math.floor((person.x - master.origin_x) / res) - centre_col
        row = math.floor((person.y - master.origin_y) / res) - centre_row
        r0, r1 = max(window.row0, row), min(window.row1, row + kernel.shape[0])
        c0, c1 = max(window.col0, col), min(window.col1, col + kernel.shape[1])
        if r0 < r1 and c0 < c1:
            target = grid[r0:r1, c0:c1]
            np.maximum(target, kernel[r0 - row:r1 - row, c0 - col:c1 - col], out=target)
    raised = (grid[window.slices] >= INSCRIBED_INFLATED_OBSTACLE) \
        & (before < INSCRIBED_INFLATED_OBSTACLE)
    return grid, raised, before[raised]


@pytest.mark.parametrize("seed", range(4))
def test_the_compiled_pass_writes_what_stamping_each_person_writes(seed) -> None:
    """Same grid and keep-out record, byte for byte, for moods and mood beliefs, still and
    walking people (any speed and heading), people on the map's edge and off it, windows of
    part of the map, costs already there (lethal, unknown), other resolutions and robots,
    and people changing from one update to the next."""
    from cogarch.tier4_skills.navigation.costmap import CellWindow

    rng = np.random.default_rng(seed)
    beliefs = [None, (("negative", 0.40), ("neutral", 0.05), ("positive", 0.55)),
               (("negative", 0.02), ("neutral", 0.03), ("positive", 0.95))]
    moods = ["positive", "neutral", "negative", "bored"]
    compared = 0
    for _ in range(12):
        size, res = int(rng.choice([60, 200])), float(rng.choice([0.025, 0.05, 0.1]))
        layer = SocialLayer(factor=float(rng.choice([0.0, 5.0, 5.0])))
        costmap = LayeredCostmap(Costmap2D(size, size, res, -size * res / 2 + rng.uniform(-1, 1),
                                           -size * res / 2 + rng.uniform(-1, 1)),
                                 robot_radius=float(rng.choice([0.0, 0.22, 0.27])))
        costmap.add_layer(layer)
        master = costmap.master
        for _ in range(3):
            reach = size * res / 2 + 2.0  # some people are off the map
            people = []
            for i in range(int(rng.integers(0, 25))):
                speed = float(rng.choice([0.0, 0.05, rng.uniform(0.1, 2.0)]))
                heading = rng.uniform(-math.pi, math.pi)
                people.append(Person(f"p{i}", float(rng.uniform(-reach, reach)),
                                     float(rng.uniform(-reach, reach)),
                                     vx=speed * math.cos(heading), vy=speed * math.sin(heading),
                                     mood=moods[rng.integers(len(moods))],
                                     mood_probabilities=beliefs[rng.integers(len(beliefs))]))
            if rng.random() < 0.5:
                r0, c0 = (int(v) for v in rng.integers(0, size, 2))
                window = CellWindow(r0, int(rng.integers(r0 + 1, size + 1)), c0,
                                    int(rng.integers(c0 + 1, size + 1)))
            else:
                window = master.full_window()
            master.grid[...] = rng.choice(np.array([0, 0, 0, 40, 120, 253, 254, 255],
                                                   dtype=np.uint8), size=(size, size))
            layer.set_people(people)
            layer.update_bounds(0.0, 0.0, 0.0, Bounds())
            expected_grid, expected_raised, expected_below = \
                _stamped_person_by_person(layer, master, window)
            layer.update_costs(master, window)
            record = layer.keep_out
            assert np.array_equal(master.grid, expected_grid)
            assert np.array_equal(record.mask[window.slices], expected_raised)
            assert np.array_equal(record.below[window.slices][expected_raised], expected_below)
            compared += 1
    assert compared == 36


@pytest.mark.parametrize("layer_type", [SocialLayer, ProxemicLayer])
@pytest.mark.parametrize("person, wrong", [
    (Person("p", math.inf, 0.0), "position (inf, 0.0) is not finite"),
    (Person("p", 0.0, math.nan), "position (0.0, nan) is not finite"),
    (Person("p", 0.0, 0.0, vx=math.inf), "velocity (inf, 0.0) is not finite"),
    (Person("p", 0.0, 0.0, vx=1e9), "speed 1e+09 m/s is over 12.5 m/s"),
])
def test_a_layer_refuses_a_person_it_cannot_draw_by_name(layer_type, person, wrong) -> None:
    # These used to end in OverflowError (infinite position), MemoryError (a 77 TiB kernel
    # for 1e9 m/s) or, for NaN, a zone silently missing.
    layer = layer_type()
    costmap_with(layer)
    with pytest.raises(ValueError, match=rf"person 'p': {re.escape(wrong)}"):
        layer.set_people([Person("ok", 1.0, 1.0), person])


def test_the_graph_passes_no_person_a_layer_cannot_draw_and_says_so_once(caplog) -> None:
    graph = KnowledgeGraph()
    graph.add_node("lost", "person")
    graph.set_transform("map", "lost", Transform.from_2d(math.inf, 0.0, 0.0))
    graph.add_node("glitch", "person", velocity=[1e6, 0.0])
    graph.set_transform("map", "glitch", Transform.from_2d(1.0, 0.0, 0.0))
    graph.add_node("walker", "person", velocity=[1.2, 0.0])
    graph.set_transform("map", "walker", Transform.from_2d(2.0, 0.0, 0.0))
    with caplog.at_level("WARNING", logger="cogarch.tier4_skills.navigation.people"):
        people = people_from_graph(graph)
        people_from_graph(graph)  # the next tick: no second warning
    assert [(p.id, p.vx) for p in people] == [("glitch", 0.0), ("walker", 1.2)]
    warnings = [r.getMessage() for r in caplog.records]
    assert len(warnings) == 2, warnings
    assert "'lost'" in warnings[0] and "skipped" in warnings[0]
    assert "'glitch'" in warnings[1] and "taken as still" in warnings[1]
    layer = SocialLayer()
    costmap = costmap_with(layer)
    layer.set_people(people)
    costmap.update(0.0, 0.0)
    assert costmap.master.cost_at(1.0, 0.0) > 0
