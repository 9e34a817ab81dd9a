"""``cogarch graph``: convert a saved knowledge graph to DOT or PNG."""

from __future__ import annotations

import argparse
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("graph", help="draw a saved knowledge graph (JSON) as DOT or PNG")
    parser.add_argument("graph_json", help="a graph saved with knowledge_graph.export.save_json")
    parser.add_argument("--out", required=True, help="output file: .dot, .png or .json")
    parser.set_defaults(handler=_run)


def _run(args: argparse.Namespace) -> int:
    from cogarch.errors import ConfigError
    from cogarch.knowledge_graph import export
    from cogarch.user_files import check_writable, write_text

    out = Path(args.out)
    if out.suffix not in (".dot", ".png", ".json"):
        raise ConfigError("expected an output file ending in .dot, .png or .json", key="--out")
    check_writable(out)
    graph = export.load_json(args.graph_json)
    if out.suffix == ".dot":
        write_text(out, export.to_dot(graph))
    elif out.suffix == ".png":
        export.draw_png(graph, out)
    else:
        export.save_json(graph, out)
    print(f"wrote {out}")
    return 0
