"""ROS 2 over DDS: generated types give rosbags' CDR bytes, ROS 2 names and QoS, the robot
adapter against the simulator served on DDS (loopback, a random domain per test)."""

from __future__ import annotations

import math
import os
import random
import time

import numpy as np
import pytest

pytest.importorskip("cyclonedds", reason="ROS 2 over DDS needs cyclonedds (the ros extra)")
pytest.importorskip("rosbags", reason="ROS message types need rosbags (the ros extra)")

from cogarch.errors import ConfigError  # noqa: E402
from cogarch.observations import PersonObservation  # noqa: E402
from cogarch.robot import LaserScan  # noqa: E402
from cogarch.ros import conversions as conv  # noqa: E402
from cogarch.ros import dds  # noqa: E402
from cogarch.ros.messages import TYPES, RosError, encode, pose2d, string  # noqa: E402
from people_support import vision_models  # noqa: E402,F401

def domain() -> int:
    """A domain id of its own for each test (parallel runs do not hear each other)."""
    return random.Random(os.getpid() * 1000 + time.monotonic_ns()).randint(1, dds.MAX_DOMAIN_ID)


def _person(i: int) -> object:
    class P:
        id, x, y, yaw, mood = f"p{i}", 1.0 + i, 2.0, 0.5, ("positive", "negative")[i % 2]
    return P()


def _box():  # type: ignore[no-untyped-def]
    from cogarch.sim.floor_plan import FloorPlan

    return FloorPlan.from_geometry((0.0, 0.0, 4.0, 3.0), 0.05)


def messages_used() -> dict[str, object]:
    """One message of every type the adapter and the served simulator read or write."""
    from cogarch.knowledge_graph.transforms import Transform
    from cogarch.ros.messages import typestore
    from cogarch.sim.camera import CameraSpec, SimCamera
    from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap

    scan = LaserScan(np.array([0.5, 1.25, np.inf, 3.0]), -1.5, 0.75, 0.05, 10.0, 12.5)
    grid = OccupancyMap(np.array([[0, 100, -1], [0, 0, 50]], dtype=np.int8), 0.05,
                        (-1.0, -2.0, 0.0), "test")
    image = np.arange(4 * 5 * 3, dtype=np.uint8).reshape(4, 5, 3)
    info = TYPES.CameraInfo(
        header=conv.header(1.5, "camera"), height=4, width=5, distortion_model="plumb_bob",
        d=np.zeros(5), k=np.arange(9, dtype=np.float64), r=np.eye(3).reshape(-1),
        p=np.arange(12, dtype=np.float64), binning_x=0, binning_y=0,
        roi=typestore().types["sensor_msgs/msg/RegionOfInterest"](
            x_offset=0, y_offset=0, height=0, width=0, do_rectify=False))
    return {
        "sensor_msgs/msg/LaserScan": conv.scan_msg(scan),
        "nav_msgs/msg/Odometry": conv.odometry_msg(3.25, (1.0, 2.0, 0.3), 0.2, -0.1),
        "tf2_msgs/msg/TFMessage": conv.tf_message([
            conv.transform_stamped("map", "odom", Transform.from_2d(1, 2, 0.1), 2.0),
            conv.transform_stamped("odom", "base_link", Transform.from_2d(0.5, 0, 1), 2.0)]),
        "nav_msgs/msg/OccupancyGrid": conv.occupancy_grid_msg(grid, 4.0),
        "sensor_msgs/msg/Image": conv.image_msg(image, 5.0, "camera"),
        "sensor_msgs/msg/Image (depth)": conv.image_msg(np.full((3, 2), 1.5, np.float32), 5.0,
                                                        "camera"),
        "sensor_msgs/msg/CameraInfo": info,
        "sensor_msgs/msg/CameraInfo (the simulated camera's)": conv.camera_info_msg(
            CameraSpec().intrinsics(), 640, 480, 5.0, "camera_optical_frame"),
        "sensor_msgs/msg/Image (a rendered frame)": conv.image_msg(
            SimCamera(CameraSpec(width=16, height=12)).render(_box(), (1.0, 1.0, 0.3)).rgb, 5.0,
            "camera_optical_frame"),
        "geometry_msgs/msg/Twist": conv.twist_msg(0.25, -0.5),
        "std_msgs/msg/String": string("hello, Ünïcode"),
        "visualization_msgs/msg/MarkerArray": conv.people_markers([_person(0), _person(1)], 6.0),
        "geometry_msgs/msg/PoseArray": conv.people_poses([_person(0), _person(1)], 6.0),
        "nav_msgs/msg/Path": conv.path_msg([(0, 0), (1, 1), (2, 1)], 7.0),
        "rosgraph_msgs/msg/Clock": typestore().types["rosgraph_msgs/msg/Clock"](
            clock=TYPES.Time(sec=8, nanosec=5)),
        "cogarch_msgs/msg/Utterance": conv.utterance_msg("Which floor is this?", 9.25,
                                                         speaker="robot", at=(1.5, -2.0)),
        "cogarch_msgs/msg/PersonObservationArray": conv.person_observations_msg(
            [PersonObservation((1.0, 0.5, 1.2), "base_link", 10.0, 0.9, "negative",
                               {"positive": 0.1, "neutral": 0.2, "negative": 0.7},
                               facing_robot=True),
             PersonObservation((2.0, -0.5, 1.2), "base_link", 10.0, 0.7,
                               extra={"name": "alice"})], 10.0),
    }


@pytest.mark.parametrize("name", list(messages_used()))
def test_the_dds_samples_serialise_to_rosbags_cdr(name):
    message = messages_used()[name]
    assert dds.cdr_bytes(message) == encode(message)
    back = dds.from_dds(dds.to_dds(message), message.__msgtype__)
    assert encode(back) == encode(message)  # and back again, field for field


def test_the_bytes_on_the_wire_are_rosbags_cdr():
    """What a DataReader receives (raw, before any decoding) is rosbags' CDR of the message,
    padded to 4 bytes as RTPS requires."""
    from cyclonedds._clayer import ddspy_take
    from cyclonedds.core import InstanceState, SampleState, ViewState

    node = dds.DdsNode(domain(), loopback=True)
    try:
        for name, message in messages_used().items():
            ros_type = message.__msgtype__
            topic = "wire_" + ros_type.split("/")[-1].lower()
            reader = node.reader(topic, ros_type, "latched")
            writer = node.writer(topic, ros_type, "latched")
            writer.write(message)
            deadline = time.monotonic() + 5.0
            taken = []
            while not taken and time.monotonic() < deadline:
                taken = ddspy_take(reader.reader._ref,
                                   SampleState.Any | ViewState.Any | InstanceState.Any, 1)
                time.sleep(0.01)
            assert taken, f"{name}: nothing received"
            data = bytes(taken[0][0])
            expected = encode(message)
            assert data[:2] == expected[:2] and data[4:len(expected)] == expected[4:], name
            assert set(data[len(expected):]) <= {0} and len(data) % 4 == 0, name
    finally:
        node.close()


def test_ros2_names():
    assert dds.dds_type_name("sensor_msgs/msg/LaserScan") == "sensor_msgs::msg::dds_::LaserScan_"
    assert dds.dds_type_name("nav_msgs/Odometry") == "nav_msgs::msg::dds_::Odometry_"
    assert dds.dds_topic_name("scan") == "rt/scan"
    assert dds.dds_topic_name("scan", "/tb3") == "rt/tb3/scan"
    assert dds.dds_topic_name("/tf", "tb3") == "rt/tf"  # absolute names ignore the namespace
    assert dds.dds_topic_name("global_costmap/costmap", "r1") == "rt/r1/global_costmap/costmap"
    assert dds.idl_type("sensor_msgs/msg/LaserScan").__idl_typename__.replace(".", "::") \
        == "sensor_msgs::msg::dds_::LaserScan_"
    for bad in ("2scan", "sc an", ""):
        with pytest.raises(RosError):
            dds.dds_topic_name(bad)
    with pytest.raises(RosError, match="0..232"):
        dds.check_domain_id(233)


def test_ros2_qos_profiles():
    from cyclonedds.core import Policy

    sensor = dds.QOS_PROFILES["sensor_data"].dds()
    assert sensor[Policy.Reliability] == Policy.Reliability.BestEffort
    assert sensor[Policy.History] == Policy.History.KeepLast(5)
    latched = dds.QOS_PROFILES["latched"].dds()
    assert latched[Policy.Durability] == Policy.Durability.TransientLocal
    assert isinstance(latched[Policy.Reliability], Policy.Reliability.Reliable)


def _served(tmp_path, room: str, rate: float = 1.0):
    from cogarch.ros.ros2_robot import Ros2Robot
    from cogarch.ros.sim_server import SimRobotServer
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World

    path = tmp_path / "room.yaml"
    path.write_text(room)
    world = World.from_scenario(load_scenario(path), 0)
    d = domain()
    server_node, robot_node = dds.DdsNode(d, "r1", loopback=True), dds.DdsNode(d, "r1",
                                                                             loopback=True)
    server = SimRobotServer(world, server_node, rate=rate)
    robot = Ros2Robot(robot_node, sensor_timeout=0.5)
    return world, server, robot


def _until(condition, step, timeout: float = 5.0) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        assert time.monotonic() < deadline, "timed out"
        step()
        time.sleep(0.01)


def test_the_adapter_drives_the_served_simulator(tmp_path, one_room):
    world, server, robot = _served(tmp_path, one_room)
    try:
        server.publish_map()  # before the adapter asks: transient local, a late joiner gets it
        occupancy = robot.occupancy_map(timeout=5.0)
        assert occupancy.data.shape == world.occupancy_map.data.shape
        assert np.array_equal(occupancy.data, world.occupancy_map.data)

        def step() -> None:
            server.step()
            robot.poll(world.time)
        _until(lambda: robot.laser_scan() is not None and robot.odometry is not None, step)
        scan, truth = robot.laser_scan(), world.laser_scan()
        assert len(scan.ranges) == len(truth.ranges)
        transforms = robot.take_transforms()
        assert {(p, c) for p, c, _ in transforms} == {("map", "odom"), ("odom", "base_link")}
        robot.send_velocity(0.3, 0.0)
        _until(lambda: world.robot.cmd_v == pytest.approx(0.3), step)
        start = world.robot.x
        for _ in range(20):
            step()
        assert world.robot.x > start + 0.1  # it drove forward on the DDS command
        assert robot.sensing_stale() is None
        time.sleep(0.7)  # the robot goes silent
        assert "/r1/scan" in robot.sensing_stale()
    finally:
        robot.close()
        server.node.close()


def test_people_observations_survive_the_round_trip():
    msg = messages_used()["cogarch_msgs/msg/PersonObservationArray"]
    seen = conv.person_observations_from_msg(msg, t=3.0)
    assert [o.mood for o in seen] == ["negative", None]
    assert seen[0].mood_probabilities == {"positive": 0.1, "neutral": 0.2, "negative": 0.7}
    assert seen[0].facing_robot and seen[0].position == (1.0, 0.5, 1.2)
    assert seen[1].extra == {"name": "alice"} and seen[1].stamp == 3.0
    assert all(o.frame == "base_link" for o in seen)
    bad = conv.person_observations_msg(seen[:1], 1.0)
    bad.people[0].mood_probabilities = np.array([0.5, 0.5])
    with pytest.raises(RosError, match="2 mood probabilities"):
        conv.person_observations_from_msg(bad)


def test_speech_on_both_topics_counts_once_and_a_plain_talker_is_heard():
    from cogarch.ros.ros2_robot import SpeechMerge

    twin = conv.utterance_msg("hello", 1.0, speaker="alice")
    both = SpeechMerge()
    assert both.merge([], ["hello"]) == ([], [])  # waits one call for its twin
    assert both.merge([twin], []) == ([twin], [])
    assert both.merge([], ["stray"]) == ([], [])  # once twins come, plain texts only match
    plain = SpeechMerge()
    assert plain.merge([], ["yes"]) == ([], [])
    assert plain.merge([], ["no"]) == ([], ["yes"])
    assert plain.merge([], []) == ([], ["no"])


def test_people_and_addressed_speech_over_the_served_simulator(tmp_path, one_room):
    """What the people sensor sees, who answered and whom the robot meant cross DDS."""
    room = one_room + ("people:\n  - {id: alice, position: [3.0, 1.5, 3.14159], mood: negative}\n"
                       "  - {id: bob, position: [3.0, 2.6, 3.14159]}\n")
    world, server, robot = _served(tmp_path, room)
    try:
        said = []
        world.say = lambda text, to=None: said.append((text, to))  # who hears what

        def step() -> None:
            server.step()
            robot.poll(world.time)
        _until(lambda: robot.recognised.people, step)
        assert {p.id for p in robot.recognised.people} == {"alice", "bob"}
        seen = []
        _until(lambda: seen.extend(robot.people_observations()) or seen, step)
        assert seen[0].frame == "base_link" and seen[0].stamp == world.time
        assert any(o.mood == "negative" for o in seen)
        robot.aim_speech((3.0, 2.5))
        robot.say("Could you call the elevator?")
        robot.say("Thank you", to="alice")
        _until(lambda: len(said) >= 2, step)
        assert said == [("Could you call the elevator?", "bob"), ("Thank you", "alice")]
        for _ in range(3):
            step()
        assert len(said) == 2  # the plain say twins were not spoken again
        server._speech_heard.write(conv.utterance_msg("Floor one.", 1.0, speaker="alice"))
        server._heard.write(string("Floor one."))
        heard = []
        _until(lambda: heard.extend(robot.heard()) or heard, step)
        for _ in range(3):
            step()
        heard.extend(robot.heard())
        assert [(u.speaker, u.text) for u in heard] == [("alice", "Floor one.")]
    finally:
        robot.close()
        server.node.close()


def test_navigation_stops_and_fails_when_the_robot_goes_silent(tmp_path, one_room):
    from cogarch.clock import SimClock
    from cogarch.ros.ros2_robot import Ros2RobotComponent
    from cogarch.runtime import Runtime
    from cogarch.tier4_skills.navigation.skill import NavigationSkill, NavigationStatus

    world, server, robot = _served(tmp_path, one_room)
    try:
        server.publish_map()
        runtime = Runtime(clock=SimClock(0.0), robot=robot)
        runtime.add(Ros2RobotComponent(waypoints=dict(world.scenario.waypoints), wait=5.0))
        server.publish()
        runtime.activate("ros2_robot")
        navigation = runtime.add(NavigationSkill(occupancy_map=robot.occupancy_map(5.0)))
        runtime.activate("navigation")
        navigation.set_goal(4.5, 1.5)
        time.sleep(0.7)  # no step of the server: nothing is published any more
        _until(lambda: navigation.status is not NavigationStatus.ACTIVE,
               lambda: runtime.run(max_ticks=1))
        assert navigation.status is NavigationStatus.FAILED
        assert "stopped publishing" in navigation.failure_reason
        assert "/r1/scan" in navigation.failure_reason
        commands = []
        _until(lambda: commands, lambda: commands.extend(server._cmd_vel.take()))
        assert (commands[-1].linear.x, commands[-1].angular.z) == (0.0, 0.0)  # base stopped
    finally:
        robot.close()
        server.node.close()


def test_cli_bad_ros_options(tmp_path, capsys, one_room):
    from cogarch.cli import main

    scenario = tmp_path / "room.yaml"
    scenario.write_text(one_room)
    assert main(["sim", str(scenario), "--ros2", "--domain-id", "999"]) == 2
    assert "0..232" in capsys.readouterr().err
    assert main(["sim", str(scenario), "--ros2", "--rate", "0"]) == 2
    assert main(["sim", str(scenario), "--ros2", "--namespace", "9bad"]) == 2
    assert "not a valid ROS topic name" in capsys.readouterr().err
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nstates:\n  done: {final: true}\n")
    assert main(["mission", str(mission), "--scenario", str(scenario),
                 "--namespace", "r1"]) == 2
    assert "--adapter" in capsys.readouterr().err
    # The camera's options: one error each, before anything is served.
    assert main(["sim", str(scenario), "--ros2", "--camera-setting", "hfov=190"]) == 2
    assert "camera setting 'hfov'" in capsys.readouterr().err
    assert main(["sim", str(scenario), "--ros2", "--no-camera", "--camera-setting",
                 "width=320"]) == 2
    assert "--no-camera" in capsys.readouterr().err
    assert main(["sim", str(scenario), "--ros2", "--camera-rate", "50"]) == 2
    assert "--camera-rate" in capsys.readouterr().err
    assert main(["sim", str(scenario), "--ros1", "--camera-setting", "width=320"]) == 2
    assert "ROS 2 (--ros2) only" in capsys.readouterr().err
    assert main(["mission", str(mission), "--scenario", str(scenario),
                 "--people-source", "camera"]) == 2  # the built-in simulator has its sensor
    assert "--people-source" in capsys.readouterr().err
    assert main(["mission", str(mission), "--scenario", str(scenario), "--adapter", "ros1",
                 "--people-source", "camera"]) == 2
    assert "is for a ROS 2 robot" in capsys.readouterr().err


def test_cli_the_challenge_on_a_robot_bad_options(tmp_path, capsys, one_room):
    """The served world's options go to the server; serving options need a challenge."""
    from pathlib import Path

    from cogarch.cli import main

    challenge = str(Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge")
    assert main(["run", challenge, "--robot", "ros2", "--seed", "3"]) == 2
    assert "--seed: the world is the robot's with --robot ros2" in capsys.readouterr().err
    assert main(["run", challenge, "--robot", "ros2", "--fault", "no_press"]) == 2
    assert "cogarch sim DIR --ros2" in capsys.readouterr().err
    assert main(["run", challenge, "--namespace", "r1"]) == 2
    assert "add --robot ros2" in capsys.readouterr().err
    assert main(["run", challenge, "--robot", "ros2", "--use-sim-time",
                 "--robot-rate", "2"]) == 2
    assert "leave out --robot-rate" in capsys.readouterr().err
    scenario = tmp_path / "room.yaml"
    scenario.write_text(one_room)
    assert main(["sim", str(scenario), "--ros2", "--fault", "no_press"]) == 2
    assert "for a challenge directory" in capsys.readouterr().err
    assert main(["sim", str(scenario), "--world", "less_helpful"]) == 2
    assert "for serving a challenge" in capsys.readouterr().err


def test_a_missing_robot_is_one_clear_error(tmp_path, capsys, one_room):
    from cogarch.cli import main

    scenario = tmp_path / "room.yaml"
    scenario.write_text(one_room)
    mission = tmp_path / "m.yaml"
    mission.write_text("mission: m\nstates:\n  done: {final: true}\n")
    started = time.monotonic()
    from cogarch.ros import robot_link

    link = robot_link.RobotLink(domain_id=domain(), loopback=True, wait=1.0)
    with pytest.raises(RosError, match="no map on '/map' within 1 s"):
        link.make_runtime(__import__("cogarch.sim.scenario", fromlist=["x"]).load_scenario(
            scenario))
    assert time.monotonic() - started < 10


def test_finite_commands_only(tmp_path, one_room):
    world, server, robot = _served(tmp_path, one_room)
    try:
        with pytest.raises(ValueError):
            robot.send_velocity(math.nan, 0.0)
        with pytest.raises(ConfigError):
            from cogarch.ros.sim_server import SimRobotServer

            SimRobotServer(world, server.node, rate=-1)
    finally:
        robot.close()
        server.node.close()


def test_a_robot_tf_tree_with_base_footprint_replaces_the_odometry_fallback():
    """Odometry gives odom -> base_link until tf places the base itself (TIAGo: odom ->
    base_footprint -> base_link); a tf arc that contradicts the graph is logged, not fatal."""
    from cogarch.clock import SimClock
    from cogarch.knowledge_graph.transforms import Transform
    from cogarch.ros.ros2_robot import Ros2RobotComponent
    from cogarch.runtime import Runtime

    class Robot:  # what the component reads of a Ros2Robot, fed by hand
        base_frame, radius = "base_link", 0.27
        static_transforms: dict = {}
        odometry = ((1.0, 0.0, 0.0), 0.0, 0.0)
        pending: list = []

        def poll(self, now):
            pass

        def wait_for_sensing(self, timeout):
            pass

        def take_transforms(self):
            out, self.pending = self.pending, []
            return out

    robot = Robot()
    runtime = Runtime(clock=SimClock(0.0), robot=robot)
    runtime.add(Ros2RobotComponent())
    runtime.activate("ros2_robot")
    graph = runtime.graph
    assert graph.parent_frame("base_link") == "odom"
    assert graph.lookup_transform("map", "base_link").to_2d()[0] == pytest.approx(1.0)
    robot.pending = [("odom", "base_footprint", Transform.from_2d(2.0, 0.0, 0.0)),
                     ("base_footprint", "base_link", Transform.from_2d(0.0, 0.0, 0.0))]
    runtime.run(max_ticks=1)
    assert graph.parent_frame("base_link") == "base_footprint"
    assert graph.lookup_transform("map", "base_link").to_2d()[0] == pytest.approx(2.0)
    robot.pending = [("base_link", "odom", Transform.identity())]  # a loop: refused, logged
    runtime.run(max_ticks=1)
    assert runtime.components["ros2_robot"].active
    assert any("not used" in line.message for line in runtime.log_lines)


def test_camera_frames_over_dds_give_people_through_the_camera_sensor(vision_models):
    """With a people sensor the adapter subscribes to image, depth and camera_info and hands
    the frames to it: three people (real photos) 2.5 m away come out as observations."""
    from people_support import three_people_frame

    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline
    from cogarch.tier4_skills.people.camera_sensor import CameraPeopleSensor
    from cogarch.ros.ros2_robot import Ros2Robot, RobotTopics

    d = domain()
    camera, node = dds.DdsNode(d, loopback=True), dds.DdsNode(d, loopback=True)
    sensor = CameraPeopleSensor(CameraPeoplePipeline(models_dir=vision_models))
    robot = Ros2Robot(node, people_sensor=sensor)
    try:
        t = RobotTopics()
        image_w = camera.writer(t.image, "sensor_msgs/msg/Image", "sensor_data")
        depth_w = camera.writer(t.depth, "sensor_msgs/msg/Image", "sensor_data")
        info_w = camera.writer(t.camera_info, "sensor_msgs/msg/CameraInfo", "sensor_data")
        image, _ = three_people_frame()
        depth = np.full(image.shape[:2], 6000, dtype=np.uint16)
        depth[np.any(image != 200, axis=2)] = 2500  # millimetres, as 16UC1 drivers send
        info = messages_used()["sensor_msgs/msg/CameraInfo"]
        info.height, info.width = 480, 640
        info.k = np.array([525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0])
        found: list = []
        deadline = time.monotonic() + 60
        while len(found) < 3:
            assert time.monotonic() < deadline, f"people seen: {found}"
            info_w.write(info)
            depth_w.write(conv.image_msg(depth, 1.0, "camera"))
            time.sleep(0.05)  # depth first: the frame is paired with the newest depth
            image_w.write(conv.image_msg(image, 1.0, "camera"))
            time.sleep(0.1)
            robot.poll(1.0)
            sensor.wait_idle(30)
            found = robot.people_observations() or found
        for obs in found:
            assert 2.2 < float(np.hypot(*obs.position[:2])) < 2.8, obs
    finally:
        robot.close()
        camera.close()


def test_use_sim_time_follows_the_served_simulators_clock(tmp_path, one_room):
    """The mission's RobotClock is the served simulator's time, at whatever pace the
    simulator manages (asked for 4x real time; a loaded machine gives less)."""
    import threading

    from cogarch.ros.sim_time import CLOCK_QOS, RobotClock

    world, server, robot = _served(tmp_path, one_room, rate=4.0)
    clock = RobotClock(robot.node.reader("/clock", "rosgraph_msgs/msg/Clock", CLOCK_QOS),
                       wait=5.0)
    serving = threading.Thread(target=server.serve, kwargs={"duration": 4.0}, daemon=True)
    try:
        server.step()  # the first step compiles the laser's kernels: seconds of silence
        serving.start()
        start = clock.now()
        clock.wait_until(start + 2.0)
        now = clock.now()
        assert start + 2.0 <= now <= world.time + 1e-9  # never ahead of the robot ...
        assert world.time - now < 0.5  # ... and a few steps behind at most
        serving.join(timeout=30)
        assert not serving.is_alive()
        # The robot went quiet: after `silence`, time goes on at wall pace, never backwards.
        before = clock.now()
        time.sleep(clock.silence + 0.3)
        after = clock.now()
        assert before < after < before + 1.0
    finally:
        serving.join(timeout=30)
        robot.close()
        server.node.close()


def test_use_sim_time_without_a_clock_is_one_clear_error():
    from cogarch.ros.sim_time import CLOCK_QOS, RobotClock

    node = dds.DdsNode(domain(), loopback=True)
    try:
        clock = RobotClock(node.reader("/clock", "rosgraph_msgs/msg/Clock", CLOCK_QOS), wait=0.3)
        with pytest.raises(RosError, match="no time on '/clock' within 0.3 s"):
            clock.now()
    finally:
        node.close()


@pytest.mark.slow  # ~80 s at load 12: the arena's world and the mission in one process
def test_the_elevator_mission_on_the_served_challenge_stops_at_its_time_limit(tmp_path):
    """A few seconds of the challenge over DDS (the served arena in a thread): the mission
    reads the data hub, sets off for the elevator and stops at the time limit with that
    reason, leaving the robot standing; the served world's passengers are ticked with it.
    (The whole run: the slow test in test_ros2_e2e.py.)"""
    import threading
    from pathlib import Path

    from cogarch.elevator.remote import run_challenge_on_robot
    from cogarch.elevator.served import served_challenge
    from cogarch.ros.robot_link import RobotLink
    from cogarch.ros.sim_server import SimRobotServer

    challenge = Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge"
    world, behaviour, _config = served_challenge(challenge, seed=0)
    d = domain()
    server = SimRobotServer(world, dds.DdsNode(d, loopback=True), behaviour=behaviour)
    server.step()  # compile the laser's kernels before the mission's watchdog starts
    done = threading.Event()
    serving = threading.Thread(target=server.serve, kwargs={"until": done.is_set}, daemon=True)
    serving.start()
    try:
        result = run_challenge_on_robot(challenge, RobotLink(domain_id=d, loopback=True),
                                        out=tmp_path / "mission", time_limit=6.0)
        # The mission's last command (stand) is on its way when the mission returns: serve
        # on until it arrives (a robot's base would obey it then too), at most 5 s.
        give_up = time.monotonic() + 5.0
        while (world.robot.cmd_v or world.robot.cmd_w) and time.monotonic() < give_up:
            time.sleep(0.05)
    finally:
        done.set()
        serving.join(timeout=30)
        server.node.close()
    assert not result.success
    assert "time limit of 6 s" in result.failure or "did not finish" in result.failure
    states = [s["state"] for s in result.report["states"]]
    assert "get_shop_list" in states and "approach_elevator" in states
    assert result.report["goal_shop"] == "shop_03" and result.report["commands_sent"] >= 1
    assert world.robot.cmd_v == 0.0 and world.robot.cmd_w == 0.0  # left standing
    assert behaviour.clock.now() == pytest.approx(world.time)  # the passengers kept pace
    assert (tmp_path / "mission" / "report.json").is_file()


def _camera_served(tmp_path, room: str, vision_models, **robot_options):
    """A served world with its camera, and an adapter seeing people through the camera."""
    from cogarch.ros.ros2_robot import Ros2Robot
    from cogarch.ros.sim_server import SimRobotServer
    from cogarch.sim.camera import SimCamera
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World
    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline
    from cogarch.tier4_skills.people.camera_sensor import CameraPeopleSensor

    path = tmp_path / "room.yaml"
    path.write_text(room)
    world = World.from_scenario(load_scenario(path), 0)
    d = domain()
    server = SimRobotServer(world, dds.DdsNode(d, loopback=True), camera=SimCamera(),
                            camera_rate_hz=5.0)
    sensor = CameraPeopleSensor(CameraPeoplePipeline(models_dir=vision_models))
    robot = Ros2Robot(dds.DdsNode(d, loopback=True), people_sensor=sensor, **robot_options)
    return world, server, robot


@pytest.mark.slow  # ~40 s: the renderer, the DDS loop and the vision models in one process
def test_people_on_the_served_cameras_frames_reach_the_knowledge_graph(tmp_path, one_room,
                                                                         vision_models):
    """The served simulator renders its camera; the real pipeline (SSDLite, faces, mood, the
    depth torso point) finds the person in the frames that crossed DDS, and the people skill
    puts them in the graph where the simulated person stands."""
    import threading

    from cogarch.clock import PacedClock, SimClock
    from cogarch.ros.ros2_robot import Ros2RobotComponent
    from cogarch.runtime import Runtime
    from cogarch.tier4_skills.people.skill import PERSON_NODE_TYPE, PeopleDetectorSkill

    room = one_room + "people:\n  - {id: alice, position: [2.5, 1.5, 3.14159], mood: positive}\n"
    world, server, robot = _camera_served(tmp_path, room, vision_models)
    stop = threading.Event()
    serving = threading.Thread(target=server.serve, kwargs=dict(until=stop.is_set), daemon=True)
    serving.start()
    try:
        # The mission's time at wall pace, as a mission on a real robot; the tracker keeps a
        # person 10 s between sightings (the pipeline shares this process with the renderer).
        runtime = Runtime(clock=PacedClock(SimClock(0.0)), robot=robot)
        runtime.add(Ros2RobotComponent(waypoints=dict(world.scenario.waypoints), wait=30.0))
        runtime.activate("ros2_robot")  # waits for the camera as well (--people-source camera)
        assert robot.people_sensor_view.frame == "camera_link"  # the camera's own view
        assert robot.people_sensor_view.fov == pytest.approx(math.radians(58.0), abs=1e-3)
        runtime.add(PeopleDetectorSkill(timeout=10.0))
        runtime.activate("people_detector")
        graph = runtime.graph
        deadline = time.monotonic() + 120
        while not graph.nodes(PERSON_NODE_TYPE):
            assert time.monotonic() < deadline, "nobody reached the graph"
            runtime.run(max_ticks=1)
            time.sleep(0.02)
        (person,) = graph.nodes(PERSON_NODE_TYPE)
        x, y, _ = graph.pose2d(person)
        assert math.hypot(x - 2.5, y - 1.5) < 0.3, (x, y)  # the depth torso point, in the map
        node = graph.node(person)
        # A face read is the photo's smile; at 1.5 m the detector's box often stops below the
        # face (docs/ros2.md), so no mood may have been read yet.
        assert node["mood"] == "positive" if node["mood_observed"] else node["mood"] == "neutral"
        assert robot.people_sensor.processed > 0
    finally:
        stop.set()
        serving.join(timeout=30)
        robot.close()
        server.node.close()


def test_a_camera_people_source_without_a_camera_is_one_clear_error(tmp_path, one_room,
                                                                     vision_models):
    world, server, robot = _camera_served(tmp_path, one_room, vision_models)
    server.camera = None  # a robot with a laser but no camera
    try:
        server.publish_map()
        server.publish()
        with pytest.raises(RosError, match=r"no image on '/camera/image_raw' or camera_info .*"
                                           r"people source is 'camera' \(--people-source\)"):
            robot.wait_for_sensing(timeout=1.5)
    finally:
        robot.close()
        server.node.close()


def test_the_people_source_must_match_the_people_sensor():
    from cogarch.ros.ros2_robot import Ros2Robot

    with pytest.raises(RosError, match="unknown people source 'cam'"):
        Ros2Robot(None, people_source="cam")
    with pytest.raises(RosError, match="'camera' needs a camera people sensor"):
        Ros2Robot(None, people_source="camera")
    with pytest.raises(RosError, match="'none' takes no camera people sensor"):
        Ros2Robot(None, people_source="none", people_sensor=object())
