"""A ROS 1 robot behind the same adapter: the ROS 2 adapter's logic on a rospy backend.

:class:`Ros1Node` has the interface of :class:`cogarch.ros.dds.DdsNode` (``reader``,
``writer``, ``close``), so :class:`~cogarch.ros.ros2_robot.Ros2Robot` and
:class:`~cogarch.ros.sim_server.SimRobotServer` run on ROS 1 unchanged: same topics, same tf,
same ``cmd_vel``. Its traffic goes through the bridge process (:mod:`cogarch.ros.ros1_bridge`)
on the interpreter that has rospy (``/usr/bin/python3`` with Debian's ``python3-rospy``; set
``COGARCH_ROS1_PYTHON`` for another one). Messages cross as ROS 1 bytes: rosbags' ROS 1
(Noetic) definitions serialise them, and :func:`ros1_message` / :func:`ros2_message` convert
field by field between those and the ROS 2 (Humble) messages the rest of cogarch builds
(``Header.seq`` exists only in ROS 1, ``CameraInfo.K`` is ``k`` in ROS 2, a ROS 2 Marker has
fields ROS 1 lacks).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import threading
import time
from collections import deque
from functools import lru_cache
from pathlib import Path
from typing import Any

import numpy as np

from cogarch.ros.dds import ros_topic
from cogarch.ros.messages import RosError, typestore

#: The interpreter with rospy (Debian's python3-rospy installs into the system one).
SYSTEM_PYTHON = "/usr/bin/python3"
BRIDGE = Path(__file__).with_name("ros1_bridge.py")


def ros1_python() -> str:
    """The interpreter that runs the bridge: ``$COGARCH_ROS1_PYTHON``, else the system one."""
    return os.environ.get("COGARCH_ROS1_PYTHON") or SYSTEM_PYTHON


def rospy_available() -> str | None:
    """Why ROS 1 cannot be used here (one line), or None when rospy imports."""
    python = ros1_python()
    if not (shutil.which(python) or Path(python).exists()):
        return f"no interpreter {python} for rospy"
    check = subprocess.run([python, "-c", "import rospy, rosbag"], capture_output=True,
                           text=True, timeout=60)
    if check.returncode != 0:
        return (f"rospy is not installed for {python} (Debian: apt-get install python3-rospy "
                "python3-rosbag python3-rosmaster and the message packages, docs/ros2.md)")
    return None


#: ROS 1 definitions rosbags' Noetic store lacks, as tf2_msgs ships them (TFMessage.msg).
_MISSING_ROS1 = {"tf2_msgs/msg/TFMessage": "geometry_msgs/TransformStamped[] transforms\n"}


@lru_cache(maxsize=1)
def ros1_typestore() -> Any:
    """rosbags' ROS 1 Noetic type store, with tf2_msgs/TFMessage added."""
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from cogarch.ros.cogarch_msgs import DEFINITIONS

    store = get_typestore(Stores.ROS1_NOETIC)
    for name, text in _MISSING_ROS1.items():
        if name not in store.fielddefs:
            store.register(get_types_from_msg(text, name))
    for name, text in DEFINITIONS.items():  # ROS 1 spells builtin_interfaces/Time 'time'
        store.register(get_types_from_msg(text.replace("builtin_interfaces/Time", "time"),
                                          name))
    return store


def _definition(ros_type: str) -> str | None:
    """The full ROS 1 definition of a type no ROS 1 package ships (cogarch_msgs), which the
    bridge builds the message class from; None for the others."""
    if not ros_type.startswith(OWN_TYPES):
        return None
    text, _md5 = ros1_typestore().generate_msgdef(ros_type, ros_version=1)
    return text


def _ros1_wire_name(ros_type: str) -> str:
    pkg, _kind, name = ros_type.split("/")
    return f"{pkg}/{name}"


# ----------------------------------------------------------------------- ROS 2 <-> ROS 1
def ros1_message(message: Any) -> Any:
    """The ROS 1 (Noetic) message of a ROS 2 (Humble) one of the same type."""
    return _convert(message, message.__msgtype__, typestore(), ros1_typestore())


def ros2_message(message: Any, ros_type: str) -> Any:
    """The ROS 2 (Humble) message of a ROS 1 (Noetic) one of type ``ros_type``."""
    return _convert(message, ros_type, ros1_typestore(), typestore())


def _convert(message: Any, ros_type: str, source: Any, target: Any) -> Any:
    from rosbags.interfaces import Nodetype

    _, fields = target.fielddefs[ros_type]
    have = {name.lower(): name for name, _ in source.fielddefs[ros_type][1]}
    values = {}
    for name, (node, detail) in fields:
        src = have.get(name.lower())
        if src is None:
            values[name] = _default((node, detail), target)
            continue
        value = getattr(message, src)
        if node == Nodetype.NAME:
            values[name] = _convert(value, detail, source, target)
        elif node in (Nodetype.ARRAY, Nodetype.SEQUENCE) and detail[0][0] == Nodetype.NAME:
            values[name] = [_convert(v, detail[0][1], source, target) for v in value]
        else:
            values[name] = value
    return target.types[ros_type](**values)


def _default(desc: tuple[Any, Any], store: Any) -> Any:
    from rosbags.interfaces import Nodetype

    node, detail = desc
    if node == Nodetype.BASE:
        base = detail[0]
        return "" if base == "string" else False if base == "bool" else \
            0.0 if base.startswith("float") else 0
    if node == Nodetype.NAME:
        _, fields = store.fielddefs[detail]
        return store.types[detail](**{n: _default(d, store) for n, d in fields})
    sub, length = detail
    if sub[0] == Nodetype.BASE and sub[1][0] != "string":
        dtype = {"float32": np.float32, "float64": np.float64, "bool": np.bool_}.get(
            sub[1][0], np.dtype(sub[1][0]) if sub[1][0] not in ("byte", "char") else np.uint8)
        return np.zeros(length if node == Nodetype.ARRAY else 0, dtype=dtype)
    return [_default(sub, store) for _ in range(length if node == Nodetype.ARRAY else 0)]


# ------------------------------------------------------------------------------ the node
class Ros1Node:
    """One process's ROS 1 presence, through a rospy bridge process.

    Args:
        namespace: the ROS namespace relative names resolve in.
        master_uri: the ROS master (``$ROS_MASTER_URI`` by default, as rospy does).
        name: the node name (anonymous: a suffix is added).
        wait: seconds to wait for the bridge to come up and reach the master.

    Raises:
        RosError: no rospy, or the bridge could not start (no master...).
    """

    def __init__(self, namespace: str = "", master_uri: str | None = None,
                 name: str = "cogarch", wait: float = 20.0) -> None:
        from cogarch.ros.ros1_bridge import read_frame

        self.namespace = namespace
        if namespace:
            ros_topic("x", namespace)
        env = dict(os.environ)
        if master_uri is not None:
            env["ROS_MASTER_URI"] = master_uri
        env.setdefault("ROS_MASTER_URI", "http://127.0.0.1:11311")
        self.master_uri = env["ROS_MASTER_URI"]
        # The bridge runs on another interpreter: none of this venv's modules on its path.
        env.pop("PYTHONPATH", None)
        env.pop("PYTHONHOME", None)
        reason = rospy_available()
        if reason is not None:
            raise RosError(f"ROS 1: {reason}")
        self._process = subprocess.Popen([ros1_python(), str(BRIDGE), name], env=env,
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         stderr=subprocess.PIPE)
        self._lock = threading.Lock()
        self._queues: dict[str, deque[tuple[bytes, float]]] = {}
        self._readers: dict[str, Any] = {}
        self.errors: list[str] = []
        ready: list[Any] = []
        started = threading.Event()

        def pump() -> None:
            while True:
                try:
                    frame = read_frame(self._process.stdout)
                except (ValueError, OSError):
                    frame = None
                if frame is None:
                    started.set()
                    return
                header, payload = frame
                if header["op"] == "ready":
                    ready.append(header)
                    started.set()
                elif header["op"] == "msg":
                    reader = self._readers.get(header["topic"])
                    if reader is not None:
                        reader._push(payload)
                elif header["op"] == "error":
                    self.errors.append(header.get("message", ""))
        self._pump = threading.Thread(target=pump, name="ros1-bridge", daemon=True)
        self._pump.start()
        if not started.wait(wait) or not ready:
            stderr = b""
            if self._process.poll() is None:
                self._process.kill()
            try:
                stderr = self._process.communicate(timeout=5)[1] or b""
            except subprocess.TimeoutExpired:
                pass
            tail = stderr.decode(errors="replace").strip().splitlines()[-1:] or ["no answer"]
            raise RosError(f"ROS 1: the rospy bridge did not reach the master "
                           f"{self.master_uri} within {wait:g} s ({tail[0]}); is rosmaster "
                           "running there?")
        self.uri = ready[0].get("uri", "")

    @property
    def where(self) -> str:
        return f"ROS master {self.master_uri}"

    def _send(self, header: dict[str, Any], payload: bytes = b"") -> None:
        from cogarch.ros.ros1_bridge import write_frame

        if self._process is None or self._process.poll() is not None:
            raise RosError("ROS 1: the rospy bridge has stopped"
                           + (f" ({self.errors[-1]})" if self.errors else ""))
        with self._lock:
            write_frame(self._process.stdin, header, payload)

    def writer(self, name: str, ros_type: str, qos: str = "default") -> Ros1Writer:
        topic = ros_topic(name, self.namespace)
        self._send({"op": "advertise", "topic": topic, "type": _ros1_wire_name(ros_type),
                    "latch": qos == "latched", "definition": _definition(ros_type)})
        return Ros1Writer(self, topic)

    def reader(self, name: str, ros_type: str, qos: str = "default") -> Ros1Reader:
        topic = ros_topic(name, self.namespace)
        reader = Ros1Reader(ros_type, topic)
        self._readers[topic] = reader
        self._send({"op": "subscribe", "topic": topic, "type": _ros1_wire_name(ros_type),
                    "definition": _definition(ros_type)})
        return reader

    def close(self) -> None:
        process, self._process = self._process, None
        if process is None:
            return
        try:
            if process.poll() is None:
                from cogarch.ros.ros1_bridge import write_frame

                with self._lock:
                    write_frame(process.stdin, {"op": "close"})
                process.stdin.close()
            process.wait(timeout=10)
        except (OSError, subprocess.TimeoutExpired, ValueError):
            process.kill()
            process.wait(timeout=10)


#: Message packages no ROS 1 machine has installed (cogarch's own): their definitions travel
#: to the bridge, which builds the classes (genpy, as rosbag does for a bag's types).
OWN_TYPES = ("cogarch_msgs/",)


class Ros1Writer:
    def __init__(self, node: Ros1Node, topic: str) -> None:
        self.node = node
        self.topic = topic
        self.count = 0

    def write(self, message: Any) -> None:
        ros1 = ros1_message(message)
        data = bytes(ros1_typestore().serialize_ros1(ros1, message.__msgtype__))
        self.node._send({"op": "publish", "topic": self.topic}, data)
        self.count += 1


class Ros1Reader:
    """What arrived on one ROS 1 topic, as ROS 2 messages (like DdsReader)."""

    def __init__(self, ros_type: str, topic: str, depth: int = 100) -> None:
        self.ros_type = ros_type
        self.topic = topic
        self.count = 0
        self.arrived: float | None = None
        self._queue: deque[bytes] = deque(maxlen=depth)
        self._lock = threading.Lock()

    def _push(self, payload: bytes) -> None:
        with self._lock:
            self._queue.append(payload)
        self.arrived = time.monotonic()

    def take(self, n: int = 100) -> list[Any]:
        with self._lock:
            raw = [self._queue.popleft() for _ in range(min(n, len(self._queue)))]
        self.count += len(raw)
        store = ros1_typestore()
        return [ros2_message(store.deserialize_ros1(r, self.ros_type), self.ros_type)
                for r in raw]

    def latest(self) -> Any | None:
        taken = self.take()
        return taken[-1] if taken else None


# ------------------------------------------------------------------ adapter and serving
def make_ros1_robot(link: Any, scenario: Any) -> tuple[Any, Any]:
    """(Ros2Robot on a Ros1Node, its component) for :class:`~cogarch.ros.robot_link.RobotLink`."""
    from cogarch.ros.ros2_robot import RobotTopics, Ros2Robot, Ros2RobotComponent

    node = Ros1Node(link.namespace, name="cogarch_mission")
    from cogarch.tier4_skills.people.field_of_view import SensorView

    robot = Ros2Robot(node, RobotTopics().with_overrides(link.topics),
                      radius=scenario.robot.radius, sensor_timeout=link.sensor_timeout,
                      people_sensor_view=SensorView.from_spec(scenario.people_sensor),
                      people_source=getattr(link, "people_source", "observations"))
    return robot, Ros2RobotComponent(waypoints=dict(scenario.waypoints), wait=link.wait)


def main_serve_ros1(scenario: str, *, seed: int | None, namespace: str, rate: float,
                    duration: float | None, out: str | None = None,
                    faults: tuple[str, ...] = (), world_kind: str = "helpful") -> int:
    """``cogarch sim SCENARIO --ros1``: the simulator through rospy ($ROS_MASTER_URI)."""
    from cogarch.ros.sim_server import main_serve

    return main_serve(scenario, seed=seed, domain_id=None, namespace=namespace, rate=rate,
                      duration=duration, out=out, faults=faults, world_kind=world_kind,
                      node_factory=lambda: Ros1Node(namespace, name="cogarch_sim"))


__all__ = ["Ros1Node", "ros1_message", "ros2_message", "rospy_available", "make_ros1_robot",
           "main_serve_ros1", "SYSTEM_PYTHON"]

if __name__ == "__main__":  # pragma: no cover
    sys.exit("use cogarch sim --ros1 or cogarch mission --adapter ros1")
