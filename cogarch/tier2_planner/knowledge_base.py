"""The knowledge base: typed instances, facts, numeric functions and goals, with change events."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from cogarch.errors import ConfigError, closest
from cogarch.tier2_planner import conditions
from cogarch.tier2_planner.domain import Domain, atom_text
from cogarch.tier2_planner.pddl_syntax import SExpr, parse_one, to_text


class KnowledgeError(ConfigError):
    """A change or query the knowledge base refuses: unknown name, wrong arity or type."""


@dataclass(frozen=True)
class KnowledgeEvent:
    """One change of the knowledge base.

    Attributes:
        kind: "add", "remove" or "update".
        element: "instance", "fact", "function" or "goals".
        name: the instance, predicate or function name ("goals" for goal changes).
        arguments: the fact's or function's arguments.
        type: the instance's type (instance events).
        value: the function's value after the change (function events).
    """

    kind: str
    element: str
    name: str
    arguments: tuple[str, ...] = ()
    type: str | None = None
    value: float | None = None


Listener = Callable[[KnowledgeEvent], None]


class Binding(dict):
    """One answer of :meth:`KnowledgeBase.query`: variable -> object.

    Keys are the variable names without '?'; ``binding["?r"]`` works as well as ``binding["r"]``.
    """

    def __getitem__(self, key: str) -> str:
        return super().__getitem__(key[1:] if key.startswith("?") else key)

    def get(self, key: str, default: Any = None) -> Any:
        return super().get(key[1:] if key.startswith("?") else key, default)


class KnowledgeBase:
    """What the robot knows, in the terms of a PDDL domain.

    Facts are ground predicates (the closed-world assumption: what is not here is false),
    functions hold numbers, goals are PDDL conditions. Every change is checked against the
    domain (known predicate and function, arity, argument types, known objects) and announced
    to subscribers, so the executive and the graph sync react to changes instead of polling.

    Args:
        domain: the (merged) domain; its constants are instances from the start.
    """

    def __init__(self, domain: Domain) -> None:
        self.domain = domain
        self.problem_name = "cogarch_problem"
        #: The problem's (:metric ...) as written, kept so saving a loaded problem keeps it.
        self.metric: str | None = None
        self._instances: dict[str, str] = dict(domain.constants)
        self._by_type: dict[str, list[str]] = {}
        self._facts: dict[str, set[tuple[str, ...]]] = {p: set() for p in domain.predicates}
        self._functions: dict[tuple[str, tuple[str, ...]], float] = {}
        self._goals: list[str] = []
        self._goal_exprs: list[SExpr] = []
        self._timed: list[tuple[float, SExpr]] = []
        self._listeners: list[Listener] = []
        self._parsed: dict[str, SExpr] = {}
        self.version = 0  # bumped on every change; lets a reader know whether it is stale

    # ------------------------------------------------------------------------- instances
    def add_instance(self, name: str, type_name: str) -> bool:
        """Add an object of a domain type. Returns False when it already exists as that type.

        Raises:
            KnowledgeError: unknown type, or the name exists with another type.
        """
        name, type_name = name.lower(), type_name.lower()
        if type_name not in self.domain.types:
            raise KnowledgeError(f"cannot add instance '{name}': unknown type '{type_name}'"
                                 f"{closest(type_name, self.domain.types)}; known types: "
                                 f"{', '.join(sorted(self.domain.types))}")
        existing = self._instances.get(name)
        if existing is not None:
            if existing != type_name:
                raise KnowledgeError(f"instance '{name}' already exists with type '{existing}', "
                                     f"cannot add it again as '{type_name}'")
            return False
        if name.startswith("?") or not name or any(c in name for c in "() \t\n;"):
            raise KnowledgeError(f"'{name}' is not a valid PDDL object name")
        self._instances[name] = type_name
        self._by_type.clear()
        self._changed(KnowledgeEvent("add", "instance", name, type=type_name))
        return True

    def remove_instance(self, name: str, cascade: bool = False) -> bool:
        """Remove an object. Returns False when there is no such object.

        An object still named by facts, function values, goals or timed literals is refused
        (the error lists them), so nothing is left pointing at a missing object; with
        ``cascade=True`` those go with it (goals naming it are dropped, the rest kept).

        Raises:
            KnowledgeError: ``name`` is a domain constant, or something still names it and
                ``cascade`` is False.
        """
        name = name.lower()
        if name not in self._instances:
            return False
        if name in self.domain.constants:
            raise KnowledgeError(f"'{name}' is a constant of the domain and cannot be removed")
        facts = [(p, a) for p, found in self._facts.items() for a in sorted(found) if name in a]
        values = [k for k in self._functions if name in k[1]]
        goals = [i for i, g in enumerate(self._goal_exprs) if name in _symbols(g)]
        timed = [i for i, (_, lit) in enumerate(self._timed) if name in _symbols(lit)]
        if not cascade and (facts or values or goals or timed):
            named = [atom_text(p, a) for p, a in facts] + \
                [f"(= {atom_text(*k)} ...)" for k in values] + \
                [f"goal {self._goals[i]}" for i in goals] + \
                [f"timed literal {to_text(self._timed[i][1])}" for i in timed]
            shown = ", ".join(named[:8]) + (f" and {len(named) - 8} more" if len(named) > 8
                                            else "")
            raise KnowledgeError(f"cannot remove instance '{name}': {len(named)} item(s) still "
                                 f"name it: {shown}; remove them first, or pass cascade=True "
                                 f"to remove them with it")
        for predicate, args in facts:
            self._remove_fact(predicate, args)
        for key in values:
            del self._functions[key]
            self._changed(KnowledgeEvent("remove", "function", key[0], key[1]))
        if timed:
            self._timed = [t for i, t in enumerate(self._timed) if i not in timed]
        if goals:
            self._goal_exprs = [g for i, g in enumerate(self._goal_exprs) if i not in goals]
            self._goals = [g for i, g in enumerate(self._goals) if i not in goals]
            self._changed(KnowledgeEvent("update", "goals", "goals"))
        type_name = self._instances.pop(name)
        self._by_type.clear()
        self._changed(KnowledgeEvent("remove", "instance", name, type=type_name))
        return True

    def instances(self, type: str | None = None) -> dict[str, str]:  # noqa: A002 - contract name
        """Objects -> type, all or those of ``type`` (subtypes included)."""
        if type is None:
            return dict(self._instances)
        self.domain.check_type(type.lower())
        return {n: self._instances[n] for n in self.objects_of(type.lower())}

    def instance_type(self, name: str) -> str | None:
        return self._instances.get(name.lower())

    def objects_of(self, type_name: str) -> list[str]:
        """Objects of ``type_name`` or of a subtype, in the order they were added."""
        found = self._by_type.get(type_name)
        if found is None:
            is_sub = self.domain.is_subtype
            found = [n for n, t in self._instances.items() if is_sub(t, type_name)]
            self._by_type[type_name] = found
        return found

    # ----------------------------------------------------------------------------- facts
    def add_fact(self, fact: str | tuple[str, ...] | list[str], *arguments: str) -> bool:
        """Make a ground predicate true: ``add_fact("(robot_at tiago kitchen)")`` or
        ``add_fact("robot_at", "tiago", "kitchen")``. Returns False when it already held.

        Raises:
            KnowledgeError: unknown predicate or object, wrong arity or argument type.
        """
        predicate, args = self._fact(fact, arguments)
        facts = self._facts[predicate]
        if args in facts:
            return False
        facts.add(args)
        self._changed(KnowledgeEvent("add", "fact", predicate, args))
        return True

    def remove_fact(self, fact: str | tuple[str, ...] | list[str], *arguments: str) -> bool:
        """Make a ground predicate false. Returns False when it did not hold.

        Raises:
            KnowledgeError: unknown predicate or object, wrong arity or argument type.
        """
        predicate, args = self._fact(fact, arguments)
        if args not in self._facts[predicate]:
            return False
        self._remove_fact(predicate, args)
        return True

    def _remove_fact(self, predicate: str, args: tuple[str, ...]) -> None:
        self._facts[predicate].discard(args)
        self._changed(KnowledgeEvent("remove", "fact", predicate, args))

    def has_fact(self, predicate: str, arguments: tuple[str, ...]) -> bool:
        facts = self._facts.get(predicate)
        return facts is not None and arguments in facts

    def facts(self, predicate: str | None = None) -> list[tuple[str, ...]]:
        """True facts as tuples ``(predicate, arg...)``, sorted, all or of one predicate."""
        if predicate is not None:
            self.domain.predicate(predicate.lower())
            names = [predicate.lower()]
        else:
            names = list(self._facts)
        return [(p, *a) for p in names for a in sorted(self._facts[p])]

    def fact_arguments(self, predicate: str) -> frozenset[tuple[str, ...]]:
        """The argument tuples of one predicate's true facts, unordered (the fast read)."""
        return frozenset(self._facts[self.domain.predicate(predicate.lower()).name])

    def _fact(self, fact: str | tuple[str, ...] | list[str], arguments: tuple[str, ...]
              ) -> tuple[str, tuple[str, ...]]:
        if isinstance(fact, str):
            if arguments:
                predicate, args = fact.lower(), tuple(a.lower() for a in arguments)
            else:
                text = fact.strip()
                if text.startswith("(") and text.endswith(")"):
                    text = text[1:-1]
                if "(" in text or ")" in text:
                    raise KnowledgeError(f"a fact is one ground atom like (robot_at tiago "
                                         f"kitchen), got {fact!r}")
                parts = text.lower().split()
                if not parts:
                    raise KnowledgeError(f"empty fact {fact!r}")
                predicate, args = parts[0], tuple(parts[1:])
        else:
            if not fact:
                raise KnowledgeError("empty fact ()")
            predicate, args = str(fact[0]).lower(), tuple(str(a).lower() for a in fact[1:])
            args += tuple(a.lower() for a in arguments)
        self._check_ground(predicate, args, self.domain.predicates, "predicate")
        return predicate, args

    def _check_ground(self, name: str, args: tuple[str, ...], table: dict, what: str) -> None:
        signature = table.get(name)
        if signature is None:
            other = self.domain.functions if what == "predicate" else self.domain.predicates
            hint = f" ('{name}' is a {'function' if what == 'predicate' else 'predicate'})" \
                if name in other else closest(name, table)
            raise KnowledgeError(f"unknown {what} '{name}'{hint}")
        types = signature.types
        if len(args) != len(types):
            raise KnowledgeError(f"{what} '{name}' takes {len(types)} argument(s) "
                                 f"({' '.join(types) or 'none'}), got {len(args)}: "
                                 f"{atom_text(name, args)}")
        instances = self._instances
        for arg, expected in zip(args, types):
            actual = instances.get(arg)
            if actual is None:
                raise KnowledgeError(f"unknown object '{arg}' in {atom_text(name, args)}"
                                     f"{closest(arg, instances)}; add it with add_instance first")
            if actual != expected and expected != "object" and \
                    not self.domain.is_subtype(actual, expected):
                raise KnowledgeError(f"type mismatch in {atom_text(name, args)}: '{arg}' is a "
                                     f"{actual}, {what} '{name}' expects a {expected}")

    # ------------------------------------------------------------------------- functions
    def set_function(self, function: str | tuple[str, ...] | list[str], value: float) -> None:
        """Set a numeric function: ``set_function("(battery tiago)", 80.0)``.

        Raises:
            KnowledgeError: unknown function or object, wrong arity or type, or a value that
                is not a number.
        """
        name, args = self._function_key(function)
        try:
            number = float(value)
        except (TypeError, ValueError):
            raise KnowledgeError(f"function {atom_text(name, args)}: expected a number, got "
                                 f"{value!r}") from None
        key = (name, args)
        previous = self._functions.get(key)
        if previous == number:
            return
        self._functions[key] = number
        self._changed(KnowledgeEvent("add" if previous is None else "update", "function", name,
                                     args, value=number))

    def function(self, function: str | tuple[str, ...] | list[str]) -> float | None:
        """The value of a numeric function, or None when it has none yet."""
        return self._functions.get(self._function_key(function))

    def function_value(self, name: str, arguments: tuple[str, ...]) -> float | None:
        return self._functions.get((name, arguments))

    def function_values(self) -> dict[tuple[str, tuple[str, ...]], float]:
        """Every numeric function with a value: (name, arguments) -> value."""
        return dict(self._functions)

    def _function_key(self, function: str | tuple[str, ...] | list[str]
                      ) -> tuple[str, tuple[str, ...]]:
        if isinstance(function, str):
            text = function.strip().lower()
            if text.startswith("(") and text.endswith(")"):
                text = text[1:-1]
            parts = text.split()
        else:
            parts = [str(p).lower() for p in function]
        if not parts:
            raise KnowledgeError(f"empty function {function!r}")
        name, args = parts[0], tuple(parts[1:])
        self._check_ground(name, args, self.domain.functions, "function")
        return name, args

    # ----------------------------------------------------------------------------- goals
    def set_goals(self, goals: Iterable[str]) -> None:
        """Replace the goals (each a PDDL condition such as ``(robot_at tiago kitchen)``).

        Raises:
            KnowledgeError: a goal naming an unknown predicate, function or object.
        """
        if isinstance(goals, str):
            raise KnowledgeError("set_goals expects a list of conditions, got one string")
        exprs = [self.condition(g, what="goal") for g in list(goals)]
        self._goals = [to_text(e) for e in exprs]
        self._goal_exprs = exprs
        self._changed(KnowledgeEvent("update", "goals", "goals"))

    @property
    def goals(self) -> list[str]:
        return list(self._goals)

    @property
    def goal_expressions(self) -> list[SExpr]:
        return list(self._goal_exprs)

    def unmet_goals(self) -> list[str]:
        """The goals that do not hold now."""
        return conditions.unsatisfied(self._goal_exprs, self, {})

    def goals_hold(self) -> bool:
        return bool(self._goal_exprs) and not self.unmet_goals()

    # -------------------------------------------------------------- timed initial literals
    def add_timed_literal(self, time: float, literal: str) -> None:
        """A fact that becomes true (``(p a)``) or false (``(not (p a))``) ``time`` seconds
        after the goals are set: a PDDL timed initial literal. The planner plans around it
        and the executive applies it when its time comes.

        Raises:
            KnowledgeError: a negative time, or a literal that is not a known ground fact.
        """
        if not time >= 0:
            raise KnowledgeError(f"timed literal at {time}: the time must be >= 0 seconds")
        expr = self.condition(literal, what="timed literal")
        atom = expr[1] if isinstance(expr, list) and expr and expr[0] == "not" else expr
        if not isinstance(atom, list) or not atom or any(isinstance(a, list) for a in atom) \
                or atom[0] not in self.domain.predicates:
            raise KnowledgeError(f"a timed literal is (p args) or (not (p args)), got "
                                 f"{to_text(expr)}")
        self._timed.append((float(time), expr))
        self._timed.sort(key=lambda t: t[0])

    @property
    def timed_literals(self) -> list[tuple[float, SExpr]]:
        """(seconds after the goals are set, literal) in time order."""
        return list(self._timed)

    # --------------------------------------------------------------------------- queries
    def condition(self, text: str | SExpr, what: str = "condition") -> SExpr:
        """Parse and check a ground PDDL condition against the domain and the instances.

        Raises:
            KnowledgeError: malformed text, unknown names, wrong arity or argument types.
        """
        if isinstance(text, str):
            expr = self._parsed.get(text)
            if expr is None:
                try:
                    expr = parse_one(text, file=f"<{what}>")
                except ConfigError as exc:
                    raise KnowledgeError(f"{what} {text!r}: {exc.message}") from None
                if len(self._parsed) < 4096:
                    self._parsed[text] = expr
        else:
            expr = text
        try:
            conditions.ConditionChecker(self.domain, self._instances).condition(expr, {})
        except ConfigError as exc:
            raise KnowledgeError(f"{what} {to_text(expr)}: {exc.message}",
                                 file=exc.file if exc.file and not exc.file.startswith("<")
                                 else None, line=exc.line if exc.file and
                                 not exc.file.startswith("<") else None) from None
        return expr

    def holds(self, expr: str | SExpr) -> bool:
        """Whether a PDDL condition holds now: atoms, (and ...), (or ...), (not ...),
        (imply ...), (exists ...), (forall ...) and numeric comparisons.

        Raises:
            KnowledgeError: malformed or unknown names; a numeric function without a value.
        """
        checked = self.condition(expr)
        try:
            return conditions.holds(checked, self, {})
        except conditions.UndefinedValue as exc:
            raise KnowledgeError(f"cannot evaluate {to_text(checked)}: {exc.message}") from None

    def query(self, pattern: str) -> list[Binding]:
        """Answers of an atom pattern, ``"robot_at ?r kitchen"`` or ``"(robot_at ?r ?w)"``, or
        of a conjunction of them, ``"(and (robot_at ?r ?w) (connected ?w ?next))"``.

        Returns:
            one :class:`Binding` (variable -> object) per answer, sorted; a pattern
            without variables gives ``[{}]`` when it holds and ``[]`` otherwise.

        Raises:
            KnowledgeError: unknown predicate or object, or wrong arity.
        """
        text = pattern.strip().lower()
        if text.startswith("(and"):
            try:
                expr = parse_one(text, file="<query>")
            except ConfigError as exc:
                raise KnowledgeError(f"query {pattern!r}: {exc.message}") from None
            atoms = []
            for part in expr[1:]:
                if not isinstance(part, list) or any(isinstance(t, list) for t in part):
                    raise KnowledgeError(f"a conjunctive query holds atom patterns only, got "
                                         f"{to_text(part)} in {pattern!r}")
                atoms.append([str(t) for t in part])
        else:
            if text.startswith("(") and text.endswith(")"):
                text = text[1:-1]
            atoms = [text.split()]
            if not atoms[0] or "(" in text or ")" in text:
                raise KnowledgeError(f"a query is an atom pattern like 'robot_at ?r kitchen' "
                                     f"or (and ...) of them, got {pattern!r}")
        for atom in atoms:
            self._check_pattern(atom, pattern)
        answers = [Binding()]
        for predicate, *terms in atoms:  # join the atoms left to right
            joined = []
            for binding in answers:
                for args in sorted(self._facts[predicate]):
                    extended = Binding(binding)
                    for term, value in zip(terms, args):
                        if term.startswith("?"):
                            if extended.setdefault(term[1:], value) != value:
                                break
                        elif term != value:
                            break
                    else:
                        joined.append(extended)
            answers = joined
        return sorted(answers, key=lambda b: sorted(b.items())) if len(atoms) > 1 else answers

    def _check_pattern(self, atom: list[str], pattern: str) -> None:
        predicate, terms = atom[0], atom[1:]
        signature = self.domain.predicates.get(predicate)
        if signature is None:
            raise KnowledgeError(f"unknown predicate '{predicate}' in query {pattern!r}"
                                 f"{closest(predicate, self.domain.predicates)}")
        if len(terms) != signature.arity:
            raise KnowledgeError(f"predicate '{predicate}' takes {signature.arity} argument(s), "
                                 f"the query {pattern!r} gives {len(terms)}")
        for term in terms:
            if not term.startswith("?") and term not in self._instances:
                raise KnowledgeError(f"unknown object '{term}' in query {pattern!r}"
                                     f"{closest(term, self._instances)}")

    # ---------------------------------------------------------------------- notifications
    def subscribe(self, listener: Listener) -> Callable[[], None]:
        """Call ``listener`` with every :class:`KnowledgeEvent`; returns the unsubscriber."""
        self._listeners.append(listener)

        def unsubscribe() -> None:
            if listener in self._listeners:
                self._listeners.remove(listener)

        return unsubscribe

    def _changed(self, event: KnowledgeEvent) -> None:
        self.version += 1
        for listener in list(self._listeners):
            listener(event)

    # ------------------------------------------------------------------------ whole state
    def clear(self) -> None:
        """Forget every instance (but the domain's constants), fact, function and goal."""
        for name in [n for n in self._instances if n not in self.domain.constants]:
            self.remove_instance(name, cascade=True)
        for predicate, facts in self._facts.items():
            for args in list(facts):
                self._remove_fact(predicate, args)
        for key in list(self._functions):
            del self._functions[key]
            self._changed(KnowledgeEvent("remove", "function", key[0], key[1]))
        if self._goals:
            self._goals, self._goal_exprs = [], []
            self._changed(KnowledgeEvent("update", "goals", "goals"))
        self._timed = []
        self.metric = None

    def load_problem(self, path: str | Path, replace: bool = True) -> None:
        """Read a PDDL problem: its objects, initial facts and functions, goal and metric.

        Args:
            path: the problem file.
            replace: forget the current contents first (the default); otherwise add to them.

        Raises:
            ConfigError: unreadable or malformed file, or a fact, function or goal the domain
                does not allow (naming the file and line).
        """
        from cogarch.tier2_planner.problem_files import read_problem
        from cogarch.user_files import read_text
        read_problem(self, read_text(path, "PDDL problem file"), str(path), replace)

    def load_problem_string(self, text: str, source: str = "<problem>",
                            replace: bool = True) -> None:
        """Like :meth:`load_problem` for a problem held in a string."""
        from cogarch.tier2_planner.problem_files import read_problem
        read_problem(self, text, source, replace)

    def save_problem(self, path: str | Path) -> None:
        """Write the current state and goals as a PDDL problem."""
        Path(path).write_text(self.to_problem_pddl())

    def to_problem_pddl(self) -> str:
        from cogarch.tier2_planner.problem_files import write_problem
        return write_problem(self)


def _symbols(expr: SExpr) -> set[str]:
    """Every symbol of an expression (to find the objects a goal names)."""
    if isinstance(expr, list):
        return set().union(*(_symbols(e) for e in expr)) if expr else set()
    return {str(expr)}
