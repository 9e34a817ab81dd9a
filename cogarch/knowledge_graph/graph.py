"""The knowledge graph: typed nodes, text arcs and transform arcs, with change notifications."""

from __future__ import annotations

import fnmatch
from collections.abc import Callable, Iterator, Mapping
from types import MappingProxyType
from typing import Any, NamedTuple

import networkx as nx

from cogarch.errors import CogarchError, closest
from cogarch.knowledge_graph.transforms import Transform

#: The networkx edge key of a transform arc; text arcs are keyed by their label.
TRANSFORM_KEY = "<transform>"


class GraphError(CogarchError):
    """A query or change the graph cannot do: unknown node, unconnected frames, type clash."""


#: The attributes of an event that has none (removals, arcs, transforms): read-only, shared.
_NO_ATTRS: Mapping[str, Any] = MappingProxyType({})


class GraphEvent(NamedTuple):
    """One change of the graph (immutable).

    A named tuple rather than a frozen dataclass: every change of a graph with listeners makes
    one, and a frozen dataclass of seven fields cost 14 us to build on the shared machine
    against about 1 us for this (benchmarks/bench_transport.py: graph replication).

    Attributes:
        kind: "add", "update" or "remove".
        element: "node", "arc" (a text arc) or "transform".
        node: the node id, for node events.
        source, target, label: the arc, for arc and transform events (label is None for transforms).
        attrs: the node's attributes after the change (a copy; empty and read-only when the
            event has none).
    """

    kind: str
    element: str
    node: str | None = None
    source: str | None = None
    target: str | None = None
    label: str | None = None
    attrs: Mapping[str, Any] = _NO_ATTRS


Listener = Callable[[GraphEvent], None]


class KnowledgeGraph:
    """A typed multigraph on networkx, readable from every tier.

    Text arcs carry a label (a predicate name such as ``robot_at``, or a message such as
    ``say: hello``); several labels may join the same pair of nodes. Transform arcs carry a
    rigid transform from a parent frame to a child frame; like tf they form a forest (each
    frame has at most one parent), so :meth:`lookup_transform` composes along the unique path.
    """

    def __init__(self) -> None:
        self._g = nx.MultiDiGraph()
        self._parent: dict[str, str] = {}
        self._transform: dict[str, tuple[Transform, float | None]] = {}
        self._listeners: list[Listener] = []
        # Node ids by type, in insertion order (``nodes(type)`` is asked every tick).
        self._by_type: dict[str, dict[str, None]] = {}
        # Each transform arc's networkx data, by child (a pose update writes only that).
        self._arc_data: dict[str, dict[str, Any]] = {}
        # pose2d results by (frame, in_frame), with the arcs they were composed from: several
        # components ask for the robot's pose between two pose updates.
        self._poses: dict[tuple[str, str], tuple[tuple[tuple[str, Any], ...],
                                                  tuple[float, float, float]]] = {}

    # ------------------------------------------------------------------------------- nodes
    def add_node(self, node_id: str, node_type: str, **attrs: Any) -> None:
        """Add a node, or update the attributes of an existing node of the same type."""
        if node_id in self._g:
            existing = self._g.nodes[node_id]["type"]
            if existing != node_type:
                raise GraphError(f"node '{node_id}' already exists with type '{existing}', "
                                 f"cannot add it again as '{node_type}'")
            if attrs:
                self.update_node(node_id, **attrs)
            return
        self._g.add_node(node_id, type=node_type, **attrs)
        self._by_type.setdefault(node_type, {})[node_id] = None
        if self._listeners:
            self._notify(GraphEvent("add", "node", node=node_id, attrs=self.node(node_id)))

    def add_nodes(self, nodes: Mapping[str, dict[str, Any]], *, copy: bool = True) -> None:
        """Add many nodes at once: node id -> its attributes, ``type`` included.

        The same as :meth:`add_node` for each (in order, with the same events). When every
        node is new, they go into networkx's node tables in one pass: a replica loading a
        50,000-node snapshot spends a quarter of the time of one ``add_node`` each. The
        attribute dicts are copied, unless ``copy=False``: then the graph keeps them (for
        dicts nobody else holds, such as a decoded snapshot's; a fifth less time).

        Raises:
            GraphError: an attribute dict without a string ``type`` (nothing is added), or an
                existing node of another type (the nodes before it are added).
        """
        graph = self._g
        present = graph._node  # networkx's node -> attributes
        existing = False
        for node_id, attrs in nodes.items():
            if not isinstance(attrs.get("type"), str):
                raise GraphError(f"node '{node_id}': attributes need a 'type' (a string), got "
                                 f"{attrs.get('type')!r}")
            existing = existing or node_id in present
        if existing:  # some exist already: one by one, in order
            for node_id, attrs in nodes.items():
                self.add_node(node_id, attrs["type"],
                              **{k: v for k, v in attrs.items() if k != "type"})
            return
        # What networkx's add_nodes_from does for new nodes, without its per-node exception,
        # copy and update (half the time): its data layout, the same since networkx 2.0.
        graph._succ.update({node_id: {} for node_id in nodes})
        graph._pred.update({node_id: {} for node_id in nodes})
        data = graph._node
        data.update(nodes if not copy else {n: dict(a) for n, a in nodes.items()})
        by_type = self._by_type
        for node_id, attrs in nodes.items():
            bucket = by_type.get(attrs["type"])
            if bucket is None:
                bucket = by_type[attrs["type"]] = {}
            bucket[node_id] = None
        nx._clear_cache(graph)
        if self._listeners:
            for node_id in nodes:
                self._notify(GraphEvent("add", "node", node_id, None, None, None,
                                        dict(data[node_id])))

    def update_node(self, node_id: str, **attrs: Any) -> None:
        """Change attributes of an existing node (``type`` cannot change)."""
        data = self._node_data(node_id)
        if "type" in attrs and attrs["type"] != data["type"]:
            raise GraphError(f"node '{node_id}': the type cannot change "
                             f"('{data['type']}' -> '{attrs['type']}')")
        data.update(attrs)
        if self._listeners:
            self._notify(GraphEvent("update", "node", node_id, None, None, None, dict(data)))

    def remove_node(self, node_id: str) -> None:
        """Remove a node with all its text and transform arcs."""
        self._node_data(node_id)
        for source, target, key in list(self._g.in_edges(node_id, keys=True)) + list(
                self._g.out_edges(node_id, keys=True)):
            if self._g.has_edge(source, target, key):
                if key == TRANSFORM_KEY:
                    self.remove_transform(source, target)
                else:
                    self.remove_arc(source, target, key)
        self._by_type[self._g.nodes[node_id]["type"]].pop(node_id, None)
        self._g.remove_node(node_id)
        if self._listeners:
            self._notify(GraphEvent("remove", "node", node=node_id))

    def has_node(self, node_id: str) -> bool:
        return node_id in self._g

    def node(self, node_id: str) -> dict[str, Any]:
        """A copy of the node's attributes, including ``type``."""
        return dict(self._node_data(node_id))

    def node_type(self, node_id: str) -> str:
        return str(self._node_data(node_id)["type"])

    def nodes(self, node_type: str | None = None) -> list[str]:
        """Node ids, all or of one type, in insertion order."""
        if node_type is None:
            return list(self._g.nodes)
        return list(self._by_type.get(node_type, ()))

    def _node_data(self, node_id: str) -> dict[str, Any]:
        try:
            return self._g.nodes[node_id]
        except KeyError:
            raise GraphError(f"unknown node '{node_id}'{closest(node_id, self._g.nodes)}") from None

    # --------------------------------------------------------------------------- text arcs
    def add_arc(self, source: str, target: str, label: str) -> None:
        """Add a text arc ``source -label-> target`` (a self arc when source == target)."""
        self._node_data(source)
        self._node_data(target)
        if label == TRANSFORM_KEY:
            raise GraphError(f"'{TRANSFORM_KEY}' is reserved for transform arcs")
        if self._g.has_edge(source, target, label):
            return
        self._g.add_edge(source, target, key=label)
        if self._listeners:
            self._notify(GraphEvent("add", "arc", source=source, target=target, label=label))

    def remove_arc(self, source: str, target: str, label: str) -> None:
        """Remove a text arc; removing one that is not there does nothing."""
        if not self._g.has_edge(source, target, label):
            return
        self._g.remove_edge(source, target, key=label)
        if self._listeners:
            self._notify(GraphEvent("remove", "arc", source=source, target=target, label=label))

    def has_arc(self, source: str, target: str, label: str) -> bool:
        return self._g.has_edge(source, target, label)

    def arcs(self, label: str | None = None, source: str | None = None,
             target: str | None = None) -> list[tuple[str, str, str]]:
        """Text arcs as (source, target, label). ``label`` may be a glob (``"say:*"``)."""
        if source is not None:
            edges: Iterator[tuple[str, str, str]] = self._g.out_edges(source, keys=True) \
                if source in self._g else iter(())
        elif target is not None:
            edges = self._g.in_edges(target, keys=True) if target in self._g else iter(())
        else:
            edges = self._g.edges(keys=True)
        glob = label is not None and any(ch in label for ch in "*?[")
        out = []
        for s, t, key in edges:
            if key == TRANSFORM_KEY:
                continue
            if target is not None and t != target:
                continue
            if label is not None and (not fnmatch.fnmatchcase(key, label) if glob else key != label):
                continue
            out.append((s, t, key))
        return out

    def neighbours(self, node_id: str, label: str | None = None) -> list[str]:
        """Targets of the node's outgoing text arcs (optionally with one label or glob)."""
        self._node_data(node_id)
        return list(dict.fromkeys(t for _, t, _ in self.arcs(label=label, source=node_id)))

    # ---------------------------------------------------------------------- transform arcs
    def set_transform(self, parent: str, child: str, transform: Transform,
                      stamp: float | None = None) -> None:
        """Set the transform arc ``parent -> child`` (the child's pose in the parent frame).

        Frames that are not nodes yet are added with type ``frame``.

        Raises:
            GraphError: the child already has another parent, or the arc would close a loop.
        """
        for frame in (parent, child):
            if frame not in self._g:
                self.add_node(frame, "frame")
        current_parent = self._parent.get(child)
        if current_parent is not None and current_parent != parent:
            raise GraphError(f"frame '{child}' already has parent '{current_parent}'; "
                             f"remove that transform before attaching it to '{parent}'")
        if current_parent is None:
            ancestor: str | None = parent
            while ancestor is not None:
                if ancestor == child:
                    raise GraphError(f"transform {parent} -> {child} would make a loop of frames")
                ancestor = self._parent.get(ancestor)
        kind = "update" if current_parent is not None else "add"
        self._parent[child] = parent
        self._transform[child] = (transform, stamp)
        arc = self._arc_data.get(child)
        if arc is None:
            self._g.add_edge(parent, child, key=TRANSFORM_KEY, transform=transform, stamp=stamp)
            self._arc_data[child] = self._g.succ[parent][child][TRANSFORM_KEY]
        else:  # a pose update (every tick for the robot and each person): the arc's data only
            arc["transform"] = transform
            arc["stamp"] = stamp
        if self._listeners:
            self._notify(GraphEvent(kind, "transform", source=parent, target=child))

    def remove_transform(self, parent: str, child: str) -> None:
        if self._parent.get(child) != parent:
            return
        del self._parent[child]
        del self._transform[child]
        del self._arc_data[child]
        self._g.remove_edge(parent, child, key=TRANSFORM_KEY)
        if self._listeners:
            self._notify(GraphEvent("remove", "transform", source=parent, target=child))

    def transform(self, parent: str, child: str) -> tuple[Transform, float | None]:
        """The stored arc ``parent -> child`` and its timestamp."""
        if self._parent.get(child) != parent:
            raise GraphError(f"no transform arc {parent} -> {child}")
        return self._transform[child]

    def parent_frame(self, frame: str) -> str | None:
        return self._parent.get(frame)

    def transforms(self) -> list[tuple[str, str, Transform, float | None]]:
        """Every transform arc as (parent, child, transform, stamp)."""
        return [(p, c, *self._transform[c]) for c, p in self._parent.items()]

    def lookup_transform(self, target_frame: str, source_frame: str) -> Transform:
        """The pose of ``source_frame`` expressed in ``target_frame`` (``target_T_source``).

        Composes the arcs along the path, inverting those walked against their direction.

        Raises:
            GraphError: a frame is unknown, or the two frames are not connected.
        """
        if target_frame == source_frame:
            self._node_data(target_frame)
            return Transform()
        down, up = self._paths(target_frame, source_frame)
        return self._compose(down, up)

    def _paths(self, target_frame: str, source_frame: str) -> tuple[list[str], list[str]]:
        """The frames whose arcs join the two: (the source's side, child first, up to the
        common ancestor; the target's side likewise)."""
        parent = self._parent
        # Chain from the source up to its root, remembering where each ancestor sits.
        source_chain = [source_frame]
        position = {source_frame: 0}
        frame = source_frame
        while frame in parent:
            frame = parent[frame]
            position[frame] = len(source_chain)
            source_chain.append(frame)
        # Walk up from the target until it meets the source's chain.
        target_chain = [target_frame]
        frame = target_frame
        while frame not in position:
            if frame not in parent:
                for name in (source_frame, target_frame):
                    self._node_data(name)
                raise GraphError(f"frames '{target_frame}' and '{source_frame}' are not connected "
                                 f"by transform arcs (roots '{frame}' and '{source_chain[-1]}')")
            frame = parent[frame]
            target_chain.append(frame)
        return source_chain[:position[frame]], target_chain[:-1]

    def _compose(self, down: list[str], up: list[str]) -> Transform:
        tf = self._transform
        # ancestor_T_source: compose downwards from the common ancestor to the source.
        matrix = None
        for child in reversed(down):
            m = tf[child][0].matrix
            matrix = m if matrix is None else matrix @ m
        # ancestor_T_target, then target_T_source = inverse(ancestor_T_target) * ancestor_T_source.
        above = None
        for child in reversed(up):
            m = tf[child][0].matrix
            above = m if above is None else above @ m
        result = Transform(matrix) if matrix is not None else Transform()
        if above is not None:
            result = Transform(above).inverse() * result
        return result

    def pose2d(self, frame: str, in_frame: str = "map") -> tuple[float, float, float]:
        """(x, y, yaw) of ``frame`` in ``in_frame``.

        Remembered until an arc between the two changes: the same numbers as composing anew.
        """
        key = (frame, in_frame)
        cached = self._poses.get(key)
        tf = self._transform
        if cached is not None:
            links, pose = cached
            for child, entry in links:
                if tf.get(child) is not entry:
                    break
            else:
                return pose
        if frame == in_frame:
            return self.lookup_transform(in_frame, frame).to_2d()
        down, up = self._paths(in_frame, frame)
        pose = self._compose(down, up).to_2d()
        if len(self._poses) > 512:  # frames of people long gone: start afresh
            self._poses.clear()
        self._poses[key] = (tuple((child, tf[child]) for child in down + up), pose)
        return pose

    # ------------------------------------------------------------------------ notifications
    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """Call ``listener`` on every change; returns a function that unsubscribes it."""
        self._listeners.append(listener)

        def unsubscribe() -> None:
            if listener in self._listeners:
                self._listeners.remove(listener)

        return unsubscribe

    def _notify(self, event: GraphEvent) -> None:
        for listener in list(self._listeners):
            listener(event)

    # ------------------------------------------------------------------------------ access
    @property
    def nx_graph(self) -> nx.MultiDiGraph:
        """The underlying networkx graph (read it; change the graph through this class)."""
        return self._g

    def __len__(self) -> int:
        return self._g.number_of_nodes()

    def __contains__(self, node_id: object) -> bool:
        return node_id in self._g
