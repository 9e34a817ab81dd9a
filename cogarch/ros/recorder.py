"""Record a run as a ROS 2 bag: an MCAP file with ``ros2msg`` schemas and CDR messages.

What ``ros2 bag record -s mcap`` writes: the ``ros2`` profile, one schema per message type
(the definition text with its dependencies), one channel per topic carrying the
``offered_qos_profiles`` rosbag2 stores, so that ``ros2 bag play`` offers a latched topic
(``/map``, ``/tf_static``) as transient local again and late subscribers such as RViz still
get the map. Log and publish times are the run's clock (simulated time in simulation).
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

from cogarch.ros.messages import RosError, schema_text
from cogarch.ros.run_topics import Topic

#: rosbag2's QoS profile (Humble's numeric form): reliability 1 = reliable, durability 1 =
#: transient local, 2 = volatile; history 3 = unknown, as rosbag2 records it.
_QOS = """- history: 3
  depth: 0
  reliability: 1
  durability: {durability}
  deadline:
    sec: 2147483647
    nsec: 4294967295
  lifespan:
    sec: 2147483647
    nsec: 4294967295
  liveliness: 1
  liveliness_lease_duration:
    sec: 2147483647
    nsec: 4294967295
  avoid_ros_namespace_conventions: false"""

TRANSIENT_LOCAL = 1
VOLATILE = 2


def offered_qos_profiles(latched: bool) -> str:
    """The ``offered_qos_profiles`` channel metadata of a topic (transient local if latched)."""
    return _QOS.format(durability=TRANSIENT_LOCAL if latched else VOLATILE)


class McapRecorder:
    """A :class:`~cogarch.ros.run_topics.TopicSink` writing a ROS 2 MCAP file.

    Args:
        path: the ``.mcap`` file to write (its directory is created).

    Attributes:
        messages: messages written so far.
        write_time: wall seconds spent writing (encoding is the publisher's).

    Raises:
        RosError: the file cannot be created, or the ``mcap`` package is missing.
    """

    def __init__(self, path: str | Path) -> None:
        try:
            from mcap.writer import CompressionType, Writer
        except ImportError as exc:
            raise RosError(f"recording needs the 'ros' extra: pip install 'cogarch[ros]' "
                           f"({exc})") from None
        from cogarch import __version__

        self.path = Path(path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._file = open(self.path, "wb")  # noqa: SIM115 - closed in close()
        except OSError as exc:
            raise RosError(f"cannot write the bag {self.path}: {exc.strerror or exc}") from None
        # LZ4: about half zstd's time for a somewhat larger file; ros2 bag, RViz and
        # Foxglove read both.
        self._writer = Writer(self._file, compression=CompressionType.LZ4)
        self._writer.start(profile="ros2", library=f"cogarch {__version__}")
        self._schemas: dict[str, int] = {}
        self._channels: dict[str, int] = {}
        self._sequence: dict[str, int] = {}
        self.messages = 0
        self.write_time = 0.0
        self.closed = False

    def add_topic(self, topic: Topic) -> None:
        if topic.name in self._channels:
            return
        started = time.perf_counter()
        schema = self._schemas.get(topic.type)
        if schema is None:
            schema = self._writer.register_schema(
                name=topic.type, encoding="ros2msg", data=schema_text(topic.type).encode())
            self._schemas[topic.type] = schema
        self._channels[topic.name] = self._writer.register_channel(
            topic=topic.name, message_encoding="cdr", schema_id=schema,
            metadata={"offered_qos_profiles": offered_qos_profiles(topic.latched)})
        self._sequence[topic.name] = 0
        self.write_time += time.perf_counter() - started

    def write(self, topic: str, data: bytes, t: float) -> None:
        self.write_ns(topic, data, max(0, int(round(t * 1e9))))

    def write_ns(self, topic: str, data: bytes, ns: int) -> None:
        """One message stamped ``ns`` nanoseconds (a bag's own log time, copied exactly)."""
        started = time.perf_counter()
        self._sequence[topic] += 1
        self._writer.add_message(channel_id=self._channels[topic], log_time=ns, data=data,
                                 publish_time=ns, sequence=self._sequence[topic])
        self.messages += 1
        self.write_time += time.perf_counter() - started

    def close(self) -> None:
        """Write the summary (indexes, statistics) and close the file."""
        if self.closed:
            return
        started = time.perf_counter()
        self._writer.finish()
        self._file.close()
        self.closed = True
        self.write_time += time.perf_counter() - started

    def __enter__(self) -> McapRecorder:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()
