"""The PDDL domain model: types, predicates, functions and actions, each with its source."""

from __future__ import annotations

from dataclasses import dataclass, field

from cogarch.errors import ConfigError, closest
from cogarch.tier2_planner.pddl_syntax import SExpr, SList, either_members, to_text

#: Timing labels of conditions and effects. An instantaneous action checks its precondition
#: "at start" and applies its effect "at end" (there is no interval between them).
AT_START, OVER_ALL, AT_END = "at start", "over all", "at end"


@dataclass(frozen=True)
class Source:
    """Where a declaration came from."""

    file: str
    line: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}"


@dataclass(frozen=True)
class Signature:
    """A predicate or function: name and typed parameters."""

    name: str
    parameters: tuple[tuple[str, str], ...]  # (?variable, type)
    source: Source

    @property
    def arity(self) -> int:
        return len(self.parameters)

    @property
    def types(self) -> tuple[str, ...]:
        return tuple(t for _, t in self.parameters)

    def to_pddl(self) -> str:
        params = " ".join(f"{v} - {t}" for v, t in self.parameters)
        return f"({self.name}{' ' + params if params else ''})"


@dataclass
class Action:
    """An instantaneous or durative action, with conditions and effects split by timing.

    Attributes:
        conditions: timing -> list of condition expressions (``at start``, ``over all``,
            ``at end``); an instantaneous action's precondition is ``at start``.
        effects: timing -> list of effect expressions (``at start``, ``at end``); an
            instantaneous action's effect is ``at end``.
        duration: the nominal duration, None when instantaneous: X of ``(= ?duration X)``,
            or for duration inequalities the lower bound (``>=``), else the upper one.
        duration_constraints: every ``(OP ?duration X)`` as (OP, X), OP one of ``=``,
            ``<=``, ``>=``; the engine picks a duration within them.
        text: the action exactly as declared, for writing the merged domain.
    """

    name: str
    parameters: tuple[tuple[str, str], ...]
    durative: bool
    conditions: dict[str, list[SExpr]]
    effects: dict[str, list[SExpr]]
    duration: SExpr | None
    source: Source
    text: SList
    sections: dict[str, SExpr] = field(default_factory=dict)
    duration_constraints: list[tuple[str, SExpr]] = field(default_factory=list)

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(v for v, _ in self.parameters)

    def bind(self, arguments: tuple[str, ...] | list[str]) -> dict[str, str]:
        """Map ``?parameter -> object`` for one grounded call.

        Raises:
            ConfigError: wrong number of arguments.
        """
        if len(arguments) != len(self.parameters):
            raise ConfigError(f"action '{self.name}' takes {len(self.parameters)} arguments "
                              f"({' '.join(self.variables)}), got {len(arguments)}: {arguments}")
        return dict(zip(self.variables, arguments))


@dataclass
class Domain:
    """A whole domain, possibly merged from several fragments.

    Attributes:
        names: the ``(domain NAME)`` of every fragment, first one first.
        types: type -> parent type ("object" is the root and has parent None).
        type_sources: where each type was declared.
        constants: constant -> type.
    """

    names: list[str] = field(default_factory=list)
    requirements: list[str] = field(default_factory=list)
    types: dict[str, str | None] = field(default_factory=lambda: {"object": None})
    type_sources: dict[str, Source] = field(default_factory=dict)
    constants: dict[str, str] = field(default_factory=dict)
    constant_sources: dict[str, Source] = field(default_factory=dict)
    predicates: dict[str, Signature] = field(default_factory=dict)
    functions: dict[str, Signature] = field(default_factory=dict)
    actions: dict[str, Action] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)

    @property
    def name(self) -> str:
        return self.names[0] if self.names else "cogarch"

    # ----------------------------------------------------------------------------- types
    def ancestors(self, type_name: str) -> list[str]:
        """``type_name`` and every parent up to ``object``."""
        chain = []
        current: str | None = type_name
        while current is not None and current not in chain:
            chain.append(current)
            current = self.types.get(current)
        return chain

    def is_subtype(self, type_name: str, parent: str) -> bool:
        """Whether ``type_name`` is ``parent`` or below it. An ``(either a b)`` parent takes
        any type below one of its members; an ``(either a b)`` type is below ``parent`` when
        each member is."""
        if parent == "object":
            return True
        members = either_members(type_name)
        if members is not None:
            return all(self.is_subtype(m, parent) for m in members)
        choices = either_members(parent)
        if choices is not None:
            return any(self.is_subtype(type_name, c) for c in choices)
        return parent in self.ancestors(type_name)

    def subtypes(self, type_name: str) -> list[str]:
        """``type_name`` and every type below it."""
        return [t for t in self.types if self.is_subtype(t, type_name)]

    def has_type(self, type_name: str) -> bool:
        """A declared type, or an ``(either ...)`` of declared types."""
        members = either_members(type_name)
        return type_name in self.types if members is None else \
            all(m in self.types for m in members)

    def common_parent(self, type_name: str) -> str:
        """The nearest type above every member of an ``(either ...)`` (``object`` at worst);
        a plain type is its own. Engines see this type, plus a guard on the members."""
        members = either_members(type_name)
        if members is None:
            return type_name
        chains = [self.ancestors(m) for m in members]
        return next((t for t in chains[0] if all(t in c for c in chains[1:])), "object")

    def check_type(self, type_name: str, what: str = "type") -> None:
        """Raises: ConfigError for an undeclared type, naming the closest one."""
        if not self.has_type(type_name):
            raise ConfigError(f"unknown {what} '{type_name}'{closest(type_name, self.types)}; "
                              f"known types: {', '.join(sorted(self.types))}")

    def predicate(self, name: str) -> Signature:
        """Raises: ConfigError for an unknown predicate, naming the closest one."""
        found = self.predicates.get(name)
        if found is None:
            raise ConfigError(f"unknown predicate '{name}'{closest(name, self.predicates)}")
        return found

    def function(self, name: str) -> Signature:
        """Raises: ConfigError for an unknown function, naming the closest one."""
        found = self.functions.get(name)
        if found is None:
            raise ConfigError(f"unknown function '{name}'{closest(name, self.functions)}")
        return found

    def action(self, name: str) -> Action:
        """Raises: ConfigError for an unknown action, naming the closest one."""
        found = self.actions.get(name)
        if found is None:
            raise ConfigError(f"unknown action '{name}'{closest(name, self.actions)}")
        return found

    @property
    def temporal(self) -> bool:
        return any(a.durative for a in self.actions.values())

    # ---------------------------------------------------------------------------- writing
    def to_pddl(self, for_engines: bool = False) -> str:
        """The merged domain as one PDDL file (empty sections left out).

        Args:
            for_engines: write what unified-planning reads: ``(either ...)`` types compiled
                away (a predicate's either-parameter takes the members' common parent; an
                action with either-parameters becomes one copy per member combination,
                named as :meth:`engine_actions` says).
        """
        out = [f"(define (domain {self.name})"]
        if self.requirements:
            out.append(f"  (:requirements {' '.join(self.requirements)})")
        declared = [t for t in self.types if t != "object"]
        if declared:
            out.append("  (:types")
            for t in declared:
                out.append(f"    {t} - {self.types[t]}")
            out.append("  )")
        if self.constants:
            out.append("  (:constants " + " ".join(f"{c} - {t}" for c, t in
                                                   self.constants.items()) + ")")

        def signature(sig: Signature) -> str:
            if not for_engines:
                return sig.to_pddl()
            params = " ".join(f"{v} - {self.common_parent(t)}" for v, t in sig.parameters)
            return f"({sig.name}{' ' + params if params else ''})"

        if self.predicates:
            out.append("  (:predicates")
            out.extend(f"    {signature(p)}" for p in self.predicates.values())
            out.append("  )")
        if self.functions:
            out.append("  (:functions")
            out.extend(f"    {signature(f)} - number" for f in self.functions.values())
            out.append("  )")
        copies = self._either_copies() if for_engines else {}
        for action in self.actions.values():
            out.append(f"  ; {action.source}")
            for name, types in copies.get(action.name, [(action.name, None)]):
                text = action.text
                if types is not None:
                    params = SList(file=text.file, line=text.line)
                    for (variable, _), kind in zip(action.parameters, types):
                        params.extend([variable, "-", kind])
                    fields = dict(action.sections)
                    fields[":parameters"] = params
                    text = SList([text[0], name, *[x for kv in fields.items() for x in kv]],
                                 file=text.file, line=text.line)
                out.append("  " + _write_action(text))
        out.append(")")
        return "\n".join(out) + "\n"

    def engine_actions(self) -> dict[str, str]:
        """Engine action name -> the user's action, for the copies :meth:`to_pddl` makes of
        actions with ``(either ...)`` parameters (other actions keep their names)."""
        return {copy: action for action, copies in self._either_copies().items()
                for copy, _ in copies}

    def _either_copies(self) -> dict[str, list[tuple[str, tuple[str, ...]]]]:
        """Action -> [(copy name, parameter types)] for actions with either-parameters."""
        from itertools import product

        taken = set(self.actions) | set(self.predicates) | set(self.functions)
        found: dict[str, list[tuple[str, tuple[str, ...]]]] = {}
        for action in self.actions.values():
            options = [either_members(t) or [t] for _, t in action.parameters]
            if all(len(o) == 1 for o in options):
                continue
            copies = []
            for types in product(*options):
                chosen = [t for t, o in zip(types, options) if len(o) > 1]
                name = f"{action.name}__{'_'.join(chosen)}"
                while name in taken:
                    name += "_"
                taken.add(name)
                copies.append((name, tuple(types)))
            found[action.name] = copies
        return found



def _write_action(text: SList) -> str:
    """An action as ``(:action name`` then one line per keyword section."""
    head = f"({text[0]} {text[1]}"
    parts = [head]
    rest = list(text[2:])
    for i in range(0, len(rest), 2):
        key = rest[i]
        value = rest[i + 1] if i + 1 < len(rest) else SList()
        parts.append(f"    {key} {to_text(value)}")
    return "\n".join(parts) + ")"


def atom_text(name: str, arguments: tuple[str, ...] | list[str]) -> str:
    """``(name a b)``."""
    return "(" + " ".join([name, *arguments]) + ")"
