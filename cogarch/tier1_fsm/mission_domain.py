"""The PDDL domain as a mission sees it: predicates, actions, and which actions a goal may need."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from cogarch.errors import ConfigError

#: Words of PDDL condition syntax that are not predicates.
_CONNECTIVES = {"and", "or", "not", "imply", "exists", "forall", "when", "=", "<", ">", "<=",
                ">=", "+", "-", "*", "/", "at", "over", "start", "end", "all", "increase",
                "decrease", "assign", "scale-up", "scale-down"}


@dataclass
class ActionSignature:
    """One PDDL action: parameter names, and the predicates it needs and changes."""

    name: str
    parameters: list[str]
    preconditions: set[str] = field(default_factory=set)
    adds: set[str] = field(default_factory=set)
    deletes: set[str] = field(default_factory=set)
    source: str = ""  # "file.pddl:line" where the action is declared


@dataclass
class DomainSignature:
    """What a mission is checked against: predicate arities and actions.

    Attributes:
        predicates: name -> arity (numeric functions are listed as predicates too: a mission
            condition may compare them).
        actions: name -> signature.
        sources: the files read.
    """

    predicates: dict[str, int] = field(default_factory=dict)
    actions: dict[str, ActionSignature] = field(default_factory=dict)
    sources: list[str] = field(default_factory=list)

    def merge(self, other: DomainSignature) -> None:
        self.predicates.update(other.predicates)
        self.actions.update(other.actions)
        self.sources.extend(other.sources)

    def achievers(self, goals: Iterable[str]) -> list[str]:
        """Actions that can make a goal predicate true (a plan for the goals ends with one)."""
        wanted = {name for goal in goals for name, _ in condition_atoms(goal)}
        return sorted(a.name for a in self.actions.values() if a.adds & wanted)

    def relevant_actions(self, goals: Iterable[str]) -> list[str]:
        """Actions a plan for ``goals`` may use: those that add a goal predicate, then those
        that add a precondition of an action already found, and so on (backward relevance)."""
        wanted = {name for goal in goals for name, _ in condition_atoms(goal)}
        found: list[str] = []
        changed = True
        while changed:
            changed = False
            for action in self.actions.values():
                if action.name not in found and action.adds & wanted:
                    found.append(action.name)
                    wanted |= action.preconditions
                    changed = True
        return sorted(found)


# ------------------------------------------------------------------------------ reading
def condition_atoms(condition: str) -> list[tuple[str, int]]:
    """The (predicate, number of arguments) pairs used in a PDDL condition.

    Raises:
        ValueError: not a parenthesised PDDL condition.
    """
    from cogarch.tier2_planner.pddl_syntax import parse

    text = condition.strip()
    if not text.startswith("(") or not text.endswith(")"):
        raise ValueError(f"expected a PDDL condition in parentheses such as "
                         f"'(robot_at tiago kitchen)', got {condition!r}")
    try:
        exprs = parse(text)
    except ConfigError as exc:
        raise ValueError(f"{exc.message} in {condition!r}") from None
    atoms: list[tuple[str, int]] = []

    def visit(expr: object) -> None:
        if not isinstance(expr, list) or not expr:
            return
        head = expr[0]
        if isinstance(head, str) and head not in _CONNECTIVES:
            atoms.append((str(head), len(expr) - 1))
            return
        for i, part in enumerate(expr[1:]):
            if head in ("exists", "forall") and i == 0:
                continue  # the variable list
            visit(part)

    for expr in exprs:
        visit(expr)
    if not atoms:
        raise ValueError(f"no predicate in condition {condition!r}")
    return atoms


def _names(expr: object, into: set[str], deletes: set[str] | None = None) -> None:
    """Predicate names in ``expr``; with ``deletes``, negated ones go there (effects)."""
    if not isinstance(expr, list) or not expr:
        return
    head = expr[0]
    if head == "not":
        for part in expr[1:]:
            _names(part, into if deletes is None else deletes)
        return
    if isinstance(head, str) and head not in _CONNECTIVES:
        into.add(str(head))
        return
    for part in expr[1:]:
        _names(part, into, deletes)


def signature_of(domain: Any) -> DomainSignature:
    """The mission's view of a Tier 2 :class:`~cogarch.tier2_planner.domain.Domain`."""
    signature = DomainSignature(sources=list(domain.files))
    for name, predicate in domain.predicates.items():
        signature.predicates[name] = predicate.arity
    for name, function in domain.functions.items():
        signature.predicates.setdefault(name, function.arity)
    for name, action in domain.actions.items():
        found = ActionSignature(name=name, parameters=list(action.variables),
                                source=str(getattr(action, "source", "") or ""))
        for exprs in action.conditions.values():
            for expr in exprs:
                _names(expr, found.preconditions)
        for exprs in action.effects.values():
            for expr in exprs:
                _names(expr, found.adds, found.deletes)
        signature.actions[name] = found
    return signature


def load_domain(entries: Iterable[str], base_dir: Path | None = None,
                file: str | None = None) -> DomainSignature:
    """Read and merge PDDL files or framework fragment names (``social_navigation``).

    Raises:
        ConfigError: an entry that is neither a readable file nor a known fragment, or a
            domain Tier 2 rejects.
    """
    from cogarch.tier2_planner import fragments

    paths: list[Path] = []
    for entry in entries:
        candidates = [Path(entry)]
        if base_dir is not None:
            candidates.insert(0, base_dir / entry)
        found = next((c for c in candidates if c.is_file()), None)
        paths.append(found if found is not None else fragments.builtin_domain_path(entry))
    return signature_of(fragments.load_domain(paths))
