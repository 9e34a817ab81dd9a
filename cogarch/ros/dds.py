"""ROS 2 over DDS without ROS: message types, topic names and QoS as ROS 2 puts them on the wire.

A ROS 2 node with rmw_cyclonedds publishes ``/scan`` as the DDS topic ``rt/scan`` of type
``sensor_msgs::msg::dds_::LaserScan_``, encoded as classic CDR (XCDR1), with the QoS of its
profile. This module gives the same on Eclipse Cyclone DDS's Python binding (the DDS ROS 2
itself ships), so a cogarch process and a ROS 2 robot see one another's topics:

* :func:`idl_type` builds the Cyclone DDS type of a ROS message from the definition rosbags
  carries (:func:`cogarch.ros.messages.typestore`: ROS's own ``.msg`` files), field by field,
  so nothing is typed twice; :func:`to_dds` / :func:`from_dds` convert between the rosbags
  message objects the rest of :mod:`cogarch.ros` builds and samples of those structs.
* :func:`dds_topic_name` and :func:`dds_type_name` are the ROS 2 -> DDS name mapping (the
  ROS 2 design article "Topic and Service name mapping to DDS").
* :data:`QOS_PROFILES` are ROS 2's profiles (rmw_qos_profile_sensor_data, the default, the
  transient-local "latched" one of ``/map`` and ``/tf_static``).

Writers put rosbags' CDR of the message on the wire and readers decode what arrives with
rosbags (numpy-fast; the binding's own Python serialiser takes seconds for a camera frame);
the generated struct is the topic's type, the one discovery announces. Tests check that the
struct's serialisation equals rosbags' CDR of the same message for every type the adapters
use, and that the bytes a reader receives are those bytes (tests/test_ros2_dds.py).
"""

from __future__ import annotations

import os
import re
import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Any

import numpy as np

from cogarch.ros.messages import RosError, decode, encode, typestore

#: ROS 2's domain id range that the RTPS port mapping allows (ROS 2 docs: 0..232 on Linux).
MAX_DOMAIN_ID = 232

# rosbags base type -> (Cyclone DDS annotation, numpy dtype for arrays of it).
_BASE: dict[str, tuple[str, str]] = {
    "bool": ("bool", "bool"), "byte": ("uint8", "uint8"), "char": ("uint8", "uint8"),
    "octet": ("uint8", "uint8"),
    "int8": ("int8", "int8"), "uint8": ("uint8", "uint8"), "int16": ("int16", "int16"),
    "uint16": ("uint16", "uint16"), "int32": ("int32", "int32"), "uint32": ("uint32", "uint32"),
    "int64": ("int64", "int64"), "uint64": ("uint64", "uint64"),
    "float32": ("float32", "float32"), "float64": ("float64", "float64"),
}


def _missing(exc: ImportError) -> RosError:
    return RosError("ROS 2 over DDS needs Eclipse Cyclone DDS: pip install 'cogarch[ros]' "
                    f"(or pip install cyclonedds) ({exc})")


def _cyclone() -> Any:
    try:
        import cyclonedds.idl as idl
        import cyclonedds.idl.types as types
    except ImportError as exc:
        raise _missing(exc) from None
    return idl, types


# ---------------------------------------------------------------------------------- names
def dds_type_name(ros_type: str) -> str:
    """``sensor_msgs/msg/LaserScan`` -> ``sensor_msgs::msg::dds_::LaserScan_``."""
    pkg, kind, name = _split_type(ros_type)
    return f"{pkg}::{kind}::dds_::{name}_"


def _split_type(ros_type: str) -> tuple[str, str, str]:
    parts = ros_type.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or not all(parts):
        raise RosError(f"'{ros_type}' is not a ROS message type (expected pkg/msg/Type)")
    return parts[0], parts[1], parts[2]


_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")


def ros_topic(name: str, namespace: str = "") -> str:
    """The fully qualified ROS name of ``name`` in ``namespace`` (``scan``, ``/tb3`` ->
    ``/tb3/scan``; an absolute ``/scan`` stays ``/scan``, as in ROS 2 name resolution).

    Raises:
        RosError: a token that is not a ROS name (letters, digits, underscores).
    """
    if not name:
        raise RosError("empty ROS topic name")
    full = name if name.startswith("/") else f"{namespace.rstrip('/')}/{name}"
    if not full.startswith("/"):
        full = "/" + full
    for token in full.strip("/").split("/"):
        if not _NAME.match(token):
            raise RosError(f"'{full}' is not a valid ROS topic name (token '{token}': letters, "
                           "digits and underscores, not starting with a digit)")
    return full


def dds_topic_name(name: str, namespace: str = "") -> str:
    """``/scan`` (in ``namespace``) -> ``rt/scan``: the DDS topic a ROS 2 topic travels on."""
    return "rt" + ros_topic(name, namespace)


def check_domain_id(domain_id: int) -> int:
    """The ROS domain id, checked (``ROS_DOMAIN_ID`` semantics)."""
    if isinstance(domain_id, bool) or not isinstance(domain_id, int) \
            or not 0 <= domain_id <= MAX_DOMAIN_ID:
        raise RosError(f"expected a ROS domain id 0..{MAX_DOMAIN_ID}, got {domain_id!r}")
    return domain_id


def default_domain_id() -> int:
    """``ROS_DOMAIN_ID`` from the environment, else 0 (what a ROS 2 node does).

    Raises:
        RosError: ``ROS_DOMAIN_ID`` is set to something else than a domain id.
    """
    text = os.environ.get("ROS_DOMAIN_ID", "").strip()
    if not text:
        return 0
    try:
        return check_domain_id(int(text))
    except ValueError:
        raise RosError(f"ROS_DOMAIN_ID='{text}' is not a domain id "
                       f"(0..{MAX_DOMAIN_ID})") from None


# ---------------------------------------------------------------------------------- types
@lru_cache(maxsize=None)
def idl_type(ros_type: str) -> Any:
    """The Cyclone DDS struct of a ROS 2 message type, built from rosbags' definition.

    Primitive arrays map to DDS sequences / arrays of the same primitive (``uint8[N]`` to an
    octet array, Python ``bytes``), nested messages to their own struct: the CDR layout
    rosidl generates for the type, so the bytes on the wire are a ROS 2 node's.

    Raises:
        RosError: the type is not in the type store.
    """
    idl, types = _cyclone()
    ros_type = _full(ros_type)
    try:
        _consts, fields = typestore().fielddefs[ros_type]
    except KeyError:
        raise RosError(f"no ROS message type '{ros_type}' in the {type(typestore()).__name__}"
                       ) from None
    annotations = {name: _field_type(desc, types) for name, desc in fields}
    pkg, kind, name = _split_type(ros_type)
    return idl.make_idl_struct(f"{name}_", dds_type_name(ros_type), annotations)


def _full(ros_type: str) -> str:
    pkg, kind, name = _split_type(ros_type)
    return f"{pkg}/{kind}/{name}"


def _field_type(desc: tuple[Any, Any], types: Any) -> Any:
    from rosbags.interfaces import Nodetype

    node, detail = desc
    if node == Nodetype.BASE:
        base, bound = detail
        if base == "string":
            return types.bounded_str[bound] if bound else str
        return getattr(types, _BASE[base][0]) if base != "bool" else bool
    if node == Nodetype.NAME:
        return idl_type(detail)
    sub, length = detail
    if node == Nodetype.ARRAY and sub[0] == Nodetype.BASE \
            and _BASE.get(sub[1][0], ("",))[0] == "uint8":
        return types.array[types.uint8, length]  # a fixed octet array: bytes of that length
    # (An octet *sequence* stays sequence[uint8]: the binding cannot describe a ``bytes``
    # member in the XTypes type information it sends at discovery.)
    element = _field_type(sub, types)
    if node == Nodetype.ARRAY:
        return types.array[element, length]
    return types.sequence[element, length] if length else types.sequence[element]


@lru_cache(maxsize=None)
def _fields(ros_type: str) -> list[tuple[str, Any]]:
    return list(typestore().fielddefs[_full(ros_type)][1])


def to_dds(message: Any) -> Any:
    """The DDS sample of a rosbags message (its type is ``message.__msgtype__``)."""
    return _to_dds(message, message.__msgtype__)


def _to_dds(message: Any, ros_type: str) -> Any:
    from rosbags.interfaces import Nodetype

    values = {}
    for name, (node, detail) in _fields(ros_type):
        value = getattr(message, name)
        if node == Nodetype.BASE:
            values[name] = value
        elif node == Nodetype.NAME:
            values[name] = _to_dds(value, detail)
        else:
            sub = detail[0]
            if sub[0] == Nodetype.NAME:
                values[name] = [_to_dds(v, sub[1]) for v in value]
            elif node == Nodetype.ARRAY and _BASE.get(sub[1][0], ("",))[0] == "uint8":
                values[name] = np.asarray(value, dtype=np.uint8).tobytes()
            elif sub[1][0] == "string":
                values[name] = list(value)
            else:
                values[name] = np.asarray(value).tolist()
    return idl_type(ros_type)(**values)


def from_dds(sample: Any, ros_type: str) -> Any:
    """The rosbags message of a DDS sample of ``ros_type`` (arrays as numpy, like rosbags)."""
    from rosbags.interfaces import Nodetype

    ros_type = _full(ros_type)
    values = {}
    for name, (node, detail) in _fields(ros_type):
        value = getattr(sample, name)
        if node == Nodetype.BASE:
            values[name] = value
        elif node == Nodetype.NAME:
            values[name] = from_dds(value, detail)
        else:
            sub = detail[0]
            if sub[0] == Nodetype.NAME:
                values[name] = [from_dds(v, sub[1]) for v in value]
            elif sub[1][0] == "string":
                values[name] = list(value)
            else:
                dtype = _BASE[sub[1][0]][1]
                if isinstance(value, (bytes, bytearray)):
                    values[name] = np.frombuffer(bytes(value), dtype=np.uint8).copy()
                else:
                    values[name] = np.asarray(value, dtype=dtype)
    return typestore().types[ros_type](**values)


def cdr_bytes(message: Any) -> bytes:
    """The CDR bytes the DDS writer puts on the wire for a rosbags message (XCDR1, little
    endian, with the 4-byte encapsulation header: what rosbags' ``serialize_cdr`` gives)."""
    return bytes(to_dds(message).serialize(use_version_2=False))


# ------------------------------------------------------------------------------------ QoS
@dataclass(frozen=True)
class QosProfile:
    """A ROS 2 QoS profile: reliability, durability and history depth."""

    reliable: bool
    transient_local: bool
    depth: int

    def dds(self) -> Any:
        """The Cyclone DDS Qos (classic CDR only, as rmw_cyclonedds writes)."""
        try:
            from cyclonedds.core import Policy, Qos
            from cyclonedds.util import duration
        except ImportError as exc:
            raise _missing(exc) from None
        return Qos(
            Policy.Reliability.Reliable(duration(milliseconds=100)) if self.reliable
            else Policy.Reliability.BestEffort,
            Policy.Durability.TransientLocal if self.transient_local
            else Policy.Durability.Volatile,
            Policy.History.KeepLast(self.depth),
            Policy.DataRepresentation(use_cdrv0_representation=True))


#: ROS 2's profiles (rmw/qos_profiles.h): sensor data is best effort, depth 5; the default
#: is reliable, volatile, depth 10; "latched" topics (/map from map_server, /tf_static from
#: the static broadcaster) are reliable and transient-local, depth 1; /tf (tf2_ros) depth 100.
QOS_PROFILES: dict[str, QosProfile] = {
    "sensor_data": QosProfile(reliable=False, transient_local=False, depth=5),
    "default": QosProfile(reliable=True, transient_local=False, depth=10),
    "latched": QosProfile(reliable=True, transient_local=True, depth=1),
    "tf": QosProfile(reliable=True, transient_local=False, depth=100),
}


# --------------------------------------------------------------------------- participants
#: Cyclone DDS configuration for loopback only (no multicast: discovery by unicast to
#: 127.0.0.1), for tests and for a simulator and a mission on one machine.
LOOPBACK_CONFIG = ("<CycloneDDS><Domain id=\"any\"><General><Interfaces>"
                   "<NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
                   "<AllowMulticast>false</AllowMulticast></General>"
                   "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
                   "<MaxAutoParticipantIndex>30</MaxAutoParticipantIndex>"
                   "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
                   "</Domain></CycloneDDS>")


_LOOPBACK_DOMAINS: dict[int, Any] = {}


def participant(domain_id: int, loopback: bool = False) -> Any:
    """A DDS domain participant on ``domain_id`` (loopback only with ``loopback``; otherwise
    Cyclone DDS's defaults, or the ``CYCLONEDDS_URI`` configuration, as a ROS 2 node uses).

    Raises:
        RosError: Cyclone DDS is not installed, or the participant cannot be created.
    """
    try:
        from cyclonedds.core import DDSException
        from cyclonedds.domain import Domain, DomainParticipant
    except ImportError as exc:
        raise _missing(exc) from None
    check_domain_id(domain_id)
    try:
        if loopback and domain_id not in _LOOPBACK_DOMAINS:
            # A Domain object configures the domain before a participant joins it; it stays
            # for the process (a second one on the same id is refused).
            _LOOPBACK_DOMAINS[domain_id] = Domain(domain_id, LOOPBACK_CONFIG)
        return DomainParticipant(domain_id)
    except DDSException as exc:
        raise RosError(f"cannot join DDS domain {domain_id}: {exc}") from None


class DdsNode:
    """One process's ROS 2 presence: a participant, and its topics, readers and writers.

    Args:
        domain_id: the ROS domain id.
        namespace: the ROS namespace relative topic names resolve in.
        loopback: keep to 127.0.0.1 (:data:`LOOPBACK_CONFIG`).
    """

    def __init__(self, domain_id: int = 0, namespace: str = "", loopback: bool = False) -> None:
        self.domain_id = check_domain_id(domain_id)
        self.namespace = namespace
        if namespace:
            ros_topic("x", namespace)  # a bad namespace is an error now, not at the first topic
        self.participant = participant(domain_id, loopback)
        self._topics: dict[str, Any] = {}

    @property
    def where(self) -> str:
        """Where this node's topics are, for messages: ``DDS domain 7``."""
        return f"DDS domain {self.domain_id}"

    def _topic(self, name: str, ros_type: str) -> Any:
        from cyclonedds.topic import Topic

        dds_name = dds_topic_name(name, self.namespace)
        topic = self._topics.get(dds_name)
        if topic is None:
            topic = Topic(self.participant, dds_name, idl_type(ros_type))
            self._topics[dds_name] = topic
        return topic

    def writer(self, name: str, ros_type: str, qos: str = "default") -> DdsWriter:
        from cyclonedds.pub import DataWriter

        topic = self._topic(name, ros_type)
        return DdsWriter(DataWriter(self.participant, topic, qos=QOS_PROFILES[qos].dds()),
                         ros_topic(name, self.namespace))

    def reader(self, name: str, ros_type: str, qos: str = "default") -> DdsReader:
        from cyclonedds.sub import DataReader

        # No listener: Python callbacks on DDS's threads crashed the process when a reader
        # was deleted while data came in; samples are taken on the caller's thread instead.
        topic = self._topic(name, ros_type)
        return DdsReader(DataReader(self.participant, topic, qos=QOS_PROFILES[qos].dds()),
                         _full(ros_type), ros_topic(name, self.namespace))

    def close(self) -> None:
        """Leave the domain (deletes every reader, writer and topic of this node)."""
        if self.participant is not None:
            try:
                from cyclonedds.core import Entity

                Entity.__del__(self.participant)  # noqa: PLC2801 (the binding's own close)
            except Exception:  # already gone
                pass
            self.participant = None


class DdsWriter:
    """Writes rosbags messages to one ROS 2 topic.

    The payload is rosbags' CDR of the message (numpy-fast: the binding's own Python
    serialiser takes seconds for a camera frame, whose bytes are a list of ints to it),
    handed to the DataWriter as it is; the topic's type is the generated struct, and the
    tests check that its serialisation is these same bytes, so what discovery announces is
    what is written.
    """

    def __init__(self, writer: Any, topic: str) -> None:
        self.writer = writer
        self.topic = topic
        self.count = 0

    def write(self, message: Any) -> None:
        from cyclonedds._clayer import ddspy_write
        from cyclonedds.core import DDSException

        data = encode(message)
        data = data.ljust((len(data) + 3) & ~3, b"\0")  # RTPS payloads are 4-byte multiples
        ret = ddspy_write(self.writer._ref, data)
        if ret < 0:
            raise DDSException(ret, f"writing to {self.topic}")
        self.count += 1


class DdsReader:
    """Takes what arrived on one ROS 2 topic, as rosbags messages.

    Attributes:
        arrived: ``time.monotonic()`` of the last take that found data (None: never).
    """

    def __init__(self, reader: Any, ros_type: str, topic: str) -> None:
        self.reader = reader
        self.ros_type = ros_type
        self.topic = topic
        self.count = 0
        self.arrived: float | None = None

    def take(self, n: int = 100) -> list[Any]:
        """Every sample waiting (up to ``n``), oldest first, decoded by rosbags from the
        bytes received (as :class:`DdsWriter` encodes)."""
        from cyclonedds._clayer import ddspy_take
        from cyclonedds.core import DDSException, InstanceState, SampleState, ViewState

        taken = ddspy_take(self.reader._ref,
                           SampleState.Any | ViewState.Any | InstanceState.Any, n)
        if isinstance(taken, int):
            raise DDSException(taken, f"taking from {self.topic}")
        # Invalid samples (a writer went away) carry no data.
        messages = [decode(data, self.ros_type) for data, info in taken if info.valid_data]
        self.count += len(messages)
        if messages:
            self.arrived = time.monotonic()
        return messages

    def latest(self) -> Any | None:
        """The newest sample waiting (older ones are dropped), or None."""
        taken = self.take()
        return taken[-1] if taken else None


