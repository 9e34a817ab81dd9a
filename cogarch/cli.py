"""The ``cogarch`` command: one subcommand per feature, each registered in COMMANDS."""

from __future__ import annotations

import argparse
import importlib
import sys
import warnings
from collections.abc import Sequence

from cogarch import __version__
from cogarch.errors import CogarchError, InputWarning

#: Subcommand name -> "module:function". The function receives the subparsers object, adds its
#: parser and sets ``handler`` (a callable taking the parsed args and returning an exit code).
#: Registration modules are light; heavy imports happen inside the handlers.
COMMANDS: dict[str, str] = {
    "graph": "cogarch.knowledge_graph.commands:register",
    "plan": "cogarch.tier2_planner.commands:register_plan",
    "execute": "cogarch.tier2_planner.commands:register_execute",
    "show": "cogarch.tier1_fsm.commands:register",
    "perceive": "cogarch.tier4_skills.people.commands:register_perceive",
    "models": "cogarch.tier4_skills.people.commands:register_models",
    "experiment": "cogarch.evaluation.commands:register",
    "sim": "cogarch.evaluation.commands:register_sim",
    "run": "cogarch.elevator.commands:register",
    "mission": "cogarch.mission_commands:register",
    "costmap": "cogarch.tier4_skills.navigation.commands:register",
    "replay": "cogarch.ros.commands:register_replay",
}

#: Exit code for invalid input (a bad file, key or value).
EXIT_INVALID_INPUT = 2


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="cogarch",
        description="PDDL-driven layered cognitive architecture for social robots.")
    parser.add_argument("--version", action="version", version=f"cogarch {__version__}")
    subparsers = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, target in COMMANDS.items():
        module_name, _, function = target.partition(":")
        try:
            register = getattr(importlib.import_module(module_name), function)
        except (ImportError, AttributeError) as exc:  # keep the other commands usable
            broken = subparsers.add_parser(name, help=f"(unavailable: {exc})")
            broken.set_defaults(handler=_unavailable(name, exc))
            continue
        register(subparsers)
    return parser


def _unavailable(name: str, exc: Exception):  # type: ignore[no-untyped-def]
    def handler(_args: argparse.Namespace) -> int:
        print(f"cogarch {name}: unavailable in this installation: {exc}", file=sys.stderr)
        return 1
    return handler


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    handler = getattr(args, "handler", None)
    if handler is None:
        parser.print_help()
        return 0
    try:
        with warnings.catch_warnings():
            warnings.showwarning = _one_line_input_warnings(args.command, warnings.showwarning)
            return int(handler(args) or 0)
    except CogarchError as exc:
        print(f"cogarch {args.command}: error: {exc}", file=sys.stderr)
        return EXIT_INVALID_INPUT
    except KeyboardInterrupt:
        print(f"cogarch {args.command}: interrupted", file=sys.stderr)
        return 130


def _one_line_input_warnings(command: str, show_other):  # type: ignore[no-untyped-def]
    """A warning about the user's input is one line naming where, like an error."""
    def show(message, category, filename, lineno, file=None, line=None):  # type: ignore[no-untyped-def]
        if issubclass(category, InputWarning):
            print(f"cogarch {command}: warning: {message}", file=sys.stderr)
        else:
            show_other(message, category, filename, lineno, file, line)
    return show


if __name__ == "__main__":
    sys.exit(main())
