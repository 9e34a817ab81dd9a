"""A replicated change stream: one identified writer, numbered deltas, snapshots, late joining.

The owner of some state (a knowledge graph, a knowledge base) is a *writer*. Every writer has
an identity: a random run id, new each time it starts (never a clock: a restarted writer with
its clock a minute behind is still recognised as a new run), and a counter, ``seq``, that
numbers its changes. Every message carries the run id. The writer sends each change as a
delta and answers snapshot queries with its state and the number of the last change that
state holds.

A follower follows exactly **one** writer per feed: the one whose liveliness token it saw
first. A second live writer of the same feed is a *conflict*: reported in :attr:`FeedFollower.health`
and logged once naming both (run id and process), never followed silently; messages from
it are dropped and counted. When the followed writer leaves and another one is (or later
becomes) alive, the follower moves to it with a fresh snapshot: that is how a restarted
writer is picked up.

The follower subscribes to the deltas *before* asking for the snapshot, holds what arrives
meanwhile, applies the snapshot and then only the held and later deltas numbered after it: no
gap, no duplicate. A gap, an announced ``seq`` ahead of the replica, or the followed writer's
token reappearing makes it fetch a fresh snapshot, once: deltas held beyond a gap are
discarded after the snapshot rather than trigger another (a forged delta far ahead cannot
cause a storm). Two different deltas with one run id and number, or two different snapshots
answered for one run, mean someone else speaks with the writer's identity: counted as a
collision, logged, and the replica resynchronises (the snapshot is refused while the two
disagree). Only authentication (mutual TLS and access control, docs/transport.md) stops a
peer on the network from doing that; these checks make it visible and self-healing.

Every received message is validated (header, then the adapter's change or state check) before
it is queued; a bad one is dropped and counted in :attr:`FeedFollower.dropped`, never applied.
What waits to be applied is bounded (``max_pending``); overflow discards it and triggers one
resynchronisation instead of growing. Keys, for topic ``T``::

    cogarch/feed/T/delta        publications  {"w": run, "s": seq, "c": change}, or a batch
                                              {"w": run, "s": first seq, "b": [change, ...]}
    cogarch/feed/T/seq          publications  {"w": run, "s": seq}, every ``announce_every`` s
    cogarch/feed/T/snapshot     queryable     {"w": run, "p": process, "s": seq, "n": parts,
                                              "i": index, "state": part}, one reply per part
    cogarch/feed/T/owner/R/P    liveliness token of writer run R of process P

Changes made inside :meth:`ChangeFeed.batch` (a runtime tick's worth) travel as one batch
message: one put, one decode, one header check and one lock for all of them, which is what
lets a follower keep up with tens of thousands of changes a second. Outside a batch each
change is sent at once (the lowest latency).

A snapshot travels in parts of about :data:`SNAPSHOT_PART_BYTES` when the adapter can cut its
state (``snapshot_parts``): each part is decoded and checked on arrival, and the parts of one
``(run, seq)`` are joined by :func:`merge_parts` once all are in; an incomplete set is
abandoned when the query ends, never applied.

Deltas are sent best-effort (a frozen follower must not stall the owner): the periodic
``seq`` announcement reveals a lost *last* delta, which no later delta would.

Changes and states are JSON; the adapters (graph, knowledge base) choose what they hold.
"""

from __future__ import annotations

import gc
import json
import logging
import re
import threading
import time
from collections import Counter, deque
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Any

from cogarch.transport.bus import Bus, Request, TransportError, check_key, new_run_id
from cogarch.transport.wire_json import from_json

#: Root of every change-feed key.
FEED_PREFIX = "cogarch/feed"

#: Largest sequence number accepted (JSON-safe integer).
MAX_SEQ = 2 ** 53

#: Most changes one batch message may carry (a follower refuses longer ones).
MAX_BATCH = 10_000

#: A batch is sent when its changes reach this many bytes: below zenoh's 64 KiB batch, so a
#: batch is never split into fragments (of which losing one loses the whole message).
BATCH_BYTES = 48_000

_RUN_ID = re.compile(r"^[0-9a-f]{16}$")

log = logging.getLogger(__name__)

#: A check of a received change or state: None when good, else why it is refused.
Check = Callable[[Any], "str | None"]


#: A snapshot is answered in parts of about this many bytes (an adapter with
#: ``snapshot_parts``): no message of unbounded size, and the follower decodes and checks each
#: part while the next ones travel.
SNAPSHOT_PART_BYTES = 512 * 1024

#: Most parts one snapshot may have (a follower refuses more: 4 GB at the size above).
MAX_PARTS = 8192

#: A snapshot reply at least this large is decoded and loaded with the garbage collector paused.
LARGE_SNAPSHOT = 256 * 1024

_gc_lock = threading.Lock()
_gc_pauses = 0
_gc_was_enabled = False


def _pause_gc() -> None:
    """Pause the cyclic garbage collector (counted: it resumes when every pause has ended).

    Building the dicts of 50,000 nodes triggers collections that walk every object made so far
    again and again: with them paused, a late join's decoding takes a third of the CPU time
    and adding the nodes two thirds (benchmarks/bench_transport.py). Nothing of a snapshot is
    cyclic garbage; the collector resumes, as it was, when the last pause ends.
    """
    global _gc_pauses, _gc_was_enabled
    with _gc_lock:
        if _gc_pauses == 0:
            _gc_was_enabled = gc.isenabled()
            gc.disable()
        _gc_pauses += 1


def _resume_gc() -> None:
    global _gc_pauses
    with _gc_lock:
        _gc_pauses -= 1
        if _gc_pauses == 0 and _gc_was_enabled:
            gc.enable()


@contextmanager
def _gc_paused() -> Iterator[None]:
    """The collector paused inside (see :func:`_pause_gc`)."""
    _pause_gc()
    try:
        yield
    finally:
        _resume_gc()


def merge_parts(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """The state a snapshot's parts describe together: each member that is an object is the
    union of the parts' (``nodes``), each list their concatenation (``arcs``), in order.

    Raises:
        ValueError: a member that is an object in one part and not in another, or another
            value (a number, a string) that differs between parts.
    """
    if len(parts) == 1:
        return parts[0]
    state = dict(parts[0])
    for part in parts[1:]:
        for key, value in part.items():
            mine = state.get(key)
            if key not in state:
                state[key] = value
            elif type(mine) is dict and type(value) is dict:
                if mine is parts[0].get(key):
                    mine = state[key] = dict(mine)
                mine.update(value)
            elif type(mine) is list and type(value) is list:
                if mine is parts[0].get(key):
                    mine = state[key] = list(mine)
                mine.extend(value)
            elif mine != value:
                raise ValueError(f"member '{key}' differs between the parts")
    return state


def feed_keys(topic: str) -> tuple[str, str, str]:
    """The (delta, snapshot, owner-token prefix) keys of ``topic``."""
    check_key(topic, "feed topic")
    base = f"{FEED_PREFIX}/{topic}"
    return f"{base}/delta", f"{base}/snapshot", f"{base}/owner"


def _seq_key(topic: str) -> str:
    return f"{FEED_PREFIX}/{topic}/seq"


def _header(message: Any, body: str | None) -> tuple[str, int] | str:
    """``(run, seq)`` of a decoded message, or why it is malformed."""
    if not isinstance(message, dict):
        return f"not an object but a {type(message).__name__}"
    run, seq = message.get("w"), message.get("s")
    if not isinstance(run, str) or not _RUN_ID.match(run):
        return f"writer run id {run!r} is not 16 hex digits"
    if not isinstance(seq, int) or isinstance(seq, bool) or not 0 <= seq <= MAX_SEQ:
        return f"sequence number {seq!r} is not an integer in [0, 2**53]"
    if body is not None and body not in message:
        return f"no '{body}'"
    return run, seq


class ChangeFeed:
    """The writer's side: numbers and publishes changes, answers snapshot queries.

    Hold :attr:`lock` while changing the state the snapshot describes *and* sending the
    change, so that a snapshot and its sequence number always agree. Changes sent inside
    :meth:`batch` leave as one message when it ends (or when they reach
    :data:`BATCH_BYTES`).

    Args:
        bus: where to publish.
        topic: the feed's name (``graph/robot``); one writer per topic.
        snapshot: returns the current state as JSON text; called with :attr:`lock` held.
        announce_every: seconds between announcements of the last sequence number (None:
            never, so a lost last delta is only noticed with the next one).

    Attributes:
        run: this writer's random run id (new for every feed, so a restart is a new run).
        seq: the number of the last change sent (counts up from 0 within the run).
    """

    def __init__(self, bus: Bus, topic: str, snapshot: Callable[[], str | bytes], *,
                 announce_every: float | None = 0.5,
                 snapshot_parts: Callable[[int], list[bytes]] | None = None) -> None:
        self.topic = topic
        self._delta_key, snapshot_key, owner_key = feed_keys(topic)
        self._seq_key = _seq_key(topic)
        self.bus = bus
        self.run = new_run_id()
        self.seq = 0
        self.lock = threading.RLock()
        self._snapshot = snapshot
        self._snapshot_parts = snapshot_parts
        self._head = f'{{"w":"{self.run}","s":'
        self._head_bytes = self._head.encode()
        self._sent = 0            # the last sequence number published (announced)
        self._batch: list[bytes] | None = None  # changes waiting for the end of a batch
        self._batch_bytes = 0
        self._process_json = json.dumps(bus.process_id)
        self._handles = [bus.serve(snapshot_key, self._answer),
                         bus.declare_token(f"{owner_key}/{self.run}/{bus.process_id}")]
        self._stop = threading.Event()
        if announce_every is not None:
            threading.Thread(target=self._announce_loop, args=(announce_every,),
                             name=f"feed-{topic}-announce", daemon=True).start()

    def send(self, change_json: str | bytes) -> int:
        """Publish one change (JSON text, or its UTF-8 bytes), or add it to the open batch;
        returns its number."""
        if type(change_json) is str:
            change_json = change_json.encode()
        with self.lock:
            self.seq += 1
            batch = self._batch
            if batch is None:
                self.bus.publish(self._delta_key, b"%s%d,\"c\":%s}" % (
                    self._head_bytes, self.seq, change_json))
                self._sent = self.seq
            else:
                batch.append(change_json)
                self._batch_bytes += len(change_json)
                if self._batch_bytes >= BATCH_BYTES or len(batch) >= MAX_BATCH:
                    self._flush_locked()
            return self.seq

    @contextmanager
    def batch(self) -> Iterator[None]:
        """Send the changes made inside as one message when the outermost ``with`` ends.

        For a tick that writes many changes. A change another thread sends meanwhile joins
        the batch (numbered in order, only sent later). Snapshots answered meanwhile already
        hold the batched changes; followers then drop them as duplicates.
        """
        with self.lock:
            outermost = self._batch is None
            if outermost:
                self._batch, self._batch_bytes = [], 0
        try:
            yield
        finally:
            if outermost:
                with self.lock:
                    self._flush_locked()
                    self._batch = None

    def _flush_locked(self) -> None:
        batch = self._batch
        if not batch:
            return
        first = self.seq - len(batch) + 1
        self.bus.publish(self._delta_key, b"%s%d,\"b\":[%s]}" % (
            self._head_bytes, first, b",".join(batch)))
        self._sent = self.seq
        batch.clear()
        self._batch_bytes = 0

    def _answer(self, request: Request) -> None:
        try:
            with self.lock:  # the state and its number agree: built together, then sent
                seq = self.seq
                if self._snapshot_parts is not None:
                    parts = self._snapshot_parts(SNAPSHOT_PART_BYTES)
                else:
                    state = self._snapshot()
                    parts = [state.encode() if isinstance(state, str) else state]
            if not 0 < len(parts) <= MAX_PARTS:
                raise TransportError(f"a snapshot of {len(parts)} parts (1 to {MAX_PARTS})")
            head = b'%s%d,"p":%s,"n":%d' % (self._head_bytes, seq, self._process_json.encode(),
                                            len(parts))
            for index, part in enumerate(parts):
                request.reply(b'%s,"i":%d,"state":%s}' % (head, index, part))
        except Exception as exc:  # noqa: BLE001 - tell the follower instead of going silent
            log.exception("feed '%s': snapshot failed", self.topic)
            request.reply_error(f"feed '{self.topic}': snapshot failed: {exc!r}")
        finally:
            request.finish()

    def announce(self) -> None:
        """Publish the last sequence number sent, so followers notice a lost last delta."""
        with self.lock:  # not ``seq``: changes of an open batch are not lost, only not sent
            self.bus.publish(self._seq_key, f'{self._head}{self._sent}}}'.encode())

    def _announce_loop(self, period: float) -> None:
        while not self._stop.wait(period):
            try:
                self.announce()
            except Exception:  # noqa: BLE001 - the bus closed under us (at exit): feed over
                return

    def close(self) -> None:
        self._stop.set()
        for handle in self._handles:
            handle.close()
        self._handles = []


_WAITING, _SYNCED = "waiting for snapshot", "synced"
_DIGESTS = 4096  # how many recent deltas' digests are kept to recognise a collision


class FeedFollower:
    """The follower's side: applies one writer's snapshot then its deltas, in the caller's thread.

    Deltas arrive on the transport's threads and are only checked and queued there;
    :meth:`poll` applies what is ready by calling ``on_snapshot(state)`` and
    ``on_change(change)`` in the thread that owns the replicated data (the runtime's, through
    a component's ``step``). A large snapshot (parts of :data:`LARGE_SNAPSHOT` bytes or more)
    pauses the garbage collector from its first part until :meth:`poll` has loaded it (or
    the follower is closed): poll a follower that is fetching one.

    Args:
        bus: where the writer publishes.
        topic: the feed's name.
        on_snapshot: replaces the replicated state with the writer's full state.
        on_change: applies one change.
        check_change, check_state: validate a received change or snapshot state before it is
            queued; return None when good, else the reason (the message is dropped, counted).
        retry_interval: seconds between snapshot queries while the writer does not answer.
        query_timeout: seconds to wait for a snapshot reply.
        max_pending: most changes held or queued; more discards them and resynchronises.
        apply_on_arrival: apply snapshots and changes on the transport's thread as soon as
            they are checked, instead of waiting for :meth:`poll` (no thread hop: the lowest
            latency). Only for data no other thread touches unlocked, or that is read under
            :attr:`apply_lock` (a watcher's or a dashboard's mirror); a runtime's graph is
            written by its own thread, through :meth:`poll`.

    Attributes:
        writer, writer_process: run id and process of the writer followed (None: none yet).
        writers: every live writer of this feed, run id -> process.
        conflict: the conflict being reported (two live writers), or None.
        seq: the last change applied (queued) from the followed writer.
        snapshots: how many snapshots were accepted (1 + resynchronisations).
        snapshot_seq: the sequence number the last accepted snapshot held.
        duplicates, gaps: deltas dropped as already seen; losses that forced a resynchronisation.
        collisions: two different messages for one (run, seq): someone uses the writer's id.
        overflows: times the pending changes hit ``max_pending``.
        abandoned: snapshots whose parts did not all arrive before their query ended (or of
            a writer no longer followed): never applied; the next query asks again.
        dropped: messages refused, by reason (malformed, not the followed writer, ...).
        errors: the last problems seen (bad payloads, snapshot errors, adapter exceptions).
    """

    def __init__(self, bus: Bus, topic: str, on_snapshot: Callable[[Any], None],
                 on_change: Callable[[Any], None], *, check_change: Check | None = None,
                 check_state: Check | None = None, retry_interval: float = 0.2,
                 query_timeout: float = 2.0, max_pending: int = 100_000,
                 apply_on_arrival: bool = False) -> None:
        self.topic = topic
        delta_key, self._snapshot_key, owner_key = feed_keys(topic)
        self.bus = bus
        self._on_snapshot = on_snapshot
        self._on_change = on_change
        self._check_change = check_change
        self._check_state = check_state
        self.retry_interval = retry_interval
        self.query_timeout = query_timeout
        self.max_pending = int(max_pending)
        self.writer: str | None = None
        self.writer_process: str | None = None
        self.writers: dict[str, str] = {}
        self.conflict: str | None = None
        self.seq = 0
        self.snapshots = 0
        self.snapshot_seq = 0
        self.duplicates = 0
        self.gaps = 0
        self.collisions = 0
        self.overflows = 0
        self.dropped: Counter[str] = Counter()
        self.errors: deque[str] = deque(maxlen=200)
        self._state = _WAITING
        self._held: list[tuple[str, int, Any, int]] = []   # run, seq, change, digest
        self._inbox: deque[tuple[str, Any]] = deque()
        self._digests: list[tuple[int, int]] = [(-1, 0)] * _DIGESTS  # seq % N -> (seq, digest)
        # The snapshot parts received during the current query: (run, seq) -> {index: (part
        # state, digest)}, and each snapshot's number of parts.
        self._replies: dict[tuple[str, int], dict[int, tuple[Any, int]]] = {}
        self._reply_parts: dict[tuple[str, int], int] = {}
        self.abandoned = 0
        self._gc_held = False  # the collector is paused for the snapshot being received
        self._lock = threading.Lock()
        self._ready = threading.Condition(self._lock)
        #: Held while snapshots and changes are applied: taken before the inbox is emptied, so
        #: two threads applying (a delta's and a snapshot reply's) keep the order they came in.
        self.apply_lock = threading.RLock()
        self.apply_on_arrival = bool(apply_on_arrival)
        self._querying = False
        self._last_query = -1e9
        self._closed = False
        self._owner_prefix = owner_key + "/"
        # Subscribe first: whatever is published from now on is either held or applied. One
        # subscription for deltas and announcements keeps them in the order they were sent.
        self._seq_key = _seq_key(topic)
        self._handles = [bus.subscribe(delta_key.rsplit("/", 1)[0] + "/*", self._on_sample)]
        self._handles.append(bus.watch_tokens(f"{owner_key}/*/*", self._owner_alive,
                                              self._owner_lost))
        self._request_snapshot()

    # ------------------------------------------------------------------- caller's thread
    @property
    def synced(self) -> bool:
        """Whether a snapshot of the one live writer was applied and nothing is pending."""
        return self._state == _SYNCED and self.conflict is None

    @property
    def owner_alive(self) -> bool:
        """Whether the writer followed is alive."""
        return self.writer is not None and self.writer in self.writers

    @property
    def health(self) -> str:
        """``synced``, ``waiting for snapshot``, ``no writer``, ``writer gone`` or ``conflict``."""
        if self.conflict is not None:
            return "conflict"
        if self.writer is None:
            return "no writer"
        if not self.owner_alive:
            return "writer gone"
        return self._state

    def poll(self) -> int:
        """Apply every snapshot and change that is ready; returns how many were applied."""
        with self.apply_lock:
            with self._lock:
                inbox = self._inbox
                items = list(inbox) if inbox else ()
                inbox.clear()
                retry = (self._state == _WAITING and not self._querying
                         and self.writer is not None
                         and time.monotonic() - self._last_query >= self.retry_interval)
            on_change = self._on_change
            loaded = False
            for kind, value in items:
                try:
                    if kind == "change":
                        on_change(value)
                    else:
                        loaded = True
                        with _gc_paused():
                            self._on_snapshot(value)
                except Exception as exc:  # noqa: BLE001 - one bad change must not stop it
                    self._error(f"applying a {kind} raised {exc!r}")
            if loaded:
                with self._lock:
                    resume = self._gc_held and not self._querying
                    if resume:
                        self._gc_held = False
                if resume:  # held since the snapshot's first part (see _on_query_done)
                    _resume_gc()
        if retry:
            self._request_snapshot()
        return len(items)

    def wait(self, timeout: float) -> bool:
        """Block until something is ready to apply (or ``timeout`` s); then :meth:`poll` it."""
        with self._ready:
            if not self._inbox:
                self._ready.wait(timeout)
            return bool(self._inbox)

    def wait_synced(self, timeout: float) -> bool:
        """Poll until a snapshot is applied and everything ready is applied, or ``timeout`` s."""
        deadline = time.monotonic() + timeout
        while True:
            self.poll()
            if self.synced and not self._inbox:
                return True
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self.wait(min(left, self.retry_interval))

    def wait_for(self, seq: int, timeout: float) -> bool:
        """Poll until the change numbered ``seq`` (of the followed writer) is applied."""
        deadline = time.monotonic() + timeout
        while True:
            self.poll()
            if self.synced and self.seq >= seq and not self._inbox:
                return True
            left = deadline - time.monotonic()
            if left <= 0:
                return False
            self.wait(min(left, self.retry_interval))

    def close(self) -> None:
        self._closed = True
        for handle in self._handles:
            handle.close()
        self._handles = []
        with self._lock:
            resume, self._gc_held = self._gc_held, False
        if resume:  # closed in the middle of a snapshot's parts
            _resume_gc()

    # ---------------------------------------------------------------- transport threads
    def _on_sample(self, key: str, payload: bytes) -> None:
        if key == self._seq_key:
            self._on_announce(payload)
        else:
            self._on_delta(payload)

    def _decode(self, payload: bytes, what: str, body: str | None) -> tuple[str, int, Any] | None:
        try:
            message = from_json(payload)
        except (ValueError, UnicodeDecodeError) as exc:
            self._drop(f"malformed {what}", f"not JSON: {exc}")
            return None
        if type(message) is dict:  # the hot path: the followed writer's run (checked when its
            run, seq = message.get("w"), message.get("s")  # token came), a plain int in range
            if run == self.writer and run is not None and type(seq) is int \
                    and 0 <= seq <= MAX_SEQ and (body is None or body in message):
                return run, seq, message
        header = _header(message, body)
        if isinstance(header, str):
            self._drop(f"malformed {what}", header)
            return None
        return header[0], header[1], message

    def _on_announce(self, payload: bytes) -> None:
        decoded = self._decode(payload, "announcement", None)
        if decoded is None:
            return
        run, seq, _ = decoded
        with self._lock:
            if run != self.writer:
                self.dropped["announcement from a writer not followed"] += 1
                return
            # Deltas up to ``seq`` were sent before this announcement and never came.
            lost = self._state == _SYNCED and seq > self.seq and self._resync_locked("gaps")
        if lost:
            self._request_snapshot()

    def _changes(self, message: dict[str, Any], run: str, first: int) -> list[Any] | None:
        """The changes of a delta (one, or a batch), each checked; None when refused."""
        if "c" in message:
            changes = [message["c"]]
        else:
            changes = message.get("b")
            if not isinstance(changes, list) or not 0 < len(changes) <= MAX_BATCH \
                    or first + len(changes) - 1 > MAX_SEQ:
                self._drop("malformed delta", f"no 'c', nor a 'b' of 1 to {MAX_BATCH} changes")
                return None
        for offset, change in enumerate(changes):
            reason = "a change must be an object" if not isinstance(change, dict) else (
                self._check_change(change) if self._check_change is not None else None)
            if reason is not None:
                self._drop("invalid change", f"seq {first + offset} of run {run}: {reason}")
                return None
        return changes

    def _on_delta(self, payload: bytes) -> None:
        try:
            message = from_json(payload)
        except (ValueError, UnicodeDecodeError) as exc:
            self._drop("malformed delta", f"not JSON: {exc}")
            return
        if type(message) is dict:
            # The hot path, one change of the followed writer: the same checks as below
            # (header, then the adapter's check of the change) in one frame instead of four.
            run, seq, change = message.get("w"), message.get("s"), message.get("c")
            if run == self.writer and run is not None and type(seq) is int \
                    and 0 <= seq <= MAX_SEQ and type(change) is dict:
                check = self._check_change
                reason = check(change) if check is not None else None
                if reason is not None:
                    self._drop("invalid change", f"seq {seq} of run {run}: {reason}")
                elif not (self.apply_on_arrival and self._apply_next(run, seq, change, payload)):
                    self._take(run, seq, [change], payload)
                return
        header = _header(message, None)
        if isinstance(header, str):
            self._drop("malformed delta", header)
            return
        run, first = header
        changes = self._changes(message, run, first)
        if changes is not None:
            self._take(run, first, changes, payload)

    def _apply_next(self, run: str, seq: int, change: Any, payload: bytes) -> bool:
        """Apply the synced writer's next change right here, if nothing waits before it.

        With ``apply_on_arrival``, the lowest latency: numbered, recorded (duplicates and
        collisions are still recognised later) and applied without going through the inbox.
        False when it is not simply the next one (held, a duplicate, a gap: the general path).
        """
        with self.apply_lock:  # before the lock, as poll: changes are applied in order
            with self._lock:
                if self._state != _SYNCED or seq != self.seq + 1 or self._inbox \
                        or run != self.writer:
                    return False
                self.seq = seq
                self._digests[seq % _DIGESTS] = (seq, hash(payload))
                self._ready.notify_all()
            try:
                self._on_change(change)
            except Exception as exc:  # noqa: BLE001 - one bad change must not stop it
                self._error(f"applying a change raised {exc!r}")
        return True

    def _take(self, run: str, first: int, changes: list[Any], payload: bytes) -> None:
        """Hold or queue checked ``changes`` numbered from ``first`` (gaps and duplicates
        recognised), then apply them at once with ``apply_on_arrival``."""
        digest = hash(payload)
        need_snapshot = False
        collision = None
        with self._lock:
            if run != self.writer:
                if self.writer is None:  # its token is still on the way: hold, bounded
                    for offset, change in enumerate(changes):
                        need_snapshot = self._hold_locked(run, first + offset, change, digest)
                        if need_snapshot:
                            break
                else:
                    self.dropped["delta from a writer not followed"] += 1
                return
            if self._state == _SYNCED:
                need_snapshot, collision = self._take_locked(run, first, changes, digest)
            else:
                for offset, change in enumerate(changes):
                    if self._hold_locked(run, first + offset, change, digest):
                        break
                need_snapshot = not self._querying and (
                    time.monotonic() - self._last_query >= self.retry_interval)
        if collision is not None:
            self._error(collision)
        if need_snapshot:
            self._request_snapshot()
        elif self.apply_on_arrival:
            self.poll()

    def _take_locked(self, run: str, first: int, changes: list[Any],
                     digest: int) -> tuple[bool, str | None]:
        """Queue the synced writer's changes numbered from ``first``: (resync?, collision)."""
        inbox, digests = self._inbox, self._digests
        for offset, change in enumerate(changes):
            seq = first + offset
            if seq == self.seq + 1:
                self.seq = seq
                digests[seq % _DIGESTS] = (seq, digest)
                if len(inbox) >= self.max_pending:
                    self._overflow_locked()
                    return True, None
                inbox.append(("change", change))
            elif seq <= self.seq:
                known_seq, known = digests[seq % _DIGESTS]
                if known_seq == seq and known != digest:
                    self._resync_locked("collisions")
                    return True, (f"two different deltas numbered {seq} from writer run {run} "
                                  f"('{self.writer_process}'): another peer is using its "
                                  f"identity; resynchronising")
                self.duplicates += 1
            else:  # a gap: hold this and the rest (bounded) for after the snapshot
                rest = [(run, first + k, c, digest) for k, c in enumerate(changes) if k >= offset]
                self._resync_locked("gaps", rest if len(rest) <= self.max_pending else None)
                self._ready.notify_all()
                return True, None
        self._ready.notify_all()
        return False, None

    def _resync_locked(self, cause: str, held: list[tuple[str, int, Any, int]] | None = None
                       ) -> bool:
        """Count ``cause`` (``gaps``, ``collisions``, ``overflows``); wait for a fresh snapshot.

        The one way back after a loss: what was held is discarded (or replaced by ``held``,
        deltas already past the gap); the caller requests the snapshot once the lock is
        released. Returns True, for ``need_snapshot = ... and self._resync_locked(...)``.
        """
        setattr(self, cause, getattr(self, cause) + 1)
        self._state = _WAITING
        self._held = held if held is not None else []
        return True

    def _hold_locked(self, run: str, seq: int, change: Any, digest: int) -> bool:
        if len(self._held) >= self.max_pending:
            self._overflow_locked()
            return True
        self._held.append((run, seq, change, digest))
        return False

    def _overflow_locked(self) -> None:
        self._resync_locked("overflows")
        self._inbox = deque(item for item in self._inbox if item[0] == "snapshot")
        log.warning("feed '%s': more than %d changes pending; discarded, resynchronising",
                    self.topic, self.max_pending)

    def _parse_owner(self, key: str) -> tuple[str, str] | None:
        rest = key[len(self._owner_prefix):] if key.startswith(self._owner_prefix) else ""
        run, _, process = rest.partition("/")
        if not _RUN_ID.match(run) or not process or "/" in process:
            self._drop("malformed writer token", key)
            return None
        return run, process

    def _owner_alive(self, key: str) -> None:
        parsed = self._parse_owner(key)
        if parsed is None:
            return
        run, process = parsed
        with self._lock:
            self.writers[run] = process
            resync = False
            if self.writer is None or (run != self.writer and self.writer not in self.writers):
                moved = self.writer is not None
                self._follow_locked(run, process)
                resync = True
                if moved:
                    log.info("feed '%s': following writer run %s of process '%s' (a new run)",
                             self.topic, run, process)
            elif run == self.writer:
                # The followed writer reappeared (this process was cut off): catch up.
                self._state = _WAITING
                resync = True
            conflict = self._update_conflict_locked()
        if conflict:
            log.warning("feed '%s': %s", self.topic, conflict)
        if resync:
            self._request_snapshot()

    def _owner_lost(self, key: str) -> None:
        parsed = self._parse_owner(key)
        if parsed is None:
            return
        run, process = parsed
        resync = False
        with self._lock:
            self.writers.pop(run, None)
            if run == self.writer and self.writers:
                new_run, new_process = next(iter(self.writers.items()))
                log.warning("feed '%s': writer run %s of process '%s' left; following run %s "
                            "of process '%s'", self.topic, run, process, new_run, new_process)
                self._follow_locked(new_run, new_process)
                resync = True
            conflict = self._update_conflict_locked()
        if conflict:
            log.warning("feed '%s': %s", self.topic, conflict)
        if resync:
            self._request_snapshot()

    def _follow_locked(self, run: str, process: str) -> None:
        self.writer, self.writer_process = run, process
        self.seq = 0
        self._state = _WAITING
        self._held = [h for h in self._held if h[0] == run]
        self._digests = [(-1, 0)] * _DIGESTS

    def _update_conflict_locked(self) -> str | None:
        """Set :attr:`conflict` from the live writers; returns it when it is new."""
        others = sorted((r, p) for r, p in self.writers.items() if r != self.writer)
        if not others or self.writer not in self.writers:
            if self.conflict is not None:
                log.warning("feed '%s': conflict over, one writer left: run %s of process "
                            "'%s'", self.topic, self.writer, self.writer_process)
            self.conflict = None
            return None
        message = (f"two writers publish this feed: run {self.writer} of process "
                   f"'{self.writer_process}' (followed) and " + ", ".join(
                       f"run {r} of process '{p}'" for r, p in others)
                   + " (ignored); give each writer its own name or namespace")
        if message == self.conflict:
            return None
        self.conflict = message
        return message

    def _request_snapshot(self) -> None:
        with self._lock:
            if self._querying or self._closed or self.writer is None or self._state == _SYNCED:
                return
            self._querying = True
            self._last_query = time.monotonic()
            self._replies, self._reply_parts = {}, {}
        try:
            self.bus.query(self._snapshot_key, on_reply=self._on_snapshot_reply,
                           on_error=lambda message: self._error(f"snapshot query: {message}"),
                           on_done=self._on_query_done, timeout=self.query_timeout)
        except TransportError as exc:
            self._error(f"snapshot query failed: {exc}")
            self._on_query_done()

    def _on_snapshot_reply(self, key: str, payload: bytes) -> None:
        if len(payload) >= LARGE_SNAPSHOT:
            # Paused from the first large part until the query is over (and, applied on
            # arrival, loaded): resumed between parts, the collector walked every part
            # decoded so far again, several times per snapshot.
            with self._lock:
                pause = self._querying and not self._gc_held
                self._gc_held = self._gc_held or pause
            if pause:
                _pause_gc()
        self._take_snapshot_reply(payload)

    def _take_snapshot_reply(self, payload: bytes) -> None:
        """One part of a snapshot (``"i"`` of ``"n"``; a whole one has neither): decoded and
        checked now, on arrival, while the next parts travel; kept until the query ends."""
        decoded = self._decode(payload, "snapshot", "state")
        if decoded is None:
            return
        run, seq, message = decoded
        index, parts = message.get("i", 0), message.get("n", 1)
        if type(parts) is not int or type(index) is not int or not 0 < parts <= MAX_PARTS \
                or not 0 <= index < parts:
            self._drop("malformed snapshot", f"part {index!r} of {parts!r} is not an integer "
                                             f"in [0, n) with n in [1, {MAX_PARTS}]")
            return
        state = message["state"]
        reason = "a state must be an object" if not isinstance(state, dict) else (
            self._check_state(state) if self._check_state is not None else None)
        if reason is not None:
            self._drop("invalid snapshot", f"part {index} of {parts} from run {run}: {reason}")
            return
        digest = hash(payload)
        collision = None
        with self._lock:
            if run != self.writer:
                self.dropped["snapshot from a writer not followed"] += 1
                return
            key = (run, seq)
            received = self._replies.setdefault(key, {})
            known_parts = self._reply_parts.setdefault(key, parts)
            known = received.get(index)
            if known_parts != parts or (known is not None and known[1] != digest):
                self.collisions += 1
                self._replies[key] = {}  # both versions dropped: neither can be trusted
                self._reply_parts[key] = -1
                collision = (f"two different snapshot parts {index} for writer run {run} "
                             f"('{self.writer_process}'), seq {seq}: another peer is using "
                             f"its identity; none accepted")
            elif known_parts > 0:
                received[index] = (state, digest)
        if collision is not None:
            self._error(collision)

    def _on_query_done(self) -> None:
        """The query is over: accept the followed writer's snapshot if it answered one whole.

        Parts of a snapshot that did not all arrive are abandoned (counted in
        :attr:`abandoned`); the next query asks for a fresh snapshot, with a new number.
        """
        collision = None
        with self._lock:
            self._querying = False
            replies, self._replies = self._replies, {}
            counts, self._reply_parts = self._reply_parts, {}
            whole = [(key, received) for key, received in replies.items()
                     if key[0] == self.writer and counts.get(key, -1) == len(received) > 0]
            self.abandoned += sum(1 for key, received in replies.items()
                                  if received and counts.get(key, -1) != len(received))
            if len(whole) > 1:
                self.collisions += 1
                collision = (f"{len(whole)} different snapshots answered for writer run "
                             f"{self.writer} ('{self.writer_process}'): another peer is using "
                             f"its identity; none accepted")
            elif whole and self._state != _SYNCED:
                (_, seq), received = whole[0]
                try:
                    state = merge_parts([received[i][0] for i in range(len(received))])
                except ValueError as exc:
                    collision = f"a snapshot's parts do not fit together: {exc}"
                else:
                    self._accept_locked(seq, state)
            self._ready.notify_all()  # let a waiting caller retry
        try:
            if collision is not None:
                self._error(collision)
            elif self.apply_on_arrival:
                self.poll()
        finally:
            with self._lock:
                # An accepted snapshot not loaded yet keeps the collector paused until poll
                # has loaded it: resumed now, its first collection walked every decoded node
                # (about 0.1 s for 50,000 under load) just before loading them.
                waiting = bool(self._inbox) and self._inbox[0][0] == "snapshot"
                resume = self._gc_held and not waiting
                if resume:
                    self._gc_held = False
            if resume:
                _resume_gc()

    def _accept_locked(self, seq: int, state: Any) -> None:
        self.seq = self.snapshot_seq = seq
        self.snapshots += 1
        # The snapshot supersedes whatever was waiting to be applied.
        self._inbox.clear()
        self._inbox.append(("snapshot", state))
        self._state = _SYNCED
        self._digests = [(-1, 0)] * _DIGESTS
        held = sorted((h for h in self._held if h[0] == self.writer), key=lambda h: h[1])
        self._held = []
        beyond = 0
        for _, d_seq, change, digest in held:
            if d_seq <= self.seq:
                self.duplicates += 1
            elif d_seq == self.seq + 1:
                self.seq = d_seq
                self._digests[d_seq % _DIGESTS] = (d_seq, digest)
                self._inbox.append(("change", change))
            else:  # beyond a gap: dropped, not a new resync (the next delta or announcement
                beyond += 1  # shows whether something real was lost)
        if beyond:
            self.dropped["held delta beyond a gap after a snapshot"] += beyond

    def _drop(self, reason: str, detail: str) -> None:
        with self._lock:
            self.dropped[reason] += 1
            first = self.dropped[reason] == 1
        if first:  # once per reason: a flood of bad messages must not flood the log
            self._error(f"dropped a {reason} ({detail}); further ones are only counted")

    def _error(self, message: str) -> None:
        log.warning("feed '%s': %s", self.topic, message)
        with self._lock:
            self.errors.append(message)


class FeedReplica:
    """Base of a local copy that follows one feed: the control calls every replica shares.

    A subclass implements ``_load_snapshot(snapshot)`` and ``_apply(change)``, which the
    follower calls from :meth:`poll` in the caller's thread, and may implement
    ``_check_change(change)`` and ``_check_state(state)``, which it calls on the transport's
    thread before queueing (None: good; a string: why the message is dropped).
    """

    def __init__(self, bus: Bus, topic: str, *, retry_interval: float = 0.2,
                 max_pending: int = 100_000, apply_on_arrival: bool = False) -> None:
        self.feed = FeedFollower(bus, topic, self._load_snapshot, self._apply,
                                 check_change=self._check_change, check_state=self._check_state,
                                 retry_interval=retry_interval, max_pending=max_pending,
                                 apply_on_arrival=apply_on_arrival)

    def _check_change(self, change: dict[str, Any]) -> str | None:
        return None

    def _check_state(self, state: dict[str, Any]) -> str | None:
        return None

    def _load_snapshot(self, snapshot: Any) -> None:
        raise NotImplementedError

    def _apply(self, change: dict[str, Any]) -> None:
        raise NotImplementedError

    def poll(self) -> int:
        """Apply what has arrived; returns the number of snapshots and changes applied."""
        return self.feed.poll()

    def wait_synced(self, timeout: float) -> bool:
        """Poll until the owner's snapshot and what followed it are applied (or ``timeout`` s)."""
        return self.feed.wait_synced(timeout)

    def wait_for(self, seq: int, timeout: float) -> bool:
        """Poll until the owner's change number ``seq`` is applied (or ``timeout`` s)."""
        return self.feed.wait_for(seq, timeout)

    @property
    def synced(self) -> bool:
        return self.feed.synced

    @property
    def seq(self) -> int:
        return self.feed.seq

    @property
    def owner_alive(self) -> bool:
        return self.feed.owner_alive

    @property
    def health(self) -> str:
        """The follower's health: ``synced``, ``conflict``, ``writer gone``... (see FeedFollower)."""
        return self.feed.health

    @property
    def conflict(self) -> str | None:
        """The two-writers conflict being reported, naming both, or None."""
        return self.feed.conflict

    def close(self) -> None:
        self.feed.close()
