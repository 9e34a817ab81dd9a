"""The navigation skill end to end on the built-in simulator: goals, social modes, replans, failures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.components import Component
from cogarch.errors import ConfigError
from cogarch.knowledge_graph.transforms import Transform
from cogarch.runtime import Runtime
from cogarch.sim.adapter import make_sim_runtime
from cogarch.sim.scenario import parse_scenario
from cogarch.sim.world import World
from cogarch.tier4_skills.navigation.skill import NavigationSkill, NavigationStatus

ROOM = """
name: nav_room
map:
  resolution: 0.05
  rooms: [[0.0, 0.0, 10.0, 6.0]]
  boxes: {boxes}
robot:
  start: [1.0, 3.0, 0.0]
  max_linear_speed: 0.5
people: {people}
"""


class PeopleFromWorld(Component):
    """Writes the simulator's people into the graph, standing in for the people tracker."""

    name = "test_people"
    rate_hz = 20.0

    def __init__(self, world: World, moods: dict[str, str] | None = None) -> None:
        super().__init__()
        self.world = world
        self.moods = moods or {}

    def step(self) -> None:
        for p in self.world.people:
            self.graph.add_node(p.id, "person")
            self.graph.update_node(p.id, mood=self.moods.get(p.id, p.mood), velocity=[0.0, 0.0])
            self.graph.set_transform("map", p.id, Transform.from_2d(p.x, p.y, p.yaw), self.now)


def sim(people: str = "[]", boxes: str = "[]", mode: str = "mood",
        overrides: dict | None = None) -> tuple[Runtime, World, NavigationSkill]:
    runtime, world = make_sim_runtime(World.from_scenario(parse_scenario(
        ROOM.format(people=people, boxes=boxes))))
    config = {"social_mode": mode, **(overrides or {})}
    nav = NavigationSkill(occupancy_map=world.occupancy_map, config=config)
    runtime.add(nav)
    runtime.add(PeopleFromWorld(world))
    runtime.activate("test_people")
    runtime.activate("navigation")
    return runtime, world, nav


def drive(runtime: Runtime, world: World, nav: NavigationSkill, seconds: float) -> list[tuple]:
    """Run until the goal ends; return the robot's (x, y) at every 0.1 s."""
    trace = []
    end = runtime.clock.now() + seconds
    while runtime.clock.now() < end and nav.status is NavigationStatus.ACTIVE:
        runtime.run(duration=0.1)
        trace.append((world.robot.x, world.robot.y, world.robot.v))
    return trace


def test_it_reaches_a_goal_at_the_configured_speed() -> None:
    runtime, world, nav = sim()
    nav.set_goal(8.5, 3.0, yaw=math.pi / 2)
    assert nav.status is NavigationStatus.ACTIVE
    trace = drive(runtime, world, nav, 60.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert nav.progress == 1.0
    assert math.hypot(world.robot.x - 8.5, world.robot.y - 3.0) <= 0.15
    assert abs(math.atan2(math.sin(world.robot.yaw - math.pi / 2),
                          math.cos(world.robot.yaw - math.pi / 2))) <= 0.25
    assert max(v for _, _, v in trace) <= 0.3 + 1e-9  # the paper's 0.3 m/s
    assert world.collisions == 0
    assert nav.path and nav.global_costmap is not None and nav.local_costmap is not None


NEGATIVE = "[{id: p1, position: [5.0, 3.0, 3.14], mood: negative}]"


def closest(trace: list[tuple]) -> float:
    return min(math.hypot(x - 5.0, y - 3.0) for x, y, _ in trace)


def test_in_mood_mode_the_robot_keeps_out_of_a_negative_persons_personal_zone() -> None:
    runtime, world, nav = sim(people=NEGATIVE, mode="mood")
    nav.set_goal(9.0, 3.0)
    trace = drive(runtime, world, nav, 90.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert closest(trace) >= 1.6 - 0.05  # within one cell of the 1.6 m zone
    assert world.collisions == 0


def test_in_default_mode_the_robot_passes_through_the_same_zone() -> None:
    runtime, world, nav = sim(people=NEGATIVE, mode="default")
    nav.set_goal(9.0, 3.0)
    trace = drive(runtime, world, nav, 90.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert closest(trace) < 1.6
    assert world.collisions == 0


def test_a_person_stepping_onto_the_path_triggers_a_replan() -> None:
    # Periodic replanning is off (once per 1000 s), so only a costmap change can replan.
    runtime, world, nav = sim(overrides={"planner_server": {"expected_planner_frequency": 0.001}})
    nav.set_goal(9.0, 3.0)
    runtime.run(duration=3.0)
    assert nav.replans == 1
    assert min(abs(y - 3.0) for _, y in nav.path) < 0.1  # straight along y = 3
    nav.graph.add_node("walker", "person", mood="negative", velocity=[0.0, 0.5])
    nav.graph.set_transform("map", "walker", Transform.from_2d(6.0, 3.0, 0.0))
    runtime.run(duration=1.5)
    assert nav.replans >= 2
    ahead = np.array([p for p in nav.path if p[0] > world.robot.x + 0.5])
    assert np.hypot(ahead[:, 0] - 6.0, ahead[:, 1] - 3.0).min() >= 1.6
    trace = drive(runtime, world, nav, 90.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert min(math.hypot(x - 6.0, y - 3.0) for x, y, _ in trace) >= 1.55


def test_an_unreachable_goal_runs_the_recoveries_then_fails_with_the_reason() -> None:
    commands: list[tuple[float, float]] = []
    runtime, world, nav = sim(boxes="[[6.0, 0.0, 6.5, 6.0]]")  # a wall across the room
    original = runtime.robot.send_velocity
    runtime.robot.send_velocity = lambda v, w: (commands.append((v, w)), original(v, w))
    nav.set_goal(8.5, 3.0)
    drive(runtime, world, nav, 120.0)
    assert nav.status is NavigationStatus.FAILED
    assert "no path" in nav.failure_reason and "after 4 recovery attempts" in nav.failure_reason
    assert nav.recoveries.attempts == 4
    assert any(w != 0 and v == 0 for v, w in commands)  # spun
    assert any(v < 0 for v, _ in commands)  # backed up
    assert commands[-1] == (0.0, 0.0)
    assert nav.active  # the skill is fine; only the goal failed


def test_cancel_stops_the_robot() -> None:
    runtime, world, nav = sim()
    nav.set_goal(8.5, 3.0)
    runtime.run(duration=2.0)
    assert nav.velocity[0] > 0
    nav.cancel()
    assert nav.status is NavigationStatus.IDLE and nav.velocity == (0.0, 0.0)
    runtime.run(duration=1.0)
    assert world.robot.v == pytest.approx(0.0, abs=1e-6)


def test_social_modes_switch_the_layers() -> None:
    _, _, nav = sim()
    for mode, social, proxemic in (("default", False, False), ("lu_smart", False, True),
                                   ("mood", True, False)):
        nav.set_social_mode(mode)
        for costmap in (nav.global_costmap, nav.local_costmap):
            assert costmap.layer("social_layer").enabled is social
            assert costmap.layer("proxemic_layer").enabled is proxemic
    with pytest.raises(ConfigError, match="did you mean 'lu_smart'"):
        nav.set_social_mode("lu-smart")


def test_the_registry_builds_it_and_without_a_map_a_goal_fails_clearly() -> None:
    runtime = Runtime()
    nav = runtime.component("navigation")
    assert isinstance(nav, NavigationSkill) and nav.global_costmap is None
    runtime.graph.set_transform("map", "base_link", Transform.from_2d(0, 0, 0))
    runtime.activate("navigation")
    nav.set_goal(1.0, 0.0)
    runtime.run(duration=0.2)
    assert nav.status is NavigationStatus.FAILED and "no map" in nav.failure_reason


def test_a_goal_needs_finite_numbers() -> None:
    _, _, nav = sim()
    with pytest.raises(ConfigError, match="goal x"):
        nav.set_goal(float("nan"), 1.0)


def test_a_goal_on_an_obstacle_ends_at_the_nearest_free_cell() -> None:
    runtime, world, nav = sim(boxes="[[6.0, 2.5, 6.5, 3.5]]")
    nav.set_goal(6.1, 3.0)  # 0.1 m inside the box: its inflation reaches 0.37 m out
    drive(runtime, world, nav, 60.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert 0.2 < math.hypot(world.robot.x - 6.1, world.robot.y - 3.0) < 0.5 + 0.15
    assert world.collisions == 0


def test_a_robot_inside_a_persons_zone_leaves_it_and_goes_round() -> None:
    # The negative person stands 1 m ahead: the robot starts inside the 1.6 m personal zone.
    runtime, world, nav = sim(people="[{id: p1, position: [2.0, 3.0, 3.14], mood: negative}]")
    nav.set_goal(8.5, 3.0)
    trace = drive(runtime, world, nav, 120.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert world.collisions == 0
    # Once out, it stays out of the personal zone.
    distance = [math.hypot(x - 2.0, y - 3.0) for x, y, _ in trace]
    first_out = next(i for i, d in enumerate(distance) if d >= 1.6)
    assert min(distance[first_out:]) >= 1.6 - 0.05


def test_a_goal_off_the_map_fails_at_once() -> None:
    runtime, world, nav = sim()
    nav.set_goal(50.0, 3.0)
    runtime.run(duration=0.3)
    assert nav.status is NavigationStatus.FAILED
    assert "outside the costmap" in nav.failure_reason and nav.recoveries.attempts == 0


CORRIDOR = """
name: corridor
map:
  resolution: 0.05
  rooms: [[0.0, 0.0, 10.0, {width}]]
robot:
  start: [1.0, {middle}, 0.0]
"""


def corridor(overrides: dict | None = None, width: float = 1.2,
             mood: str = "negative") -> tuple[Runtime, World, NavigationSkill]:
    runtime, world = make_sim_runtime(World.from_scenario(parse_scenario(
        CORRIDOR.format(width=width, middle=width / 2))))
    nav = NavigationSkill(occupancy_map=world.occupancy_map,
                          config={"social_mode": "mood", **(overrides or {})})
    runtime.add(nav)
    runtime.activate("navigation")
    # A person in the middle of the corridor: in a 1.2 m corridor their body leaves no room
    # to pass; in a 2.4 m one their personal zone spans it but the robot fits by them.
    nav.graph.add_node("blocker", "person", mood=mood, velocity=[0.0, 0.0])
    nav.graph.set_transform("map", "blocker", Transform.from_2d(5.0, width / 2, 0.0))
    return runtime, world, nav


def test_when_only_a_persons_body_blocks_the_way_the_robot_waits_then_goes() -> None:
    runtime, world, nav = corridor()
    nav.set_goal(9.0, 0.6)
    runtime.run(duration=5.0)
    assert nav.status is NavigationStatus.ACTIVE and nav.waiting_for_people
    assert nav.recoveries.attempts == 0 and nav.velocity == (0.0, 0.0)
    assert world.robot.x < 5.0 - 0.52
    nav.graph.remove_node("blocker")  # the person walks away
    drive(runtime, world, nav, 60.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert not nav.waiting_for_people


def test_a_person_who_never_moves_fails_the_goal_after_the_wait_and_recoveries() -> None:
    runtime, world, nav = corridor({"behavior_server": {"people_wait_time": 3.0}})
    nav.set_goal(9.0, 0.6)
    drive(runtime, world, nav, 120.0)
    assert nav.status is NavigationStatus.FAILED
    assert "people blocked the way for 3 s" in nav.failure_reason
    assert math.hypot(world.robot.x - 5.0, world.robot.y - 0.6) >= 0.52 - 0.05


def test_a_zone_spanning_the_corridor_is_crossed_slowly_and_reported() -> None:
    runtime, world, nav = corridor(width=2.4)
    nav.set_goal(9.0, 1.2)
    trace = drive(runtime, world, nav, 90.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert world.collisions == 0
    record = nav.intrusions["blocker"]
    assert record.radius == 1.6 and 0.52 < record.closest < 1.6 and record.seconds > 0
    assert "crossed the personal zone of blocker" in nav.result_reason
    inside = [v for x, y, v in trace if math.hypot(x - 5.0, y - 1.2) < 1.5]
    assert inside and max(inside) <= 0.15 + 1e-6


def test_walls_alone_do_not_count_as_people_blocking() -> None:
    runtime, world, nav = sim(boxes="[[6.0, 0.0, 6.5, 6.0]]")
    nav.set_goal(8.5, 3.0)
    runtime.run(duration=1.0)
    assert not nav.waiting_for_people and nav.recoveries.attempts >= 1


def test_goals_in_a_row_each_succeed() -> None:
    runtime, world, nav = sim()
    for x, y in ((3.0, 3.0), (3.0, 4.5), (1.5, 4.5)):
        nav.set_goal(x, y)
        drive(runtime, world, nav, 60.0)
        assert nav.status is NavigationStatus.SUCCEEDED, (x, y, nav.failure_reason)
        runtime.run(duration=1.5)  # idle ticks between goals, costmaps still updating
        assert nav.active


@pytest.mark.parametrize("mode", ["mood", "default"])
def test_a_goal_exactly_on_a_person_is_an_approach_that_succeeds_with_the_reason(mode) -> None:
    runtime, world, nav = sim(people="[{id: p1, position: [6.0, 3.0, 3.14], mood: negative}]",
                              mode=mode)
    nav.set_goal(6.0, 3.0)
    drive(runtime, world, nav, 60.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    p = world.people[0]  # the simulated person steps back a little
    d = math.hypot(world.robot.x - p.x, world.robot.y - p.y)
    if mode == "mood":
        assert nav.result_reason == "stopped at the personal-zone edge of p1, 1.6 m"
        assert 1.6 <= d <= 1.6 + 0.3
    else:  # the ROS default knows only the body
        assert nav.result_reason.startswith("stopped next to p1") and "on them" in nav.result_reason
        assert 0.52 <= d <= 0.9
    heading = math.atan2(3.0 - world.robot.y, 6.0 - world.robot.x)
    assert abs(math.remainder(heading - world.robot.yaw, math.tau)) <= 0.3  # facing them
    assert world.collisions == 0


def test_approach_person_stops_at_the_edge_of_their_moods_zone() -> None:
    runtime, world, nav = sim(people="[{id: p1, position: [6.0, 4.5, 3.14], mood: neutral}]",
                              mode="default")
    runtime.run(duration=0.2)  # the people component writes p1 into the graph
    nav.approach_person("p1")
    drive(runtime, world, nav, 60.0)
    assert nav.status is NavigationStatus.SUCCEEDED, nav.failure_reason
    assert nav.result_reason == "stopped at the personal-zone edge of p1, 0.9 m"
    p = world.people[0]  # the simulated person steps back a little
    assert 0.9 <= math.hypot(world.robot.x - p.x, world.robot.y - p.y) <= 0.9 + 0.3
    with pytest.raises(ConfigError, match="no person 'p2'"):
        nav.approach_person("p2")
