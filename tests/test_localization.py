"""The localisation skill: odometry drift in the simulator, the particle filter on a hand-built
map, lost and wrong-floor states, its config, determinism, and the elevator wiring."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cogarch.errors import ConfigError
from cogarch.evaluation.localization_error import LocalizationErrorRecorder
from cogarch.sim.adapter import make_sim_runtime
from cogarch.sim.robot import RobotSpec, SimRobot
from cogarch.sim.scenario import parse_scenario
from cogarch.sim.world import World
from cogarch.tier4_skills.localization import LikelihoodField, LocalizationConfig, LocalizationSkill
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap

CHALLENGE = Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge"

# An 8 x 5 m room with furniture that makes every place look different.
ROOM = """
map:
  rooms: [[0, 0, 8, 5]]
  boxes: [[2.0, 3.0, 2.6, 5.0], [5.0, 0.0, 5.5, 1.5], [6.5, 3.5, 7.0, 4.0]{extra_box}]
robot:
  start: [4.0, 2.5, 0.0]
  max_linear_speed: 0.5
  odometry_noise_linear: 0.05
  odometry_noise_angular: 0.05
  odometry_noise_heading: 0.05
"""


def room(extra_box: str = "") -> World:
    return World.from_scenario(parse_scenario(ROOM.format(extra_box=extra_box)))


def drive(seed: int = 1, seconds: float = 40.0, kidnap_at: float | None = None,
          maps=None, floor_arc: str | None = None):
    """Drive loops of 0.75 m radius in the room with the filter on; returns (runtime, world,
    skill, recorder)."""
    runtime, world = make_sim_runtime(parse_scenario(ROOM.format(extra_box="")), seed=seed,
                                      perfect_localization=False)
    graph = runtime.graph
    if floor_arc is not None:
        graph.add_node("tiago", "robot")
        graph.add_node(floor_arc, "floor")
        graph.add_arc("tiago", floor_arc, "robot_at_floor")
    skill = LocalizationSkill(maps=maps if maps is not None else world.occupancy_map,
                              initial_pose=(4.0, 2.5, 0.0), seed=seed, robot="tiago")
    runtime.add(skill)
    runtime.activate("localization")
    recorder = LocalizationErrorRecorder(world)
    runtime.add(recorder)
    runtime.activate(recorder.name)
    for k in range(int(seconds * 10)):
        if kidnap_at is not None and abs(k / 10 - kidnap_at) < 1e-9:
            world.robot.teleport(1.2, 1.2, 0.0)   # carried off without the wheels turning
        runtime.robot.send_velocity(0.3, 0.4)
        runtime.run(duration=0.1)
    return runtime, world, skill, recorder


def test_odometry_drift_grows_with_the_square_root_of_the_distance_at_any_rate() -> None:
    spec = RobotSpec(max_linear_accel=0.0, max_angular_accel=0.0, odometry_noise_linear=0.04,
                     odometry_noise_heading=0.0)
    for rate in (10, 50):
        errors = []
        for seed in range(300):
            robot = SimRobot(spec, (0.0, 0.0, 0.0), rng=np.random.default_rng(seed))
            robot.command(0.25, 0.0)
            for _ in range(4 * rate):            # 4 s at 0.25 m/s: 1 m
                x, y, yaw, v, w = robot.propose(1.0 / rate)
                robot.apply(x, y, yaw, v, w, 1.0 / rate)
            errors.append(robot.odom_x - robot.x)
        # 0.04 m after one metre, whatever the rate (within the sampling error of 300 runs).
        assert float(np.std(errors)) == pytest.approx(0.04, rel=0.15)


def test_likelihood_field_is_the_distance_to_the_surface_on_the_robots_side() -> None:
    world = room()
    field = LikelihoodField(world.occupancy_map, max_dist=2.0, reachable_from=(4.0, 2.5))
    # The box's face at x = 5.0 (y 0 .. 1.5): 0 on the face, 0.5 m in front of it, and
    # inside the box the distance back to its face (not 0, as AMCL would have it).
    d = field.lookup(np.array([5.0, 4.5, 5.2]), np.array([1.0, 1.0, 1.0]))
    assert d == pytest.approx([0.0, 0.5, 0.2], abs=0.015)
    # Beyond the outer wall (x > 8.05) nothing is reachable: far from every surface.
    assert field.lookup(np.array([8.3]), np.array([2.5]))[0] == pytest.approx(2.0)


def test_the_filter_tracks_the_robot_with_drifting_odometry() -> None:
    runtime, world, skill, recorder = drive()
    summary = recorder.summary()
    odom_x, odom_y, _ = world.robot.odom_pose
    odometry_error = math.hypot(4.0 + odom_x - world.robot.x, 2.5 + odom_y - world.robot.y)
    assert world.robot.distance_travelled > 10.0
    assert skill.status == "tracking"
    assert summary["position_error_m"]["mean"] < 0.04
    assert summary["position_error_m"]["final"] < 0.05
    assert summary["heading_error_deg"]["mean"] < 2.0
    assert summary["position_error_m"]["final"] < odometry_error   # better than dead reckoning
    # The estimate is the graph's map -> base_link, what navigation reads.
    x, y, _ = runtime.graph.pose2d("base_link")
    assert (x, y) == pytest.approx(skill.estimate().pose[:2], abs=0.2)
    assert runtime.graph.node("localization")["status"] == "tracking"


def test_same_seed_same_estimates() -> None:
    a, b = drive(seed=4, seconds=15)[3], drive(seed=4, seconds=15)[3]
    assert a.samples == b.samples


def test_a_kidnapped_robot_is_lost_and_says_why() -> None:
    _, _, skill, _ = drive(seconds=25, kidnap_at=8.0)
    assert skill.status == "lost"
    assert "fit to the map fell from" in skill.reason and "not on this floor" in skill.reason
    assert any(event[2] == "lost" for event in skill.events)


def test_a_floor_change_switches_the_map_and_a_wrong_floor_is_lost() -> None:
    world = room()
    other = World.from_scenario(parse_scenario(
        "map:\n  bounds: [-0.2, -0.2, 8.2, 5.2]\n  rooms: [[1.5, 0, 7, 4.6]]\n"
        "  boxes: [[3.0, 1.5, 3.6, 2.0], [5.2, 4.0, 5.6, 4.6]]\nrobot:\n  start: [4.0, 2.5, 0.0]\n"
    )).occupancy_map
    # The robot believes it is on floor 1, whose plan differs from the room it is in.
    _, _, skill, _ = drive(seconds=25, maps={0: world.occupancy_map, 1: other},
                           floor_arc="floor_1")
    assert skill.floor == 1
    assert skill.status == "lost" and "floor 1" in skill.reason
    # Told the right floor, it is at home.
    _, _, skill, _ = drive(seconds=10, maps={0: world.occupancy_map, 1: other},
                           floor_arc="floor_0")
    assert skill.floor == 0 and skill.status == "tracking"


def test_a_floor_without_a_map_is_lost() -> None:
    world = room()
    _, _, skill, _ = drive(seconds=2, maps={0: world.occupancy_map}, floor_arc="floor_3")
    assert skill.status == "lost" and skill.reason == "no map of floor 3"


def test_bad_parameters_name_the_key() -> None:
    with pytest.raises(ConfigError, match="unknown localisation parameter 'particle'.*particles"):
        LocalizationConfig.from_dict({"particle": 100})
    with pytest.raises(ConfigError, match="an integer > 0") as info:
        LocalizationConfig.from_dict({"particles": 0})
    assert info.value.key == "localization.particles"
    with pytest.raises(ConfigError, match=r"in \[0, 1\]"):
        LocalizationConfig.from_dict({"z_rand": 2})
    with pytest.raises(ConfigError, match="true or false"):
        LocalizationConfig.from_dict({"do_beamskip": "yes"})
    with pytest.raises(ConfigError, match="needs a map"):
        LocalizationSkill()
    with pytest.raises(ConfigError, match="origin yaw"):
        LikelihoodField(OccupancyMap(np.zeros((4, 4)), 0.1, (0.0, 0.0, 0.5)))


def _challenge(tmp_path: Path, replace: tuple[str, str] | None = None, extra: str = "") -> Path:
    for name in ("mission.yaml", "problem.pddl", "world.yaml", "navigation.yaml",
                 "shop_list.json"):
        (tmp_path / name).write_text((CHALLENGE / name).read_text())
    text = (CHALLENGE / "config.yaml").read_text()
    if replace is not None:
        assert replace[0] in text
        text = text.replace(*replace)
    (tmp_path / "config.yaml").write_text(text + extra)
    return tmp_path


@pytest.mark.parametrize("replace, extra, message, key", [
    (("  particles: 300", "  particles: many"), "", "an integer > 0",
     "localization.particles"),
    (("  particles: 300", "  partcles: 300"), "", "unknown localisation parameter 'partcles'",
     "localization.partcles"),
    (("localization: particle_filter", "localization: gps"), "", "expected one of",
     "less_helpful.localization"),
    (("    heading: 0.02", "    sideways: 0.02"), "", "unknown key 'sideways'",
     "less_helpful.odometry_noise.sideways"),
    (("    linear: 0.02", "    linear: -1"), "", ">= 0", "less_helpful.odometry_noise.linear"),
])
def test_challenge_config_errors_name_the_key(tmp_path, replace, extra, message, key) -> None:
    from cogarch.elevator.world import load_config

    with pytest.raises(ConfigError, match=message) as info:
        load_config(_challenge(tmp_path, replace, extra))
    assert info.value.key == key and info.value.file.endswith("config.yaml")


def test_scenario_odometry_keys_are_checked() -> None:
    with pytest.raises(ConfigError, match="odometry_noise_heading"):
        parse_scenario(ROOM.format(extra_box="").replace("odometry_noise_heading: 0.05",
                                                         "odometry_noise_heading: -1"))


def test_the_less_helpful_world_localises_and_the_helpful_one_is_perfect() -> None:
    from cogarch.elevator.run import build_runtime
    from cogarch.elevator.world import build_world, load_config

    config = load_config(CHALLENGE)
    helpful = build_world(config, 2)
    less = build_world(config, 2, world="less_helpful")
    assert helpful.localization == "perfect" and less.localization == "particle_filter"
    assert not helpful.scenario.robot.odometry_drifts and less.scenario.robot.odometry_drifts
    runtime, world, _ = build_runtime(config, less)
    skill = runtime.components["localization"]
    assert skill.active and skill.floor == 0   # from the problem's (robot_at_floor tiago floor_0)
    start = world.waypoints["wp_start"]
    assert runtime.graph.pose2d("base_link")[:2] == pytest.approx(start[:2], abs=0.5)
    runtime.run(duration=3.0)
    # The simulator no longer writes map -> odom: the graph holds the filter's estimate.
    x, y, yaw = runtime.graph.pose2d("base_link")
    assert (x, y, yaw) == pytest.approx(skill.estimate().pose, abs=0.05)
    runtime, _, _ = build_runtime(config, helpful)
    assert "localization" not in runtime.components


@pytest.mark.slow
def test_a_less_helpful_run_drives_on_the_estimate_and_reports_its_error() -> None:
    from cogarch.elevator.run import run_challenge

    result = run_challenge(CHALLENGE, seed=2, figures=False, world="less_helpful")
    loc = result.report["localization"]
    assert result.success, result.score.reason
    assert loc["mode"] == "particle_filter" and loc["status"] == "tracking"
    assert loc["position_error_m"]["mean"] < 0.05 and loc["position_error_m"]["max"] < 0.25
    assert loc["heading_error_deg"]["mean"] < 2.0
    # The robot's floor changed with the mission's belief (the same floor plan: no restart).
    assert any(e["floor"] == 2 for e in loc["events"])
