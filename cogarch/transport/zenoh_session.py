"""The zenoh bus: loopback by default, multicast scouting off, sessions closed cleanly at exit.

zenoh is imported only here and only when a :class:`ZenohBus` is opened, so the base install
works without the ``dist`` extra. Two safety defaults differ from zenoh's own: a session listens
on ``tcp/127.0.0.1`` (zenoh listens on every interface) and does not scout by multicast (zenoh
does, and would join every peer on the LAN). A session with a live Python-callback subscriber
keeps the interpreter from exiting, so every bus is closed by ``close()``, by its context
manager or, failing both, by an ``atexit`` hook.
"""

from __future__ import annotations

import atexit
import json
import logging
import re
import socket
import threading
import weakref
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from cogarch.errors import ConfigError
from cogarch.transport.namespace import Namespaced, namespace_prefix
from cogarch.transport.settings import TlsFiles, access_control_config, is_loopback
from cogarch.transport.bus import (Handle, RequestHandler, SampleCallback, TransportError,
                                   check_key, check_name, default_process_id, new_run_id,
                                   process_token)

#: Most keys a bus keeps a declared zenoh publisher for (further keys use ``session.put``).
_MAX_PUBLISHERS = 256

#: zenoh's own default port, used when a locator names none.
DEFAULT_PORT = 7447

_ENDPOINT = re.compile(r"^(tcp|udp|quic|tls|ws|unixsock-stream)/.+$")

log = logging.getLogger(__name__)


def require_zenoh() -> Any:
    """The ``zenoh`` module.

    Raises:
        TransportError: eclipse-zenoh is not installed (it comes with the ``dist`` extra).
    """
    try:
        import zenoh
    except ImportError as exc:
        raise TransportError(
            "running components in several processes needs eclipse-zenoh: "
            "pip install 'cogarch[dist]'  (or: pip install eclipse-zenoh)") from exc
    return zenoh


def loopback(port: int) -> str:
    """The zenoh locator ``tcp/127.0.0.1:<port>``."""
    return f"tcp/127.0.0.1:{int(port)}"


def pick_free_port() -> int:
    """A TCP port on 127.0.0.1 that was free a moment ago (for tests and examples)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as probe:
        probe.bind(("127.0.0.1", 0))
        return int(probe.getsockname()[1])


@dataclass
class ZenohSettings:
    """How a process joins the zenoh network.

    Attributes:
        listen: locators to accept connections on; loopback on a free port by default
            (``tcp/127.0.0.1:0``, or ``tls/127.0.0.1:0`` with ``tls``), so peers found by
            gossip can connect (never every interface unless listed here).
        connect: locators of peers to connect to (retried until they come up).
        lease: seconds after which a silent peer (dead, hung, cut off) is declared gone and
            its liveliness tokens dropped.
        multicast_scouting: find peers by UDP multicast (off: only configured locators and
            the gossip of connected peers are used).
        tls: this process's certificates: every link is then mutual TLS (use ``tls/``
            locators); None: plain TCP, which is only allowed on loopback.
        peers: certificate common name -> key expressions that peer may write (zenoh access
            control; every listed peer may read everything; unlisted ones nothing). None: no
            access control (any peer the CA signed may do anything).
        insecure: allow listening on a non-loopback interface without TLS (warned about).
        robot, domain: the namespace ``<domain>/<robot>/`` :func:`open_bus` puts before
            every key (None: no namespace).
    """

    listen: list[str] | None = None
    connect: list[str] = field(default_factory=list)
    lease: float = 2.0
    multicast_scouting: bool = False
    tls: TlsFiles | None = None
    peers: dict[str, list[str]] | None = None
    insecure: bool = False
    robot: str | None = None
    domain: int = 0

    def __post_init__(self) -> None:
        if self.listen is None:
            self.listen = ["tls/127.0.0.1:0" if self.tls is not None else "tcp/127.0.0.1:0"]
        for key in ("listen", "connect"):
            value = getattr(self, key)
            if isinstance(value, str) or not isinstance(value, Sequence):
                raise ConfigError(f"expected a list of locators such as 'tcp/127.0.0.1:7447', "
                                  f"got {value!r}", key=key)
            for endpoint in value:
                if not isinstance(endpoint, str) or not _ENDPOINT.match(endpoint):
                    raise ConfigError(f"'{endpoint}' is not a zenoh locator; expected "
                                      f"'<protocol>/<address>', e.g. 'tcp/127.0.0.1:7447'", key=key)
            setattr(self, key, list(value))
        if not isinstance(self.lease, (int, float)) or not 0.1 <= self.lease <= 600:
            raise ConfigError(f"expected seconds between 0.1 and 600, got {self.lease!r}",
                              key="lease")
        for endpoint in self.listen + self.connect:
            if endpoint.startswith("tls/") and self.tls is None:
                raise ConfigError(f"'{endpoint}' is a TLS locator but no certificates are set "
                                  f"(tls: ca, certificate, private_key)", key="tls")
        exposed = [e for e in self.listen if not is_loopback(e) and not e.startswith("tls/")]
        if self.tls is not None and not self.insecure:
            plain = [e for e in self.listen if not e.startswith("tls/")]
            if plain:
                raise ConfigError(f"with certificates set, listen on 'tls/' locators only: "
                                  f"{plain} would let any local process in without one "
                                  f"(or set 'insecure: true')", key="listen")
        if exposed and self.insecure:
            log.warning("zenoh settings listen on %s WITHOUT authentication (insecure: true): "
                        "anyone who reaches it can write the graph and command the robot",
                        exposed)
        elif exposed:
            raise ConfigError(
                f"refusing to listen on {exposed} without authentication: any machine that "
                f"reaches it could rewrite the graph and drive the robot. Use 'tls/' locators "
                f"with certificates (docs/transport.md), or set 'insecure: true' on a network "
                f"you trust", key="listen")
        if self.peers is not None:
            if self.tls is None:
                raise ConfigError("access control names peers by their certificate: set tls "
                                  "too", key="peers")
            for name, writes in self.peers.items():
                if isinstance(writes, str) or not isinstance(writes, Sequence) or \
                        not all(isinstance(w, str) and w for w in writes):
                    raise ConfigError(f"expected a list of key expressions peer '{name}' may "
                                      f"write, got {writes!r}", key=f"peers.{name}")
        if self.robot is not None:
            try:
                namespace_prefix(self.robot, self.domain)
            except TransportError as exc:
                raise ConfigError(str(exc), key="robot") from None

    @property
    def authenticated(self) -> bool:
        """Whether peers must show a certificate signed by our CA (mutual TLS)."""
        return self.tls is not None

    def to_config(self) -> Any:
        """The ``zenoh.Config`` these settings describe."""
        zenoh = require_zenoh()
        config = zenoh.Config()
        config.insert_json5("mode", json.dumps("peer"))
        config.insert_json5("listen/endpoints", json.dumps(self.listen))
        config.insert_json5("connect/endpoints", json.dumps(self.connect))
        config.insert_json5("scouting/multicast/enabled", json.dumps(self.multicast_scouting))
        config.insert_json5("transport/link/tx/lease", json.dumps(int(self.lease * 1000)))
        # Several keep-alives per lease: one lost keep-alive must not drop a live peer.
        config.insert_json5("transport/link/tx/keep_alive", json.dumps(4))
        # Retry quickly: a restarted process is found again within about half a second.
        config.insert_json5("connect/retry", json.dumps(
            {"period_init_ms": 100, "period_max_ms": 500, "period_increase_factor": 2}))
        if self.tls is not None:
            self.tls.check()
            config.insert_json5("transport/link/tls", json.dumps(self.tls.zenoh_config()))
        if self.peers is not None:
            config.insert_json5("access_control", json.dumps(access_control_config(self.peers)))
        return config


_open_buses: weakref.WeakSet[ZenohBus] = weakref.WeakSet()
_open_lock = threading.Lock()


def _close_all_at_exit() -> None:
    with _open_lock:
        buses = list(_open_buses)
    for bus in buses:
        bus.close()


# zenoh runs Python callbacks on non-daemon threads, and the interpreter joins those *before*
# ordinary atexit hooks run; threading's own exit hooks run before that join (concurrent.futures
# relies on them), so register there when available.
_register_before_thread_join = getattr(threading, "_register_atexit", None)
if _register_before_thread_join is not None:
    _register_before_thread_join(_close_all_at_exit)
atexit.register(_close_all_at_exit)


class _ZenohHandle:
    def __init__(self, bus: ZenohBus, entity: Any) -> None:
        self._bus = bus
        self._entity: Any = entity

    def close(self) -> None:
        entity, self._entity = self._entity, None
        if entity is not None:
            self._bus._forget(self)
            try:
                entity.undeclare()
            except Exception:  # noqa: BLE001 - already gone with its session
                pass

    def _drop(self) -> None:
        self._entity = None


class _ZenohRequest:
    def __init__(self, query: Any) -> None:
        self._query: Any = query
        self.key = str(query.key_expr)
        payload = query.payload
        self.payload = payload.to_bytes() if payload is not None else b""

    def reply(self, payload: bytes) -> None:
        if self._query is not None:
            self._query.reply(self._query.key_expr, payload)

    def reply_error(self, message: str) -> None:
        if self._query is not None:
            self._query.reply_err(message.encode())

    def finish(self) -> None:
        query, self._query = self._query, None
        if query is not None:
            query.drop()


class ZenohBus:
    """A :class:`~cogarch.transport.bus.Bus` over a zenoh peer session.

    Use it as a context manager, or call :meth:`close`; an ``atexit`` hook closes any bus left
    open so the interpreter can exit.

    Args:
        process_id: this process's name on the network (one key chunk); ``<host>-<pid>`` by default.
        settings: how to join; :class:`ZenohSettings` defaults (loopback, no multicast) otherwise.
        **options: shorthand for ``ZenohSettings(**options)`` (``listen``, ``connect``, ``lease``).

    Raises:
        TransportError: zenoh is missing or the session cannot open (for example a port in use).
    """

    def __init__(self, process_id: str | None = None, settings: ZenohSettings | None = None,
                 **options: Any) -> None:
        if settings is not None and options:
            raise TypeError("give either settings or options, not both")
        self.process_id = check_name(process_id or default_process_id(), "process id")
        self.run_id = new_run_id()
        self.settings = settings if settings is not None else ZenohSettings(**options)
        zenoh = require_zenoh()
        self._zenoh = zenoh
        try:
            self._session = zenoh.open(self.settings.to_config())
        except zenoh.ZError as exc:
            raise TransportError(f"cannot open a zenoh session listening on "
                                 f"{self.settings.listen} and connecting to "
                                 f"{self.settings.connect}: {exc}") from exc
        self._handles: list[_ZenohHandle] = []
        self._publishers: dict[str, Any] = {}  # key -> zenoh.Publisher (see publish)
        self._lock = threading.Lock()
        self._closed = False
        with _open_lock:
            _open_buses.add(self)
        self._presence = self.declare_token(process_token(self.process_id, self.run_id))

    # -------------------------------------------------------------------------- messages
    def publish(self, key: str, payload: bytes) -> None:
        # A declared publisher per key (the first _MAX_PUBLISHERS keys): its key expression is
        # resolved and routed once, not on every put; across processes at 1,000/s that was
        # 20-60 us of the median latency (benchmarks/bench_transport.py, raw zenoh rows).
        # Congestion control stays zenoh's default, DROP: a frozen peer must not stall this
        # process (BLOCK would hold every put for seconds); change feeds detect a dropped delta
        # and resynchronise. Not ``express``: it measured no lower latency and costs batching.
        publisher = self._publishers.get(key)
        if publisher is not None:
            try:
                publisher.put(payload)
            except self._zenoh.ZError:
                self._check_open()  # closed meanwhile by another thread: say so
                raise
            return
        self._check_open()
        if len(self._publishers) < _MAX_PUBLISHERS:
            with self._lock:
                publisher = self._publishers.get(key)
                if publisher is None:
                    publisher = self._session.declare_publisher(key)
                    self._publishers[key] = publisher
            publisher.put(payload)
            return
        self._session.put(key, payload)

    def subscribe(self, key_expr: str, callback: SampleCallback) -> Handle:
        self._check_open()
        check_key(key_expr, "key expression", wildcards=True)

        def on_sample(sample: Any) -> None:
            callback(str(sample.key_expr), sample.payload.to_bytes())

        return self._keep(self._session.declare_subscriber(key_expr, on_sample))

    def serve(self, key_expr: str, handler: RequestHandler) -> Handle:
        self._check_open()
        check_key(key_expr, "key expression", wildcards=True)
        return self._keep(self._session.declare_queryable(
            key_expr, lambda query: handler(_ZenohRequest(query))))

    def query(self, key_expr: str, payload: bytes = b"", *,
              on_reply: SampleCallback, on_error: Callable[[str], None] | None = None,
              on_done: Callable[[], None] | None = None, timeout: float = 2.0) -> None:
        self._check_open()

        def on_answer(reply: Any) -> None:
            if reply.ok is not None:
                on_reply(str(reply.ok.key_expr), reply.ok.payload.to_bytes())
            elif on_error is not None:
                on_error(reply.err.payload.to_string())

        handler = self._zenoh.handlers.Callback(on_answer, on_done)
        # Every reply as it comes (zenoh's default would keep the latest per key and hold
        # replies until the query ends): a snapshot in parts is decoded part by part while
        # the next travel, and the in-process bus behaves the same.
        self._session.get(key_expr, handler, payload=payload or None, timeout=timeout,
                          consolidation=self._zenoh.ConsolidationMode.NONE)

    # ------------------------------------------------------------------------ liveliness
    def declare_token(self, key: str) -> Handle:
        self._check_open()
        check_key(key, "token key")
        return self._keep(self._session.liveliness().declare_token(key))

    def watch_tokens(self, key_expr: str, on_alive: Callable[[str], None],
                     on_lost: Callable[[str], None]) -> Handle:
        self._check_open()
        check_key(key_expr, "key expression", wildcards=True)
        put = self._zenoh.SampleKind.PUT

        def on_sample(sample: Any) -> None:
            (on_alive if sample.kind == put else on_lost)(str(sample.key_expr))

        return self._keep(self._session.liveliness().declare_subscriber(
            key_expr, on_sample, history=True))

    # --------------------------------------------------------------------------- closing
    def close(self) -> None:
        """Undeclare every subscriber, queryable and token, then close the session."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
            handles, self._handles = self._handles, []
            publishers, self._publishers = list(self._publishers.values()), {}
        for publisher in publishers:
            try:
                publisher.undeclare()
            except Exception:  # noqa: BLE001 - closing anyway
                pass
        for handle in reversed(handles):
            entity = handle._entity
            handle._drop()
            if entity is not None:
                try:
                    entity.undeclare()
                except Exception:  # noqa: BLE001 - closing anyway
                    pass
        try:
            self._session.close()
        finally:
            with _open_lock:
                _open_buses.discard(self)

    @property
    def closed(self) -> bool:
        return self._closed

    @property
    def zenoh_session(self) -> Any:
        """The underlying ``zenoh.Session`` (for what this bus does not wrap)."""
        return self._session

    def __enter__(self) -> ZenohBus:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _keep(self, entity: Any) -> Handle:
        handle = _ZenohHandle(self, entity)
        with self._lock:
            self._handles.append(handle)
        return handle

    def _forget(self, handle: _ZenohHandle) -> None:
        with self._lock:
            if handle in self._handles:
                self._handles.remove(handle)

    def _check_open(self) -> None:
        if self._closed:
            raise TransportError(f"zenoh bus of process '{self.process_id}' is closed")

    def __repr__(self) -> str:
        return (f"<ZenohBus '{self.process_id}' listen={self.settings.listen} "
                f"connect={self.settings.connect}{' closed' if self._closed else ''}>")


def open_bus(process_id: str | None = None, settings: ZenohSettings | None = None) -> Any:
    """A zenoh bus from ``settings``, inside its namespace when they name a robot.

    Closing the returned bus closes the session too.
    """
    settings = settings if settings is not None else ZenohSettings()
    bus = ZenohBus(process_id, settings)
    if settings.robot is None:
        return bus
    return Namespaced(bus, settings.robot, settings.domain, owns_bus=True)
