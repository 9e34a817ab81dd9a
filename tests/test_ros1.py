"""ROS 1 through rospy (Debian's python3-rospy, in the system interpreter): messages as ROS 1's
own classes read them, the adapter against the simulator served through a real rosmaster, and
(slow) a mission to success with a bag written by rosbag read back by ``cogarch replay``."""

from __future__ import annotations

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("rosbags", reason="ROS message types need rosbags (the ros extra)")

from cogarch.ros.ros1_robot import BRIDGE, ros1_python, rospy_available  # noqa: E402

_WHY = rospy_available() or (None if shutil.which("rosmaster") else "no rosmaster on PATH")
pytestmark = pytest.mark.skipif(_WHY is not None, reason=f"ROS 1: {_WHY}")

ROOT = Path(__file__).resolve().parents[1]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def rosmaster(monkeypatch):
    """A real rosmaster on a free loopback port; ROS_MASTER_URI and ROS_IP point at it."""
    port = _free_port()
    uri = f"http://127.0.0.1:{port}"
    monkeypatch.setenv("ROS_MASTER_URI", uri)
    monkeypatch.setenv("ROS_IP", "127.0.0.1")  # rospy then binds to loopback only
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    master = subprocess.Popen(["rosmaster", "--core", "-p", str(port)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 20
    while True:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                break
        assert master.poll() is None and time.monotonic() < deadline, "rosmaster did not start"
        time.sleep(0.1)
    yield uri
    master.terminate()
    master.wait(timeout=10)


def test_ros1_bytes_are_what_rospy_reads_and_writes():
    """Each ROS 2 message used, turned into ROS 1 bytes, deserialises with Debian's message
    class and serialises back to the same bytes (ROS 1's own layout, md5 checked by rospy)."""
    from test_ros2_dds import messages_used

    from cogarch.ros.ros1_robot import (BRIDGE, _definition, ros1_message, ros1_typestore,
                                        ros2_message)

    payloads = {}
    for name, message in messages_used().items():
        ros_type = message.__msgtype__
        data = bytes(ros1_typestore().serialize_ros1(ros1_message(message), ros_type))
        # cogarch_msgs: the class the bridge builds from the definition (genpy), no package
        payloads[name] = (ros_type.replace("/msg/", "/"), data.hex(), _definition(ros_type))
        back = ros2_message(ros1_typestore().deserialize_ros1(data, ros_type), ros_type)
        if "CameraInfo" not in name and "Marker" not in name:  # fields only ROS 2 has
            from cogarch.ros.messages import encode

            assert encode(back) == encode(message), name
    script = (
        "import io, json, sys\n"
        f"sys.path.insert(0, {str(BRIDGE.parent)!r})\n"
        "from ros1_bridge import _message_class\n"
        "out = {}\n"
        "for name, (t, hexdata, definition) in json.load(sys.stdin).items():\n"
        "    m = _message_class(t, definition)()\n"
        "    m.deserialize(bytes.fromhex(hexdata))\n"
        "    b = io.BytesIO(); m.serialize(b)\n"
        "    out[name] = b.getvalue().hex() == hexdata\n"
        "print(json.dumps(out))\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    done = subprocess.run([ros1_python(), "-c", script], input=json.dumps(payloads),
                          capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 0, done.stderr
    same = json.loads(done.stdout)
    assert same == {name: True for name in payloads}


def test_the_adapter_drives_the_simulator_served_through_rospy(tmp_path, rosmaster, one_room):

    from cogarch.ros.ros1_robot import Ros1Node
    from cogarch.ros.ros2_robot import Ros2Robot
    from cogarch.ros.sim_server import SimRobotServer
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World

    path = tmp_path / "room.yaml"
    path.write_text(one_room)
    world = World.from_scenario(load_scenario(path), 0)
    server_node, robot_node = Ros1Node("r1", name="test_sim"), None
    try:
        server = SimRobotServer(world, server_node)
        server.publish_map()  # latched: the adapter joins later and still gets it
        robot_node = Ros1Node("r1", name="test_robot")
        robot = Ros2Robot(robot_node, sensor_timeout=1.0)
        occupancy = robot.occupancy_map(timeout=20.0)
        assert occupancy.data.shape == world.occupancy_map.data.shape
        deadline = time.monotonic() + 30
        while robot.laser_scan() is None or robot.odometry is None:
            assert time.monotonic() < deadline, "no scan or odometry through rospy"
            server.step()
            robot.poll(world.time)
            time.sleep(0.02)
        assert {(p, c) for p, c, _ in robot.take_transforms()} >= {("odom", "base_link")}
        deadline = time.monotonic() + 30
        while world.robot.cmd_v != pytest.approx(0.3):
            assert time.monotonic() < deadline, "cmd_vel did not arrive through rospy"
            # Sent again each step, as navigation does: ROS 1 drops what a publisher sends
            # before the subscriber's connection is up.
            robot.send_velocity(0.3, 0.0)
            server.step()
            time.sleep(0.02)
        assert "/r1/cmd_vel" in [w.topic for w in (robot._cmd_vel,)]
    finally:
        if robot_node is not None:
            robot_node.close()
        server_node.close()


def test_without_a_master_the_bridge_is_one_clear_error(monkeypatch):
    from cogarch.ros.messages import RosError
    from cogarch.ros.ros1_robot import Ros1Node

    with pytest.raises(RosError, match="did not reach the master"):
        Ros1Node(master_uri=f"http://127.0.0.1:{_free_port()}", wait=3.0)


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(ROOT)
    return env


@pytest.mark.slow  # ~1-2 min: three processes through a rosmaster, a 3.5 m drive at real time
def test_a_mission_over_ros1_succeeds_and_its_rosbag_replays(tmp_path, rosmaster, one_room,
                                                             to_desk_mission):

    from cogarch.cli import main

    mission, scenario = tmp_path / "mission.yaml", tmp_path / "room.yaml"
    mission.write_text(to_desk_mission)
    scenario.write_text(one_room)
    bag = tmp_path / "run.bag"
    system_env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    recorder = subprocess.Popen(
        [ros1_python(), str(BRIDGE), "--record", str(bag), "/scan:sensor_msgs/LaserScan",
         "/odom:nav_msgs/Odometry", "/tf:tf2_msgs/TFMessage", "/cmd_vel:geometry_msgs/Twist"],
        env=system_env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    server = subprocess.Popen(
        [sys.executable, "-m", "cogarch", "sim", str(scenario), "--ros1", "--time-limit", "600",
         "--out", str(tmp_path / "served")], env=_env(), stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT, text=True)
    try:
        run = subprocess.run(
            [sys.executable, "-m", "cogarch", "mission", str(mission), "--scenario",
             str(scenario), "--adapter", "ros1", "--time-limit", "90", "--quiet"],
            env=_env(), capture_output=True, text=True, timeout=300)
    finally:
        server.send_signal(signal.SIGTERM)
        log, _ = server.communicate(timeout=30)
        recorder.send_signal(signal.SIGTERM)
        recorded, errors = recorder.communicate(timeout=30)
    assert run.returncode == 0 and run.stdout.startswith("outcome: succeeded"), \
        run.stdout + run.stderr
    assert server.returncode == 0, log
    served = json.loads((tmp_path / "served" / "served.json").read_text())
    assert abs(served["pose"][0] - 4.5) < 0.3 and served["collisions"] == 0
    counts = json.loads(recorded.strip().splitlines()[-1])
    assert counts.get("/scan", 0) > 10 and counts.get("/cmd_vel", 0) > 10, recorded + errors
    # The bag rosbag wrote, read back by the project's replay.
    out = tmp_path / "replay"
    assert main(["replay", str(bag), "--out", str(out), "--no-people-detection"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["topics_copied"]["/scan"] == counts["/scan"]
    assert summary["robot_distance_m"] > 3.0  # the drive to the desk, from the bag's tf


@pytest.mark.slow  # ~5 min: the served challenge through a rosmaster at real time (10 if rerun)
def test_the_elevator_challenge_over_ros1_succeeds(tmp_path, rosmaster):
    """The elevator challenge (seed 0) served through rospy and run with ``--robot ros1``:
    speech with speakers and the people sensor's detections cross ROS 1 as cogarch_msgs
    (classes the bridges build from the definitions), and the mission succeeds (run once more
    if it did not, see tests/served_challenge.py: real time is not deterministic)."""
    from served_challenge import serve_and_run, why

    done = serve_and_run(tmp_path, ["--ros1"], ["--robot", "ros1"], environ=_env(),
                         ok=lambda run: run.stdout.startswith("mission outcome: succeeded"))
    run, served, report = done.run, done.served, done.report
    assert run.returncode == 0 and run.stdout.startswith("mission outcome: succeeded"), \
        why(run, report, served) + "\n" + run.stderr[-2000:]
    assert served["end_reached"] and served["collisions"] == 0, served
    print(f"\nelevator over ROS 1: {report['mission_outcome']} in {report['sim_time_s']:.1f} s "
          f"mission time ({report['wall_time_s']:.0f} s wall), {report['replans']} replans, "
          f"run {done.attempts}")
