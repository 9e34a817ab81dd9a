"""Namespaces: several robots on one network, each seeing only its own keys unless asked.

Like ``ROS_DOMAIN_ID`` plus a robot name: every key a component uses is prefixed with
``<domain>/<robot>/``, so two robots running the same components (each with a graph called
``robot``, an ``activation_host``, a ``robot_feed``) share one zenoh network without seeing
or overwriting each other. A :class:`Namespaced` bus is a view: several views can share one
session, which is how a watcher follows two robots from one process::

    bus = ZenohBus("watcher", connect=[...])
    robot_a, robot_b = Namespaced(bus, "robot_a"), Namespaced(bus, "robot_b")
    GraphReplica(robot_a, graph_a, "robot"); GraphReplica(robot_b, graph_b, "robot")

Callbacks get keys without the prefix, so the code above a view is the code above a bus.
Each view declares its process's liveliness token inside its namespace, so activation hosts
and stand-ins of one robot watch only that robot's processes.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from cogarch.transport.bus import (Bus, Handle, Request, RequestHandler, SampleCallback,
                                   TransportError, check_name, process_token)

#: Largest domain id accepted (ROS 2 allows 0-232; any small integer will do here).
MAX_DOMAIN = 232


def namespace_prefix(robot: str, domain: int = 0) -> str:
    """The key prefix ``<domain>/<robot>``.

    Raises:
        TransportError: ``robot`` is not one key chunk, or ``domain`` is not 0..232.
    """
    if isinstance(domain, bool) or not isinstance(domain, int) or not 0 <= domain <= MAX_DOMAIN:
        raise TransportError(f"domain id {domain!r} must be an integer from 0 to {MAX_DOMAIN}")
    return f"{domain}/{check_name(robot, 'robot name')}"


class _ScopedRequest:
    def __init__(self, request: Request, key: str) -> None:
        self._request = request
        self.key = key
        self.payload = request.payload

    def reply(self, payload: bytes) -> None:
        self._request.reply(payload)

    def reply_error(self, message: str) -> None:
        self._request.reply_error(message)

    def finish(self) -> None:
        self._request.finish()


class Namespaced:
    """A :class:`~cogarch.transport.bus.Bus` whose keys all live under ``<domain>/<robot>/``.

    Args:
        bus: the bus (session) underneath; closing the view does not close it.
        robot: the robot's name (one key chunk).
        domain: the domain id, as ``ROS_DOMAIN_ID``: robots in different domains never meet.
        owns_bus: close ``bus`` when the view is closed (a process's one and only view).
    """

    def __init__(self, bus: Bus, robot: str, domain: int = 0, *, owns_bus: bool = False) -> None:
        self.inner = bus
        self.owns_bus = owns_bus
        self.robot = robot
        self.domain = domain
        self.prefix = namespace_prefix(robot, domain)
        self.process_id = bus.process_id
        self.run_id = bus.run_id
        self._cut = len(self.prefix) + 1
        self._handles: list[Handle] = []
        self._closed = False
        self.declare_token(process_token(self.process_id, self.run_id))

    def key(self, key: str) -> str:
        """The full key of ``key`` in this namespace."""
        return f"{self.prefix}/{key}"

    def _strip(self, key: str) -> str:
        return key[self._cut:] if key.startswith(self.prefix + "/") else key

    def _keep(self, handle: Handle) -> Handle:
        self._handles.append(handle)
        return handle

    def publish(self, key: str, payload: bytes) -> None:
        self.inner.publish(self.key(key), payload)

    def subscribe(self, key_expr: str, callback: SampleCallback) -> Handle:
        strip = self._strip
        return self._keep(self.inner.subscribe(
            self.key(key_expr), lambda key, payload: callback(strip(key), payload)))

    def serve(self, key_expr: str, handler: RequestHandler) -> Handle:
        strip = self._strip
        return self._keep(self.inner.serve(
            self.key(key_expr),
            lambda request: handler(_ScopedRequest(request, strip(request.key)))))

    def query(self, key_expr: str, payload: bytes = b"", *,
              on_reply: SampleCallback, on_error: Callable[[str], None] | None = None,
              on_done: Callable[[], None] | None = None, timeout: float = 2.0) -> None:
        strip = self._strip
        self.inner.query(self.key(key_expr), payload,
                         on_reply=lambda key, data: on_reply(strip(key), data),
                         on_error=on_error, on_done=on_done, timeout=timeout)

    def declare_token(self, key: str) -> Handle:
        return self._keep(self.inner.declare_token(self.key(key)))

    def watch_tokens(self, key_expr: str, on_alive: Callable[[str], None],
                     on_lost: Callable[[str], None]) -> Handle:
        strip = self._strip
        return self._keep(self.inner.watch_tokens(
            self.key(key_expr), lambda key: on_alive(strip(key)),
            lambda key: on_lost(strip(key))))

    def close(self) -> None:
        """Withdraw what was declared through this view (and close the bus if it owns it)."""
        if self._closed:
            return
        self._closed = True
        for handle in reversed(self._handles):
            handle.close()
        self._handles = []
        if self.owns_bus:
            self.inner.close()

    @property
    def closed(self) -> bool:
        return self._closed or bool(getattr(self.inner, "closed", False))

    def __enter__(self) -> Namespaced:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __getattr__(self, name: str) -> Any:  # zenoh_session and the like, from the bus below
        if name == "inner":
            raise AttributeError(name)
        return getattr(self.inner, name)

    def __repr__(self) -> str:
        return f"<Namespaced {self.prefix!r} over {self.inner!r}>"
