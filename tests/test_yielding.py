"""Yielding to walkers: the robot stands, for a bounded time, when a walker's zone is about to
cross its path (cogarch/tier4_skills/navigation/yielding.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.components import Component
from cogarch.errors import ConfigError
from cogarch.knowledge_graph.transforms import Transform
from cogarch.sim.adapter import make_sim_runtime
from cogarch.sim.scenario import parse_scenario
from cogarch.sim.world import World
from cogarch.tier4_skills.navigation.skill import NavigationSkill, NavigationStatus
from cogarch.tier4_skills.navigation.yielding import Walker, WalkerYield

PATH = np.stack([np.linspace(0.0, 6.0, 61), np.zeros(61)], axis=1)  # along +x from (0, 0)
POSE = (0.0, 0.0, 0.0)


def test_a_walker_about_to_cross_the_path_makes_the_robot_stand() -> None:
    decider = WalkerYield()
    # A negative walker 2.5 m to the left of the path, coming across it at 0.5 m/s.
    crossing = Walker("w", 2.0, 2.5, 0.0, -0.5, 1.6)
    conflict = decider.decide(POSE, PATH, 0.3, [crossing], 0.1)
    assert conflict is not None and conflict.person == "w"
    assert 0.0 < conflict.time_to_conflict < decider.horizon
    assert conflict.intrusion > 0 and not decider.in_lane(0.0, 0.0, crossing)
    assert decider.yielding_to == "w"


def test_a_walker_going_away_or_too_slow_or_coming_at_the_robot_is_not_waited_for() -> None:
    decider = WalkerYield()
    away = Walker("away", 2.0, -2.0, 0.0, -0.5, 1.6)      # walking off, behind the path
    slow = Walker("slow", 2.0, 1.0, 0.0, -0.1, 1.6)       # tracker noise, not a walker
    assert decider.decide(POSE, PATH, 0.3, [away, slow], 0.1) is None
    # Head-on along the path: standing is no better than going on (the planners go round).
    oncoming = Walker("oncoming", 3.0, 0.0, -0.5, 0.0, 0.6)
    assert decider.decide(POSE, PATH, 0.3, [oncoming], 0.1) is None


def test_the_wait_for_one_person_is_capped_and_the_reason_says_so() -> None:
    decider = WalkerYield(max_wait=2.0)
    stopped_on_path = Walker("w", 2.0, 0.9, 0.0, -0.3, 0.9)  # keeps coming, never passes
    stood = 0
    for _ in range(60):  # 6 s of cycles at 10 Hz, the walker's prediction unchanged
        if decider.decide(POSE, PATH, 0.3, [stopped_on_path], 0.1) is not None:
            stood += 1
    assert stood == 20  # 2 s, then on
    record = decider.records["w"]
    assert record.capped and record.seconds == pytest.approx(2.0)
    assert decider.notes() == [record.describe(2.0)]
    assert "yielded to w for 2.0 s" in decider.notes()[0]
    assert "then went on at the 2 s cap" in decider.notes()[0]
    decider.reset()
    assert decider.records == {} and decider.yielding_to is None


def test_max_wait_zero_never_yields() -> None:
    decider = WalkerYield(max_wait=0.0)
    assert decider.decide(POSE, PATH, 0.3, [Walker("w", 2.0, 2.5, 0.0, -0.5, 1.6)], 0.1) is None


def test_bad_yield_parameters_name_the_key() -> None:
    with pytest.raises(ConfigError, match="behavior_server.walker_yield.max_wait"):
        NavigationSkill(config={"behavior_server": {"walker_yield": {"max_wait": -1}}})
    with pytest.raises(ConfigError, match="behavior_server.walker_yield.horizn.*horizon"):
        NavigationSkill(config={"behavior_server": {"walker_yield": {"horizn": 5}}})
    with pytest.raises(ConfigError, match="expected a number"):
        NavigationSkill(config={"behavior_server": {"walker_yield": {"margin": "wide"}}})


ROOM = """
name: crossing
map:
  resolution: 0.05
  rooms: [[0.0, 0.0, 10.0, 7.0]]
robot:
  start: [1.0, 2.0, 0.0]
  max_linear_speed: 0.3
people:
  - id: walker
    position: [5.0, 6.2, -1.5708]
    mood: negative
    waypoints: [[5.0, 0.6], [5.0, 6.2]]
    speed: 0.5
"""


class TruePeople(Component):
    """The simulator's people, with their true velocity, written into the graph."""

    name = "true_people"
    rate_hz = 20.0

    def __init__(self, world: World) -> None:
        super().__init__()
        self.world = world

    def step(self) -> None:
        for p in self.world.people:
            self.graph.add_node(p.id, "person")
            self.graph.update_node(p.id, mood=p.mood, velocity=[p.vx, p.vy])
            self.graph.set_transform("map", p.id, Transform.from_2d(p.x, p.y, p.yaw), self.now)


def crossing_run(max_wait: float, room: str = ROOM
                 ) -> tuple[NavigationSkill, list[tuple[float, float, float]]]:
    runtime, world = make_sim_runtime(World.from_scenario(parse_scenario(room)))
    nav = NavigationSkill(occupancy_map=world.occupancy_map,
                          config={"social_mode": "mood",
                                  "behavior_server": {"walker_yield": {"max_wait": max_wait}}})
    runtime.add(nav)
    runtime.add(TruePeople(world))
    runtime.activate("true_people")
    runtime.activate("navigation")
    nav.set_goal(9.0, 2.0)
    trace = []
    while runtime.clock.now() < 120.0 and nav.status is NavigationStatus.ACTIVE:
        runtime.run(duration=0.1)
        walker = world.people[0]
        trace.append((math.hypot(world.robot.x - walker.x, world.robot.y - walker.y),
                      world.robot.v, float(nav.yielding_to is not None)))
    return nav, trace


def test_the_robot_stands_for_a_negative_walker_crossing_its_path_then_goes_on() -> None:
    nav, trace = crossing_run(15.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert "yielded to walker" in nav.result_reason
    stood = [v for _, v, yielding in trace if yielding]
    assert stood and sorted(stood)[len(stood) // 2] < 0.01  # standing (after braking)
    assert sum(y for _, _, y in trace) * 0.1 <= 15.0 + 0.2  # the cap holds
    assert min(d for d, _, _ in trace) >= 1.6 - 0.15  # at most grazing the 1.6 m zone


def test_standing_for_a_walker_keeps_further_from_them_than_going_on() -> None:
    # The walker starts 2.2 m nearer, so that a robot going on meets them as they cross (from
    # 6.2 m the straightened path gets a robot that never yields across before the walker
    # turns back: 1.57 m, as far as one that yields).
    room = ROOM.replace("position: [5.0, 6.2, -1.5708]", "position: [5.0, 4.0, -1.5708]")
    nav, trace = crossing_run(15.0, room)
    _, never = crossing_run(0.0, room)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert min(d for d, _, _ in never) < 1.6  # going on enters the walker's zone
    # Measured 1.64 against 0.98 m (1.66 against 1.43 m on the 8-connected cell path).
    assert min(d for d, _, _ in trace) >= min(d for d, _, _ in never) + 0.25


def test_a_robot_at_the_edge_of_a_walkers_lane_stands_rather_than_going_into_it() -> None:
    # 1.65 m beside the line a 1.6 m walker walks on: within the zone plus the tracker margin
    # (0.1 m) but outside the zone itself. Standing lets them pass by the zone's edge, going
    # on takes the robot into the lane; counting it as in the lane made a robot that followed
    # a straightened path 9 cm nearer the line go on, and meet the walker (0.74 m, 18 s in
    # their zone in the crossing room, against 1.48 m on the cell path).
    decider = WalkerYield()
    walker = Walker("w", 5.0, 0.9, 0.0, 0.5, 1.6)  # walking up the line x = 5
    pose = (3.35, 3.0, 0.0)
    path = np.stack([np.linspace(3.35, 9.0, 60), np.full(60, 3.0)], axis=1)
    assert not decider.in_lane(pose[0], pose[1], walker)
    assert decider.in_lane(3.45, 3.0, walker)
    conflict = decider.decide(pose, path, 0.3, [walker], 0.1)
    assert conflict is not None and conflict.person == "w"
