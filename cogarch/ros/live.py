"""Watch a run live in Foxglove: the run's ROS 2 topics over the Foxglove WebSocket protocol.

:class:`LiveServer` is a :class:`~cogarch.ros.run_topics.TopicSink` on foxglove-sdk's
WebSocket server: each topic is a channel with its ``ros2msg`` schema and CDR messages, the
same bytes the recorder writes, so Foxglove decodes them as it decodes a ROS 2 robot's. A
client that subscribes to a latched topic (``/map``, ``/tf_static``) late gets its last message
again, as a transient-local subscriber would. The server listens on loopback by default.
"""

from __future__ import annotations

import threading
from typing import Any

from cogarch.ros.messages import RosError, schema_text
from cogarch.ros.run_topics import Topic


class _Resubscribe:
    """foxglove-sdk listener: notes which latched topics a client just subscribed to."""

    def __init__(self, server: LiveServer) -> None:
        self._server = server

    def on_subscribe(self, client: Any, channel: Any) -> None:
        with self._server._lock:
            self._server._resend.add(channel.topic)

    def on_unsubscribe(self, client: Any, channel: Any) -> None:
        return None


class LiveServer:
    """A Foxglove WebSocket server carrying the run's topics.

    Args:
        host: the address to listen on (loopback by default: only this machine can connect).
        port: the TCP port (0: any free one; :attr:`port` tells which).

    Raises:
        RosError: foxglove-sdk is missing, or the port cannot be opened.
    """

    def __init__(self, host: str = "127.0.0.1", port: int = 8765) -> None:
        try:
            import foxglove
        except ImportError as exc:
            raise RosError(f"--live needs the 'ros' extra: pip install 'cogarch[ros]' ({exc})") \
                from None
        self._foxglove = foxglove
        self._context = foxglove.Context()  # our own: nothing else logged in the process mixes in
        self._lock = threading.Lock()
        self._resend: set[str] = set()
        self._channels: dict[str, Any] = {}
        self._latched: dict[str, tuple[bytes, int]] = {}
        self.messages = 0
        try:
            self._server = foxglove.start_server(
                name="cogarch", host=host, port=port, context=self._context,
                server_listener=_Resubscribe(self), supported_encodings=["cdr"])
        except Exception as exc:  # noqa: BLE001 - the SDK raises its own error types
            raise RosError(f"cannot start the live server on {host}:{port}: {exc}") from None
        self.host = host
        self.port = int(self._server.port)
        self.closed = False

    @property
    def url(self) -> str:
        """The address to open in Foxglove (Open connection -> Foxglove WebSocket)."""
        return f"ws://{self.host}:{self.port}"

    def add_topic(self, topic: Topic) -> None:
        if topic.name in self._channels:
            return
        fg = self._foxglove
        self._channels[topic.name] = fg.Channel(
            topic.name, message_encoding="cdr", context=self._context,
            schema=fg.Schema(name=topic.type, encoding="ros2msg",
                             data=schema_text(topic.type).encode()))
        if topic.latched:
            self._latched.setdefault(topic.name, (b"", -1))

    def write(self, topic: str, data: bytes, t: float) -> None:
        ns = max(0, int(round(t * 1e9)))
        if topic in self._latched:
            self._latched[topic] = (data, ns)
        with self._lock:
            resend, self._resend = self._resend, set()
        for name in resend:
            last, last_ns = self._latched.get(name, (b"", -1))
            if last_ns >= 0 and name != topic:
                self._channels[name].log(last, log_time=last_ns)
        self._channels[topic].log(data, log_time=ns)
        self.messages += 1

    def close(self) -> None:
        if self.closed:
            return
        self._server.stop()
        for channel in self._channels.values():
            channel.close()
        self.closed = True
