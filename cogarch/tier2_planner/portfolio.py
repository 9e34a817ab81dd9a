"""The engine portfolio: which installed engine plans a problem of a given kind best.

``Planner(engine="auto")`` classifies each problem with unified-planning's problem kind
(temporal, numeric, with action costs, classical; large classical problems apart) and takes
the first installed engine of that kind's preference list that supports the problem. The
lists come from ``benchmarks/bench_portfolio.py`` (planned / seconds per engine and kind,
run on this project's corpus and the shared PDDL); rerun it when an engine changes.
"""

from __future__ import annotations

from typing import Any

TEMPORAL, NUMERIC, COSTS, CLASSICAL, LARGE_CLASSICAL = (
    "temporal", "numeric", "costs", "classical", "large classical")

#: A classical problem with at least this many objects is "large": there fast-downward's
#: grounding and search beat kairos (driverlog with 158 objects: fast-downward plans in
#: 105 s on a loaded machine, kairos not within 150 s), while on small ones kairos's
#: in-process start wins (the elevator: 29 ms against 208 ms).
LARGE_OBJECTS = 60

#: Kind -> engines, best first, with why (what the portfolio benchmark measured).
PREFERENCES: dict[str, tuple[tuple[str, ...], str]] = {
    TEMPORAL: (("kairos",), "the only installed engine that plans durative actions"),
    NUMERIC: (("kairos", "enhsp"), "kairos plans the numeric corpus fastest in-process; "
              "enhsp (java) is the second opinion"),
    COSTS: (("kairos", "fast-downward"), "kairos was fastest on the small cost problems"),
    CLASSICAL: (("kairos", "fast-downward", "enhsp"),
                "kairos was fastest on small classical problems (no process start)"),
    LARGE_CLASSICAL: (("fast-downward", "kairos", "enhsp"),
                      f"fast-downward plans large classical problems (>= {LARGE_OBJECTS} "
                      f"objects) that kairos does not within 150 s"),
}

#: Features an engine may lack yet still plan: UP types integer action costs read from PDDL
#: as reals, and flags cost functions left undefined for groundings no action uses; in both
#: cases fast-downward declares no support, but plans.
_TOLERATED = {"REAL_NUMBERS_IN_ACTIONS_COST", "STATIC_FLUENTS_IN_ACTIONS_COST",
              "FLUENTS_IN_ACTIONS_COST", "INT_NUMBERS_IN_ACTIONS_COST", "ACTIONS_COST",
              "UNDEFINED_INITIAL_NUMERIC"}


def problem_class(problem: Any) -> str:
    """The portfolio's name for a UP problem's kind."""
    kind = problem.kind
    features = set(kind.features)
    if features & {"CONTINUOUS_TIME", "DISCRETE_TIME"}:
        return TEMPORAL
    if features & {"REAL_FLUENTS", "INT_FLUENTS", "SIMPLE_NUMERIC_PLANNING",
                   "GENERAL_NUMERIC_PLANNING"}:
        return NUMERIC
    if features & {"ACTIONS_COST", "FINAL_VALUE", "MAKESPAN", "PLAN_LENGTH"}:
        return COSTS
    if len(problem.all_objects) >= LARGE_OBJECTS:
        return LARGE_CLASSICAL
    return CLASSICAL


def missing_features(engine: str, problem: Any) -> list[str]:
    """The features of the problem ``engine`` cannot plan (lower-case UP feature names);
    empty when it can. Cost-typing features fast-downward plans anyway are not counted."""
    from unified_planning.shortcuts import get_environment

    supported = set(get_environment().factory.engine(engine).supported_kind().features)
    return sorted(f.lower() for f in problem.kind.features
                  if f not in supported and f not in _TOLERATED)


def choose(problem: Any, installed: list[str]) -> tuple[str, str]:
    """(engine, why) for ``problem`` among the ``installed`` engines.

    Falls back to the first installed engine lacking the fewest features, saying so.
    """
    kind = problem_class(problem)
    order, why = PREFERENCES[kind]
    for engine in order:
        if engine in installed and not missing_features(engine, problem):
            return engine, f"auto: {kind} problem -> {engine} ({why})"
    candidates = [e for e in installed if e in {n for o, _ in PREFERENCES.values() for n in o}]
    if not candidates:
        candidates = installed
    best = min(candidates, key=lambda e: (len(missing_features(e, problem)), e))
    lacks = ", ".join(missing_features(best, problem))
    return best, (f"auto: {kind} problem, and no installed engine supports all of it; "
                  f"{best} lacks the least ({lacks})")
