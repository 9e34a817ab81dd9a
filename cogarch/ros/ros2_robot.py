"""A real ROS 2 robot behind the RobotAdapter interface, over DDS (no ROS installation needed).

:class:`Ros2Robot` subscribes to the robot's topics and publishes the commands, with ROS 2's
names, types and QoS (:mod:`cogarch.ros.dds`); :class:`Ros2RobotComponent` takes what arrived
once per tick on the runtime's thread (no callbacks racing the components) and keeps the
knowledge graph's transform arcs up to date from ``/tf`` and ``/tf_static`` (and from ``/odom``
when no transform gives ``odom -> base_link``). It also publishes what the robot sees and plans
for ROS tools: the people (MarkerArray and PoseArray), both costmaps and the global plan
(through the bag recorder's :class:`~cogarch.ros.run_topics.RunPublisher`).

Topics, all settings (:class:`RobotTopics`), relative names resolve in the namespace:

====================  ===========================  ==================  =========
topic                 type                         QoS                 direction
====================  ===========================  ==================  =========
scan                  sensor_msgs/LaserScan        sensor data         in
odom                  nav_msgs/Odometry            sensor data         in
/tf, /tf_static       tf2_msgs/TFMessage           tf / latched        in
map                   nav_msgs/OccupancyGrid       latched             in
camera image, depth   sensor_msgs/Image            sensor data         in
camera_info           sensor_msgs/CameraInfo       sensor data         in
heard                 std_msgs/String              default             in
speech/heard          cogarch_msgs/Utterance       default             in
people/observations   cogarch_msgs/PersonObs.Array sensor data         in (no camera)
people/names          cogarch_msgs/PersonObs.Array default             in
cmd_vel               geometry_msgs/Twist          default (reliable)  out
say                   std_msgs/String              default             out
speech/said           cogarch_msgs/Utterance       default             out
people, people/poses  MarkerArray, PoseArray       default             out
costmaps, plan        OccupancyGrid, Path          latched / default   out
====================  ===========================  ==================  =========

(``/tf`` and ``/tf_static`` are absolute, as tf2 keeps them outside a robot's namespace
unless remapped.) Sensor readers are best effort, which matches reliable publishers too.

A robot that stops publishing is noticed: :meth:`Ros2Robot.sensing_stale` names the topic
that has been silent for longer than ``sensor_timeout`` (wall seconds), and the navigation
skill then stops the base and fails its goal with that reason.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from cogarch.components import Component
from cogarch.observations import PersonObservation
from cogarch.robot import LaserScan, Utterance
from cogarch.ros import conversions as conv
from cogarch.ros.messages import RosError, decode, seconds, string

#: Where a mission's people come from on a ROS robot: its camera through the camera people
#: pipeline, a people node's detections on ``people_observations``, or nowhere.
PEOPLE_SOURCES = ("camera", "observations", "none")

#: Seconds without a scan or odometry after which the robot counts as silent.
DEFAULT_SENSOR_TIMEOUT = 1.0


@dataclass(frozen=True)
class RobotTopics:
    """The ROS topic names the adapter uses (remap by changing them)."""

    scan: str = "scan"
    odom: str = "odom"
    tf: str = "/tf"
    tf_static: str = "/tf_static"
    map: str = "map"
    image: str = "camera/image_raw"
    depth: str = "camera/depth/image_raw"
    camera_info: str = "camera/camera_info"
    cmd_vel: str = "cmd_vel"
    say: str = "say"
    heard: str = "heard"
    #: cogarch_msgs beside say / heard: who spoke, whom the robot meant (cogarch.ros.cogarch_msgs)
    speech_said: str = "speech/said"
    speech_heard: str = "speech/heard"
    #: a people sensor's detections (cogarch_msgs/PersonObservationArray), e.g. the served
    #: simulator's, and the names a recogniser gives the people on the robot's floor
    people_observations: str = "people/observations"
    people_names: str = "people/names"
    people: str = "people"
    people_poses: str = "people/poses"
    global_costmap: str = "global_costmap/costmap"
    local_costmap: str = "local_costmap/costmap"
    plan: str = "plan"

    def with_overrides(self, overrides: dict[str, str]) -> RobotTopics:
        """These topics with some renamed (``{"scan": "/base_scan"}``).

        Raises:
            RosError: a key that is not a topic setting.
        """
        known = [f.name for f in fields(self)]
        for key in overrides:
            if key not in known:
                raise RosError(f"unknown robot topic setting '{key}' (known: {', '.join(known)})")
        return replace(self, **overrides)


class Ros2Robot:
    """A RobotAdapter for a ROS 2 robot reached over DDS.

    Args:
        node: the DDS node (domain, namespace) of this process.
        topics: the topic names.
        base_frame: the robot's base frame (REP 105 ``base_link``).
        radius: the robot's footprint radius (m), for navigation.
        sensor_timeout: wall seconds of silence on scan or odometry that make
            :meth:`sensing_stale` report.
        people_sensor: turns camera frames into people (a
            :class:`~cogarch.tier4_skills.people.camera_sensor.CameraPeopleSensor`); without
            it, image topics are not subscribed and the people are those a people sensor
            publishes on ``people_observations`` (the served simulator's).
        people_sensor_view: the people sensor's view
            (:class:`~cogarch.tier4_skills.people.field_of_view.SensorView`), for the tracker.
            With a camera people sensor and no view given, the camera's (from the first
            camera_info and image).
        people_source: where people come from, one of :data:`PEOPLE_SOURCES`: ``camera``
            (needs ``people_sensor``), ``observations`` (a people node's
            ``people_observations``) or ``none``. :meth:`wait_for_sensing` waits for the
            chosen source too and names it when it stays silent. Default: ``camera`` with a
            people sensor, else ``observations``.

    Speech: :meth:`say` writes the text on ``say`` (std_msgs/String, for a text-to-speech
    node) and, just before it, on ``speech_said`` as a cogarch_msgs/Utterance with whom it is
    meant for (a name the robot heard them as, or the map point its voice is aimed at:
    :meth:`aim_speech`). Heard speech comes from ``heard`` (std_msgs/String: no speaker) or,
    with the speaker's name, from ``speech_heard``; a text on both counts once
    (:class:`SpeechMerge`).
    """

    def __init__(self, node: Any, topics: RobotTopics | None = None, *,
                 base_frame: str = "base_link", radius: float = 0.27,
                 sensor_timeout: float = DEFAULT_SENSOR_TIMEOUT,
                 people_sensor: Any = None, people_sensor_view: Any = None,
                 people_source: str | None = None) -> None:
        if people_source is None:
            people_source = "observations" if people_sensor is None else "camera"
        if people_source not in PEOPLE_SOURCES:
            raise RosError(f"unknown people source '{people_source}' (expected one of "
                           f"{', '.join(PEOPLE_SOURCES)})")
        if (people_source == "camera") != (people_sensor is not None):
            raise RosError("people source 'camera' needs a camera people sensor" if
                           people_sensor is None else
                           f"people source '{people_source}' takes no camera people sensor")
        self.people_source = people_source
        self.node = node
        self.topics = topics or RobotTopics()
        self.base_frame = base_frame
        self.radius = float(radius)
        self.sensor_timeout = float(sensor_timeout)
        self.people_sensor = people_sensor
        t = self.topics
        self._readers = {
            "scan": node.reader(t.scan, "sensor_msgs/msg/LaserScan", "sensor_data"),
            "odom": node.reader(t.odom, "nav_msgs/msg/Odometry", "sensor_data"),
            "tf": node.reader(t.tf, "tf2_msgs/msg/TFMessage", "tf"),
            "tf_static": node.reader(t.tf_static, "tf2_msgs/msg/TFMessage", "latched"),
            "map": node.reader(t.map, "nav_msgs/msg/OccupancyGrid", "latched"),
            "heard": node.reader(t.heard, "std_msgs/msg/String", "default"),
            "speech_heard": node.reader(t.speech_heard, "cogarch_msgs/msg/Utterance", "default"),
            "people_names": node.reader(t.people_names, "cogarch_msgs/msg/PersonObservationArray",
                                        "default"),
        }
        if people_source == "observations":
            self._readers["people_observations"] = node.reader(
                t.people_observations, "cogarch_msgs/msg/PersonObservationArray", "sensor_data")
        if people_sensor is not None:
            self._readers.update(
                image=node.reader(t.image, "sensor_msgs/msg/Image", "sensor_data"),
                depth=node.reader(t.depth, "sensor_msgs/msg/Image", "sensor_data"),
                camera_info=node.reader(t.camera_info, "sensor_msgs/msg/CameraInfo",
                                        "sensor_data"))
        self._cmd_vel = node.writer(t.cmd_vel, "geometry_msgs/msg/Twist", "default")
        self._say = node.writer(t.say, "std_msgs/msg/String", "default")
        self._said = node.writer(t.speech_said, "cogarch_msgs/msg/Utterance", "default")
        if people_sensor_view is not None:
            self.people_sensor_view = people_sensor_view
        self._view_from_camera = people_sensor is not None and people_sensor_view is None
        #: (width, height) of the last camera image, and whether people observations came.
        self.camera_size: tuple[int, int] | None = None
        self._observed = False
        #: The knowledge graph (set by :class:`Ros2RobotComponent`), to aim speech at a node.
        self.graph: Any = None
        self._aim: Any = None
        self._speech = SpeechMerge()
        self._seen: list[PersonObservation] = []
        #: The people on the robot's floor with the names a recogniser gave them
        #: (:class:`RecognisedPeople`, what :class:`~cogarch.sim.identities.PersonIdentities`
        #: binds tracks to).
        self.recognised = RecognisedPeople()
        self._heard_plain: list[str] = []
        self._pending_rich: list[Any] = []
        self._lock = threading.Lock()
        self._scan: LaserScan | None = None
        self._odom: tuple[tuple[float, float, float], float, float] | None = None
        self._transforms: list[tuple[str, str, Any]] = []
        self._static: dict[tuple[str, str], Any] = {}
        self._map_msg: Any = None
        self._heard: list[Utterance] = []
        self._depth: np.ndarray | None = None
        self._started = time.monotonic()
        self._now = 0.0
        self.commands_sent = 0

    # ------------------------------------------------------------------ RobotAdapter
    def send_velocity(self, linear: float, angular: float) -> None:
        if not (math.isfinite(linear) and math.isfinite(angular)):
            raise ValueError(f"velocity command must be finite, got ({linear}, {angular})")
        self._cmd_vel.write(conv.twist_msg(linear, angular))
        self.commands_sent += 1

    def laser_scan(self) -> LaserScan | None:
        return self._scan

    def people_observations(self) -> list[PersonObservation]:
        if self.people_sensor is None:
            seen, self._seen = self._seen, []
            return seen
        # Stamped on the mission's clock, as the observations topic's are: the frames carry
        # the robot's time, which a mission that is not on /clock does not share.
        return [replace(o, stamp=self._now) for o in self.people_sensor.people_observations()]

    def aim_speech(self, target: str | tuple[float, float]) -> None:
        """Aim the next utterance at a graph node (a tracked person) or a map point."""
        self._aim = target

    def say(self, text: str, to: str | None = None) -> None:
        aim, self._aim = self._aim, None
        at = None
        if to is None and isinstance(aim, tuple):
            at = (float(aim[0]), float(aim[1]))
        elif to is None and aim is not None and self.graph is not None:
            to, at = self._behind(aim)
        # The addressed twin first: a listener that has both counts the text once.
        self._said.write(conv.utterance_msg(text, self._now, speaker="robot", to=to, at=at))
        # std_msgs/String has no addressee: a text-to-speech node speaks to whoever is there.
        self._say.write(string(text))

    def _behind(self, node: str) -> tuple[str | None, tuple[float, float] | None]:
        """(name, map point) of the person behind a graph node (its bound name, else where
        it stands)."""
        from cogarch.errors import CogarchError

        try:
            name = self.graph.node(node).get("name")
        except CogarchError:
            return None, None
        if name:
            return str(name), None
        try:
            x, y, _ = self.graph.pose2d(node)
        except CogarchError:
            return None, None
        return None, (x, y)

    def heard(self) -> list[Utterance]:
        heard, self._heard = self._heard, []
        return heard

    # ----------------------------------------------------------------------- polling
    def poll(self, now: float) -> None:
        """Take everything that arrived since the last call (the component calls this once
        per tick); ``now`` stamps what arrives (speech, people seen: the mission's clock,
        not the robot's)."""
        self._now = now
        self._heard_plain = []
        for key, reader in self._readers.items():
            messages = reader.take()
            if messages:
                getattr(self, f"_on_{key}")(messages, now)
        rich, self._pending_rich = self._pending_rich, []
        rich, plain = self._speech.merge(rich, self._heard_plain)
        self._heard.extend(Utterance(m.speaker, m.text, now) for m in rich)
        self._heard.extend(Utterance("", text, now) for text in plain)

    def _on_scan(self, messages: list[Any], now: float) -> None:
        self._scan = conv.scan_from_msg(messages[-1], t=now)

    def _on_odom(self, messages: list[Any], now: float) -> None:
        msg = messages[-1]
        twist = msg.twist.twist
        self._odom = (conv.odometry_from_msg(msg), float(twist.linear.x), float(twist.angular.z))
        self._odom_frames = (msg.header.frame_id or "odom", msg.child_frame_id or self.base_frame)

    def _on_tf(self, messages: list[Any], now: float) -> None:
        for msg in messages:
            self._transforms.extend(conv.transform_from_msg(t) for t in msg.transforms)

    def _on_tf_static(self, messages: list[Any], now: float) -> None:
        for msg in messages:
            for t in msg.transforms:
                parent, child, transform = conv.transform_from_msg(t)
                self._static[(parent, child)] = transform

    def _on_map(self, messages: list[Any], now: float) -> None:
        self._map_msg = messages[-1]

    def _on_heard(self, messages: list[Any], now: float) -> None:
        self._heard_plain.extend(m.data for m in messages)

    def _on_speech_heard(self, messages: list[Any], now: float) -> None:
        self._pending_rich = messages

    def _on_people_observations(self, messages: list[Any], now: float) -> None:
        # The newest frame, as a camera pipeline takes the newest image.
        self._observed = True
        self._seen = conv.person_observations_from_msg(messages[-1], t=now)

    def _on_people_names(self, messages: list[Any], now: float) -> None:
        self.recognised.update(messages[-1])

    def _on_depth(self, messages: list[Any], now: float) -> None:
        from cogarch.tier4_skills.people.projection import depth_in_metres

        # 32FC1 metres (NaN: no reading) or 16UC1 millimetres (0: no reading), as ROS depth
        # drivers publish (REP 118).
        self._depth = depth_in_metres(conv.image_from_msg(messages[-1])).astype(np.float32)

    def _on_camera_info(self, messages: list[Any], now: float) -> None:
        self.people_sensor.intrinsics = conv.camera_intrinsics_from_msg(messages[-1])
        self._camera_view()

    def _on_image(self, messages: list[Any], now: float) -> None:
        msg = messages[-1]
        self.camera_size = (int(msg.width), int(msg.height))
        self._camera_view()
        self.people_sensor.submit(conv.image_from_msg(msg), self._depth, seconds(msg.header.stamp))

    def _camera_view(self) -> None:
        """The tracker's view is the camera's once its intrinsics and image width are known."""
        if self._view_from_camera and self.camera_size and self.people_sensor.intrinsics:
            from cogarch.tier4_skills.people.field_of_view import SensorView

            self.people_sensor_view = SensorView.from_intrinsics(
                self.people_sensor.intrinsics, self.camera_size[0],
                frame=self.people_sensor.pipeline.camera_frame)
            self._view_from_camera = False

    def take_transforms(self) -> list[tuple[str, str, Any]]:
        """The ``/tf`` transforms received since the last call, oldest first."""
        out, self._transforms = self._transforms, []
        return out

    @property
    def static_transforms(self) -> dict[tuple[str, str], Any]:
        return dict(self._static)

    @property
    def odometry(self) -> tuple[tuple[float, float, float], float, float] | None:
        """The latest odometry: ((x, y, yaw) in odom, forward speed, turn rate), or None."""
        return self._odom

    def occupancy_map(self, timeout: float = 10.0, source: str = "/map") -> Any:
        """The map the robot publishes (waits up to ``timeout`` wall seconds for it).

        Raises:
            RosError: no map arrived in time.
        """
        deadline = time.monotonic() + timeout
        while self._map_msg is None:
            messages = self._readers["map"].take()
            if messages:
                self._map_msg = messages[-1]
                break
            if time.monotonic() > deadline:
                raise RosError(f"no map on '{self._readers['map'].topic}' within {timeout:g} s "
                               f"({self.node.where}): is the robot's map server "
                               "running, on this domain and namespace?")
            time.sleep(0.05)
        return conv.occupancy_map_from_msg(self._map_msg, source)

    def _people_silent(self) -> str | None:
        """The people source's topic(s) that have sent nothing yet, or None."""
        if self.people_source == "observations" and not self._observed:
            return f"people observations on '{self._readers['people_observations'].topic}'"
        if self.people_source == "camera":
            missing = [key for key, seen in (("image", self.camera_size),
                                             ("camera_info", self.people_sensor.intrinsics))
                       if not seen]
            if missing:
                return " or ".join(f"{key} on '{self._readers[key].topic}'" for key in missing)
        return None

    def wait_for_sensing(self, timeout: float = 10.0) -> None:
        """Wait until scan and odometry have arrived once, and the people source (camera
        image and camera_info, or people observations) has spoken.

        Raises:
            RosError: one of them did not come within ``timeout`` wall seconds.
        """
        deadline = time.monotonic() + timeout
        while self._scan is None or self._odom is None or self._people_silent():
            self.poll(0.0)
            if time.monotonic() > deadline:
                missing = [n for n, v in (("scan", self._scan), ("odom", self._odom)) if v is None]
                if not missing:
                    other = "observations" if self.people_source == "camera" else "camera"
                    raise RosError(f"no {self._people_silent()} from the robot within "
                                   f"{timeout:g} s ({self.node.where}): the people source is "
                                   f"'{self.people_source}' (--people-source); does the robot "
                                   f"publish it? (--people-source {other}, or none)")
                raise RosError(f"no {' or '.join(missing)} from the robot within {timeout:g} s "
                               f"(topics {', '.join(self._readers[m].topic for m in missing)}, "
                               f"{self.node.where})")
            time.sleep(0.02)

    def sensing_stale(self) -> str | None:
        """Why the robot's sensing cannot be trusted now (a topic silent for longer than
        ``sensor_timeout``), or None. Takes what is waiting on scan and odometry first, so a
        caller that was busy (a long plan) does not mistake its own pause for the robot's."""
        for key in ("scan", "odom"):
            messages = self._readers[key].take()
            if messages:
                getattr(self, f"_on_{key}")(messages, self._now)
        wall = time.monotonic()
        for key in ("scan", "odom"):
            arrived = self._readers[key].arrived
            last = self._started if arrived is None else arrived
            if wall - last > self.sensor_timeout:
                return (f"the robot stopped publishing: nothing on '{self._readers[key].topic}' "
                        f"for {wall - last:.1f} s (timeout {self.sensor_timeout:g} s)")
        return None

    def close(self) -> None:
        if self.people_sensor is not None:
            self.people_sensor.close()
        self.node.close()


class SpeechMerge:
    """One speech stream from a plain std_msgs/String topic and its cogarch_msgs/Utterance
    twin (the same text with speaker and addressee), both optional.

    A talker that has the twin writes it first. Once a twin has been seen, plain texts only
    match twins (a talker that writes both); until then a plain text waits one call for its
    twin and is then taken on its own (a talker that only has the plain topic: a real
    robot's speech recogniser, a ROS controller's ``say``).
    """

    def __init__(self) -> None:
        self._pending: list[str] = []
        self._rich_seen = False

    def merge(self, rich: list[Any], plain: list[str]) -> tuple[list[Any], list[str]]:
        """(twins, plain texts to take now on their own) of what arrived in one call."""
        older, newer = self._pending, list(plain)
        for message in rich:
            if message.text in older:
                older.remove(message.text)
            elif message.text in newer:
                newer.remove(message.text)
        self._rich_seen = self._rich_seen or bool(rich)
        if self._rich_seen:
            self._pending = []
            return rich, []
        self._pending = newer
        return rich, older


class RecognisedPeople:
    """The people a recogniser names on the robot's floor (``people_names``): what
    :class:`~cogarch.sim.identities.PersonIdentities` reads as its ``world`` (``people`` with
    ``id, x, y, floor`` in the map frame and ``robot.floor``). The served simulator publishes
    its ground truth there, standing in for a face recogniser as it does in one process."""

    @dataclass
    class _Named:
        id: str
        x: float
        y: float
        floor: int = 0

    @dataclass
    class _Robot:
        floor: int = 0

    def __init__(self) -> None:
        self.people: list[RecognisedPeople._Named] = []
        self.robot = RecognisedPeople._Robot()

    def update(self, msg: Any) -> None:
        self.people = [RecognisedPeople._Named(p.name, float(p.position.x), float(p.position.y))
                       for p in msg.people if p.name]


class Ros2RobotComponent(Component):
    """Takes the robot's topics each tick and writes the graph's frames from them.

    Every ``/tf`` and ``/tf_static`` transform becomes the arc ``parent -> child``; when no
    transform gives ``odom -> <base>``, the odometry does. On activation it adds the
    waypoints (``map -> <name>`` arcs, as the simulator component does) and waits until
    scan and odometry have arrived.

    Args:
        waypoints: name -> (x, y, yaw) in the map frame.
        wait: wall seconds to wait for the robot's first scan and odometry.
    """

    name = "ros2_robot"
    rate_hz = 20.0

    def __init__(self, name: str | None = None, *,
                 waypoints: dict[str, tuple[float, float, float]] | None = None,
                 wait: float = 10.0, rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        self.waypoints = dict(waypoints or {})
        self.wait = wait
        self._tf_base = False
        self._fallback = False
        self._refused: set[tuple[str, str]] = set()

    @property
    def robot(self) -> Ros2Robot:
        robot = self.runtime.robot
        if not hasattr(robot, "poll"):
            raise RuntimeError(f"the ros2_robot component needs a Ros2Robot, got {robot!r}")
        return robot

    def on_activate(self) -> None:
        from cogarch.knowledge_graph.transforms import Transform

        for name, (x, y, yaw) in self.waypoints.items():
            if not self.graph.has_node(name):
                self.graph.add_node(name, "waypoint")
            self.graph.set_transform("map", name, Transform.from_2d(x, y, yaw), self.now)
        self.robot.graph = self.graph  # to aim speech at a tracked person
        self.robot.wait_for_sensing(self.wait)
        self.step()

    def step(self) -> None:
        from cogarch.knowledge_graph.transforms import Transform

        robot = self.robot
        now = self.now
        robot.poll(now)
        base = robot.base_frame
        arcs = [(p, c, t) for (p, c), t in robot.static_transforms.items()]
        for parent, child, transform in arcs + robot.take_transforms():
            if child == base:
                self._tf_base = True  # tf places the base (odom -> base_footprint -> base_link...)
                if self._fallback:
                    self.graph.remove_transform("odom", base)
                    self._fallback = False
            self._set(parent, child, transform, now)
        odom = robot.odometry
        if odom is not None and not self._tf_base:
            self.graph.set_transform("odom", base, Transform.from_2d(*odom[0]), now)
            self._fallback = True
        if self.graph.parent_frame("odom") is None and self.graph.has_node("odom"):
            # A robot without a localiser: its odometry frame is the map (no correction).
            self.graph.set_transform("map", "odom", Transform.identity(), now)


    def _set(self, parent: str, child: str, transform: Any, now: float) -> None:
        from cogarch.knowledge_graph.graph import GraphError

        try:
            self.graph.set_transform(parent, child, transform, now)
        except GraphError as exc:  # the robot's tf tree disagrees with the graph's: say so once
            if (parent, child) not in self._refused:
                self._refused.add((parent, child))
                self.log.warning("tf %s -> %s not used: %s", parent, child, exc)


class DdsTopicSink:
    """A :class:`~cogarch.ros.run_topics.TopicSink` that publishes some of a run's topics to
    DDS: what the robot sees and plans (people, costmaps, plan), for RViz or ``ros2 topic
    echo``. The robot's own topics (scan, tf, odometry, map, cmd_vel) are not echoed back.

    Args:
        node: the DDS node.
        topics: the robot's topic names (where the outputs go).
    """

    def __init__(self, node: Any, topics: RobotTopics) -> None:
        self.node = node
        self._names = {"/people": (topics.people, "default"),
                       "/people/poses": (topics.people_poses, "default"),
                       "/global_costmap/costmap": (topics.global_costmap, "latched"),
                       "/local_costmap/costmap": (topics.local_costmap, "latched"),
                       "/plan": (topics.plan, "default")}
        self._writers: dict[str, Any] = {}
        self._types: dict[str, str] = {}

    def add_topic(self, topic: Any) -> None:
        if topic.name in self._names and topic.name not in self._writers:
            name, qos = self._names[topic.name]
            self._writers[topic.name] = self.node.writer(name, topic.type, qos)
            self._types[topic.name] = topic.type

    def write(self, topic: str, data: bytes, t: float) -> None:
        writer = self._writers.get(topic)
        if writer is not None:
            writer.write(decode(data, self._types[topic]))

    def close(self) -> None:
        pass


__all__ = ["RobotTopics", "Ros2Robot", "Ros2RobotComponent", "DdsTopicSink", "SpeechMerge",
           "RecognisedPeople",
           "DEFAULT_SENSOR_TIMEOUT", "PEOPLE_SOURCES"]
