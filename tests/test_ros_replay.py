"""`cogarch replay`: bags written by rosbags (not cogarch's recorder) replayed through the skills."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags")
pytest.importorskip("mcap")

from cogarch.cli import main  # noqa: E402
from people_support import vision_models  # noqa: E402,F401

REPO = Path(__file__).resolve().parents[1]
EXP2 = REPO / "examples" / "paper_experiments" / "exp2_three_moods.yaml"
START_NS = 1_700_000_000_000_000_000  # a real robot's clock, far from 0


def simulated_drive(seconds: float = 4.0):
    """Ten scans, odometry poses and map -> odom corrections a second from the simulator,
    the robot driving forward while turning a little; and the world."""
    from cogarch.sim.scenario import load_scenario
    from cogarch.sim.world import World

    world = World.from_scenario(load_scenario(EXP2), seed=0)
    frames = []
    for k in range(int(seconds * 10)):
        world.robot.command(0.4, 0.1)
        world.advance_to(0.1 * (k + 1))
        robot = world.robot
        frames.append((0.1 * (k + 1), world.laser_scan(), robot.odom_pose,
                       (robot.x, robot.y, robot.yaw)))
    return world, frames


def _ros2_messages(store, world, frames):
    """(topic, type, t_ns, message) of a ROS 2 bag built from the simulator's data."""
    from cogarch.knowledge_graph.transforms import Transform

    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]

    def hdr(t_ns: int, frame: str):
        return Header(stamp=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id=frame)

    def tf(t_ns, parent, child, transform):
        x, y, z = transform.translation
        qx, qy, qz, qw = transform.quaternion
        return T["geometry_msgs/msg/TransformStamped"](
            header=hdr(t_ns, parent), child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](
                translation=T["geometry_msgs/msg/Vector3"](x=x, y=y, z=z),
                rotation=T["geometry_msgs/msg/Quaternion"](x=qx, y=qy, z=qz, w=qw)))

    out = []
    occupancy = world.occupancy_map
    meta = T["nav_msgs/msg/MapMetaData"](
        map_load_time=Time(sec=0, nanosec=0), resolution=occupancy.resolution,
        width=occupancy.width, height=occupancy.height,
        origin=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=occupancy.origin[0], y=occupancy.origin[1],
                                                  z=0.0),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)))
    out.append(("/map", "nav_msgs/msg/OccupancyGrid", START_NS, T["nav_msgs/msg/OccupancyGrid"](
        header=hdr(START_NS, "map"), info=meta, data=occupancy.data.reshape(-1).copy())))
    for t, scan, odom, pose in frames:
        t_ns = START_NS + int(round(t * 1e9))
        odom_base = Transform.from_2d(*odom)
        map_odom = Transform.from_2d(*pose) * odom_base.inverse()
        out.append(("/tf", "tf2_msgs/msg/TFMessage", t_ns, T["tf2_msgs/msg/TFMessage"](
            transforms=[tf(t_ns, "map", "odom", map_odom),
                        tf(t_ns, "odom", "base_link", odom_base)])))
        ranges = np.where(np.isfinite(scan.ranges), scan.ranges, np.inf).astype(np.float32)
        out.append(("/scan", "sensor_msgs/msg/LaserScan", t_ns, T["sensor_msgs/msg/LaserScan"](
            header=hdr(t_ns, "base_link"), angle_min=scan.angle_min,
            angle_max=scan.angle_min + scan.angle_increment * (len(ranges) - 1),
            angle_increment=scan.angle_increment, time_increment=0.0, scan_time=0.1,
            range_min=scan.range_min, range_max=scan.range_max, ranges=ranges,
            intensities=np.zeros(0, dtype=np.float32))))
    return out


def write_ros2_bag(path: Path, storage: str) -> tuple[object, list]:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS2_HUMBLE)
    world, frames = simulated_drive()
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    with Writer(path, version=8, storage_plugin=plugin) as writer:
        connections = {}
        for topic, msgtype, t_ns, msg in _ros2_messages(store, world, frames):
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(connections[topic], t_ns, store.serialize_cdr(msg, msgtype))
    return world, frames


def write_ros1_bag(path: Path) -> tuple[object, list]:
    """The same drive as a ROS 1 bag: scans and tf (ROS 1 headers have a seq)."""
    from rosbags.rosbag1 import Writer
    from rosbags.typesys import Stores, get_typestore

    from rosbags.typesys import get_types_from_msg

    store1 = get_typestore(Stores.ROS1_NOETIC)
    if "tf2_msgs/msg/TFMessage" not in store1.types:  # noetic's tf2_msgs, as its .msg says
        store1.register(get_types_from_msg("geometry_msgs/TransformStamped[] transforms",
                                           "tf2_msgs/msg/TFMessage"))
    store2 = get_typestore(Stores.ROS2_HUMBLE)
    world, frames = simulated_drive()
    with Writer(path) as writer:
        connections = {}
        for topic, msgtype, t_ns, msg in _ros2_messages(store2, world, frames):
            msg1 = _as_ros1(store1, msg)
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store1)
            writer.write(connections[topic], t_ns, store1.serialize_ros1(msg1, msgtype))
    return world, frames


def _as_ros1(store1, msg):
    import dataclasses

    if isinstance(msg, list):
        return [_as_ros1(store1, m) for m in msg]
    if not dataclasses.is_dataclass(msg):
        return msg
    cls = store1.types[msg.__msgtype__]
    values = {f.name: _as_ros1(store1, getattr(msg, f.name)) for f in dataclasses.fields(msg)
              if f.name != "__msgtype__"}
    if msg.__msgtype__ == "std_msgs/msg/Header":
        values["seq"] = 0
    return cls(**values)


def read_back(path: Path) -> dict[str, list]:
    """The replay's output bag, read by mcap_ros2 (decoding from the schema text in it)."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory

    out: dict[str, list] = {}
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, message, decoded in reader.iter_decoded_messages():
            out.setdefault(channel.topic, []).append((message.log_time, decoded))
    return out


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_a_rosbag2_bag_replays_into_costmaps_and_a_summary(tmp_path, storage):
    bag = tmp_path / f"drive_{storage}"
    world, frames = write_ros2_bag(bag, storage)
    out = tmp_path / "out"
    assert main(["replay", str(bag), "--out", str(out)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["localised"] and summary["method"] == "mood"
    assert summary["topics_copied"] == {"/map": 1, "/scan": len(frames), "/tf": len(frames)}
    assert summary["people_seen"] == 0  # no camera: nobody to see
    # The robot's path as the replay saw it through tf, against the simulator's.
    truth = sum(math.dist(a[3][:2], b[3][:2]) for a, b in zip(frames, frames[1:]))
    assert summary["robot_distance_m"] == pytest.approx(truth, rel=0.1)
    assert (out / "trajectory.png").stat().st_size > 0
    back = read_back(out / "replay.mcap")
    assert len(back["/scan"]) == len(frames) and len(back["/tf"]) == len(frames)
    assert back["/scan"][0][0] == START_NS + 100_000_000  # original log times kept
    local = back["/local_costmap/costmap"]
    assert local and all(START_NS <= t <= START_NS + 5 * 10**9 for t, _ in local)
    grid = np.asarray(local[-1][1].data, dtype=np.int8)
    assert (grid == 100).any(), "the scans' walls are lethal in the local costmap"
    assert back["/global_costmap/costmap"][-1][1].info.width == world.occupancy_map.width


def test_a_ros1_bag_replays_as_ros2(tmp_path):
    bag = tmp_path / "drive.bag"
    _, frames = write_ros1_bag(bag)
    out = tmp_path / "out"
    assert main(["replay", str(bag), "--out", str(out)]) == 0
    back = read_back(out / "replay.mcap")
    scan = back["/scan"][3][1]
    assert scan.header.frame_id == "base_link"
    assert np.allclose(np.asarray(scan.ranges, dtype=np.float64)[np.isfinite(frames[3][1].ranges)],
                       frames[3][1].ranges[np.isfinite(frames[3][1].ranges)], atol=1e-5)
    assert back["/local_costmap/costmap"]


def test_topic_names_are_options_and_a_bag_without_them_is_one_clear_error(tmp_path, capsys):
    bag = tmp_path / "drive"
    write_ros2_bag(bag, "mcap")
    assert main(["replay", str(bag), "--out", str(tmp_path / "o"), "--scan-topic", "/base_scan",
                 "--tf-topic", "/tf_robot", "--odom-topic", "/wheel_odom"]) == 2
    err = capsys.readouterr().err
    assert "has no /base_scan, /wheel_odom or /tf_robot" in err and "/scan" in err
    assert main(["replay", str(tmp_path / "nothing.mcap")]) == 2
    assert "no bag at" in capsys.readouterr().err


def write_camera_bag(path: Path, frames: int = 8) -> None:
    """A robot standing still, its head camera 1.2 m up facing forward, seeing three people
    (scikit-image's astronaut, three times) 2.5 m away: rgb8 images, 16UC1 depth in mm,
    CameraInfo and the camera's static transforms, written through rosbags."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys import Stores, get_typestore

    from people_support import three_people_frame

    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types
    Time, Header = T["builtin_interfaces/msg/Time"], T["std_msgs/msg/Header"]
    V3, Q = T["geometry_msgs/msg/Vector3"], T["geometry_msgs/msg/Quaternion"]

    def hdr(t_ns, frame):
        return Header(stamp=Time(sec=t_ns // 10**9, nanosec=t_ns % 10**9), frame_id=frame)

    def tf(t_ns, parent, child, xyz, q):
        return T["geometry_msgs/msg/TransformStamped"](
            header=hdr(t_ns, parent), child_frame_id=child,
            transform=T["geometry_msgs/msg/Transform"](translation=V3(x=xyz[0], y=xyz[1],
                                                                      z=xyz[2]),
                                                       rotation=Q(x=q[0], y=q[1], z=q[2], w=q[3])))

    image, lefts = three_people_frame()
    depth = np.full(image.shape[:2], 6000, dtype=np.uint16)
    depth[np.any(image != 200, axis=2)] = 2500  # the people stand 2.5 m away
    k = [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]
    info = T["sensor_msgs/msg/CameraInfo"](
        header=hdr(START_NS, "camera_optical"), height=480, width=640, distortion_model="",
        d=np.zeros(0), k=np.array(k), r=np.eye(3).reshape(-1),
        p=np.array([525.0, 0, 319.5, 0, 0, 525.0, 239.5, 0, 0, 0, 1, 0]), binning_x=0,
        binning_y=0, roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0,
                                                                width=0, do_rectify=False))
    # REP 103 optical frame: z forward, x right, y down.
    optical = (-0.5, 0.5, -0.5, 0.5)
    messages = [("/tf_static", "tf2_msgs/msg/TFMessage", START_NS, T["tf2_msgs/msg/TFMessage"](
        transforms=[tf(START_NS, "base_link", "camera_optical", (0.0, 0.0, 1.2), optical)]))]
    for i in range(frames):
        t_ns = START_NS + i * 200_000_000
        messages.append(("/tf", "tf2_msgs/msg/TFMessage", t_ns, T["tf2_msgs/msg/TFMessage"](
            transforms=[tf(t_ns, "map", "odom", (0, 0, 0), (0, 0, 0, 1)),
                        tf(t_ns, "odom", "base_link", (1.0, 2.0, 0), (0, 0, 0, 1))])))
        messages.append(("/camera/camera_info", "sensor_msgs/msg/CameraInfo", t_ns, info))
        messages.append(("/camera/image_raw", "sensor_msgs/msg/Image", t_ns, T["sensor_msgs/msg/Image"](
            header=hdr(t_ns, "camera_optical"), height=480, width=640, encoding="rgb8",
            is_bigendian=0, step=640 * 3, data=image.reshape(-1).copy())))
        messages.append(("/camera/depth/image_raw", "sensor_msgs/msg/Image", t_ns, T["sensor_msgs/msg/Image"](
            header=hdr(t_ns, "camera_optical"), height=480, width=640, encoding="16UC1",
            is_bigendian=0, step=640 * 2, data=depth.view(np.uint8).reshape(-1).copy())))
    with Writer(path, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        connections = {}
        for topic, msgtype, t_ns, msg in messages:
            if topic not in connections:
                connections[topic] = writer.add_connection(topic, msgtype, typestore=store)
            writer.write(connections[topic], t_ns, store.serialize_cdr(msg, msgtype))


def test_camera_frames_of_real_photos_give_tracked_people_with_moods(tmp_path, vision_models):
    bag = tmp_path / "camera"
    write_camera_bag(bag)
    out = tmp_path / "out"
    assert main(["replay", str(bag), "--out", str(out), "--models-dir", str(vision_models)]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["camera_frames_processed"] >= 6
    assert summary["people_seen"] == 3, summary["tracks"]
    for track in summary["tracks"]:
        _, x, y = track["path"][-1]
        # 2.5 m in front of the robot at (1, 2), within the camera's view.
        assert 3.2 < x < 3.8 and abs(y - 2.0) < 1.5, track
        assert track["moods"][-1][1] == "positive"  # the astronaut smiles
    back = read_back(out / "replay.mcap")
    assert len(back["/camera/image_raw"]) == 8
    last = back["/people"][-1][1]
    zones = [m for m in last.markers if m.ns == "personal_zone"]
    assert len(zones) == 3 and all(m.scale.x == pytest.approx(1.2) for m in zones)
