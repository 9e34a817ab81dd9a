"""Scenario YAML: the examples load, and bad input names the file, line and key path."""

from __future__ import annotations

from pathlib import Path

import pytest

from cogarch.errors import ConfigError
from cogarch.sim.scenario import load_scenario, parse_scenario
from cogarch.sim.world import World


EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "scenarios"

GOOD = """\
name: test
map:
  rooms: [[0, 0, 6, 4]]
robot:
  start: [1, 1, 0]
waypoints:
  door: [5, 2, 0]
people:
  - id: a
    position: [3, 2]
    mood: positive
  - id: b
    position: [4, 3, 1.57]
goals: [door]
"""


@pytest.mark.parametrize("name", ["corridor_walker", "f_formation", "elevator_hall"])
def test_examples_load_and_build_worlds(name: str) -> None:
    scenario = load_scenario(EXAMPLES / f"{name}.yaml")
    assert scenario.name == name and scenario.goals
    world = World.from_scenario(scenario)
    world.step(0.05)
    assert world.time == pytest.approx(0.05)


def test_good_scenario_fields() -> None:
    s = parse_scenario(GOOD)
    assert s.robot_start == (1, 1, 0) and s.robot.max_linear_speed == 0.3
    assert [p.id for p in s.people] == ["a", "b"] and s.people[1].pose[2] == 1.57
    assert s.goals[0].name == "door" and s.goals[0].pose == (5, 2, 0)


def error_of(text: str, tmp_path: Path) -> ConfigError:
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError) as info:
        load_scenario(path)
    return info.value


def test_bad_mood_names_key_path_line_and_choices(tmp_path: Path) -> None:
    err = error_of(GOOD.replace("mood: positive", "mood: happy"), tmp_path)
    assert err.key == "people[0].mood" and err.line == 11
    assert err.file is not None and err.file.endswith("bad.yaml")
    assert "positive, neutral, negative" in str(err)


def test_unknown_key_suggests_the_closest(tmp_path: Path) -> None:
    err = error_of(GOOD.replace("    mood: positive", "    moood: positive"), tmp_path)
    assert err.key == "people[0].moood" and "did you mean 'mood'" in str(err)
    err = error_of(GOOD + "peopel: []\n", tmp_path)
    assert err.key == "peopel" and "did you mean 'people'" in str(err)


def test_missing_required_key(tmp_path: Path) -> None:
    err = error_of(GOOD.replace("  - id: b\n", "  - \n"), tmp_path)
    assert err.key == "people[1].id" and "missing required key 'id'" in str(err)


def test_wrong_types_and_ranges(tmp_path: Path) -> None:
    err = error_of(GOOD.replace("start: [1, 1, 0]", "start: [1, one, 0]"), tmp_path)
    assert err.key == "robot.start[1]" and "expected a number" in str(err)
    err = error_of(GOOD.replace("start: [1, 1, 0]", "start: [1, 1, 0]\n  radius: -1"), tmp_path)
    assert err.key == "robot.radius" and "> 0" in str(err)
    err = error_of(GOOD.replace("rooms: [[0, 0, 6, 4]]", "rooms: [[6, 0, 0, 4]]"), tmp_path)
    assert err.key == "map.rooms[0]" and "xmin < xmax" in str(err)
    err = error_of(GOOD.replace("goals: [door]", "goals: [dor]"), tmp_path)
    assert err.key == "goals[0]" and "unknown waypoint 'dor'" in str(err)


def test_duplicates_and_invalid_yaml(tmp_path: Path) -> None:
    err = error_of(GOOD.replace("  - id: b", "  - id: a"), tmp_path)
    assert "duplicate person id 'a'" in str(err) and err.key == "people[1]" and err.line == 12
    err = error_of(GOOD.replace("name: test", "name: test\nname: again"), tmp_path)
    assert "duplicate key 'name'" in str(err) and err.line == 2
    err = error_of("map: [unclosed\n", tmp_path)
    assert "invalid YAML" in str(err) and err.line is not None


def test_a_person_inside_a_wall_is_reported_when_building(tmp_path: Path) -> None:
    path = tmp_path / "wall.yaml"
    path.write_text(GOOD.replace("position: [3, 2]", "position: [6, 2]"))
    with pytest.raises(ConfigError, match="inside a wall") as info:
        World.from_scenario(load_scenario(path))
    assert info.value.key == "people[0].position" and info.value.line == 10


def test_floors_must_be_served_by_the_elevator(tmp_path: Path) -> None:
    elevator = "elevator: {cab: [0.5, 0.5, 2, 2], door: [1, 2, 1.5, 2], floors: [0, 1]}\n"
    err = error_of(GOOD.replace("    mood: positive", "    mood: positive\n    floor: 4")
                   + elevator, tmp_path)
    assert err.key == "people[0].floor" and "floor 4" in str(err)


@pytest.mark.parametrize("where, name", [("project", "maps/warehouse.yaml"),
                                         ("shared", "maps/depot.yaml")])
def test_ros_map_file_scenario(corpus, where, name, tmp_path: Path) -> None:
    map_file = corpus(where) / name
    path = tmp_path / "scenario.yaml"
    path.write_text(f"map:\n  file: {map_file}\nrobot:\n  start: [5.0, 5.0, 0.0]\n")
    world = World.from_scenario(load_scenario(path))
    assert world.occupancy_map.source == str(map_file)
    assert world.floor_plan.resolution == 0.05
    scan = world.laser_scan()
    assert (scan.ranges < 10.0).any()
    furnished = tmp_path / "furnished.yaml"
    furnished.write_text(f"map:\n  file: {map_file}\n  boxes: [[6, 6, 7, 7]]\n"
                         "robot:\n  start: [5.0, 5.0, 0.0]\n")
    grid = World.from_scenario(load_scenario(furnished)).occupancy_map
    col, row = grid.world_to_cell(6.5, 6.5)
    assert grid.data[row, col] == 100
    err = error_of("map:\n  file: nowhere.yaml\n", tmp_path)
    assert err.key == "map.file" and "not found" in str(err)


def test_geometry_occupancy_map_is_the_navigation_class() -> None:
    from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap

    world = World.from_scenario(parse_scenario(GOOD))
    grid = world.occupancy_map
    assert isinstance(grid, OccupancyMap)
    col, row = grid.world_to_cell(0.0, 2.0)
    assert grid.data[row, col] == 100
    col, row = grid.world_to_cell(3.0, 1.0)
    assert grid.data[row, col] == 0


@pytest.mark.parametrize("goal, words", [("[6, 2]", "inside a wall"),
                                         ("[40, 2]", "outside the map")])
def test_a_goal_the_robot_cannot_reach_is_refused_at_load_with_file_and_line(
        tmp_path: Path, goal: str, words: str) -> None:
    path = tmp_path / "scenario.yaml"
    path.write_text(GOOD.replace("goals: [door]", f"goals:\n  - door\n  - {goal}"))
    with pytest.raises(ConfigError, match=words) as info:
        World.from_scenario(load_scenario(path))
    assert (info.value.file, info.value.line, info.value.key) == (str(path), 16, "goals[1]")


def test_cogarch_sim_refuses_a_goal_inside_a_wall_before_it_runs(tmp_path: Path, capsys) -> None:
    from cogarch.cli import main

    path = tmp_path / "scenario.yaml"
    path.write_text(GOOD.replace("goals: [door]", "goals: [[6, 2]]"))
    assert main(["sim", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert f"{path}:14: goals[0]: goal 'goal_0' at (6.00, 2.00) is inside a wall" in err
    assert not (tmp_path / "out").exists()
