"""``cogarch plan`` and ``cogarch execute``: plan a PDDL problem, or dry-run it."""

from __future__ import annotations

import argparse
import json
import signal
import sys
import threading
from collections.abc import Callable

#: Exit codes of ``cogarch plan`` beyond 0 (plan) and 2 (invalid input, including an
#: engine forced on a problem kind it lacks). ``cogarch execute`` uses the same codes; its 1
#: means the goals were not reached.
EXIT_ENGINE_FAILED = 1
EXIT_NO_PLAN = 3
EXIT_TIMEOUT = 4
EXIT_NOT_REACHED = 1
EXIT_INTERRUPTED = 130  # Ctrl-C (SIGINT), as shells report 128 + 2
EXIT_TERMINATED = 143  # SIGTERM, as shells report 128 + 15

EXIT_CODES_HELP = ("Exit codes: 0 a validated plan; 1 the engine failed (crashed, returned an "
                   "error, or its plan failed validation); 2 invalid input (a bad file, "
                   "option or value, or --engine NAME lacking a feature the problem needs); "
                   "3 no plan exists; 4 timeout; 130 interrupted by Ctrl-C; 143 terminated "
                   "by SIGTERM. The engine's processes are ended before exiting.")


class _Terminated(KeyboardInterrupt):
    """SIGTERM as an exception, so it unwinds (and kills the engine) like Ctrl-C."""


def _raise_terminated(_signum: int, _frame: object) -> None:
    raise _Terminated()


def _interruptible(handler: Callable[[argparse.Namespace], int]
                   ) -> Callable[[argparse.Namespace], int]:
    """``handler`` answering Ctrl-C and SIGTERM with one line and exit 130 / 143."""
    def run(args: argparse.Namespace) -> int:
        main_thread = threading.current_thread() is threading.main_thread()
        previous = signal.signal(signal.SIGTERM, _raise_terminated) if main_thread else None
        try:
            return handler(args)
        except KeyboardInterrupt as exc:
            terminated = isinstance(exc, _Terminated)
            what = "terminated (SIGTERM)" if terminated else "interrupted"
            print(f"cogarch {args.command}: {what}; planning stopped", file=sys.stderr)
            return EXIT_TERMINATED if terminated else EXIT_INTERRUPTED
        finally:
            if main_thread:
                signal.signal(signal.SIGTERM, previous)
    return run


def register_plan(subparsers: argparse._SubParsersAction) -> None:
    plan = subparsers.add_parser(
        "plan", help="plan a PDDL problem (domain fragments merged)",
        description="Merge the domain fragments, load the problem and plan with one engine.",
        epilog=EXIT_CODES_HELP)
    _common(plan)
    plan.set_defaults(handler=_interruptible(_plan))


def register_execute(subparsers: argparse._SubParsersAction) -> None:
    execute = subparsers.add_parser(
        "execute", help="run the executive on a PDDL problem with simulated actions",
        description="Plan, dispatch every action to a simulated implementation and replan "
                    "on failures. Exit 0 when the goals hold, 1 when they were not reached, "
                    "otherwise as cogarch plan: 2 invalid input, 3 no plan, 4 timeout, 130 "
                    "Ctrl-C, 143 SIGTERM.")
    _common(execute)
    execute.add_argument("--simulate", action="store_true", required=True,
                         help="use simulated action implementations (required for now: real "
                              "ones come from a mission)")
    execute.add_argument("--failure-rate", type=float, default=0.0, metavar="P",
                         help="chance that one simulated dispatch fails (default 0)")
    execute.add_argument("--stddev", type=float, default=0.0, metavar="S",
                         help="spread of simulated durations, seconds (default 0)")
    execute.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    execute.add_argument("--max-replans", type=int, default=5, metavar="N",
                         help="replans allowed after failures (default 5)")
    execute.add_argument("--trace", metavar="FILE", help="write the plan trace (JSON) here")
    execute.add_argument("--progress", type=float, default=1.0, metavar="S",
                         help="print each running action's progress every S simulated "
                              "seconds (default 1; 0 turns it off)")
    execute.set_defaults(handler=_interruptible(_execute))


def _common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("files", nargs="+", metavar="PDDL",
                        help="DOMAIN.pddl [MORE_FRAGMENTS.pddl ...] PROBLEM.pddl (a domain "
                             "may be a shipped fragment's name: topological_navigation)")
    parser.add_argument("--engine", default="auto",
                        help="unified-planning engine name, or auto (the default): the "
                             "installed engine that measured best on the problem's kind "
                             "(temporal, numeric, costs, classical; see docs/pddl_support.md)")
    parser.add_argument("--timeout", type=float, default=None, metavar="S",
                        help="planning timeout, seconds (default: none)")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")


def _load(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from cogarch.errors import ConfigError
    from cogarch.tier2_planner.fragments import load_domain
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase
    from cogarch.tier2_planner.planner import Planner

    if len(args.files) < 2:
        raise ConfigError("expected DOMAIN.pddl [MORE_FRAGMENTS.pddl ...] PROBLEM.pddl: the last "
                          "file is the problem", key="files")
    domain = load_domain([_fragment(f) for f in args.files[:-1]])
    kb = KnowledgeBase(domain)
    kb.load_problem(args.files[-1])
    if not kb.goals:
        raise ConfigError("the problem has no (:goal ...)", file=args.files[-1])
    planner = Planner(args.engine, timeout=args.timeout)
    planner.in_child = True  # so that Ctrl-C and SIGTERM end the engine at once
    return domain, kb, planner


def _fragment(entry: str):  # type: ignore[no-untyped-def]
    """A PDDL file, or the name of a shipped fragment (``topological_navigation``) as a
    mission's ``domain:`` names it."""
    from pathlib import Path

    from cogarch.tier2_planner.fragments import builtin_domain_path

    if Path(entry).exists() or "/" in entry or entry.endswith(".pddl"):
        return entry
    return builtin_domain_path(entry)


def _plan(args: argparse.Namespace) -> int:
    domain, kb, planner = _load(args)
    result = planner.plan(domain, kb)  # in a child process of its own group (see _load)
    if args.json:
        print(json.dumps(result.to_json(), indent=2))
    elif result.ok:
        for action in result.actions:
            if result.temporal:
                print(f"{action.start:.3f}: {action} [{action.duration:g}]")
            else:
                print(action)
        print(f"; {len(result.actions)} action(s), engine {result.engine}, "
              f"{result.planning_time:.3f} s, validated: {result.validated}"
              + (f", makespan {result.makespan:g}" if result.temporal else ""))
        print(f"; engine choice: {result.engine_reason}")
    else:
        print(f"cogarch plan: {result.status}: {result.message}", file=sys.stderr)
    return {"plan": 0, "no_plan": EXIT_NO_PLAN, "timeout": EXIT_TIMEOUT}.get(
        result.status, EXIT_ENGINE_FAILED)


def _execute(args: argparse.Namespace) -> int:
    from cogarch.errors import ConfigError
    from cogarch.tier2_planner.dry_run import dry_run
    from cogarch.tier2_planner.executive import ExecutiveStatus

    if not 0.0 <= args.failure_rate <= 1.0:
        raise ConfigError(f"expected a probability in [0, 1], got {args.failure_rate}",
                          key="--failure-rate")
    if args.stddev < 0:
        raise ConfigError(f"expected a spread >= 0, got {args.stddev}", key="--stddev")
    from cogarch.user_files import check_writable, write_text

    if args.trace:
        check_writable(args.trace, "trace file")  # before the run, not after it
    domain, kb, planner = _load(args)
    if planner.engine != "auto":  # a forced engine lacking a feature: exit 2 before running
        from cogarch.tier2_planner.up_problem import build_problem

        planner.engine_for(build_problem(domain, kb))

    def show(record: dict) -> None:
        if args.json:
            return
        event, t = record["event"], record["time"]
        if event == "plan":
            print(f"[{t:9.3f}] plan: {record['status']}, {len(record['actions'])} action(s) "
                  f"in {record['planning_time']:.3f} s by {record['engine']}"
                  + (f" ({record['message']})" if record["message"] else ""))
        elif event == "dispatch":
            print(f"[{t:9.3f}] dispatch {record['action']}")
        elif event == "outcome" and record["outcome"] != "succeeded":
            print(f"[{t:9.3f}] {record['outcome']} {record['action']}: {record['reason']}")
        elif event == "replan":
            print(f"[{t:9.3f}] replan {record['attempt']}: {record['reason']}")
        elif event == "finished":
            print(f"[{t:9.3f}] {record['status']}: {record['reason']}")
        elif event == "progress":
            print(f"[{t:9.3f}] running " + ", ".join(
                f"{action} {fraction:.0%}" for action, fraction in record["running"].items()))
        elif event == "timed_literal":
            print(f"[{t:9.3f}] timed literal {record['literal']}")

    if args.progress < 0:
        raise ConfigError(f"expected a period >= 0 seconds, got {args.progress}",
                          key="--progress")
    executive = dry_run(domain, kb, planner, max_replans=args.max_replans, listener=show,
                        progress_every=args.progress or None,
                        failure_rate=args.failure_rate, stddev=args.stddev, seed=args.seed)
    reached = executive.status is ExecutiveStatus.SUCCEEDED and kb.goals_hold()
    if args.trace:
        write_text(args.trace, executive.trace_json(), "trace file")
    if args.json:
        print(json.dumps({"status": executive.status.value, "reason": executive.outcome_reason,
                          "goals_hold": reached, "replans": executive.replans,
                          "trace": executive.trace}, indent=2))
    if reached:
        return 0
    last_plan = executive.plan
    if last_plan is not None and last_plan.status == "no_plan" and executive.replans == 0:
        return EXIT_NO_PLAN
    if last_plan is not None and last_plan.status == "timeout" and executive.replans == 0:
        return EXIT_TIMEOUT
    return EXIT_NOT_REACHED
