"""Replay a robot's bag through the skills: people detection, tracking and the costmap layers.

``replay_bag("run.mcap", out="out/replay")`` reads a ROS 2 bag (MCAP or rosbag2 sqlite3) or a
ROS 1 ``.bag`` through rosbags, feeds its laser scans, transforms, odometry and (when there are
any) camera images with registered depth to the same components a live run uses — the camera
people pipeline, the people tracker (``people_detector``) and the navigation costmaps with the
social layer (the paper's mood method by default) — on a clock that follows the bag's time,
and writes a new ROS 2 MCAP bag with the original topics plus ``/people`` and both costmaps,
``trajectory.png`` (the robot's path and the people tracked) and ``summary.json`` (people
seen, their tracks, moods over time).

Without ``map -> odom`` in the bag the robot is localised by odometry alone (``map -> odom``
is the identity); without depth images people cannot be placed in 3D and none are tracked.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.components import Component
from cogarch.robot import LaserScan, Utterance
from cogarch.ros import conversions as conv
from cogarch.ros.messages import RosError, encode, to_ros_name, typestore
from cogarch.ros.run_topics import Topic
from cogarch.observations import PersonObservation

#: The topics the replay computes and adds to the output bag.
DERIVED_TOPICS = ("/people", "/people/poses", "/global_costmap/costmap",
                  "/local_costmap/costmap")
#: Where an input topic of the same name as a computed one goes in the output bag.
RECORDED_PREFIX = "/recorded"


@dataclass(frozen=True)
class ReplayTopics:
    """Which input topics hold what (ROS defaults; every one may be absent from the bag)."""

    scan: str = "/scan"
    odom: str = "/odom"
    tf: str = "/tf"
    tf_static: str = "/tf_static"
    map: str = "/map"
    image: str = "/camera/image_raw"
    depth: str = "/camera/depth/image_raw"
    camera_info: str = "/camera/camera_info"


@dataclass
class ReplayResult:
    """What a replay gives back: the summary written and the files."""

    summary: dict[str, Any]
    files: dict[str, str] = field(default_factory=dict)
    runtime: Any = None


class ReplayRobot:
    """A RobotAdapter whose sensors are the bag: the newest scan, people from camera frames.

    Commands and speech go nowhere (the bag's robot already moved and spoke).
    """

    def __init__(self, base_frame: str = "base_link", radius: float = 0.3,
                 pipeline: Any = None) -> None:
        self.base_frame = base_frame
        self.radius = radius
        self.pipeline = pipeline
        self.scan: LaserScan | None = None
        self.intrinsics: Any = None
        self.camera_frame_id = ""
        self.frames_processed = 0
        self._image: tuple[np.ndarray, float, str] | None = None
        self._depth: tuple[np.ndarray, float] | None = None

    def send_velocity(self, linear: float, angular: float) -> None:
        pass

    def laser_scan(self) -> LaserScan | None:
        return self.scan

    def say(self, text: str, to: str | None = None) -> None:
        pass

    def heard(self) -> list[Utterance]:
        return []

    def camera(self, image: np.ndarray, t: float, frame_id: str) -> None:
        self._image = (image, t, frame_id)

    def depth(self, depth: np.ndarray, t: float) -> None:
        from cogarch.tier4_skills.people.projection import depth_in_metres

        self._depth = (depth_in_metres(depth), t)

    def people_observations(self) -> list[PersonObservation]:
        """People in the newest camera frame (once per frame), in the camera's optical frame."""
        if self._image is None or self.pipeline is None:
            return []
        image, t, frame_id = self._image
        self._image = None
        depth = None
        if self._depth is not None and self.intrinsics is not None \
                and self._depth[0].shape[:2] == image.shape[:2]:
            depth = self._depth[0]
        detections = self.pipeline.detect(image, depth, self.intrinsics if depth is not None
                                          else None)
        self.frames_processed += 1
        self.camera_frame_id = frame_id
        out = []
        for d in detections:
            if d.position is None:
                continue
            x, y, z = d.position  # the pipeline's camera body frame; back to the optical one
            out.append(PersonObservation(
                position=(-y, -z, x), frame=frame_id, stamp=t, confidence=d.score, mood=d.mood,
                mood_probabilities=d.mood_probabilities, box=d.box,
                facing_robot=d.face is not None))
        return out


class PeopleLog(Component):
    """Samples the tracked people for the summary and the figure (component ``people_log``)."""

    name = "people_log"
    rate_hz = 2.0

    def __init__(self, name: str | None = None) -> None:
        super().__init__(name)
        self.samples: list[tuple[float, list[Any]]] = []
        self.robot: list[tuple[float, float, float]] = []

    def step(self) -> None:
        from cogarch.tier4_skills.navigation.people import people_from_graph

        self.samples.append((self.now, people_from_graph(self.graph)))
        base = getattr(self.runtime.robot, "base_frame", "base_link")
        try:
            x, y, _ = self.graph.pose2d(base, "map")
        except Exception:  # noqa: BLE001 - not localised yet
            return
        self.robot.append((self.now, x, y))


# ------------------------------------------------------------------------------ the bag
def open_bag(path: str | Path) -> Any:
    """An open rosbags AnyReader on a ROS 2 bag (directory or .mcap/.db3) or a ROS 1 .bag.

    Raises:
        RosError: no such bag, or one rosbags cannot read.
    """
    try:
        from rosbags.highlevel import AnyReader
    except ImportError as exc:
        raise RosError(f"replay needs the 'ros' extra: pip install 'cogarch[ros]' ({exc})") \
            from None
    bag = Path(path)
    if not bag.exists():
        raise RosError(f"no bag at {bag}")
    if bag.is_file() and bag.suffix in (".db3", ".mcap") and (bag.parent / "metadata.yaml").is_file():
        bag = bag.parent  # a rosbag2 storage file: open its bag directory
    reader = AnyReader([bag], default_typestore=typestore())
    try:
        reader.open()
    except Exception as exc:  # noqa: BLE001 - rosbags raises its own per format
        raise RosError(f"cannot read the bag {path}: {exc}") from None
    return reader


def _field_map(cls: Any) -> dict[str, str]:
    return {f.name.lower(): f.name for f in dataclasses.fields(cls)}


def to_ros2(msg: Any) -> Any:
    """A ROS 1 message (as rosbags reads it) as the ROS 2 message of the same type.

    Fields match by name, case aside (ROS 1 CameraInfo's ``K`` is ROS 2's ``k``); ROS 1
    fields ROS 2 dropped (``Header.seq``) go away.

    Raises:
        KeyError: the type has no ROS 2 definition, or ROS 2 has a field ROS 1 lacks.
    """
    if not dataclasses.is_dataclass(msg):
        if isinstance(msg, list):
            return [to_ros2(m) for m in msg]
        return msg
    cls = typestore().types[msg.__msgtype__]
    source = {f.name.lower(): getattr(msg, f.name) for f in dataclasses.fields(msg)}
    values = {}
    for lower, name in _field_map(cls).items():
        if lower == "__msgtype__":
            continue
        values[name] = to_ros2(source[lower])
    return cls(**values)


def replay_bag(bag: str | Path, out: str | Path, *, topics: ReplayTopics | None = None,
               method: str = "mood", base_frame: str = "base_link",
               pipeline: Any = None, detect_people: bool = True,
               models_dir: str | Path | None = None, figures: bool = True) -> ReplayResult:
    """Replay ``bag`` through the people and navigation skills; write the outputs in ``out``.

    Args:
        bag: the input bag.
        out: directory for ``replay.mcap``, ``trajectory.png``, ``summary.json``.
        topics: the input topic names (ROS defaults).
        method: the costmaps' social layer: ``mood`` (the paper's), ``lu_smart`` or ``default``.
        base_frame: the robot's base frame in the bag's tf tree.
        pipeline: the camera people pipeline (the default detectors when the bag has images).
        detect_people: run the camera pipeline on the images (False: only copy them).
        models_dir: the vision models cache for the default pipeline.
        figures: draw ``trajectory.png``.

    Raises:
        RosError: an unreadable bag, or one with neither scans nor odometry/tf.
        ModelsMissingError: the bag has images and the vision models are not fetched.
    """
    from cogarch.clock import SimClock
    from cogarch.knowledge_graph.transforms import Transform
    from cogarch.ros.recorder import McapRecorder
    from cogarch.ros.run_topics import RunPublisher
    from cogarch.runtime import Runtime
    from cogarch.tier4_skills.navigation.skill import NavigationSkill
    from cogarch.tier4_skills.people.skill import PeopleDetectorSkill

    topics = topics or ReplayTopics()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    reader = open_bag(bag)
    try:
        present = {c.topic: to_ros_name(c.msgtype) for c in reader.connections}
        if topics.scan not in present and topics.odom not in present and topics.tf not in present:
            raise RosError(f"the bag {bag} has no {topics.scan}, {topics.odom} or {topics.tf} "
                           f"(its topics: {', '.join(sorted(present)) or 'none'}); name yours "
                           "with --scan-topic / --odom-topic / --tf-topic")
        has_images = topics.image in present
        if has_images and detect_people and pipeline is None:
            from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline

            pipeline = CameraPeoplePipeline(models_dir=models_dir)
        robot = ReplayRobot(base_frame, pipeline=pipeline if detect_people else None)
        runtime = Runtime(clock=SimClock(0.0), robot=robot)
        occupancy = _first_map(reader, topics.map)
        navigation = NavigationSkill(occupancy_map=occupancy, base_frame=base_frame,
                                     config={"social_mode": method})
        runtime.add(navigation)
        runtime.add(PeopleDetectorSkill())
        runtime.add(PeopleLog())
        recorder = McapRecorder(out / "replay.mcap")
        # Stamped in the bag's own time, like the topics copied from it.
        publisher = RunPublisher([recorder], only=DERIVED_TOPICS,
                                 time_offset=reader.start_time * 1e-9)
        runtime.add(publisher)

        start = reader.start_time
        tf_frames: set[tuple[str, str]] = set()
        copied: dict[str, int] = {}
        skipped: dict[str, str] = {}
        channels: set[str] = set()
        graph = runtime.graph
        started = odometry_only = False
        for connection, t_ns, raw in reader.messages():
            t = (t_ns - start) * 1e-9
            if t > runtime.clock.now():
                if started:
                    runtime.run(duration=t - runtime.clock.now())
                else:
                    runtime.clock.wait_until(t)
            topic, msgtype = connection.topic, to_ros_name(connection.msgtype)
            msg = reader.deserialize(raw, connection.msgtype)
            if not reader.is2:
                try:
                    msg = to_ros2(msg)
                except (KeyError, TypeError) as exc:
                    skipped.setdefault(topic, f"{msgtype} has no ROS 2 equivalent ({exc})")
                    continue
            # The original topics, unchanged (ROS 1 messages re-encoded as ROS 2); one the
            # replay computes itself (a cogarch recording's /people) keeps its data under
            # RECORDED_PREFIX.
            out_topic = RECORDED_PREFIX + topic if topic in DERIVED_TOPICS else topic
            if out_topic not in channels:
                recorder.add_topic(Topic(out_topic, msgtype,
                                         latched=topic in (topics.map, topics.tf_static)))
                channels.add(out_topic)
            recorder.write_ns(out_topic, bytes(raw) if reader.is2 else encode(msg), t_ns)
            copied[out_topic] = copied.get(out_topic, 0) + 1
            if topic in (topics.tf, topics.tf_static):
                for tr in msg.transforms:
                    parent, child, transform = conv.transform_from_msg(tr)
                    if child in graph.nodes("person"):
                        continue
                    graph.set_transform(parent, child, transform, t)
                    tf_frames.add((parent, child))
            elif topic == topics.odom:
                if (msg.header.frame_id.lstrip("/") or "odom", base_frame) not in tf_frames:
                    x, y, yaw = conv.odometry_from_msg(msg)
                    graph.set_transform(msg.header.frame_id.lstrip("/") or "odom", base_frame,
                                        Transform.from_2d(x, y, yaw), t)
            elif topic == topics.scan:
                robot.scan = conv.scan_from_msg(msg, t)
            elif topic == topics.image:
                image = conv.compressed_image_from_msg(msg) if msgtype.endswith(
                    "CompressedImage") else conv.image_from_msg(msg)
                robot.camera(image, t, msg.header.frame_id.lstrip("/"))
            elif topic == topics.depth:
                depth = conv.compressed_image_from_msg(msg) if msgtype.endswith(
                    "CompressedImage") else conv.image_from_msg(msg)
                robot.depth(depth, t)
            elif topic == topics.camera_info:
                robot.intrinsics = conv.camera_intrinsics_from_msg(msg)
            if not started:
                if not _connected(graph, base_frame) and _connected(graph, base_frame, "odom") \
                        and graph.parent_frame("odom") is None:
                    # Nobody localises the robot in the bag: odometry is the map.
                    graph.set_transform("map", "odom", Transform.identity(), None)
                    odometry_only = True
                if _connected(graph, base_frame):
                    for name in ("navigation", "people_detector", "people_log", publisher.name):
                        runtime.activate(name)
                    started = True
        end = (reader.end_time - start) * 1e-9
        if started:
            runtime.run(duration=max(0.0, end - runtime.clock.now()) + 1e-6)
            publisher.step()
            runtime.components["people_log"].step()  # the bag's last moment too
        recorder.close()
    finally:
        reader.close()
    log = runtime.components["people_log"]
    summary = _summary(bag, end, copied, skipped, publisher.counts, log, robot, started, method)
    summary["map_from_odometry_only"] = odometry_only
    files = {"bag": str(out / "replay.mcap"), "summary": str(out / "summary.json")}
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    if figures:
        files["trajectory"] = str(draw_replay(log, occupancy, out / "trajectory.png",
                                              f"replay of {Path(bag).name} ({method})"))
    return ReplayResult(summary, files, runtime)


def _first_map(reader: Any, topic: str) -> Any:
    for connection in reader.connections:
        if connection.topic == topic:
            for c, _, raw in reader.messages(connections=[connection]):
                msg = reader.deserialize(raw, c.msgtype)
                return conv.occupancy_map_from_msg(msg if reader.is2 else to_ros2(msg), topic)
    return None


def _connected(graph: Any, base: str, frame: str = "map") -> bool:
    try:
        graph.pose2d(base, frame)
    except Exception:  # noqa: BLE001 - not in one tree yet
        return False
    return True


def _summary(bag: Any, duration: float, copied: dict[str, int], skipped: dict[str, str],
             derived: dict[str, int], log: PeopleLog, robot: ReplayRobot, started: bool,
             method: str) -> dict[str, Any]:
    tracks: dict[str, dict[str, Any]] = {}
    moods_over_time = []
    for t, people in log.samples:
        counts = {"positive": 0, "neutral": 0, "negative": 0}
        for p in people:
            counts[p.mood] = counts.get(p.mood, 0) + 1
            track = tracks.setdefault(p.id, {"id": p.id, "first_seen": round(t, 3),
                                             "moods": [], "path": []})
            track["last_seen"] = round(t, 3)
            if not track["moods"] or track["moods"][-1][1] != p.mood:
                track["moods"].append([round(t, 3), p.mood])
            track["path"].append([round(t, 3), round(p.x, 3), round(p.y, 3)])
        moods_over_time.append({"time": round(t, 3), **counts})
    distance = sum(math.hypot(b[1] - a[1], b[2] - a[2]) for a, b in zip(log.robot, log.robot[1:]))
    return {
        "bag": str(bag), "duration_s": round(duration, 3), "method": method,
        "localised": started, "camera_frames_processed": robot.frames_processed,
        "people_seen": len(tracks), "tracks": list(tracks.values()),
        "moods_over_time": moods_over_time,
        "robot_distance_m": round(distance, 3),
        "topics_copied": dict(sorted(copied.items())),
        "topics_not_copied": skipped,
        "topics_added": {k: v for k, v in sorted(derived.items())},
    }


def draw_replay(log: PeopleLog, occupancy: Any, path: Path, title: str) -> Path:
    """The robot's path and each tracked person's, coloured by the mood last read."""
    from cogarch.evaluation.plots import _pyplot
    from cogarch.ros.conversions import MOOD_COLOURS

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 6), dpi=110)
    if occupancy is not None:
        w, h = occupancy.size_m
        ox, oy = occupancy.origin[:2]
        shown = np.where(occupancy.data < 0, 0.8, 1.0 - occupancy.data / 100.0)
        ax.imshow(shown, origin="lower", cmap="gray", vmin=0, vmax=1,
                  extent=(ox, ox + w, oy, oy + h))
    if log.robot:
        xy = np.array([(x, y) for _, x, y in log.robot])
        ax.plot(xy[:, 0], xy[:, 1], color="#1f77b4", lw=1.8, label="robot")
        ax.plot(*xy[0], "o", color="#1f77b4")
    paths: dict[str, list[tuple[float, float, str]]] = {}
    for _, people in log.samples:
        for p in people:
            paths.setdefault(p.id, []).append((p.x, p.y, p.mood))
    for pid, points in paths.items():
        mood = points[-1][2]
        colour = MOOD_COLOURS.get(mood, MOOD_COLOURS["neutral"])[:3]
        xy = np.array([(x, y) for x, y, _ in points])
        ax.plot(xy[:, 0], xy[:, 1], ".", ms=3, color=colour)
        ax.annotate(f"{pid} ({mood})", xy[-1], fontsize=7, color=colour)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{title}: {len(paths)} people tracked", fontsize=10)
    if log.robot:
        ax.legend(loc="upper right", fontsize=7)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return path


__all__ = ["ReplayTopics", "ReplayResult", "ReplayRobot", "replay_bag", "open_bag", "to_ros2"]
