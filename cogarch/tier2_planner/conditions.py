"""PDDL conditions and effects: checked against a domain, evaluated and applied to a state."""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from itertools import product
from typing import Protocol

from cogarch.errors import ConfigError, closest
from cogarch.tier2_planner.domain import Domain
from cogarch.tier2_planner.pddl_syntax import SExpr, SList, error, to_text, typed_list

COMPARISONS = {"<", ">", "<=", ">=", "="}
ARITHMETIC = {"+", "-", "*", "/"}
NUMERIC_EFFECTS = {"assign", "increase", "decrease", "scale-up", "scale-down"}
TIMINGS = {("at", "start"): "at start", ("at", "end"): "at end", ("over", "all"): "over all"}


class State(Protocol):
    """What evaluation needs from a knowledge base."""

    def has_fact(self, predicate: str, arguments: tuple[str, ...]) -> bool: ...
    def function_value(self, name: str, arguments: tuple[str, ...]) -> float | None: ...
    def objects_of(self, type_name: str) -> list[str]: ...


@dataclass(frozen=True)
class Change:
    """One effect on the state: add or delete a fact, or set a function."""

    kind: str  # "add", "delete" or "set"
    name: str
    arguments: tuple[str, ...]
    value: float | None = None


# ====================================================================================== check
class ConditionChecker:
    """Validates conditions and effects against a domain: names, arities and argument types.

    Args:
        domain: the domain the expressions belong to.
        objects: object -> type for the objects a ground expression may name (the domain's
            constants plus the problem's instances); None accepts any non-variable term.
    """

    def __init__(self, domain: Domain, objects: Mapping[str, str] | None = None) -> None:
        self.domain = domain
        self.objects = objects

    def condition(self, expr: SExpr, variables: Mapping[str, str], timed: bool = False) -> None:
        """Check a goal or precondition (``timed``: durative-action condition with timings).

        Raises:
            ConfigError: located at the offending expression.
        """
        if not isinstance(expr, SList):
            raise error(f"expected a condition in parentheses, got '{expr}'", expr)
        if not expr:
            return  # "()" is the empty condition, as some writers emit it
        head = expr.head
        if timed and _timing(expr) is not None:
            self._arity(expr, 3)
            self.condition(expr[2], variables, timed=False)
            return
        if timed and head not in ("and",):
            raise error(f"a durative-action condition must be (at start ...), (over all ...) or "
                        f"(at end ...), got {to_text(expr)}", expr)
        if head == "and" or head == "or":
            for part in expr[1:]:
                self.condition(part, variables, timed)
        elif head == "not":
            self._arity(expr, 2)
            self.condition(expr[1], variables)
        elif head == "imply":
            self._arity(expr, 3)
            self.condition(expr[1], variables)
            self.condition(expr[2], variables)
        elif head in ("exists", "forall"):
            self._arity(expr, 3)
            self.condition(expr[2], {**variables, **self._quantified(expr)})
        elif head in COMPARISONS:
            self._arity(expr, 3)
            if head == "=" and all(self._is_term(e, variables) for e in expr[1:]):
                for term in expr[1:]:
                    self._term(term, variables, "object")
                return
            for side in expr[1:]:
                self.numeric(side, variables)
        else:
            self.atom(expr, variables)

    def effect(self, expr: SExpr, variables: Mapping[str, str], timed: bool = False) -> None:
        """Check an action effect.

        Raises:
            ConfigError: located at the offending expression.
        """
        if not isinstance(expr, SList):
            raise error(f"expected an effect in parentheses, got '{expr}'", expr)
        if not expr:
            return
        head = expr.head
        if timed:
            timing = _timing(expr)
            if timing == "over all":
                raise error("an effect happens at start or at end, not over all", expr)
            if timing is not None:
                self._arity(expr, 3)
                self.effect(expr[2], variables)
                return
            if head != "and":
                raise error(f"a durative-action effect must be (at start ...) or (at end ...), "
                            f"got {to_text(expr)}", expr)
        if head == "and":
            for part in expr[1:]:
                self.effect(part, variables, timed)
        elif head == "not":
            self._arity(expr, 2)
            self.atom(expr[1], variables)
        elif head == "forall":
            self._arity(expr, 3)
            self.effect(expr[2], {**variables, **self._quantified(expr)})
        elif head == "when":
            self._arity(expr, 3)
            self.condition(expr[1], variables)
            self.effect(expr[2], variables)
        elif head in NUMERIC_EFFECTS:
            self._arity(expr, 3)
            self._function_term(expr[1], variables)
            self.numeric(expr[2], variables)
        else:
            self.atom(expr, variables)

    def numeric(self, expr: SExpr, variables: Mapping[str, str]) -> None:
        """Check a numeric expression: a number, ?duration, a function or arithmetic."""
        if not isinstance(expr, SList):
            if expr == "?duration" or _is_number(expr):
                return
            if expr in self.domain.functions and self.domain.functions[expr].arity == 0:
                return  # a 0-ary function written without parentheses
            raise error(f"expected a number or a numeric expression, got '{expr}'", expr)
        if expr.head in ARITHMETIC and len(expr) >= 2 and expr.head not in self.domain.functions:
            if expr.head != "-" and len(expr) < 3:
                raise error(f"'{expr.head}' needs two operands: {to_text(expr)}", expr)
            for part in expr[1:]:
                self.numeric(part, variables)
            return
        self._function_term(expr, variables)

    def atom(self, expr: SExpr, variables: Mapping[str, str]) -> None:
        """Check ``(predicate term...)``: known predicate, arity, argument types."""
        if not isinstance(expr, SList) or not expr.head:
            raise error(f"expected (predicate arguments...), got {to_text(expr)}", expr)
        name = expr.head
        signature = self.domain.predicates.get(name)
        if signature is None:
            if name in self.domain.functions:
                raise error(f"'{name}' is a function, not a predicate; compare it, e.g. "
                            f"(> {to_text(expr)} 0)", expr)
            raise error(f"unknown predicate '{name}'{closest(name, self.domain.predicates)}",
                        expr)
        self._arguments(expr, signature.types, variables, "predicate")

    def _function_term(self, expr: SExpr, variables: Mapping[str, str]) -> None:
        if not isinstance(expr, SList) or not expr.head:
            if isinstance(expr, str) and expr in self.domain.functions:
                return
            raise error(f"expected (function arguments...), got {to_text(expr)}", expr)
        signature = self.domain.functions.get(expr.head)
        if signature is None:
            if expr.head in self.domain.predicates:
                raise error(f"'{expr.head}' is a predicate, not a numeric function", expr)
            raise error(f"unknown function '{expr.head}'"
                        f"{closest(expr.head, self.domain.functions)}", expr)
        self._arguments(expr, signature.types, variables, "function")

    def _arguments(self, expr: SList, types: tuple[str, ...], variables: Mapping[str, str],
                   what: str) -> None:
        arguments = expr[1:]
        if len(arguments) != len(types):
            raise error(f"{what} '{expr.head}' takes {len(types)} argument(s) "
                        f"({' '.join(types) or 'none'}), got {len(arguments)} in {to_text(expr)}",
                        expr)
        for term, expected in zip(arguments, types):
            actual = self._term(term, variables, expected)
            if actual is not None and not self.domain.is_subtype(actual, expected) \
                    and not self.domain.is_subtype(expected, actual):
                raise error(f"type mismatch in {to_text(expr)}: '{term}' is a {actual}, "
                            f"{what} '{expr.head}' expects a {expected} there", term)

    def _term(self, term: SExpr, variables: Mapping[str, str], expected: str) -> str | None:
        if isinstance(term, SList):
            raise error(f"expected an object or ?variable, got {to_text(term)}", term)
        if term.startswith("?"):
            if term not in variables:
                known = list(variables)
                raise error(f"undeclared variable '{term}'{closest(term, known)}; declared: "
                            f"{' '.join(known) or 'none'}", term)
            return variables[term]
        if term in self.domain.constants:
            return self.domain.constants[term]
        if self.objects is None:
            raise error(f"unknown constant '{term}'{closest(term, self.domain.constants)}; "
                        "declare it in (:constants ...) or use a ?parameter", term)
        if term not in self.objects:
            raise error(f"unknown object '{term}'{closest(term, self.objects)}", term)
        return self.objects[term]

    def _is_term(self, term: SExpr, variables: Mapping[str, str]) -> bool:
        if isinstance(term, SList) or _is_number(term):
            return False
        if term in self.domain.functions:
            return False
        return term.startswith("?") and term != "?duration" or term in self.domain.constants \
            or (self.objects is not None and term in self.objects)

    def _quantified(self, expr: SList) -> dict[str, str]:
        if not isinstance(expr[1], SList):
            raise error(f"'{expr.head}' needs a parameter list, got '{expr[1]}'", expr)
        found = {}
        for name, kind in typed_list(list(expr[1]), expr[1]):
            if kind.startswith("(either"):
                raise error(f"'{expr.head}' over an {kind} type is not supported: quantify "
                            f"over each member type", kind)
            if kind not in self.domain.types:
                _raise_type(self.domain, kind)
            found[str(name)] = str(kind)
        return found

    @staticmethod
    def _arity(expr: SList, size: int) -> None:
        if len(expr) != size:
            what = " ".join(expr[:2]) if _timing(expr) else expr.head
            raise error(f"'{what}' expects {size - 1} operand(s), got {len(expr) - 1} in "
                        f"{to_text(expr)}", expr)


def _raise_type(domain: Domain, kind: SExpr) -> None:
    raise error(f"unknown type '{kind}'{closest(str(kind), domain.types)}", kind)


def _timing(expr: SList) -> str | None:
    if len(expr) >= 2 and isinstance(expr[0], str) and isinstance(expr[1], str):
        return TIMINGS.get((expr[0], expr[1]))
    return None


def _is_number(token: object) -> bool:
    if not isinstance(token, str):
        return False
    try:
        float(token)
    except ValueError:
        return False
    return True


def split_timed(expr: SExpr | None, kinds: Iterable[str]) -> dict[str, list[SExpr]]:
    """Split a checked durative condition/effect into timing -> expressions."""
    found: dict[str, list[SExpr]] = {k: [] for k in kinds}
    if expr is None or not isinstance(expr, SList) or not expr:
        return found
    timing = _timing(expr)
    if timing is not None:
        found[timing].append(expr[2])
        return found
    for part in expr[1:]:  # an (and ...) of timed parts
        for k, items in split_timed(part, kinds).items():
            found[k].extend(items)
    return found


# =================================================================================== evaluate
Binding = Mapping[str, str]


def _resolve(term: str, binding: Binding) -> str:
    return binding.get(term, term) if term.startswith("?") else term


def ground_arguments(expr: SList, binding: Binding) -> tuple[str, ...]:
    return tuple(_resolve(t, binding) for t in expr[1:])


def ground_text(expr: SExpr, binding: Binding) -> str:
    """The expression as PDDL with its variables replaced by their objects."""
    if isinstance(expr, SList):
        return "(" + " ".join(ground_text(e, binding) for e in expr) + ")"
    return _resolve(expr, binding) if expr.startswith("?") else str(expr)


class UndefinedValue(ConfigError):
    """A numeric function read before any value was given to it."""


def holds(expr: SExpr, state: State, binding: Binding) -> bool:
    """Whether a (checked) condition holds in ``state``."""
    if not isinstance(expr, SList) or not expr:
        return True
    head = expr[0]
    if head == "and":
        return all(holds(e, state, binding) for e in expr[1:])
    if head == "or":
        return any(holds(e, state, binding) for e in expr[1:])
    if head == "not":
        return not holds(expr[1], state, binding)
    if head == "imply":
        return not holds(expr[1], state, binding) or holds(expr[2], state, binding)
    if head in ("exists", "forall"):
        bindings = _quantifier_bindings(expr[1], state, binding)
        test = any if head == "exists" else all
        return test(holds(expr[2], state, b) for b in bindings)
    timing = _timing(expr)
    if timing is not None:
        return holds(expr[2], state, binding)
    if head in COMPARISONS and len(expr) == 3:
        if head == "=" and _object_terms(expr, state):
            return _resolve(expr[1], binding) == _resolve(expr[2], binding)
        left = number(expr[1], state, binding)
        right = number(expr[2], state, binding)
        return _compare(head, left, right)
    return state.has_fact(head, ground_arguments(expr, binding))


def _object_terms(expr: SList, state: State) -> bool:
    return all(isinstance(e, str) and not _is_number(e) and
               (e.startswith("?") and e != "?duration" or state.function_value(e, ()) is None)
               and not isinstance(e, SList) for e in expr[1:])


def _compare(op: str, left: float, right: float) -> bool:
    if op == "<":
        return left < right
    if op == ">":
        return left > right
    if op == "<=":
        return left <= right
    if op == ">=":
        return left >= right
    return abs(left - right) <= 1e-9


def number(expr: SExpr, state: State, binding: Binding, duration: float | None = None) -> float:
    """Value of a numeric expression.

    Raises:
        UndefinedValue: a function without a value.
    """
    if not isinstance(expr, SList):
        if expr == "?duration":
            if duration is None:
                raise UndefinedValue("?duration is only defined inside a durative action")
            return duration
        try:
            return float(expr)
        except ValueError:
            value = state.function_value(str(expr), ())
            if value is None:
                raise UndefinedValue(f"function ({expr}) has no value") from None
            return value
    head = expr[0]
    if head in ARITHMETIC and (len(expr) != 1) and state.function_value(head, ()) is None:
        values = [number(e, state, binding, duration) for e in expr[1:]]
        if head == "-" and len(values) == 1:
            return -values[0]
        result = values[0]
        for v in values[1:]:
            if head == "+":
                result += v
            elif head == "-":
                result -= v
            elif head == "*":
                result *= v
            else:
                if v == 0:
                    raise UndefinedValue(f"division by zero in {to_text(expr)}")
                result /= v
        return result
    arguments = ground_arguments(expr, binding)
    value = state.function_value(head, arguments)
    if value is None:
        raise UndefinedValue(f"function ({' '.join([head, *arguments])}) has no value")
    return value


def _quantifier_bindings(params: SList, state: State, binding: Binding) -> Iterable[dict[str, str]]:
    names, domains = [], []
    for name, kind in typed_list(list(params), params):
        names.append(str(name))
        domains.append(state.objects_of(str(kind)))
    for combo in product(*domains):
        yield {**binding, **dict(zip(names, combo))}


def unsatisfied(expressions: Iterable[SExpr], state: State, binding: Binding) -> list[str]:
    """The ground text of each top-level conjunct that does not hold (why a check failed)."""
    missing: list[str] = []
    for expr in expressions:
        if isinstance(expr, SList) and expr and expr[0] == "and":
            missing.extend(unsatisfied(expr[1:], state, binding))
        else:
            try:
                ok = holds(expr, state, binding)
            except UndefinedValue as exc:
                missing.append(f"{ground_text(expr, binding)} [{exc.message}]")
                continue
            if not ok:
                missing.append(ground_text(expr, binding))
    return missing


def effect_changes(expressions: Iterable[SExpr], state: State, binding: Binding,
                   duration: float | None = None) -> list[Change]:
    """The changes a (checked) effect makes, all evaluated in the state before any applies."""
    changes: list[Change] = []
    for expr in expressions:
        _collect(expr, state, binding, duration, changes)
    return changes


def _collect(expr: SExpr, state: State, binding: Binding, duration: float | None,
             out: list[Change]) -> None:
    if not isinstance(expr, SList) or not expr:
        return
    head = expr[0]
    if head == "and":
        for part in expr[1:]:
            _collect(part, state, binding, duration, out)
    elif _timing(expr) is not None:
        _collect(expr[2], state, binding, duration, out)
    elif head == "not":
        atom = expr[1]
        out.append(Change("delete", atom[0], ground_arguments(atom, binding)))
    elif head == "forall":
        for b in _quantifier_bindings(expr[1], state, binding):
            _collect(expr[2], state, b, duration, out)
    elif head == "when":
        if holds(expr[1], state, binding):
            _collect(expr[2], state, binding, duration, out)
    elif head in NUMERIC_EFFECTS:
        target = expr[1]
        name = target[0] if isinstance(target, SList) else str(target)
        arguments = ground_arguments(target, binding) if isinstance(target, SList) else ()
        operand = number(expr[2], state, binding, duration)
        if head == "assign":
            value = operand
        else:
            current = state.function_value(name, arguments)
            if current is None:
                raise UndefinedValue(f"function ({' '.join([name, *arguments])}) has no value "
                                     f"to {head}")
            value = {"increase": current + operand, "decrease": current - operand,
                     "scale-up": current * operand, "scale-down": current / operand
                     if operand else float("nan")}[head]
        out.append(Change("set", name, arguments, value))
    else:
        out.append(Change("add", head, ground_arguments(expr, binding)))


def order_changes(changes: list[Change]) -> list[Change]:
    """Deletes before adds, so ``(and (not (p)) (p))`` leaves ``p`` true as PDDL says."""
    return [c for c in changes if c.kind == "delete"] + [c for c in changes if c.kind != "delete"]

