"""PDDL problem files: read into a knowledge base and written back from one."""

from __future__ import annotations

from typing import TYPE_CHECKING

from cogarch.errors import ConfigError
from cogarch.tier2_planner.pddl_syntax import SExpr, SList, error, parse, to_text, typed_list

if TYPE_CHECKING:
    from cogarch.tier2_planner.knowledge_base import KnowledgeBase

_SECTIONS = (":domain", ":requirements", ":objects", ":init", ":goal", ":metric")


def read_problem(kb: KnowledgeBase, text: str, file: str, replace: bool = True) -> None:
    """Load a problem's objects, initial state, goal and metric into ``kb``.

    Raises:
        ConfigError: malformed problem, a domain name that is none of the domain's, or a
            fact, function or goal the domain does not allow, located at its line.
    """
    top = parse(text, file)
    if len(top) != 1 or not isinstance(top[0], SList) or top[0].head != "define":
        raise ConfigError("expected one (define (problem NAME) ...) in a problem file",
                          file=file, line=getattr(top[1] if len(top) > 1 else None, "line", 1))
    define = top[0]
    if len(define) < 2 or not isinstance(define[1], SList) or define[1].head != "problem" \
            or len(define[1]) != 2:
        hint = " (is this a domain file?)" if len(define) > 1 and isinstance(
            define[1], SList) and define[1].head == "domain" else ""
        raise error(f"expected (problem NAME) right after 'define'{hint}", define)
    sections: dict[str, SList] = {}
    for section in define[2:]:
        if not isinstance(section, SList) or section.head not in _SECTIONS:
            raise error(f"unexpected {to_text(section)[:40]} in a problem; expected one of "
                        f"{' '.join(_SECTIONS)}", section)
        if section.head in sections:
            raise error(f"section {section.head} given twice (first at line "
                        f"{sections[section.head].line})", section)
        sections[section.head] = section
    domain = kb.domain
    if ":domain" in sections:
        named = sections[":domain"]
        if len(named) != 2 or str(named[1]) not in domain.names:
            wanted = " ".join(str(n) for n in named[1:])
            raise error(f"problem is for domain '{wanted}', but the domain loaded is "
                        f"{' + '.join(repr(n) for n in domain.names)}", named)
    if replace:
        kb.clear()
    kb.problem_name = str(define[1][1])
    if ":objects" in sections:
        section = sections[":objects"]
        for name, kind in typed_list(list(section[1:]), section):
            _located(lambda n=name, k=kind: kb.add_instance(n, k), name)
    for item in sections.get(":init", SList())[1:]:
        _init(kb, item)
    if ":goal" in sections:
        goal = sections[":goal"]
        if len(goal) != 2:
            raise error("(:goal ...) holds exactly one condition", goal)
        body = goal[1]
        parts = list(body[1:]) if isinstance(body, SList) and body.head == "and" else [body]
        exprs = []
        for part in parts:
            _located(lambda p=part: kb.condition(p, what="goal"), part)
            exprs.append(to_text(part))
        kb.set_goals(exprs)
    if ":metric" in sections:
        kb.metric = to_text(sections[":metric"][1:])[1:-1]


def _init(kb: KnowledgeBase, item: SExpr) -> None:
    if not isinstance(item, SList) or not item.head:
        raise error(f"expected a fact such as (robot_at tiago kitchen) in :init, got "
                    f"{to_text(item)}", item)
    if item.head == "=":
        if len(item) != 3 or not isinstance(item[1], (SList, str)):
            raise error(f"expected (= (function args) NUMBER), got {to_text(item)}", item)
        target = item[1]
        key = [str(t) for t in target] if isinstance(target, SList) else [str(target)]
        try:
            value = float(item[2]) if not isinstance(item[2], SList) else None
        except ValueError:
            value = None
        if value is None:
            raise error(f"initial value of {to_text(target)} must be a number, got "
                        f"{to_text(item[2])}", item)
        _located(lambda: kb.set_function(key, value), item)
        return
    if item.head == "at" and len(item) == 3 and isinstance(item[2], SList) and \
            _is_number(item[1]):
        if not kb.domain.temporal:
            raise error(f"timed initial literal {to_text(item)}: the domain has no durative "
                        f"actions, so nothing can wait for it", item)
        _located(lambda: kb.add_timed_literal(float(item[1]), to_text(item[2])), item)
        return
    if item.head == "not":
        return  # closed world: a negative initial fact is the default
    _located(lambda: kb.add_fact([str(t) for t in item]), item)


def _is_number(token: SExpr) -> bool:
    try:
        float(token)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return False
    return True


def _located(action, where: SExpr):  # type: ignore[no-untyped-def]
    """Run a knowledge-base change; errors get the file and line of ``where``."""
    try:
        return action()
    except ConfigError as exc:
        if exc.file and not exc.file.startswith("<"):
            raise
        raise ConfigError(exc.message, file=getattr(where, "file", None),
                          line=getattr(where, "line", None)) from None


def write_problem(kb: KnowledgeBase) -> str:
    """The knowledge base as a PDDL problem (objects, init, goal, metric)."""
    out = [f"(define (problem {kb.problem_name})", f"  (:domain {kb.domain.name})"]
    objects = [(n, t) for n, t in kb.instances().items() if n not in kb.domain.constants]
    if objects:
        by_type: dict[str, list[str]] = {}
        for name, kind in objects:
            by_type.setdefault(kind, []).append(name)
        out.append("  (:objects")
        out.extend(f"    {' '.join(names)} - {kind}" for kind, names in by_type.items())
        out.append("  )")
    out.append("  (:init")
    out.extend(f"    ({' '.join(f)})" for f in kb.facts())
    for (name, args), value in sorted(kb.function_values().items()):
        out.append(f"    (= ({' '.join([name, *args])}) {to_text(value)})")
    for time, literal in kb.timed_literals:
        out.append(f"    (at {to_text(time)} {to_text(literal)})")
    out.append("  )")
    out.append("  (:goal (and")
    out.extend(f"    {g}" for g in kb.goals)
    out.append("  ))")
    if kb.metric:
        out.append(f"  (:metric {kb.metric})")
    out.append(")")
    return "\n".join(out) + "\n"
