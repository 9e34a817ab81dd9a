"""A run as ROS 2 topics: the component that samples the runtime and publishes to sinks.

:class:`RunPublisher` ticks after the other components and turns what the run holds into
the topics a ROS user expects (:data:`TOPICS`): frames from the graph's transform arcs,
odometry, the laser scan, the map, both costmaps as Nav2 publishes them, the global plan, the
velocity command, the tracked people, camera frames when the robot has a camera, and the
mission (state, plan, dispatches, speech) as text. It only reads: it never calls a sensor
method that would consume data or draw from the world's random stream, so a run with it is
the same run, bit for bit, as one without. Each message goes to every sink (an MCAP file, the
live Foxglove server) as CDR bytes stamped with the runtime clock.
"""

from __future__ import annotations

import json
import time
from collections.abc import Collection
from dataclasses import dataclass
from typing import Any, Protocol

from cogarch.components import Component
from cogarch.ros import conversions as conv
from cogarch.ros.messages import TYPES, encode, string


#: A transform arc whose stamp has not moved for this long (s) is static (/tf_static).
STATIC_AFTER = 1.0
#: /people is sent again when someone moved this far (m) ...
PEOPLE_MOVED = 0.05
#: ... and /people and /cmd_vel at least this often (s), unchanged or not.
KEEPALIVE = 2.0


@dataclass(frozen=True)
class Topic:
    """One topic: its name, message type and whether late subscribers get the last message
    (transient local durability, as a latched map)."""

    name: str
    type: str
    latched: bool = False


def _topic(name: str, short: str, latched: bool = False) -> Topic:
    return Topic(name, TYPES.name(short), latched)


#: Every topic a run publishes, by role.
TOPICS: dict[str, Topic] = {t.name: t for t in (
    _topic("/tf", "TFMessage"),
    _topic("/tf_static", "TFMessage", latched=True),
    _topic("/odom", "Odometry"),
    _topic("/scan", "LaserScan"),
    _topic("/map", "OccupancyGrid", latched=True),
    _topic("/global_costmap/costmap", "OccupancyGrid"),
    _topic("/local_costmap/costmap", "OccupancyGrid"),
    _topic("/plan", "Path"),
    _topic("/cmd_vel", "Twist"),
    _topic("/people", "MarkerArray"),
    _topic("/people/poses", "PoseArray"),
    _topic("/camera/image_raw", "Image"),
    _topic("/mission/state", "String"),
    _topic("/mission/plan", "String"),
    _topic("/mission/dispatch", "String"),
    _topic("/speech", "String"),
)}


class TopicSink(Protocol):
    """Where published messages go (:class:`~cogarch.ros.recorder.McapRecorder`,
    :class:`~cogarch.ros.live.LiveServer`)."""

    def add_topic(self, topic: Topic) -> None:
        """Declare a topic before its first message."""

    def write(self, topic: str, data: bytes, t: float) -> None:
        """One CDR-encoded message stamped ``t`` (runtime seconds)."""

    def close(self) -> None:
        """Flush and release."""


class RunPublisher(Component):
    """Publishes the run's ROS topics to ``sinks`` (component ``ros_publisher``).

    Args:
        sinks: where the messages go.
        rate_hz: ticks per second: /tf, /odom, /cmd_vel and /people at this rate, /scan when
            a new scan was taken.
        costmap_rate_hz: the costmaps at most this often, and only when they changed (Nav2's
            ``publish_frequency`` is 1 Hz).
        people_rate_hz: /people and /people/poses at most this often, when they changed
            (their markers are the dearest messages to build and encode).
        map_frame, odom_frame: the frames of the map and of odometry.
        only: publish only these topics (None: all of TOPICS); the bag replay publishes
            just what it computes.
        time_offset: seconds added to the clock for stamps (the replay stamps in the bag's
            time, which starts far from 0).
    """

    name = "ros_publisher"
    #: 5 Hz keeps recording under a tenth of a run's time (benchmarks/bench_ros.py): encoding
    #: in Python costs about as much per message as a simulation step.
    rate_hz = 5.0

    def __init__(self, sinks: list[TopicSink], *, name: str | None = None,
                 rate_hz: float | None = None, costmap_rate_hz: float = 1.0,
                 people_rate_hz: float = 2.0,
                 map_frame: str = "map", odom_frame: str = "odom",
                 only: Collection[str] | None = None, time_offset: float = 0.0) -> None:
        super().__init__(name, rate_hz=rate_hz)
        self.sinks = list(sinks)
        self.costmap_period = 1.0 / costmap_rate_hz
        self.people_period = 1.0 / people_rate_hz
        self.map_frame = map_frame
        self.odom_frame = odom_frame
        self.only = None if only is None else frozenset(only)
        self.time_offset = float(time_offset)
        self.counts: dict[str, int] = {}
        #: Wall seconds spent publishing (sampling, encoding, the sinks): the recording's cost.
        self.wall_time = 0.0
        self._declared: set[str] = set()
        self._static: dict[tuple[str, str], Any] = {}
        self._stamps: dict[tuple[str, str], tuple[float | None, float]] = {}
        self._moving: set[tuple[str, str]] = set()
        self._last: dict[str, Any] = {}
        self._costmap_sent: dict[str, tuple[int, float]] = {}
        self._dispatches: list[dict[str, Any]] = []
        self._unsubscribe: Any = None
        self._spoken = 0

    # ------------------------------------------------------------------------- lifecycle
    def on_activate(self) -> None:
        executive = self.runtime.components.get("executive")
        if executive is not None and hasattr(executive, "subscribe"):
            self._unsubscribe = executive.subscribe(self._dispatches.append)

    def on_deactivate(self) -> None:
        if self._unsubscribe is not None:
            self._unsubscribe()
            self._unsubscribe = None

    def publish(self, topic: str, message: Any, t: float | None = None) -> None:
        """Encode ``message`` once and hand it to every sink."""
        if self.only is not None and topic not in self.only:
            return
        if topic not in self._declared:
            spec = TOPICS.get(topic) or Topic(topic, message.__msgtype__)
            for sink in self.sinks:
                sink.add_topic(spec)
            self._declared.add(topic)
        data = encode(message)
        stamp = self.now + self.time_offset if t is None else t
        for sink in self.sinks:
            sink.write(topic, data, stamp)
        self.counts[topic] = self.counts.get(topic, 0) + 1

    def step(self) -> None:
        started = time.perf_counter()
        now = self.now + self.time_offset
        self._frames(now)
        self._robot(now)
        self._map(now)
        self._navigation(now)
        self._people(now)
        self._camera()
        self._mission(now)
        self.wall_time += time.perf_counter() - started

    # ---------------------------------------------------------------------------- topics
    def _frames(self, now: float) -> None:
        """Arcs whose stamp moves go to /tf; arcs whose stamp stays (waypoints, sensor mounts)
        to /tf_static, once each. An arc goes to /tf until its stamp has stayed the same for
        STATIC_AFTER seconds. People have their own topic."""
        dynamic, static = [], []
        people = set(self.graph.nodes("person"))
        for parent, child, transform, stamp in self.graph.transforms():
            if child in people:
                continue
            key = (parent, child)
            if key in self._static:
                continue
            seen = self._stamps.get(key)
            if seen is None or seen[0] != stamp:
                if seen is not None:
                    self._moving.add(key)
                self._stamps[key] = (stamp, now)
            elif key not in self._moving and now - seen[1] >= STATIC_AFTER:
                self._static[key] = conv.transform_stamped(parent, child, transform, now)
                static.append(key)
                continue
            dynamic.append(conv.transform_stamped(parent, child, transform, now))
        if static:
            # Latched: one message holding every static frame so far, as tf2's broadcaster.
            self.publish("/tf_static", conv.tf_message(self._static.values()))
        if dynamic:
            self.publish("/tf", conv.tf_message(dynamic))

    def _robot(self, now: float) -> None:
        robot = self.runtime.robot
        world = getattr(robot, "world", None)
        body = getattr(world, "robot", None)
        navigation = self.runtime.components.get("navigation")
        if body is not None:
            base = getattr(robot, "base_frame", "base_link")
            self.publish("/odom", conv.odometry_msg(now, body.odom_pose, body.v, body.w,
                                                    self.odom_frame, base))
        command = getattr(navigation, "velocity", None) if navigation is not None else None
        if command is None and body is not None:
            command = (body.cmd_v, body.cmd_w)
        if command is not None and (command != self._last.get("cmd") or now - self._last.get(
                "cmd_sent", -1e18) >= KEEPALIVE - 1e-9):
            self._last["cmd"], self._last["cmd_sent"] = command, now
            self.publish("/cmd_vel", conv.twist_msg(*command))
        # The simulated laser draws noise when asked: read the scan the world already took.
        scan = getattr(world, "last_scan", None) if world is not None else robot.laser_scan() \
            if robot is not None else None
        if scan is not None and scan.stamp != self._last.get("scan_stamp"):
            self._last["scan_stamp"] = scan.stamp
            self.publish("/scan", conv.scan_msg(scan), scan.stamp)

    def _map(self, now: float) -> None:
        navigation = self.runtime.components.get("navigation")
        occupancy = getattr(navigation, "occupancy_map", None)
        if occupancy is None:
            occupancy = getattr(getattr(self.runtime.robot, "world", None), "occupancy_map", None)
        if occupancy is not None and occupancy is not self._last.get("map"):
            self._last["map"] = occupancy
            self.publish("/map", conv.occupancy_grid_msg(occupancy, now, self.map_frame))

    def _navigation(self, now: float) -> None:
        navigation = self.runtime.components.get("navigation")
        if navigation is None:
            return
        for topic, costmap in (("/global_costmap/costmap", navigation.global_costmap),
                               ("/local_costmap/costmap", navigation.local_costmap)):
            if costmap is None:
                continue
            version, sent = self._costmap_sent.get(topic, (-1, -1e18))
            if costmap.version != version and now - sent >= self.costmap_period - 1e-9:
                self._costmap_sent[topic] = (costmap.version, now)
                self.publish(topic, conv.costmap_msg(costmap.master, now, self.map_frame))
        path = navigation.path
        if path is not self._last.get("path"):
            self._last["path"] = path
            self.publish("/plan", conv.path_msg(list(path), now, self.map_frame))

    def _people(self, now: float) -> None:
        from cogarch.tier4_skills.navigation.people import people_from_graph

        if now - self._last.get("people_sent", -1e18) < self.people_period - 1e-9:
            return
        people = people_from_graph(self.graph, self.map_frame)
        # Markers are the dearest messages: sent again only when someone came, went, moved
        # by PEOPLE_MOVED or changed mood, and every KEEPALIVE for viewers who join late.
        seen = tuple((p.id, p.mood, round(p.x / PEOPLE_MOVED), round(p.y / PEOPLE_MOVED))
                     for p in people)
        if seen == self._last.get("people") and \
                now - self._last.get("people_sent", -1e18) < KEEPALIVE - 1e-9:
            return
        if not people and not self._last.get("people"):
            return  # nobody now and nobody before: nothing to clear
        self._last["people"] = seen
        self._last["people_sent"] = now
        self.publish("/people", conv.people_markers(people, now, self.map_frame))
        self.publish("/people/poses", conv.people_poses(people, now, self.map_frame))

    def _camera(self) -> None:
        # A robot with a camera gives its newest frame as ``camera_frame`` (image, stamp,
        # frame); the simulator has none.
        frame = getattr(self.runtime.robot, "camera_frame", None)
        if frame is None or frame[1] == self._last.get("camera_stamp"):
            return
        image, stamp, frame_id = frame
        self._last["camera_stamp"] = stamp
        self.publish("/camera/image_raw", conv.image_msg(image, stamp, frame_id), stamp)

    def _mission(self, now: float) -> None:
        from cogarch.tier1_fsm.machine import MissionMachine

        mission = next((c for c in self.runtime.components.values()
                        if isinstance(c, MissionMachine)), None)
        if mission is not None:
            state = ", ".join(mission.active_leaves()) if mission.active else \
                f"finished: {getattr(mission, 'outcome', None)}"
            if state != self._last.get("state"):
                self._last["state"] = state
                self.publish("/mission/state", string(state))
        executive = self.runtime.components.get("executive")
        plan = getattr(executive, "plan", None)
        if plan is not None and plan is not self._last.get("plan"):
            self._last["plan"] = plan
            self.publish("/mission/plan", string("\n".join(str(a) for a in plan.actions)
                                                 or f"({plan.status}) {plan.message}"))
        for record in self._dispatches:
            self.publish("/mission/dispatch", string(json.dumps(record, default=str)))
        self._dispatches.clear()
        conversation = getattr(getattr(self.runtime.robot, "world", None), "conversation", None)
        said = getattr(conversation, "transcript", [])
        for utterance in said[self._spoken:]:
            self.publish("/speech", string(f"{utterance.speaker}: {utterance.text}"),
                         utterance.stamp)
        self._spoken = len(said)
