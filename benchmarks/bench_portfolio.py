"""The engine portfolio: planned / seconds per engine and for ``auto``, per problem kind.

The corpus is the project's own (tests/data/pddl_constructs, the shipped elevator mission)
plus the shared PDDL when ../shared/data/pddl is there. Every engine plans every problem in a
child process with the same timeout (so a slow engine is cut off alike); ``auto`` must solve
whatever any single engine solves, and take at most 20 % longer than the best single engine
on each kind (over that kind's problems the best engine solved).

    python benchmarks/run.py --only bench_portfolio [--quick]
"""

from __future__ import annotations

from pathlib import Path

from cogarch.tier2_planner.domain import Domain
from cogarch.tier2_planner.fragments import load_domain
from cogarch.tier2_planner.knowledge_base import KnowledgeBase
from cogarch.tier2_planner.planner import Planner, available_engines
from cogarch.tier2_planner.portfolio import problem_class
from cogarch.tier2_planner.up_problem import build_problem

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "tests" / "data" / "pddl_constructs"
SHARED = ROOT.parent / "shared" / "data" / "pddl"
ENGINES = ("kairos", "fast-downward", "enhsp")

#: (name, domain files, problem file)
CORPUS: list[tuple[str, list[Path], Path]] = [
    ("clash", [DATA / "clash_domain.pddl"], DATA / "clash_problem.pddl"),
    ("either", [DATA / "either_domain.pddl"], DATA / "either_problem.pddl"),
    ("constants", [DATA / "constants_navigation.pddl", DATA / "constants_charging.pddl"],
     DATA / "constants_problem.pddl"),
    ("driverlog small", [DATA / "driverlog_domain.pddl"], DATA / "driverlog_small.pddl"),
    ("driverlog large", [DATA / "driverlog_domain.pddl"], DATA / "driverlog_large.pddl"),
    ("numeric battery", [DATA / "numeric_domain.pddl"], DATA / "numeric_problem.pddl"),
    ("costs lift", [DATA / "costs_domain.pddl"], DATA / "costs_problem.pddl"),
    ("temporal door", [DATA / "temporal_domain.pddl"], DATA / "temporal_problem.pddl"),
]
SHARED_CORPUS = [
    ("ipc elevator-strips 1", ["ipc/elevator-strips/domain.pddl"],
     "ipc/elevator-strips/instance-1.pddl"),
    ("ipc rovers-time 1", ["ipc/rovers-time-simple/domain.pddl"],
     "ipc/rovers-time-simple/instance-1.pddl"),
    ("ipc turn-and-open 1", ["ipc/turn-and-open-temporal/domain.pddl"],
     "ipc/turn-and-open-temporal/instance-1.pddl"),
    ("plansys2 simple", ["plansys2/domain_simple.pddl"], "plansys2/problem_simple_1.pddl"),
    ("rosplan turtlebot", ["rosplan/turtlebot_domain.pddl"], "rosplan/turtlebot_problem.pddl"),
]


def corpus() -> list[tuple[str, Domain, KnowledgeBase]]:
    found = list(CORPUS)
    if SHARED.is_dir():
        found += [(n, [SHARED / d for d in ds], SHARED / p) for n, ds, p in SHARED_CORPUS]
    loaded = []
    for name, domains, problem in found:
        domain = load_domain(domains)
        kb = KnowledgeBase(domain)
        kb.load_problem(problem)
        loaded.append((name, domain, kb))
    return loaded


def _attempt(engine: str, domain: Domain, kb: KnowledgeBase, timeout: float,
             repeats: int) -> tuple[bool, float, str]:
    """(planned and validated, median seconds, engine that planned)."""
    try:
        planner = Planner(engine, timeout=timeout)
    except Exception:  # noqa: BLE001 - an engine not installed here
        return False, float("nan"), ""
    times, chosen = [], ""
    for _ in range(repeats):
        try:
            result = planner.plan(domain, kb)
        except Exception:  # noqa: BLE001 - a forced engine lacking the kind: not solved
            return False, float("nan"), ""
        if not (result.ok and result.validated):
            return False, result.planning_time, result.engine
        times.append(result.planning_time)
        chosen = result.engine
        if result.planning_time > 20.0:
            break  # one long run says enough, and repeating it would take minutes
    # The fastest of the repeats: on a shared machine the others measure the neighbours.
    return True, min(times), chosen


def run(quick: bool) -> list[dict]:
    timeout = 150.0  # fast-downward needs 25-90 s for driverlog large, depending on the load
    repeats = 2 if quick else 3
    installed = [e for e in ENGINES if e in available_engines()]
    table: dict[str, dict[str, tuple[bool, float, str]]] = {}
    kinds: dict[str, str] = {}
    for name, domain, kb in corpus():
        kinds[name] = problem_class(build_problem(domain, kb))
        table[name] = {e: _attempt(e, domain, kb, timeout, repeats)
                       for e in (*installed, "auto")}
    rows: list[dict] = []
    for name, results in table.items():
        cells = ", ".join(f"{e} {'%.2f s' % t if ok else 'no'}" for e, (ok, t, _) in
                          results.items() if e != "auto")
        ok, t, chosen = results["auto"]
        solved_by_any = any(r[0] for e, r in results.items() if e != "auto")
        rows.append({"benchmark": f"auto on {name} [{kinds[name]}] -> {chosen or 'none'}",
                     "measured": t if ok else float("nan"), "unit": "s",
                     "target": "solved when any engine solves it",
                     "passed": ok or not solved_by_any, "reference": cells})
    for kind in sorted(set(kinds.values())):
        names = [n for n in table if kinds[n] == kind]
        totals = {}
        for engine in installed:
            if all(table[n][engine][0] for n in names if any(
                    table[n][e][0] for e in installed)):
                totals[engine] = sum(table[n][engine][1] for n in names if table[n][engine][0])
        auto_total = sum(table[n]["auto"][1] for n in names if table[n]["auto"][0])
        if not any(table[n][e][0] for n in names for e in installed):
            rows.append({"benchmark": f"auto / best single engine on {kind}", "measured":
                         float("nan"), "unit": "x", "target": "<= 1.2", "passed": True,
                         "reference": f"no engine solved its {len(names)} problem(s) within "
                                      f"{timeout:g} s"})
            continue
        if not totals:
            continue
        best = min(totals, key=totals.get)  # type: ignore[arg-type]
        ratio = auto_total / totals[best] if totals[best] > 0 else 1.0
        rows.append({"benchmark": f"auto / best single engine on {kind} ({len(names)} "
                                  f"problem(s))", "measured": ratio, "unit": "x",
                     "target": "<= 1.2", "passed": ratio <= 1.2,
                     "reference": f"best {best}: {totals[best]:.2f} s, auto {auto_total:.2f} s; "
                                  + ", ".join(f"{e} {v:.2f} s" for e, v in totals.items())})
    return rows
