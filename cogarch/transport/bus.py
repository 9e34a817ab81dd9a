"""The message bus components talk over: in-process by default, zenoh between processes.

A bus carries four things, with zenoh's meaning so that the in-process bus and the zenoh bus
are interchangeable: publications on keys, queries answered by a queryable (possibly later,
from the thread that owns the data), and liveliness tokens whose loss tells a watcher that a
process died. Keys are zenoh key expressions: ``/``-separated chunks, ``*`` matches one chunk
and ``**`` any number of chunks.

The in-process bus delivers synchronously on the caller's thread. Several buses on one
:class:`InProcessNetwork` behave like several processes on one zenoh network, which is how the
replication and remote-activation logic is tested without sockets.
"""

from __future__ import annotations

import os
import re
import secrets
import socket
import threading
from collections.abc import Callable
from typing import Protocol

from cogarch.errors import CogarchError

#: Liveliness token every bus declares: ``cogarch/process/<process_id>/<run_id>``.
PROCESS_TOKEN_PREFIX = "cogarch/process"

_KEY_CHUNK = re.compile(r"^[^*$?#/]+$")


class TransportError(CogarchError):
    """A transport problem a user must fix: missing extra, bad key, unreachable peer."""


class Handle(Protocol):
    """Something declared on a bus (subscription, queryable, token) that ``close()`` withdraws."""

    def close(self) -> None: ...


class Request(Protocol):
    """A query received by a queryable. Answer it now or later, from any thread, then ``finish``.

    Attributes:
        key: the key the query was sent to.
        payload: the query's payload (``b""`` when it has none).
    """

    key: str
    payload: bytes

    def reply(self, payload: bytes) -> None: ...

    def reply_error(self, message: str) -> None: ...

    def finish(self) -> None: ...


SampleCallback = Callable[[str, bytes], None]
RequestHandler = Callable[[Request], None]


class Bus(Protocol):
    """What cogarch's distributed parts need from a transport.

    Attributes:
        process_id: the name this process is known by (chosen by the user; two processes may
            be given the same one by mistake).
        run_id: random, new for every bus: tells apart two processes with one ``process_id``
            and a restarted process from its previous run, whatever their clocks say.
    """

    process_id: str
    run_id: str

    def publish(self, key: str, payload: bytes) -> None:
        """Send ``payload`` to every subscriber whose key expression matches ``key``."""

    def subscribe(self, key_expr: str, callback: SampleCallback) -> Handle:
        """Call ``callback(key, payload)`` for every publication matching ``key_expr``."""

    def serve(self, key_expr: str, handler: RequestHandler) -> Handle:
        """Answer queries on ``key_expr``; ``handler`` must ``finish()`` each request (maybe later)."""

    def query(self, key_expr: str, payload: bytes = b"", *,
              on_reply: SampleCallback, on_error: Callable[[str], None] | None = None,
              on_done: Callable[[], None] | None = None, timeout: float = 2.0) -> None:
        """Send a query without waiting: replies, errors and the end arrive through callbacks."""

    def declare_token(self, key: str) -> Handle:
        """Declare a liveliness token; it disappears when closed or when this process dies."""

    def watch_tokens(self, key_expr: str, on_alive: Callable[[str], None],
                     on_lost: Callable[[str], None]) -> Handle:
        """Report tokens matching ``key_expr`` (those alive now first) as they come and go."""

    def close(self) -> None:
        """Withdraw everything declared and leave the network."""


def new_run_id() -> str:
    """A random run id (64 bits, hex): never derived from a clock, so never "older" or "newer"."""
    return secrets.token_hex(8)


def process_token(process_id: str, run_id: str) -> str:
    """The liveliness token of one run of a process."""
    return f"{PROCESS_TOKEN_PREFIX}/{process_id}/{run_id}"


def process_token_expr(process_id: str = "*") -> str:
    """The key expression matching every run's token of ``process_id`` (``*``: of anyone)."""
    return f"{PROCESS_TOKEN_PREFIX}/{process_id}/*"


def parse_process_token(key: str) -> tuple[str, str]:
    """``(process_id, run_id)`` of a process token key (its last two chunks)."""
    process_id, run_id = key.rsplit("/", 2)[-2:]
    return process_id, run_id


def default_process_id() -> str:
    """``<host>-<pid>``, usable as a key chunk."""
    host = re.sub(r"[^A-Za-z0-9_.-]", "_", socket.gethostname()) or "host"
    return f"{host}-{os.getpid()}"


def check_key(key: str, what: str = "key", wildcards: bool = False) -> str:
    """Return ``key`` if it is a valid key (or key expression when ``wildcards``).

    Raises:
        TransportError: an empty chunk, a leading or trailing ``/`` or a reserved character.
    """
    if not key or key.startswith("/") or key.endswith("/"):
        raise TransportError(f"{what} '{key}' is not a valid key: use chunks joined by '/', "
                             f"without a leading or trailing '/'")
    for chunk in key.split("/"):
        if wildcards and chunk in ("*", "**"):
            continue
        if not _KEY_CHUNK.match(chunk):
            raise TransportError(f"{what} '{key}': chunk '{chunk}' is empty or has one of "
                                 f"'*', '$', '?', '#'" + ("" if wildcards else
                                                        " (wildcards are not allowed here)"))
    return key


def check_name(name: str, what: str) -> str:
    """Return ``name`` if it can be one key chunk (a process id, a graph name...).

    Raises:
        TransportError: it is empty or has ``/``, ``*``, ``$``, ``?`` or ``#``.
    """
    if not _KEY_CHUNK.match(name or ""):
        raise TransportError(f"{what} '{name}' must be one key chunk: non-empty, without "
                             f"'/', '*', '$', '?' or '#'")
    return name


def key_matches(key_expr: str, key: str) -> bool:
    """Whether the concrete ``key`` is one of the keys ``key_expr`` denotes (``*``, ``**``)."""
    return _match(key_expr.split("/"), key.split("/"))


def _match(pattern: list[str], chunks: list[str]) -> bool:
    if not pattern:
        return not chunks
    head = pattern[0]
    if head == "**":
        return any(_match(pattern[1:], chunks[i:]) for i in range(len(chunks) + 1))
    if not chunks:
        return False
    if head == "*" or head == chunks[0]:
        return _match(pattern[1:], chunks[1:])
    return False


class _Declared:
    """A handle that runs ``undo`` once when closed."""

    def __init__(self, undo: Callable[[], None]) -> None:
        self._undo: Callable[[], None] | None = undo

    def close(self) -> None:
        undo, self._undo = self._undo, None
        if undo is not None:
            undo()


class _InProcessRequest:
    def __init__(self, key: str, payload: bytes, on_reply: SampleCallback,
                 on_error: Callable[[str], None] | None, on_finished: Callable[[], None]) -> None:
        self.key = key
        self.payload = payload
        self._on_reply = on_reply
        self._on_error = on_error
        self._on_finished = on_finished
        self._done = False

    def reply(self, payload: bytes) -> None:
        if not self._done:
            self._on_reply(self.key, payload)

    def reply_error(self, message: str) -> None:
        if not self._done and self._on_error is not None:
            self._on_error(message)

    def finish(self) -> None:
        if not self._done:
            self._done = True
            self._on_finished()


class InProcessNetwork:
    """What the buses of one Python process share: subscriptions, queryables and tokens."""

    def __init__(self) -> None:
        self.lock = threading.RLock()
        self.subscribers: list[tuple[str, SampleCallback]] = []
        self.queryables: list[tuple[str, RequestHandler]] = []
        self.tokens: dict[str, int] = {}  # key -> how many declarations
        self.token_watchers: list[tuple[str, Callable[[str], None], Callable[[str], None]]] = []


#: The network every :class:`InProcessBus` joins unless given another.
DEFAULT_NETWORK = InProcessNetwork()


class InProcessBus:
    """The default bus: every party lives in this Python process; delivery is synchronous.

    Args:
        process_id: the name this party is known by (one key chunk); ``<host>-<pid>`` by default.
        network: the network to join; :data:`DEFAULT_NETWORK` by default. Give each test its own.
    """

    def __init__(self, process_id: str | None = None, network: InProcessNetwork | None = None) -> None:
        self.process_id = check_name(process_id or default_process_id(), "process id")
        self.run_id = new_run_id()
        self.network = network if network is not None else DEFAULT_NETWORK
        self._declared: list[_Declared] = []
        self._closed = False
        self._presence = self.declare_token(process_token(self.process_id, self.run_id))

    def publish(self, key: str, payload: bytes) -> None:
        self._check_open()
        with self.network.lock:
            targets = [cb for expr, cb in self.network.subscribers if key_matches(expr, key)]
        for callback in targets:
            callback(key, payload)

    def subscribe(self, key_expr: str, callback: SampleCallback) -> Handle:
        self._check_open()
        check_key(key_expr, "key expression", wildcards=True)
        entry = (key_expr, callback)
        with self.network.lock:
            self.network.subscribers.append(entry)
        return self._remember(lambda: self._discard(self.network.subscribers, entry))

    def serve(self, key_expr: str, handler: RequestHandler) -> Handle:
        self._check_open()
        check_key(key_expr, "key expression", wildcards=True)
        entry = (key_expr, handler)
        with self.network.lock:
            self.network.queryables.append(entry)
        return self._remember(lambda: self._discard(self.network.queryables, entry))

    def query(self, key_expr: str, payload: bytes = b"", *,
              on_reply: SampleCallback, on_error: Callable[[str], None] | None = None,
              on_done: Callable[[], None] | None = None, timeout: float = 2.0) -> None:
        """Like zenoh's ``get``: ``on_done`` runs when every matching queryable has finished.

        A queryable that never finishes keeps the query open; the in-process bus has no timer
        thread, so ``timeout`` is only honoured by the zenoh bus.
        """
        self._check_open()
        with self.network.lock:
            handlers = [h for expr, h in self.network.queryables if _intersects(expr, key_expr)]
        remaining = [len(handlers)]

        def finished() -> None:
            remaining[0] -= 1
            if remaining[0] == 0 and on_done is not None:
                on_done()

        if not handlers:
            if on_done is not None:
                on_done()
            return
        for handler in handlers:
            handler(_InProcessRequest(key_expr, payload, on_reply, on_error, finished))

    def declare_token(self, key: str) -> Handle:
        self._check_open()
        check_key(key, "token key")
        net = self.network
        with net.lock:
            net.tokens[key] = net.tokens.get(key, 0) + 1
            first = net.tokens[key] == 1
            watchers = [w for w in net.token_watchers if key_matches(w[0], key)]
        if first:
            for _, on_alive, _ in watchers:
                on_alive(key)

        def undeclare() -> None:
            with net.lock:
                net.tokens[key] -= 1
                last = net.tokens[key] == 0
                if last:
                    del net.tokens[key]
                lost = [w for w in net.token_watchers if key_matches(w[0], key)]
            if last:
                for _, _, on_lost in lost:
                    on_lost(key)

        return self._remember(undeclare)

    def watch_tokens(self, key_expr: str, on_alive: Callable[[str], None],
                     on_lost: Callable[[str], None]) -> Handle:
        self._check_open()
        check_key(key_expr, "key expression", wildcards=True)
        entry = (key_expr, on_alive, on_lost)
        with self.network.lock:
            alive = [k for k in self.network.tokens if key_matches(key_expr, k)]
            self.network.token_watchers.append(entry)
        for key in alive:
            on_alive(key)
        return self._remember(lambda: self._discard(self.network.token_watchers, entry))

    def close(self) -> None:
        """Withdraw everything this bus declared (its process token last, as a dying process)."""
        if self._closed:
            return
        for handle in reversed(self._declared):
            handle.close()
        self._declared.clear()
        self._closed = True

    @property
    def closed(self) -> bool:
        return self._closed

    def __enter__(self) -> InProcessBus:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _remember(self, undo: Callable[[], None]) -> Handle:
        handle = _Declared(undo)
        self._declared.append(handle)
        return handle

    def _discard(self, entries: list, entry: object) -> None:
        with self.network.lock:
            if entry in entries:
                entries.remove(entry)

    def _check_open(self) -> None:
        if self._closed:
            raise TransportError(f"bus of process '{self.process_id}' is closed")

    def __repr__(self) -> str:
        return f"<InProcessBus '{self.process_id}'{' closed' if self._closed else ''}>"


def _intersects(expr_a: str, expr_b: str) -> bool:
    """Whether two key expressions share a key (enough for the literal and ``*`` keys used here)."""
    return key_matches(expr_a, expr_b) or key_matches(expr_b, expr_a)
