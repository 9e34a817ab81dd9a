"""Knowledge-graph replication: the owner publishes its changes, other processes mirror them.

:class:`GraphPublisher` turns every :class:`~cogarch.knowledge_graph.graph.GraphEvent` of a
graph into a numbered delta (node attributes and transforms included) on the change feed
``graph/<name>``; :class:`GraphReplica` applies that feed to a local graph. A process may own
some of its graph and mirror the rest: what a replica writes is not published again (no echo),
so the people tracker's process can publish ``person`` nodes while mirroring the robot's frames
from the main process. :class:`GraphReplication` is the component that wires both into a runtime.

Wire format (JSON), one change per delta::

    {"k": "node", "id": ..., "a": {attrs incl. type}}     {"k": "node-", "id": ...}
    {"k": "ref", "id": ..., "t": type}   a node an arc needs, owned elsewhere: created if missing
    {"k": "arc", "s": ..., "t": ..., "l": label}          {"k": "arc-", ...}
    {"k": "tf", "p": parent, "c": child, "m": [16 floats, row-major], "st": stamp}
    {"k": "tf-", "p": parent, "c": child}

Attribute values travel as JSON: numbers, strings, booleans, None, lists and string-keyed
dicts; tuples arrive as lists, numpy arrays and scalars as lists and numbers.
"""

from __future__ import annotations

import logging
import math
import threading
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from cogarch.components import Component
from cogarch.knowledge_graph.graph import GraphError, GraphEvent, KnowledgeGraph
from cogarch.knowledge_graph.transforms import Transform
from cogarch.transport.bus import Bus, TransportError, check_name
from cogarch.transport.change_feed import ChangeFeed, FeedReplica
from cogarch.transport.wire_json import to_json, to_json_bytes

log = logging.getLogger(__name__)

_applying = threading.local()  # ids of the graphs a replica is writing to, on this thread


class _replica_writes:  # noqa: N801 - used as a context manager, one per applied change
    """Marks ``graph`` as being written by a replica on this thread (a class: a generator
    context manager costs several microseconds per change). Re-entrant, so one instance per
    replica serves every change (a replica applies one change at a time: its apply lock)."""

    __slots__ = ("_id", "_ids", "_depth")

    def __init__(self, graph: KnowledgeGraph) -> None:
        self._id = id(graph)
        self._depth = 0

    def __enter__(self) -> None:
        if self._depth == 0:
            ids = getattr(_applying, "ids", None)
            if ids is None:
                ids = _applying.ids = set()
            ids.add(self._id)
            self._ids = ids
        self._depth += 1

    def __exit__(self, *exc: object) -> None:
        self._depth -= 1
        if self._depth == 0:
            self._ids.discard(self._id)


def graph_topic(name: str) -> str:
    """The change-feed topic of the graph called ``name``."""
    return f"graph/{check_name(name, 'graph name')}"


class GraphPublisher:
    """Publishes a graph's changes on the feed ``graph/<name>`` and answers snapshot queries.

    Changes written by a :class:`GraphReplica` into the same graph are not published (each
    process publishes only what it writes). An arc is always preceded by its end nodes, sent
    as ``ref`` when this process does not own them.

    Args:
        bus: where to publish.
        graph: the graph to publish.
        name: the graph's name on the network (one key chunk).
        include: publish only the events for which this returns True (all by default).

    Raises:
        TransportError: (from the graph's writer) a node attribute that is not JSON.
    """

    def __init__(self, bus: Bus, graph: KnowledgeGraph, name: str = "robot", *,
                 include: Callable[[GraphEvent], bool] | None = None) -> None:
        self.graph = graph
        self.name = name
        self.include = include
        # What the replicas hold, already as JSON: id -> b'"id":{attrs}' (the snapshot's
        # entry, UTF-8), id -> type, arcs, child -> tf.
        self._nodes: dict[str, bytes] = {}
        self._ids: dict[str, bytes] = {}   # id -> its JSON, for the ids of nodes updated often
        self._refs: dict[str, str] = {}
        self._arcs: set[tuple[str, str, str]] = set()
        self._tfs: dict[str, str] = {}
        self._parents: dict[str, str] = {}
        # The state so far, before the feed exists: its first snapshot must already hold it.
        for node_id in graph.nodes():
            self._nodes[node_id] = b"%s:%s" % (
                to_json_bytes(node_id), self._encode_attrs(node_id, graph.node(node_id)))
        for source, target, label in graph.arcs():
            self._arcs.add((source, target, label))
        for parent, child, transform, stamp in graph.transforms():
            self._tfs[child] = _tf_json(parent, child, transform, stamp)
            self._parents[child] = parent
        self.feed = ChangeFeed(bus, graph_topic(name), self._snapshot,
                               snapshot_parts=self._snapshot_parts)
        self._unsubscribe = graph.subscribe(self._on_event)

    @property
    def seq(self) -> int:
        """Number of the last change published."""
        return self.feed.seq

    def batch(self) -> Any:
        """``with publisher.batch():`` sends the graph changes made inside as one message.

        Wrap a tick that writes many changes (a people tracker updating every person): one
        put and one decode for all of them instead of one each (benchmarks/bench_transport.py).
        """
        return self.feed.batch()

    def close(self) -> None:
        self._unsubscribe()
        self.feed.close()

    # ------------------------------------------------------------------------- changes
    def _on_event(self, event: GraphEvent) -> None:
        ids = getattr(_applying, "ids", None)
        if ids and id(self.graph) in ids:  # a replica's write: not ours to publish
            return
        if self.include is not None and not self.include(event):
            return
        with self.feed.lock:
            if event.element == "node":
                if event.kind == "update":  # the hot path: a node's new attributes
                    self._node_update(event.node, event.attrs)  # type: ignore[arg-type]
                    return
                self._node_event(event)
            elif event.element == "arc":
                self._arc_event(event)
            else:
                self._transform_event(event)

    def _node_update(self, node_id: str, attrs: dict[str, Any]) -> None:
        try:
            attrs_json = to_json_bytes(attrs)
        except (TypeError, ValueError):
            attrs_json = self._encode_attrs(node_id, attrs)  # raises, naming the attributes
        id_json = self._ids.get(node_id)
        if id_json is None:
            id_json = self._ids[node_id] = to_json_bytes(node_id)
        self._nodes[node_id] = b"%s:%s" % (id_json, attrs_json)
        if self._refs:
            self._refs.pop(node_id, None)
        self.feed.send(b'{"k":"node","id":%s,"a":%s}' % (id_json, attrs_json))

    def _node_event(self, event: GraphEvent) -> None:
        node_id = event.node
        assert node_id is not None
        if event.kind == "remove":
            self._nodes.pop(node_id, None)
            self._refs.pop(node_id, None)
            self._ids.pop(node_id, None)
            self.feed.send(f'{{"k":"node-","id":{to_json(node_id)}}}')
            return
        attrs = self._encode_attrs(node_id, event.attrs)
        id_json = to_json_bytes(node_id)
        self._nodes[node_id] = b"%s:%s" % (id_json, attrs)
        self._refs.pop(node_id, None)
        self.feed.send(b'{"k":"node","id":%s,"a":%s}' % (id_json, attrs))

    def _arc_event(self, event: GraphEvent) -> None:
        arc = (str(event.source), str(event.target), str(event.label))
        body = f'"s":{to_json(arc[0])},"t":{to_json(arc[1])},"l":{to_json(arc[2])}'
        if event.kind == "remove":
            self._arcs.discard(arc)
            self.feed.send(f'{{"k":"arc-",{body}}}')
            return
        self._send_refs(arc[0], arc[1])
        self._arcs.add(arc)
        self.feed.send(f'{{"k":"arc",{body}}}')

    def _transform_event(self, event: GraphEvent) -> None:
        parent, child = str(event.source), str(event.target)
        if event.kind == "remove":
            if self._parents.get(child) == parent:
                del self._parents[child]
                del self._tfs[child]
            self.feed.send(f'{{"k":"tf-","p":{to_json(parent)},"c":{to_json(child)}}}')
            return
        self._send_refs(parent, child)
        transform, stamp = self.graph.transform(parent, child)
        body = _tf_json(parent, child, transform, stamp)
        self._tfs[child] = body
        self._parents[child] = parent
        self.feed.send(body)

    def _send_refs(self, *node_ids: str) -> None:
        for node_id in node_ids:
            if node_id not in self._nodes and node_id not in self._refs:
                node_type = to_json(self.graph.node_type(node_id))
                self._refs[node_id] = node_type
                self.feed.send(f'{{"k":"ref","id":{to_json(node_id)},"t":{node_type}}}')

    def _encode_attrs(self, node_id: str, attrs: dict[str, Any]) -> bytes:
        try:
            return to_json_bytes(attrs)
        except (TypeError, ValueError) as exc:
            bad = [k for k, v in attrs.items() if not _encodes(v)]
            raise TransportError(
                f"graph '{self.name}': node '{node_id}' attribute(s) {bad} cannot be "
                f"replicated: {exc}") from None

    def _snapshot(self) -> bytes:
        """The whole state as one JSON object (UTF-8)."""
        return b"".join(self._snapshot_parts(None))

    def _snapshot_parts(self, part_bytes: int | None) -> list[bytes]:
        """The state in parts of about ``part_bytes`` (None: one part), each a state of its own
        (``nodes``, ``refs``, ``arcs``, ``tfs``), together the whole (``merge_parts``).

        The nodes are cut into parts at entry boundaries; the references, arcs and transforms
        (a few per node at most) go into the last part. Built from the JSON kept per node: no
        node is encoded again.
        """
        refs = ",".join(f"{to_json(k)}:{v}" for k, v in self._refs.items()).encode()
        arcs = to_json_bytes(sorted(self._arcs))
        tfs = ",".join(self._tfs.values()).encode()
        entries = list(self._nodes.values())
        cuts = [0]
        if part_bytes is not None:
            size = 0
            for index, entry in enumerate(entries):
                size += len(entry) + 1
                if size >= part_bytes:
                    cuts.append(index + 1)
                    size = 0
        if cuts[-1] != len(entries) or len(cuts) == 1:
            cuts.append(len(entries))
        parts = []
        for k in range(len(cuts) - 1):
            nodes = b",".join(entries[cuts[k]:cuts[k + 1]])
            if k < len(cuts) - 2:
                parts.append(b'{"nodes":{%s},"refs":{},"arcs":[],"tfs":[]}' % nodes)
            else:
                parts.append(b'{"nodes":{%s},"refs":{%s},"arcs":%s,"tfs":[%s]}'
                             % (nodes, refs, arcs, tfs))
        return parts


def _encodes(value: Any) -> bool:
    try:
        to_json(value)
    except (TypeError, ValueError):
        return False
    return True


def _tf_json(parent: str, child: str, transform: Transform, stamp: float | None) -> str:
    return (f'{{"k":"tf","p":{to_json(parent)},"c":{to_json(child)},'
            f'"m":{to_json(transform.matrix.ravel().tolist())},"st":{to_json(stamp)}}}')


_MAX_ID = 256  # characters in a node id, type or arc label


def _bad_name(value: Any, what: str) -> str | None:
    if not isinstance(value, str) or not 0 < len(value) <= _MAX_ID:
        return f"{what} {value!r:.80} is not a string of 1 to {_MAX_ID} characters"
    return None


def _bad_number(value: Any) -> bool:
    return isinstance(value, bool) or not isinstance(value, (int, float)) or (
        isinstance(value, float) and not math.isfinite(value))


def check_graph_change(change: dict[str, Any]) -> str | None:
    """Why a received graph change is malformed, or None (before it touches any graph)."""
    kind = change.get("k")
    if kind in ("node", "node-", "ref"):
        reason = _bad_name(change.get("id"), "node id")
        if reason or kind == "node-":
            return reason
        if kind == "ref":
            return _bad_name(change.get("t"), "node type")
        attrs = change.get("a")
        if not isinstance(attrs, dict):
            return "node attributes are not an object"
        return _bad_name(attrs.get("type"), "node type")
    if kind in ("arc", "arc-"):
        return (_bad_name(change.get("s"), "arc source") or _bad_name(change.get("t"), "arc target")
                or _bad_name(change.get("l"), "arc label"))
    if kind in ("tf", "tf-"):
        reason = _bad_name(change.get("p"), "parent frame") or _bad_name(change.get("c"), "frame")
        if reason or kind == "tf-":
            return reason
        matrix = change.get("m")
        if not isinstance(matrix, list) or len(matrix) != 16 or any(map(_bad_number, matrix)):
            return "transform matrix is not 16 finite numbers"
        stamp = change.get("st")
        if stamp is not None and _bad_number(stamp):
            return f"transform stamp {stamp!r} is not a finite number"
        return None
    return f"unknown change kind {kind!r}"


def check_graph_state(state: dict[str, Any]) -> str | None:
    """Why a received graph snapshot is malformed, or None."""
    nodes, refs, arcs, tfs = (state.get(k) for k in ("nodes", "refs", "arcs", "tfs"))
    if not isinstance(nodes, dict) or not isinstance(refs, dict) or not isinstance(arcs, list) \
            or not isinstance(tfs, list):
        return "a graph snapshot has objects 'nodes', 'refs' and lists 'arcs', 'tfs'"
    for node_id, attrs in nodes.items():
        if not isinstance(attrs, dict) or not isinstance(attrs.get("type"), str) \
                or len(node_id) > _MAX_ID:
            return f"node {node_id!r:.80} has no attributes with a 'type'"
    for node_id, node_type in refs.items():
        if not isinstance(node_type, str) or len(node_id) > _MAX_ID:
            return f"reference {node_id!r:.80} has no type"
    for arc in arcs:
        if not isinstance(arc, list) or len(arc) != 3 or not all(isinstance(a, str) for a in arc):
            return f"arc {arc!r:.80} is not [source, target, label]"
    for tf in tfs:
        reason = check_graph_change(tf) if isinstance(tf, dict) and tf.get("k") == "tf" \
            else "a transform entry is not a 'tf' change"
        if reason:
            return reason
    return None


class GraphReplica(FeedReplica):
    """Mirrors the graph published as ``graph/<name>`` into a local graph.

    Changes are applied by :meth:`poll` in the caller's thread (the runtime's, through
    :class:`GraphReplication`). A change that clashes with what this process wrote itself (a
    node of another type, a frame with another parent) is not applied and is recorded in
    :attr:`errors`. When the owner restarts, the next snapshot replaces what the replica got
    from the previous run; ``ref`` nodes (owned by someone else) are never removed.

    Args:
        bus: where the owner publishes.
        graph: the local graph to write to.
        name: the published graph's name.
        retry_interval: seconds between snapshot queries while the owner does not answer.
        max_pending: most changes waiting to be applied (more: one resynchronisation).
        apply_on_arrival: write the graph on the transport's thread as soon as a change is
            checked, without waiting for :meth:`poll` (the lowest latency: no thread hop).
            Only for a graph nothing else writes, read under ``replica.feed.apply_lock`` or
            by one thread that tolerates it (a watcher's mirror); a runtime's graph is
            written by its own thread, through :meth:`poll` (what :class:`GraphReplication`
            does).
    """

    def __init__(self, bus: Bus, graph: KnowledgeGraph, name: str = "robot", *,
                 retry_interval: float = 0.2, max_pending: int = 100_000,
                 apply_on_arrival: bool = False) -> None:
        self.graph = graph
        self.name = name
        self.errors: list[str] = []
        self._nodes: set[str] = set()
        self._arcs: set[tuple[str, str, str]] = set()
        self._tfs: dict[str, str] = {}  # child -> parent, of transforms this replica set
        self._writing = _replica_writes(graph)
        super().__init__(bus, graph_topic(name), retry_interval=retry_interval,
                         max_pending=max_pending, apply_on_arrival=apply_on_arrival)

    # The checks, called for every received change and snapshot (plain functions: no frame).
    _check_change = staticmethod(check_graph_change)  # type: ignore[assignment]
    _check_state = staticmethod(check_graph_state)  # type: ignore[assignment]

    # ------------------------------------------------------------------------ applying
    def _apply(self, change: dict[str, Any]) -> None:
        with self._writing:
            if change["k"] == "node":  # the hot path: checked already (check_graph_change)
                try:
                    self._put_node(change["id"], change["a"])
                except GraphError as exc:
                    self._error(f"change {change} not applied: {exc}")
                return
            self._apply_one(change)

    def _apply_one(self, change: dict[str, Any]) -> None:
        kind = change.get("k")
        try:
            if kind == "node":
                self._put_node(change["id"], change["a"])
            elif kind == "node-":
                self._remove_node(change["id"])
            elif kind == "ref":
                if not self.graph.has_node(change["id"]):
                    self.graph.add_node(change["id"], change["t"])
            elif kind == "arc":
                arc = (change["s"], change["t"], change["l"])
                if not self.graph.has_arc(*arc):
                    self.graph.add_arc(*arc)
                    self._arcs.add(arc)
            elif kind == "arc-":
                arc = (change["s"], change["t"], change["l"])
                self.graph.remove_arc(*arc)
                self._arcs.discard(arc)
            elif kind == "tf":
                self._put_transform(change)
            elif kind == "tf-":
                self.graph.remove_transform(change["p"], change["c"])
                self._tfs.pop(change["c"], None)
            else:
                self._error(f"unknown change kind {kind!r}")
        except GraphError as exc:
            self._error(f"change {change} not applied: {exc}")
        except (KeyError, TypeError, ValueError) as exc:
            self._error(f"malformed change {change}: {exc!r}")

    def _put_node(self, node_id: str, attrs: dict[str, Any]) -> None:
        # ``attrs`` was decoded for this call alone: no copy (50,000 of them in a snapshot).
        node_type = attrs.pop("type")
        graph = self.graph
        if graph.has_node(node_id):
            here = graph.node_type(node_id)
            if here == node_type:
                # A node this process had already is updated but not claimed: a later
                # snapshot without it must not remove what this process owns.
                graph.update_node(node_id, **attrs)
                return
            if node_id not in self._nodes:
                raise GraphError(f"node '{node_id}' is a '{here}' here and a '{node_type}' "
                                 f"in graph '{self.name}'")
            graph.remove_node(node_id)  # the owner replaced it by a node of another type
        graph.add_node(node_id, node_type, **attrs)
        self._nodes.add(node_id)

    def _remove_node(self, node_id: str) -> None:
        self._nodes.discard(node_id)
        if self.graph.has_node(node_id):
            self.graph.remove_node(node_id)
        self._arcs = {a for a in self._arcs if node_id not in (a[0], a[1])}
        self._tfs = {c: p for c, p in self._tfs.items() if node_id not in (c, p)}

    def _put_transform(self, change: dict[str, Any]) -> None:
        matrix = np.asarray(change["m"], dtype=float).reshape(4, 4)
        parent, child = change["p"], change["c"]
        claimed = self._tfs.get(child) == parent or self.graph.parent_frame(child) is None
        self.graph.set_transform(parent, child, Transform(matrix), stamp=change["st"])
        if claimed:
            self._tfs[child] = parent

    def _load_snapshot(self, state: dict[str, Any]) -> None:
        """Make the local graph hold exactly the owner's state, for what came from the owner."""
        nodes: dict[str, dict[str, Any]] = state["nodes"]
        arcs = {tuple(a) for a in state["arcs"]}
        tfs = {tf["c"]: tf for tf in state["tfs"]}
        with self._writing:
            graph = self.graph
            for child, parent in list(self._tfs.items()):
                if tfs.get(child, {}).get("p") != parent:
                    graph.remove_transform(parent, child)
                    del self._tfs[child]
            for arc in list(self._arcs):
                if arc not in arcs:
                    graph.remove_arc(*arc)
                    self._arcs.discard(arc)
            for node_id in list(self._nodes):
                if node_id not in nodes:
                    self._remove_node(node_id)
            # The nodes this graph has not got are added in one call (a late joiner's: all).
            existing = nodes.keys() & set(graph.nodes()) if len(graph) else set()
            for node_id in existing:
                try:
                    self._put_node(node_id, nodes[node_id])
                except GraphError as exc:
                    self._error(f"node '{node_id}' not applied: {exc}")
            fresh = {n: a for n, a in nodes.items() if n not in existing} if existing else nodes
            # Every 'type' is a string (check_graph_state); the decoded dicts are the
            # replica's own: the graph keeps them.
            graph.add_nodes(fresh, copy=False)
            self._nodes.update(fresh)
            for node_id, node_type in state["refs"].items():
                self._apply_one({"k": "ref", "id": node_id, "t": node_type})
            for source, target, label in sorted(arcs):
                self._apply_one({"k": "arc", "s": source, "t": target, "l": label})
            for tf in _parents_first(tfs):
                self._apply_one(tf)

    def _error(self, message: str) -> None:
        log.warning("graph replica '%s': %s", self.name, message)
        self.errors.append(message)


def _parents_first(tfs: dict[str, dict[str, Any]]) -> list[dict[str, Any]]:
    """Transforms ordered so that a frame's own parent arc comes before its children's."""
    ordered: list[dict[str, Any]] = []
    done: set[str] = set()

    def visit(child: str, depth: int) -> None:
        if child in done or depth > len(tfs):
            return
        parent = tfs[child]["p"]
        if parent in tfs:
            visit(parent, depth + 1)
        done.add(child)
        ordered.append(tfs[child])

    for child in tfs:
        visit(child, 0)
    return ordered


class GraphReplication(Component):
    """Keeps the runtime's graph shared: publishes what this process writes, mirrors others.

    Activate it before the components that write the graph, so that its publisher starts from
    the process's own content only.

    Args:
        bus: the bus to the other processes.
        publish_as: the name this process's graph is published under (None: publish nothing).
        follow: names of the graphs of other processes to mirror into this one.
        name: component name (default ``graph_replication``).
        rate_hz: how often arrived changes are applied.
    """

    name = "graph_replication"
    rate_hz = 50.0

    def __init__(self, bus: Bus, *, publish_as: str | None = None,
                 follow: Sequence[str] = (), name: str | None = None,
                 rate_hz: float | None = None) -> None:
        super().__init__(name, rate_hz=rate_hz)
        if publish_as is None and not follow:
            raise ValueError("graph_replication needs publish_as, follow, or both")
        self.bus = bus
        self.publish_as = publish_as
        self.follow = tuple(follow)
        for graph_name in ((publish_as,) if publish_as else ()) + self.follow:
            check_name(graph_name, "graph name")
        self.publisher: GraphPublisher | None = None
        self.replicas: dict[str, GraphReplica] = {}

    def on_activate(self) -> None:
        if self.publish_as is not None:
            self.publisher = GraphPublisher(self.bus, self.graph, self.publish_as)
        self.replicas = {n: GraphReplica(self.bus, self.graph, n) for n in self.follow}

    def step(self) -> None:
        for replica in self.replicas.values():
            replica.poll()

    def on_deactivate(self) -> None:
        for replica in self.replicas.values():
            replica.close()
        self.replicas = {}
        if self.publisher is not None:
            self.publisher.close()
            self.publisher = None
