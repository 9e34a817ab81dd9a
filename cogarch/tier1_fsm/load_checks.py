"""Checks a mission gets when it is loaded for a run, not minutes into it: every object a goal
names exists, and every PDDL action a state may trigger has a component that performs it."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any

from cogarch.errors import ConfigError, closest


@dataclass(frozen=True)
class MissingAction:
    """A PDDL action a state may trigger that no component performs."""

    state: str
    action: str
    declared_at: str  # "file.pddl:line"

    def describe(self) -> str:
        where = f" (declared at {self.declared_at})" if self.declared_at else ""
        return f"'{self.action}'{where}"


def triggered_actions(mission: Any) -> dict[str, list[str]]:
    """State path -> the PDDL actions it may trigger: an action state's own action, a goal
    state's every action a plan for its goals may use (backward relevance)."""
    from cogarch.tier1_fsm.states import ActionState, GoalState

    found: dict[str, list[str]] = {}
    for state in mission.states():
        if isinstance(state, ActionState):
            found[state.path] = [state.action_name]
        elif isinstance(state, GoalState) and mission.domain is not None:
            found[state.path] = mission.domain.relevant_actions(state.goals)
    return found


def missing_actions(mission: Any, performs: Callable[[str], bool],
                    bindings: dict[str, Any] | None = None) -> list[MissingAction]:
    """The actions some state may trigger that no component performs, once per action.

    Args:
        performs: is there a component of this name (added, or in the registry)?
        bindings: PDDL action -> component name(s), where they differ (the executive's).
    """
    missing: dict[str, MissingAction] = {}
    for state, actions in triggered_actions(mission).items():
        for action in actions:
            if action in missing:
                continue
            names = (bindings or {}).get(action, action)
            names = [names] if isinstance(names, str) else list(names)
            if not any(performs(n) for n in names):
                signature = mission.domain.actions.get(action) if mission.domain else None
                missing[action] = MissingAction(state, action,
                                                getattr(signature, "source", "") or "")
    return list(missing.values())


def check_implementations(mission: Any, performs: Callable[[str], bool],
                          bindings: dict[str, Any] | None = None) -> None:
    """Raise on the first state that may trigger a PDDL action nothing performs.

    Raises:
        ConfigError: at the state's line, naming the actions and where each is declared.
    """
    missing = missing_actions(mission, performs, bindings)
    if not missing:
        return
    first = missing[0]
    state = mission.state(first.state)
    location = state.locations.get("goals", state.locations.get("action", state.location))
    names = ", ".join(m.describe() for m in missing)
    raise ConfigError(
        f"state '{first.state}' may trigger PDDL action {names} but no component performs "
        f"{'it' if len(missing) == 1 else 'them'}: register one under the action's name "
        f"(COMPONENTS.register, or a 'cogarch.components' entry point), or leave the fragment "
        f"that declares it out of 'domain:'",
        file=location.file or mission.source, line=location.line,
        key=location.key or first.state)


def goal_objects(goal: str) -> list[str]:
    """The object names a PDDL goal condition uses (variables and numbers left out)."""
    from cogarch.tier1_fsm.mission_domain import _CONNECTIVES
    from cogarch.tier2_planner.pddl_syntax import parse

    found: list[str] = []

    def visit(expr: object, bound: set[str]) -> None:
        if not isinstance(expr, list) or not expr:
            return
        head = expr[0]
        if head in ("exists", "forall") and len(expr) > 2:
            variables = {str(v) for v in (expr[1] if isinstance(expr[1], list) else [])
                         if str(v).startswith("?")}
            for part in expr[2:]:
                visit(part, bound | variables)
            return
        if isinstance(head, str) and head not in _CONNECTIVES:
            for arg in expr[1:]:
                if isinstance(arg, list):
                    visit(arg, bound)
                    continue
                text = str(arg)
                if text.startswith("?") or _is_number(text):
                    continue
                found.append(text)
            return
        for part in expr[1:]:
            visit(part, bound)

    for expr in parse(goal.strip()):
        visit(expr, set())
    return found


def _is_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True


def check_goal_objects(mission: Any, known: Iterable[str]) -> None:
    """Every object a goal state names is in the knowledge base (or a domain constant).

    Raises:
        ConfigError: at the goal's line, naming the unknown object and the known ones.
    """
    from cogarch.tier1_fsm.states import GoalState

    names = set(known)
    lowered = {n.lower() for n in names}
    for state in mission.states():
        if not isinstance(state, GoalState):
            continue
        for i, goal in enumerate(state.goals):
            for obj in goal_objects(goal):
                if obj in names or obj.lower() in lowered:
                    continue
                location = state.locations.get(f"goals[{i}]", state.location)
                raise ConfigError(
                    f"unknown object '{obj}' in goal {goal!r}{closest(obj, names)}; the "
                    f"knowledge base has: {', '.join(sorted(names)) or 'nothing'}",
                    file=location.file or mission.source, line=location.line,
                    key=location.key or f"{state.path}.goals[{i}]")
