"""Export the knowledge graph: JSON (round-trips), DOT, and a PNG drawing like the paper's Figure 2."""

from __future__ import annotations

import io
import json
import math
from pathlib import Path
from typing import Any

from cogarch.errors import CogarchError, ConfigError
from cogarch.knowledge_graph.graph import KnowledgeGraph
from cogarch.knowledge_graph.transforms import Transform
from cogarch.user_files import read_text, write_bytes, write_text

FORMAT_VERSION = 1


def _plain(value: Any) -> Any:
    """Attribute values as JSON types (numpy scalars and arrays become numbers and lists)."""
    if hasattr(value, "tolist"):
        return value.tolist()
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    return value


def to_json(graph: KnowledgeGraph) -> dict[str, Any]:
    """The graph as a JSON-ready dict: nodes, text arcs and transform arcs."""
    g = graph.nx_graph
    return {
        "format": "cogarch-knowledge-graph",
        "version": FORMAT_VERSION,
        "nodes": [{"id": n, **_plain(dict(data))} for n, data in g.nodes(data=True)],
        "arcs": [{"source": s, "target": t, "label": label} for s, t, label in graph.arcs()],
        "transforms": [{"parent": p, "child": c, "stamp": stamp, **tf.to_dict()}
                       for p, c, tf, stamp in graph.transforms()],
    }


def from_json(data: Any, source: str = "<json>") -> KnowledgeGraph:
    """Rebuild a graph written by :func:`to_json`.

    Raises:
        ConfigError: a missing key or a wrong format, naming the entry.
    """
    if not isinstance(data, dict) or data.get("format") != "cogarch-knowledge-graph":
        raise ConfigError("not a cogarch knowledge graph (expected format "
                          "'cogarch-knowledge-graph')", file=source, key="format")
    sections: dict[str, list[dict[str, Any]]] = {}
    for section, required in (("nodes", ("id", "type")), ("arcs", ("source", "target", "label")),
                              ("transforms", ("parent", "child", "translation", "rotation"))):
        entries = data.get(section, [])
        if not isinstance(entries, list):
            raise ConfigError(f"expected a list, got {type(entries).__name__}", file=source,
                              key=section)
        for index, entry in enumerate(entries):
            where = f"{section}[{index}]"
            if not isinstance(entry, dict):
                raise ConfigError(f"expected a mapping, got {type(entry).__name__}",
                                  file=source, key=where)
            missing = [k for k in required if k not in entry]
            if missing:
                raise ConfigError(f"missing {', '.join(missing)}", file=source, key=where)
            for key in required:
                if key not in ("translation", "rotation") and not isinstance(entry[key], str):
                    raise ConfigError(f"expected a name, got {entry[key]!r}", file=source,
                                      key=f"{where}.{key}")
        sections[section] = entries
    graph = KnowledgeGraph()
    for section, add in (("nodes", _add_node), ("transforms", _add_transform),
                         ("arcs", _add_arc)):
        for index, entry in enumerate(sections[section]):
            try:
                add(graph, entry)
            except (CogarchError, ValueError, TypeError, KeyError) as exc:
                message = exc.message if isinstance(exc, ConfigError) else str(exc)
                raise ConfigError(message, file=source, key=f"{section}[{index}]") from None
    return graph


def _add_node(graph: KnowledgeGraph, entry: dict[str, Any]) -> None:
    graph.add_node(entry["id"], entry["type"],
                   **{k: v for k, v in entry.items() if k not in ("id", "type")})


def _add_transform(graph: KnowledgeGraph, entry: dict[str, Any]) -> None:
    for key, size in (("translation", 3), ("rotation", 4)):
        value = entry[key]
        if (not isinstance(value, list) or len(value) != size
                or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                           and math.isfinite(v) for v in value)):
            raise ValueError(f"{key} must be a list of {size} numbers, got {value!r}")
    if not any(entry["rotation"]):
        raise ValueError("rotation must be a unit quaternion, got all zeros")
    stamp = entry.get("stamp")
    if stamp is not None and (isinstance(stamp, bool) or not isinstance(stamp, (int, float))):
        raise ValueError(f"stamp must be a number or null, got {stamp!r}")
    graph.set_transform(entry["parent"], entry["child"], Transform.from_dict(entry), stamp)


def _add_arc(graph: KnowledgeGraph, entry: dict[str, Any]) -> None:
    graph.add_arc(entry["source"], entry["target"], entry["label"])


def save_json(graph: KnowledgeGraph, path: str | Path) -> None:
    write_text(path, json.dumps(to_json(graph), indent=2), "graph JSON file")


def load_json(path: str | Path) -> KnowledgeGraph:
    try:
        data = json.loads(read_text(path, "graph JSON file"))
    except json.JSONDecodeError as exc:
        raise ConfigError(f"invalid JSON: {exc.msg}", file=str(path), line=exc.lineno) from None
    return from_json(data, str(path))


def _dot_id(text: str) -> str:
    return '"' + text.replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(graph: KnowledgeGraph) -> str:
    """Graphviz DOT: text arcs black with their label, transform arcs blue."""
    lines = ["digraph knowledge_graph {", "  rankdir=LR;", "  node [shape=box, style=rounded];"]
    for node in graph.nodes():
        label = f"{node}\\n[{graph.node_type(node)}]"
        lines.append(f"  {_dot_id(node)} [label={_dot_id(label)}];")
    for s, t, label in graph.arcs():
        lines.append(f"  {_dot_id(s)} -> {_dot_id(t)} [label={_dot_id(label)}, color=black];")
    for parent, child, tf, _ in graph.transforms():
        x, y, yaw = tf.to_2d()
        lines.append(f"  {_dot_id(parent)} -> {_dot_id(child)} "
                     f"[label={_dot_id(f'tf ({x:.2f}, {y:.2f}, {yaw:.2f})')}, color=blue, "
                     f"fontcolor=blue];")
    lines.append("}")
    return "\n".join(lines) + "\n"


def draw_png(graph: KnowledgeGraph, path: str | Path, title: str | None = None) -> None:
    """Draw the graph: node colour by type, text arcs black, transform arcs blue."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import networkx as nx

    g = graph.nx_graph
    types = sorted({graph.node_type(n) for n in g.nodes})
    palette = plt.get_cmap("tab10")
    colour = {t: palette(i % 10) for i, t in enumerate(types)}
    simple = nx.DiGraph()
    simple.add_nodes_from(g.nodes)
    simple.add_edges_from((s, t) for s, t in g.edges())
    layout = nx.spring_layout(simple, seed=7, k=1.6 / max(1, len(simple)) ** 0.5)
    fig, ax = plt.subplots(figsize=(12, 9))
    text_edges = [(s, t) for s, t, _ in graph.arcs() if s != t]
    tf_edges = [(p, c) for p, c, _, _ in graph.transforms()]
    nx.draw_networkx_edges(simple, layout, edgelist=tf_edges, edge_color="tab:blue", ax=ax,
                           arrows=True, width=1.5)
    nx.draw_networkx_edges(simple, layout, edgelist=text_edges, edge_color="black", ax=ax,
                           arrows=True, width=1.0)
    labels: dict[tuple[str, str], list[str]] = {}
    for s, t, label in graph.arcs():
        labels.setdefault((s, t), []).append(label)
    self_labels = {s: "\n".join(v) for (s, t), v in labels.items() if s == t}
    nx.draw_networkx_edge_labels(simple, layout, ax=ax, font_size=7,
                                 edge_labels={k: "\n".join(v) for k, v in labels.items()
                                              if k[0] != k[1]})
    nx.draw_networkx_nodes(simple, layout, ax=ax, node_size=500,
                           node_color=[colour[graph.node_type(n)] for n in simple.nodes])
    node_labels = {n: n + (f"\n({self_labels[n]})" if n in self_labels else "") for n in simple}
    nx.draw_networkx_labels(simple, layout, labels=node_labels, ax=ax, font_size=7)
    for t in types:
        ax.scatter([], [], color=colour[t], label=t)
    ax.plot([], [], color="black", label="text arc")
    ax.plot([], [], color="tab:blue", label="transform arc")
    ax.legend(loc="upper left", fontsize=8)
    ax.set_title(title or "knowledge graph")
    ax.axis("off")
    # Fixed margins: the axes are off, and matplotlib's tight layout cost a whole extra draw.
    fig.subplots_adjust(left=0.01, right=0.99, bottom=0.01, top=0.95)
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    write_bytes(path, buffer.getvalue(), "PNG file")
    plt.close(fig)
