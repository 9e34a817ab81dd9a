"""Translation to unified-planning: the domain parsed once, each problem built from the KB."""

from __future__ import annotations

import threading
import warnings
from fractions import Fraction
from typing import TYPE_CHECKING, Any

from cogarch.errors import ConfigError
from cogarch.tier2_planner.conditions import ARITHMETIC, COMPARISONS
from cogarch.tier2_planner.domain import Domain
from cogarch.tier2_planner.pddl_syntax import SExpr, SList, typed_list

if TYPE_CHECKING:
    import unified_planning.model as up_model

    from cogarch.tier2_planner.knowledge_base import KnowledgeBase

_BASE_CACHE: dict[tuple[str, str | None], Any] = {}
_CACHE_LOCK = threading.Lock()
_CACHE_SIZE = 16


def quiet_environment() -> Any:
    """The unified-planning environment with the engine credits banner silenced and kairos
    registered (it is not among UP's default engines yet)."""
    from unified_planning.environment import get_environment

    env = get_environment()
    env.credits_stream = None
    env.error_used_name = False
    _skip_silenced_credits(env.factory)
    if "kairos" not in env.factory.engines:
        try:
            import up_kairos
        except ImportError:  # an installation without kairos still runs other engines
            return env
        up_kairos.register(env)
    return env


def _skip_silenced_credits(factory: Any) -> None:
    """Make the factory's credits banner cost nothing while it is silenced.

    unified-planning 1.3 calls ``inspect.stack()`` on every engine it creates (the source
    lines of every frame are read, ~30 ms a solve in the elevator run) before it looks at
    ``credits_stream``; with the stream off that is all the call does. The banner is
    printed as before if someone turns the stream back on.
    """
    original = getattr(type(factory), "_print_credits", None)
    if original is None or getattr(factory, "_cogarch_quiet_credits", False):
        return  # another unified-planning: leave it as it is (only slower)

    def print_credits(all_credits: Any) -> None:
        if factory.environment.credits_stream is not None:
            original(factory, all_credits)

    factory._print_credits = print_credits
    factory._cogarch_quiet_credits = True


def base_problem(domain: Domain, metric: str | None = None) -> up_model.Problem:
    """The domain as a UP problem without objects, state or goals (parsed once, cached).

    Raises:
        ConfigError: unified-planning cannot read the merged domain.
    """
    text = domain.to_pddl(for_engines=True)
    key = (text, metric)
    with _CACHE_LOCK:
        cached = _BASE_CACHE.get(key)
    if cached is not None:
        return cached
    from unified_planning.io import PDDLReader

    quiet_environment()
    # UP turns total-cost into action costs only when the problem starts it at 0.
    init = "(= (total-cost) 0)" if "total-cost" in domain.functions and metric and \
        "total-cost" in metric else ""
    skeleton = (f"(define (problem cogarch_problem) (:domain {domain.name}) (:init {init}) "
                f"(:goal (and)){f' (:metric {metric})' if metric else ''})")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            problem = PDDLReader().parse_problem_string(text, skeleton)
    except Exception as exc:  # noqa: BLE001 - pyparsing and UP raise many kinds
        raise ConfigError(f"unified-planning cannot read the domain: {exc}",
                          file=" + ".join(domain.files) or None) from None
    with _CACHE_LOCK:
        if len(_BASE_CACHE) >= _CACHE_SIZE:
            _BASE_CACHE.pop(next(iter(_BASE_CACHE)))
        _BASE_CACHE[key] = problem
    return problem


def build_problem(domain: Domain, kb: KnowledgeBase, elapsed: float = 0.0) -> up_model.Problem:
    """A UP problem with the KB's objects, facts, function values, goals and timed literals
    (those after ``elapsed`` seconds, shifted to start from now).

    Raises:
        ConfigError: no goals, or a numeric function the domain uses has no value.
    """
    base = base_problem(domain, kb.metric)
    problem = base.clone()
    env = problem.environment
    em = env.expression_manager
    from unified_planning.model import Object

    objects: dict[str, Any] = {o.name: o for o in problem.all_objects}
    types = {t.name: t for t in problem.user_types}
    for name, kind in kb.instances().items():
        if name in objects:
            continue
        up_type = types.get(kind)
        if up_type is None:  # an untyped domain: UP made a single "object" type, or none
            up_type = types.get("object") or env.type_manager.UserType("object")
        obj = Object(name, up_type, env)
        with warnings.catch_warnings():
            # An object named as a type is legal PDDL; UP warns when error_used_name is off.
            warnings.simplefilter("ignore", UserWarning)
            problem.add_object(obj)
        objects[name] = obj
    fluents = {f.name: f for f in problem.fluents}
    true = em.TRUE()
    for predicate, *args in kb.facts():
        problem.set_initial_value(em.FluentExp(fluents[predicate], [objects[a] for a in args]),
                                  true)
    for (name, args), value in kb.function_values().items():
        fluent = fluents.get(name)
        if fluent is None:
            continue  # total-cost turned into action costs by the metric
        # Integers stay integers: engines such as fast-downward take only integer costs.
        problem.set_initial_value(em.FluentExp(fluent, [objects[a] for a in args]),
                                  em.Int(int(value)) if value.is_integer()
                                  else em.Real(Fraction(repr(value))))
    for name, fluent in fluents.items():
        if name == "total-cost" and fluent.arity == 0 and \
                kb.function_value(name, ()) is None:
            problem.set_initial_value(em.FluentExp(fluent), em.Real(Fraction(0)))
    goals = kb.goal_expressions
    if not goals:
        raise ConfigError("no goals to plan for: set goals first (set_goals or a problem's "
                          ":goal)")
    _check_durations(domain, kb)
    translator = _Expressions(problem, objects, fluents)
    if kb.timed_literals:
        from unified_planning.model import GlobalStartTiming

        for time, literal in kb.timed_literals:
            if time <= elapsed:
                continue  # already happened: it is in the facts now
            positive = literal[0] != "not"
            atom = literal if positive else literal[1]
            problem.add_timed_effect(
                GlobalStartTiming(Fraction(repr(time - elapsed))),
                translator.condition(atom, {}), em.TRUE() if positive else em.FALSE())
    for goal in goals:
        problem.add_goal(translator.condition(goal, {}))
    problem.__class__ = _planned_problem_class(type(problem))
    # Engine action copies (of actions with (either ...) parameters) -> the user's actions,
    # read when the plan is converted back (in the engine's process too: it is forked).
    problem.__dict__["_cogarch_actions"] = domain.engine_actions()
    # The state planned from, for checking long sequential plans (see planner._validate).
    problem.__dict__["_cogarch_state"] = (domain, StateSnapshot(kb))
    return problem


class StateSnapshot:
    """A copy of a knowledge base's facts, function values and goals that effects can be
    applied to (the conditions.State protocol), independent of later KB changes."""

    def __init__(self, kb: KnowledgeBase) -> None:
        # Unsorted copies (the executive takes one per knowledge change, every tick at worst).
        self.facts: dict[str, set[tuple[str, ...]]] = {
            p: set(kb.fact_arguments(p)) for p in kb.domain.predicates}
        self.functions = kb.function_values()
        self.goals = kb.goal_expressions
        self._kb = kb  # objects only: they do not change while a plan is replayed

    def has_fact(self, predicate: str, arguments: tuple[str, ...]) -> bool:
        return arguments in self.facts.get(predicate, ())

    def function_value(self, name: str, arguments: tuple[str, ...]) -> float | None:
        return self.functions.get((name, arguments))

    def objects_of(self, type_name: str) -> list[str]:
        return self._kb.objects_of(type_name)


def _check_durations(domain: Domain, kb: KnowledgeBase) -> None:
    """Refuse a duration that is one function with a negative value in the knowledge base
    (engines fail on it with an internal error); a negative number is refused at load.

    Raises:
        ConfigError: naming the action and the value.
    """
    for action in domain.actions.values():
        for op, bound in action.duration_constraints:
            if op == "<=" or not isinstance(bound, SList) or bound.head not in domain.functions:
                continue
            for (name, args), value in kb.function_values().items():
                if name == bound.head and value < 0:
                    raise ConfigError(
                        f"durative action '{action.name}' ({action.source}): its duration "
                        f"{_text(bound)} is "
                        f"negative for ({' '.join([name, *args])}) = {value:g}; a duration is "
                        f">= 0 seconds")


def _text(expr: SExpr) -> str:
    from cogarch.tier2_planner.pddl_syntax import to_text

    return to_text(expr)


_PLANNED_CLASSES: dict[type, type] = {}


def _planned_problem_class(base: type) -> type:
    """``base`` with ``kind`` computed once and ``initial_values`` without the defaults.

    UP recomputes ``Problem.kind`` (a walk over every action, goal and initial value) each
    time it is read, and one solve plus validation reads it over a dozen times: most of a
    warm planning call. A problem built here is not changed after it is built, so its kind
    can be cached; the subclass keeps every other behaviour.
    """
    cached = _PLANNED_CLASSES.get(base)
    if cached is None:
        def kind(self):  # type: ignore[no-untyped-def]
            found = self.__dict__.get("_cogarch_kind")
            if found is None:
                found = base.kind.fget(self)
                self.__dict__["_cogarch_kind"] = found
            return found

        def initial_values(self):  # type: ignore[no-untyped-def]
            # UP's version enumerates every grounding of every fluent to fill in defaults
            # (26 000 for the 158-object driverlog instance: most of the PDDL writing time of
            # both kairos and fast-downward) and stores them all among the explicit values,
            # which then slows validation too. The PDDL writers only write true and numeric
            # values, and a problem built here sets every one of those explicitly; fluents
            # whose default is not false still get UP's full treatment.
            found = dict(self.explicit_initial_values)
            for fluent, default in self.fluents_defaults.items():
                if default.is_false():
                    continue
                from unified_planning.model.fluent import get_all_fluent_exp

                for exp in get_all_fluent_exp(self, fluent):
                    found.setdefault(exp, default)
            return found

        cached = type(f"Planned{base.__name__}", (base,),
                      {"kind": property(kind), "initial_values": property(initial_values)})
        _PLANNED_CLASSES[base] = cached
    return cached


class _Expressions:
    """A checked PDDL condition as UP expressions."""

    def __init__(self, problem: up_model.Problem, objects: dict[str, Any],
                 fluents: dict[str, Any]) -> None:
        self.problem = problem
        self.em = problem.environment.expression_manager
        self.objects = objects
        self.fluents = fluents
        self.types = {t.name: t for t in problem.user_types}

    def condition(self, expr: SExpr, variables: dict[str, Any]) -> Any:
        em = self.em
        if not isinstance(expr, SList) or not expr:
            return em.TRUE()
        head = expr[0]
        if head == "and":
            return em.And(*[self.condition(e, variables) for e in expr[1:]])
        if head == "or":
            return em.Or(*[self.condition(e, variables) for e in expr[1:]])
        if head == "not":
            return em.Not(self.condition(expr[1], variables))
        if head == "imply":
            return em.Implies(self.condition(expr[1], variables),
                              self.condition(expr[2], variables))
        if head in ("exists", "forall"):
            from unified_planning.model import Variable

            declared = {str(n): Variable(str(n)[1:], self.types[str(t)], self.problem.environment)
                        for n, t in typed_list(list(expr[1]), expr[1])}
            body = self.condition(expr[2], {**variables, **declared})
            make = em.Exists if head == "exists" else em.Forall
            return make(body, *declared.values())
        if head in COMPARISONS and len(expr) == 3:
            left, right = self.term_or_number(expr[1], variables), \
                self.term_or_number(expr[2], variables)
            return {"<": em.LT, ">": em.GT, "<=": em.LE, ">=": em.GE, "=": em.Equals}[head](
                left, right)
        return em.FluentExp(self.fluents[head], [self.term(a, variables) for a in expr[1:]])

    def term(self, token: SExpr, variables: dict[str, Any]) -> Any:
        if token in variables:
            return self.em.VariableExp(variables[token])
        return self.em.ObjectExp(self.objects[str(token)])

    def term_or_number(self, expr: SExpr, variables: dict[str, Any]) -> Any:
        em = self.em
        if isinstance(expr, SList):
            if expr[0] in ARITHMETIC and expr[0] not in self.fluents:
                parts = [self.term_or_number(e, variables) for e in expr[1:]]
                if expr[0] == "-" and len(parts) == 1:
                    return em.Minus(em.Real(Fraction(0)), parts[0])
                return {"+": em.Plus, "-": em.Minus, "*": em.Times, "/": em.Div}[expr[0]](*parts)
            return em.FluentExp(self.fluents[expr[0]], [self.term(a, variables) for a in expr[1:]])
        if token_is_number(expr):
            return em.Real(Fraction(str(expr)))
        if expr in self.fluents:
            return em.FluentExp(self.fluents[str(expr)])
        return self.term(expr, variables)


def token_is_number(token: object) -> bool:
    try:
        float(str(token))
    except ValueError:
        return False
    return True

