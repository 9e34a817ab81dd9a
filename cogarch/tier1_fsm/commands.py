"""``cogarch show``: print a mission's state tree, or export it as Mermaid or DOT."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "show", help="print a mission's state machine (tree, Mermaid or DOT)")
    parser.add_argument("mission", help="a mission YAML file, or package.module:name of a "
                                        "Python Mission (or a function returning one)")
    parser.add_argument("--format", choices=("tree", "mermaid", "dot"), default="tree",
                        help="tree (default): states, what they activate and may trigger")
    parser.add_argument("--out", help="write to this file instead of printing")
    parser.set_defaults(handler=_run)


def _run(args: argparse.Namespace) -> int:
    from cogarch.tier1_fsm import introspection
    from cogarch.tier1_fsm.mission_loader import load_mission
    from cogarch.user_files import check_writable, write_text

    if args.out:
        check_writable(args.out)
    mission = _python_mission(args.mission) if _names_python(args.mission) \
        else load_mission(args.mission)
    render = {"tree": introspection.render_tree, "mermaid": introspection.to_mermaid,
              "dot": introspection.to_dot}[args.format]
    text = render(mission)
    if args.out:
        write_text(args.out, text if text.endswith("\n") else text + "\n")
        print(f"wrote {args.out}")
    else:
        print(text.rstrip("\n"))
    return 0


def _names_python(target: str) -> bool:
    module, sep, name = target.partition(":")
    return bool(sep and module and name) and not Path(target).exists() and "/" not in module


def _python_mission(target: str):  # type: ignore[no-untyped-def]
    """The Mission named ``package.module:name`` (an object or a function returning one)."""
    import importlib

    from cogarch.errors import ConfigError
    from cogarch.tier1_fsm.machine import Mission

    module_name, _, name = target.partition(":")
    if "" not in sys.path and os.getcwd() not in sys.path:
        sys.path.insert(0, os.getcwd())  # like `python -m`: modules of the current directory
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise ConfigError(f"cannot import '{module_name}': {exc}", key="mission") from None
    found = getattr(module, name, None)
    if callable(found) and not isinstance(found, Mission):
        found = found()
    if not isinstance(found, Mission):
        raise ConfigError(f"'{target}' is not a Mission (got {type(found).__name__})",
                          key="mission")
    return found
