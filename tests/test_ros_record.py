"""`--record`: runs written as ROS 2 MCAP bags (with mcap), read back with rosbags and mcap_ros2."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("mcap")
pytest.importorskip("rosbags")

from cogarch.cli import main  # noqa: E402
from cogarch.ros.session import RosOptions  # noqa: E402

REPO = Path(__file__).resolve().parents[1]
EXP2 = REPO / "examples" / "paper_experiments" / "exp2_three_moods.yaml"

def read_bag(path: Path) -> dict[str, list[tuple[int, object]]]:
    """Every message by topic, as (log time ns, message), read by rosbags (not the writer)."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    out: dict[str, list[tuple[int, object]]] = {}
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        for connection, t, raw in reader.messages():
            out.setdefault(connection.topic, []).append(
                (t, reader.deserialize(raw, connection.msgtype)))
    out["__types__"] = types  # type: ignore[assignment]
    return out


def stamp_ns(msg: object) -> int:
    s = msg.header.stamp  # type: ignore[attr-defined]
    return s.sec * 1_000_000_000 + s.nanosec


@pytest.fixture(scope="module")
def exp2_bag(tmp_path_factory):
    """Eight simulated seconds of experiment 2 (three people, three moods), recorded, and the
    same run unrecorded."""
    from cogarch.evaluation.experiments import RunTask, run_once

    path = tmp_path_factory.mktemp("bag") / "exp2.mcap"
    task = RunTask("exp2", EXP2, "mood", 0, time_limit=8.0)
    plain = run_once(task)
    from dataclasses import replace

    recorded = run_once(replace(task, ros=RosOptions(record=path)))
    return path, plain, recorded


def test_the_bag_has_the_ros_topics_with_their_types(exp2_bag):
    path, _, outcome = exp2_bag
    bag = read_bag(path)
    assert bag["__types__"] == {
        "/tf": "tf2_msgs/msg/TFMessage", "/tf_static": "tf2_msgs/msg/TFMessage",
        "/odom": "nav_msgs/msg/Odometry", "/scan": "sensor_msgs/msg/LaserScan",
        "/map": "nav_msgs/msg/OccupancyGrid",
        "/global_costmap/costmap": "nav_msgs/msg/OccupancyGrid",
        "/local_costmap/costmap": "nav_msgs/msg/OccupancyGrid", "/plan": "nav_msgs/msg/Path",
        "/cmd_vel": "geometry_msgs/msg/Twist", "/people": "visualization_msgs/msg/MarkerArray",
        "/people/poses": "geometry_msgs/msg/PoseArray"}
    # 5 Hz for 8 s, plus the final state when the session closes.
    assert 40 <= len(bag["/odom"]) <= 42
    assert len(bag["/map"]) == 1
    assert 8 <= len(bag["/global_costmap/costmap"]) <= 10  # at most 1 Hz
    assert len(bag["/scan"]) >= 38
    assert 4 <= len(bag["/people"]) <= 18  # at most 2 Hz, when they changed or every 2 s


def test_stamps_are_simulated_time_in_order(exp2_bag):
    path, _, outcome = exp2_bag
    bag = read_bag(path)
    for topic in ("/odom", "/scan", "/global_costmap/costmap", "/people/poses"):
        times = [t for t, _ in bag[topic]]
        assert times == sorted(times), topic
        assert all(t == stamp_ns(m) for t, m in bag[topic]), topic
        # The clock may stand one tick past the last world step.
        assert 0 <= times[0] and times[-1] <= (outcome.sim_time + 0.1) * 1e9, topic
    tf_times = [t for t, _ in bag["/tf"]]
    assert tf_times[1] - tf_times[0] == 200_000_000  # 5 Hz on the simulated clock


def test_values_match_the_run(exp2_bag):
    from cogarch.ros.conversions import transform_from_msg
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World

    path, _, outcome = exp2_bag
    bag = read_bag(path)
    world = World.from_scenario(load_scenario(EXP2))
    grid = bag["/map"][0][1]
    assert (grid.info.width, grid.info.height) == (world.occupancy_map.width,
                                                   world.occupancy_map.height)
    assert np.array_equal(grid.data.reshape(grid.info.height, grid.info.width),
                          world.occupancy_map.data)
    # map -> odom -> base_link at the end is where the run's trajectory ends, and the last
    # odometry message is the odom -> base_link arc.
    last = {(tr.header.frame_id, tr.child_frame_id): transform_from_msg(tr)[2]
            for tr in bag["/tf"][-1][1].transforms}
    x, y, _ = (last[("map", "odom")] * last[("odom", "base_link")]).to_2d()
    assert math.hypot(x - outcome.robot[-1, 1], y - outcome.robot[-1, 2]) < 1e-6
    odom = bag["/odom"][-1][1].pose.pose.position
    assert (odom.x, odom.y) == pytest.approx(last[("odom", "base_link")].to_2d()[:2])
    static = {tr.child_frame_id for tr in bag["/tf_static"][-1][1].transforms}
    assert {"wp1", "wp2"} <= static
    scan = bag["/scan"][10][1]
    assert scan.header.frame_id == "base_link" and len(scan.ranges) == len(world.laser_scan().ranges)
    # Nav2's scaling: walls are lethal (100), inflation in 1..99, free 0.
    costmap = bag["/global_costmap/costmap"][-1][1].data
    assert costmap.max() == 100 and set(np.unique(costmap)) <= set(range(-1, 101))
    assert 0 < np.count_nonzero((costmap > 0) & (costmap < 99))
    assert len(bag["/plan"][-1][1].poses) > 2
    assert any(m.linear.x > 0.05 for _, m in bag["/cmd_vel"])


def test_people_zones_are_coloured_and_sized_by_mood(exp2_bag):
    from cogarch.proxemics import PERSONAL_ZONE_RADIUS
    from cogarch.ros.conversions import MOOD_COLOURS

    bag = read_bag(exp2_bag[0])
    _, markers = bag["/people"][-1]
    zones = [m for m in markers.markers if m.ns == "personal_zone"]
    labels = [m.text for m in markers.markers if m.ns == "label"]
    assert markers.markers[0].action == 3  # DELETEALL, then this frame's people
    assert len(zones) == len(bag["/people/poses"][-1][1].poses) >= 1
    for zone, label in zip(zones, labels):
        mood = label.rsplit("(", 1)[1].rstrip(")")
        assert zone.scale.x == pytest.approx(2 * PERSONAL_ZONE_RADIUS[mood])
        assert (zone.color.r, zone.color.g, zone.color.b) == pytest.approx(MOOD_COLOURS[mood][:3])


def test_recording_does_not_change_the_run(exp2_bag):
    _, plain, recorded = exp2_bag
    assert np.array_equal(plain.robot, recorded.robot)


def test_latched_topics_carry_transient_local_qos(exp2_bag):
    """Read with the mcap library and decoded by mcap_ros2 from the schema text in the file."""
    import yaml
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    with open(exp2_bag[0], "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        qos = {c.topic: yaml.safe_load(c.metadata["offered_qos_profiles"])[0]["durability"]
               for c in summary.channels.values()}
        assert {c.message_encoding for c in summary.channels.values()} == {"cdr"}
        assert {s.encoding for s in summary.schemas.values()} == {"ros2msg"}
        assert qos["/map"] == 1 and qos["/tf_static"] == 1 and qos["/scan"] == 2
        decoded = next(m for _, c, _, m in reader.iter_decoded_messages(topics=["/scan"]))
        assert decoded.header.frame_id == "base_link" and len(decoded.ranges) > 100


def test_a_mission_records_its_state_plan_and_dispatches(tmp_path, one_room, to_desk_mission):
    mission, scenario = tmp_path / "mission.yaml", tmp_path / "room.yaml"
    mission.write_text(to_desk_mission)
    scenario.write_text(one_room)
    bag_path = tmp_path / "mission.mcap"
    assert main(["mission", str(mission), "--scenario", str(scenario), "--quiet",
                 "--record", str(bag_path)]) == 0
    bag = read_bag(bag_path)
    states = [m.data for _, m in bag["/mission/state"]]
    assert states[0].endswith("go") and states[-1] == "finished: succeeded"
    assert "move tiago entrance desk" in bag["/mission/plan"][0][1].data
    events = [m.data for _, m in bag["/mission/dispatch"]]
    assert any('"event": "dispatch"' in e for e in events)


def test_record_must_be_an_mcap_file(tmp_path, capsys):
    assert main(["sim", str(EXP2), "--record", str(tmp_path / "run.bag")]) == 2
    assert "must be a .mcap file" in capsys.readouterr().err


def test_an_elevator_run_records_speech_and_mission_state(tmp_path):
    from cogarch.elevator.run import run_challenge

    bag_path = tmp_path / "elevator.mcap"
    result = run_challenge(REPO / "examples" / "elevator_challenge", seed=0, time_limit=12,
                           figures=False, ros=RosOptions(record=bag_path))
    assert result.report["ros"]["bag"] == str(bag_path)
    assert result.report["ros"]["bag_bytes"] == bag_path.stat().st_size
    bag = read_bag(bag_path)
    said = [m.data for _, m in bag["/speech"]]
    assert any(s.startswith("robot: ") and "I have to go to Pizzeria" in s for s in said)
    assert len(bag["/mission/state"]) >= 2 and bag["/mission/plan"]
    assert result.report["ros"]["topics"]["/speech"] == len(said)


@pytest.mark.slow
def test_the_cli_records_a_full_elevator_run_and_every_experiment_run(tmp_path):
    bag_path = tmp_path / "run.mcap"
    assert main(["run", str(REPO / "examples" / "elevator_challenge"), "--quiet",
                 "--record", str(bag_path)]) == 0
    bag = read_bag(bag_path)
    states = [m.data for _, m in bag["/mission/state"]]
    assert states[-1] == "finished: succeeded"
    floors = {round(m.info.origin.position.x, 3) for _, m in bag["/map"]}
    assert len(bag["/map"]) >= 1 and floors
    out = tmp_path / "exp"
    assert main(["experiment", "paper", "--exp", "2", "--seeds", "1", "--methods",
                 "default,mood", "--jobs", "1", "--out", str(out / "results"),
                 "--record", str(out / "bags")]) == 0
    assert sorted(p.name for p in (out / "bags").iterdir()) == ["exp2_default_seed0.mcap",
                                                                 "exp2_mood_seed0.mcap"]
    assert read_bag(out / "bags" / "exp2_mood_seed0.mcap")["/people"]


def test_a_bag_that_cannot_be_written_is_one_clear_error(tmp_path, capsys):
    blocker = tmp_path / "not_a_directory"
    blocker.write_text("")
    assert main(["sim", str(EXP2), "--time-limit", "1", "--out", str(tmp_path / "o"),
                 "--record", str(blocker / "run.mcap")]) == 2
    assert "cannot write the bag" in capsys.readouterr().err
