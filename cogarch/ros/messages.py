"""ROS 2 message types from ROS's own .msg definitions (via rosbags), and CDR encoding.

Every part of cogarch that speaks ROS (the bag recorder, the live Foxglove server, the bag
replay, a DDS robot adapter) builds its messages with :data:`TYPES` and encodes them with
:func:`encode`, so there is one set of message definitions: the ones rosbags ships for
:data:`ROS_DISTRO`, which are ROS's own ``.msg`` files. :func:`schema_text` gives the
``ros2msg`` schema text (the message and its dependencies, as ``ros2 bag record`` writes it)
that MCAP files and the Foxglove protocol carry.
"""

from __future__ import annotations

import math
from functools import lru_cache
from typing import Any

from cogarch.errors import ConfigError

#: The ROS 2 distribution whose message definitions are used (TIAGo's ROS 2 release).
ROS_DISTRO = "humble"


class RosError(ConfigError):
    """A ROS bag or message that cannot be read or written (naming the file and topic).

    Bad input like any other (exit code 2), so an experiment sweep stops on it instead of
    counting every run as crashed."""


def _missing(exc: ImportError) -> RosError:
    return RosError(f"ROS support needs the 'ros' extra: pip install 'cogarch[ros]' ({exc})")


@lru_cache(maxsize=1)
def typestore() -> Any:
    """The rosbags type store of :data:`ROS_DISTRO` (every standard ROS 2 message), with
    cogarch's own :mod:`cogarch_msgs <cogarch.ros.cogarch_msgs>`."""
    try:
        from rosbags.typesys import Stores, get_typestore
    except ImportError as exc:
        raise _missing(exc) from None
    store = get_typestore(getattr(Stores, f"ROS2_{ROS_DISTRO.upper()}"))
    from cogarch.ros.cogarch_msgs import register

    register(store)  # speech with speakers, people-sensor detections (cogarch_msgs)
    return store


class _Types:
    """``TYPES.LaserScan`` -> the message class ``sensor_msgs/msg/LaserScan`` (by short name)."""

    _SHORT = {
        "Time": "builtin_interfaces/msg/Time",
        "Duration": "builtin_interfaces/msg/Duration",
        "Header": "std_msgs/msg/Header",
        "String": "std_msgs/msg/String",
        "ColorRGBA": "std_msgs/msg/ColorRGBA",
        "Point": "geometry_msgs/msg/Point",
        "Quaternion": "geometry_msgs/msg/Quaternion",
        "Vector3": "geometry_msgs/msg/Vector3",
        "Pose": "geometry_msgs/msg/Pose",
        "PoseStamped": "geometry_msgs/msg/PoseStamped",
        "PoseArray": "geometry_msgs/msg/PoseArray",
        "PoseWithCovariance": "geometry_msgs/msg/PoseWithCovariance",
        "Twist": "geometry_msgs/msg/Twist",
        "TwistWithCovariance": "geometry_msgs/msg/TwistWithCovariance",
        "Transform": "geometry_msgs/msg/Transform",
        "TransformStamped": "geometry_msgs/msg/TransformStamped",
        "TFMessage": "tf2_msgs/msg/TFMessage",
        "Odometry": "nav_msgs/msg/Odometry",
        "OccupancyGrid": "nav_msgs/msg/OccupancyGrid",
        "MapMetaData": "nav_msgs/msg/MapMetaData",
        "Path": "nav_msgs/msg/Path",
        "LaserScan": "sensor_msgs/msg/LaserScan",
        "Image": "sensor_msgs/msg/Image",
        "CompressedImage": "sensor_msgs/msg/CompressedImage",
        "CameraInfo": "sensor_msgs/msg/CameraInfo",
        "Marker": "visualization_msgs/msg/Marker",
        "MarkerArray": "visualization_msgs/msg/MarkerArray",
        "MeshFile": "visualization_msgs/msg/MeshFile",
        "Utterance": "cogarch_msgs/msg/Utterance",
        "PersonObservation": "cogarch_msgs/msg/PersonObservation",
        "PersonObservationArray": "cogarch_msgs/msg/PersonObservationArray",
    }

    def __getattr__(self, short: str) -> Any:
        try:
            cls = typestore().types[self._SHORT[short]]
        except KeyError:
            raise AttributeError(f"no ROS message type '{short}' in cogarch.ros.messages "
                                 f"(known: {', '.join(sorted(self._SHORT))})") from None
        setattr(self, short, cls)  # found once: later look-ups are plain attributes
        return cls

    def name(self, short: str) -> str:
        """The full type name (``sensor_msgs/msg/LaserScan``) of a short name."""
        return self._SHORT[short]


#: The message classes, by short name: ``TYPES.LaserScan(header=..., ...)``.
TYPES = _Types()


def encode(message: Any) -> bytes:
    """CDR bytes of a message (its type is the class's ``__msgtype__``)."""
    return bytes(typestore().serialize_cdr(message, message.__msgtype__))


def decode(data: bytes | memoryview, typename: str) -> Any:
    """A message from CDR bytes."""
    return typestore().deserialize_cdr(bytes(data), typename)


@lru_cache(maxsize=None)
def schema_text(typename: str) -> str:
    """The ``ros2msg`` schema of a type: its definition, then each dependency's after a
    ``MSG: pkg/Type`` separator (what rosbag2 stores, and what Foxglove decodes with)."""
    text, _ = typestore().generate_msgdef(typename, ros_version=2)
    return text


def to_ros_name(typename: str) -> str:
    """``sensor_msgs/LaserScan`` or ``sensor_msgs/msg/LaserScan`` -> the ``/msg/`` form."""
    parts = typename.split("/")
    return typename if len(parts) == 3 else f"{parts[0]}/msg/{parts[-1]}"


# -------------------------------------------------------------------------- small builders
def stamp(t: float) -> Any:
    """builtin_interfaces/Time of ``t`` seconds."""
    sec = math.floor(t)
    nanosec = int(round((t - sec) * 1e9))
    if nanosec >= 1_000_000_000:
        sec, nanosec = sec + 1, nanosec - 1_000_000_000
    return TYPES.Time(sec=int(sec), nanosec=nanosec)


def seconds(time_msg: Any) -> float:
    """Seconds of a builtin_interfaces/Time (or ROS 1 time)."""
    return float(time_msg.sec) + 1e-9 * float(time_msg.nanosec)


def header(t: float, frame: str) -> Any:
    return TYPES.Header(stamp=stamp(t), frame_id=frame)


def quaternion_yaw(yaw: float) -> Any:
    """The quaternion of a rotation by ``yaw`` about z."""
    return TYPES.Quaternion(x=0.0, y=0.0, z=math.sin(0.5 * yaw), w=math.cos(0.5 * yaw))


def yaw_of(q: Any) -> float:
    """Rotation about z of a quaternion (the planar part of any orientation)."""
    return math.atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z))


def pose2d(x: float, y: float, yaw: float = 0.0, z: float = 0.0) -> Any:
    return TYPES.Pose(position=TYPES.Point(x=float(x), y=float(y), z=float(z)),
                      orientation=quaternion_yaw(yaw))


def string(text: str) -> Any:
    return TYPES.String(data=text)
