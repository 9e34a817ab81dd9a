"""Domain fragments: each module's PDDL portion, merged into one domain with located conflicts."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from cogarch.errors import ConfigError, closest
from cogarch.tier2_planner.conditions import ConditionChecker, split_timed
from cogarch.tier2_planner.domain import (AT_END, AT_START, OVER_ALL, Action, Domain,
                                          Signature, Source)
from cogarch.tier2_planner.pddl_syntax import Atom, SExpr, SList, error, parse, to_text, \
    typed_list

#: Where the domains shipped with cogarch live (``domains/`` at the repository root links here).
DOMAINS_DIR = Path(__file__).resolve().parent.parent / "domains"

_SECTIONS = (":requirements", ":types", ":constants", ":predicates", ":functions", ":action",
             ":durative-action")
#: Domain sections PDDL allows but no engine cogarch can drive plans: refused by name.
_UNPLANNABLE = {":derived": "derived predicates", ":constraints": "state-trajectory constraints"}
_REWRITE = {":derived": "write the derived condition out in each precondition that uses it, "
                        "or keep the predicate as a fact the actions maintain",
            ":constraints": "express them as goals or preconditions"}
_ACTION_KEYS = {":action": (":parameters", ":precondition", ":effect"),
                ":durative-action": (":parameters", ":duration", ":condition", ":effect")}


def builtin_domain_path(name: str) -> Path:
    """The path of ``cogarch/domains/<name>.pddl``.

    Raises:
        ConfigError: no such shipped domain (naming the closest and listing the others).
    """
    path = DOMAINS_DIR / f"{name.removesuffix('.pddl')}.pddl"
    if not path.is_file():
        known = sorted(p.stem for p in DOMAINS_DIR.glob("*.pddl"))
        raise ConfigError(f"no built-in domain '{name}'{closest(name, known)}; "
                          f"shipped: {', '.join(known) or 'none'}", file=str(DOMAINS_DIR))
    return path


def load_domain(sources: Iterable[str | Path | tuple[str, str]]) -> Domain:
    """Read and merge domain fragments (or one complete domain).

    Args:
        sources: file paths, or ``(source_name, pddl_text)`` pairs for fragments held in
            memory (the name is used in error messages).

    Raises:
        ConfigError: unreadable file, malformed PDDL, or a conflict between fragments
            (naming both files and lines), or an action using an undeclared name.
    """
    domain = Domain()
    loaded = 0
    for source in sources:
        if isinstance(source, tuple):
            name, text = source
        else:
            name, text = str(source), _read(Path(source))
        merge_fragment(domain, text, name)
        loaded += 1
    if not loaded:
        raise ConfigError("no domain file given: expected at least one PDDL domain fragment")
    _check_actions(domain)
    return domain


def load_domain_string(text: str, source: str = "<string>") -> Domain:
    """One domain (or fragment) held in a string."""
    return load_domain([(source, text)])


def _read(path: Path) -> str:
    from cogarch.user_files import read_text

    return read_text(path, "PDDL file")


# ====================================================================================== parse
def merge_fragment(domain: Domain, text: str, file: str) -> None:
    """Parse one fragment and add its declarations to ``domain``.

    Raises:
        ConfigError: malformed fragment or a conflict with what is already merged.
    """
    name, body = _domain_body(text, file)
    if name not in domain.names:
        domain.names.append(name)
    domain.files.append(file)
    for section in body:
        if not isinstance(section, SList) or not section.head.startswith(":"):
            raise error(f"expected a section such as (:predicates ...), got {to_text(section)}",
                        section)
        key = section.head
        if key == ":requirements":
            for req in section[1:]:
                if req not in domain.requirements:
                    domain.requirements.append(str(req))
        elif key == ":types":
            _merge_types(domain, section)
        elif key == ":constants":
            for name, kind in typed_list(list(section[1:]), section):
                if kind.startswith("(either"):
                    raise error(f"constant '{name}': an object has one type, not {kind}", kind)
                _merge_constant(domain, name, kind)
        elif key == ":predicates":
            for item in section[1:]:
                _merge_signature(domain, _signature(item), "predicate")
        elif key == ":functions":
            for item in _function_items(section):
                _merge_signature(domain, _signature(item), "function")
        elif key in _ACTION_KEYS:
            _merge_action(domain, _action(section))
        elif key in _UNPLANNABLE:
            raise error(f"{_UNPLANNABLE[key]} ({key}) are not supported: no installed engine "
                        f"plans them (unified-planning has no model of them); "
                        f"{_REWRITE[key]}", section)
        else:
            raise error(f"unsupported domain section '{key}'{closest(key, _SECTIONS)}; "
                        f"supported: {' '.join(_SECTIONS)}", section)


def _domain_body(text: str, file: str) -> tuple[str, list[SExpr]]:
    top = parse(text, file)
    if len(top) != 1 or not isinstance(top[0], SList) or top[0].head != "define":
        where = top[1] if len(top) > 1 else (top[0] if top else None)
        raise ConfigError("expected one (define (domain NAME) ...) in a domain file",
                          file=file, line=getattr(where, "line", 1))
    define = top[0]
    if len(define) < 2 or not isinstance(define[1], SList) or define[1].head != "domain" \
            or len(define[1]) != 2:
        raise error("expected (domain NAME) right after 'define'"
                    + (" (is this a problem file?)" if len(define) > 1 and isinstance(
                        define[1], SList) and define[1].head == "problem" else ""), define)
    return str(define[1][1]), list(define[2:])


def _merge_types(domain: Domain, section: SList) -> None:
    # Parents are checked once every fragment is in (a fragment may extend another's type),
    # but a type given two different parents is a conflict right away.
    for name, parent in typed_list(list(section[1:]), section):
        if parent.startswith("(either"):
            raise error(f"type '{name}': a type has one parent, not {parent}; (either ...) "
                        "goes on parameters", parent)
        if name == "object":
            continue  # some domains re-declare the root type
        previous = domain.types.get(name)
        if previous is None or previous == "object":
            domain.types[str(name)] = str(parent)  # new, or first declared without a parent
            domain.type_sources[str(name)] = Source(name.file, name.line)
        elif parent != previous and parent != "object":
            raise ConfigError(
                f"type '{name}' declared with parent '{parent}' here and with parent "
                f"'{previous}' at {domain.type_sources[name]}", file=name.file, line=name.line)


def _merge_constant(domain: Domain, name: Atom, kind: Atom) -> None:
    previous = domain.constants.get(name)
    if previous is not None and previous != kind:
        raise ConfigError(f"constant '{name}' declared as '{kind}' here and as '{previous}' at "
                          f"{domain.constant_sources[name]}", file=name.file, line=name.line)
    domain.constants[str(name)] = str(kind)
    domain.constant_sources.setdefault(str(name), Source(name.file, name.line))


def _function_items(section: SList) -> list[SList]:
    items: list[SList] = []
    rest = list(section[1:])
    i = 0
    while i < len(rest):
        item = rest[i]
        if item == "-":  # "- number" after one or several functions
            if i + 1 >= len(rest) or rest[i + 1] != "number":
                where = rest[i + 1] if i + 1 < len(rest) else item
                raise error(f"functions are numeric: expected '- number', got "
                            f"'- {to_text(where) if where is not item else ''}'", where)
            i += 2
            continue
        if not isinstance(item, SList):
            raise error(f"expected (function ?param - type ...), got '{item}'", item)
        items.append(item)
        i += 1
    return items


def _signature(item: SExpr) -> Signature:
    if not isinstance(item, SList) or not item.head or item.head.startswith("?"):
        raise error(f"expected (name ?param - type ...), got {to_text(item)}", item)
    params = tuple((str(v), str(t)) for v, t in typed_list(list(item[1:]), item))
    for variable, _ in params:
        if not variable.startswith("?"):
            raise error(f"parameter '{variable}' of '{item.head}' must start with '?'", item)
    return Signature(str(item.head), params, Source(item.file, item.line))


def _merge_signature(domain: Domain, signature: Signature, what: str) -> None:
    table = domain.predicates if what == "predicate" else domain.functions
    other_table = domain.functions if what == "predicate" else domain.predicates
    name = signature.name
    if name in other_table:
        other = other_table[name]
        raise ConfigError(f"'{name}' declared as a {what} here and as a "
                          f"{'function' if what == 'predicate' else 'predicate'} at {other.source}",
                          file=signature.source.file, line=signature.source.line)
    previous = table.get(name)
    if previous is None:
        table[name] = signature
        return
    if previous.types != signature.types:
        raise ConfigError(
            f"{what} '{name}' declared as {signature.to_pddl()} here and as "
            f"{previous.to_pddl()} at {previous.source}",
            file=signature.source.file, line=signature.source.line)


def _action(section: SList) -> Action:
    kind = section.head
    if len(section) < 2 or isinstance(section[1], SList):
        raise error(f"({kind} ...) needs a name", section)
    name = section[1]
    allowed = _ACTION_KEYS[kind]
    fields: dict[str, SExpr] = {}
    rest = section[2:]
    i = 0
    while i < len(rest):
        key = rest[i]
        if not isinstance(key, str) or key not in allowed:
            raise error(f"action '{name}': unexpected {to_text(key)}"
                        f"{closest(str(key), allowed) if isinstance(key, str) else ''}; a "
                        f"{kind[1:]} has {' '.join(allowed)}", key)
        if i + 1 >= len(rest):
            raise error(f"action '{name}': '{key}' has no value", key)
        if key in fields:
            raise error(f"action '{name}': '{key}' given twice", key)
        fields[key] = rest[i + 1]
        i += 2
    params_expr = fields.get(":parameters", SList(file=section.file, line=section.line))
    if not isinstance(params_expr, SList):
        raise error(f"action '{name}': :parameters must be a list", params_expr)
    params = tuple((str(v), str(t)) for v, t in typed_list(list(params_expr), params_expr))
    seen: set[str] = set()
    for variable, _ in params:
        if not variable.startswith("?"):
            raise error(f"action '{name}': parameter '{variable}' must start with '?'",
                        params_expr)
        if variable in seen:
            raise error(f"action '{name}': parameter '{variable}' declared twice", params_expr)
        seen.add(variable)
    durative = kind == ":durative-action"
    duration = None
    if durative:
        constraints = _duration_constraints(name, fields.get(":duration"), section)
        duration = _nominal_duration(constraints)
        conditions = split_timed(fields.get(":condition"), (AT_START, OVER_ALL, AT_END))
        effects = split_timed(fields.get(":effect"), (AT_START, AT_END))
    else:
        pre = fields.get(":precondition")
        conditions = {AT_START: [pre] if pre is not None else [], OVER_ALL: [], AT_END: []}
        eff = fields.get(":effect")
        effects = {AT_START: [], AT_END: [eff] if eff is not None else []}
    action = Action(str(name), params, durative, conditions, effects, duration,
                    Source(section.file, section.line), section)
    if durative:
        action.duration_constraints = constraints
    action.sections = fields  # checked once every fragment is merged
    return action


def _duration_constraints(name: SExpr, spec: SExpr | None, section: SList
                          ) -> list[tuple[str, SExpr]]:
    """``(= ?duration X)``, ``(<= ?duration X)``, ``(>= ?duration X)`` or an ``(and ...)`` of
    inequalities, as [(operator, X)]; a duration that is a negative number is refused here
    (engines fail on it with an internal error)."""
    if isinstance(spec, SList) and spec.head == "and" and len(spec) > 1:
        parts = list(spec[1:])
    else:
        parts = [spec]
    found: list[tuple[str, SExpr]] = []
    for part in parts:
        if not isinstance(part, SList) or len(part) != 3 or part[0] not in ("=", "<=", ">=") \
                or part[1] != "?duration":
            raise error(f"durative action '{name}': expected :duration (= ?duration EXPR), "
                        f"(<= ?duration EXPR), (>= ?duration EXPR) or an (and ...) of the "
                        f"last two, got {to_text(part) if part is not None else 'nothing'}",
                        part if part is not None else section)
        if part[0] == "=" and len(parts) > 1:
            raise error(f"durative action '{name}': (= ?duration ...) cannot be combined with "
                        f"other duration constraints", part)
        constant = _constant_value(part[2])
        if constant is not None and constant < 0:
            raise error(f"durative action '{name}': its duration {to_text(part)} is negative; "
                        f"a duration is >= 0 seconds", part)
        found.append((str(part[0]), part[2]))
    return found


def _nominal_duration(constraints: list[tuple[str, SExpr]]) -> SExpr:
    """The duration a dry run gives the action: the exact one, else the lower bound, else the
    upper one."""
    for wanted in ("=", ">=", "<="):
        for op, expr in constraints:
            if op == wanted:
                return expr
    raise AssertionError("a durative action has at least one duration constraint")


def _constant_value(expr: SExpr) -> float | None:
    """The value of a numeric expression made of numbers only, else None."""
    if isinstance(expr, SList):
        if expr.head not in ("+", "-", "*", "/") or len(expr) < 2:
            return None
        values = [_constant_value(e) for e in expr[1:]]
        if any(v is None for v in values):
            return None
        if expr.head == "-" and len(values) == 1:
            return -values[0]  # type: ignore[operator]
        result = values[0]
        for v in values[1:]:
            if expr.head == "/" and v == 0:
                return None
            result = {"+": result + v, "-": result - v, "*": result * v,  # type: ignore
                      "/": result / v if v else 0.0}[expr.head]  # type: ignore[operator]
        return result
    try:
        return float(expr)
    except ValueError:
        return None


def _merge_action(domain: Domain, action: Action) -> None:
    previous = domain.actions.get(action.name)
    if previous is not None:
        raise ConfigError(f"action '{action.name}' is declared twice: here and at "
                          f"{previous.source}", file=action.source.file,
                          line=action.source.line)
    domain.actions[action.name] = action


# ====================================================================================== check
def _check_actions(domain: Domain) -> None:
    _check_types(domain)
    for signature in list(domain.predicates.values()) + list(domain.functions.values()):
        for variable, kind in signature.parameters:
            if not domain.has_type(kind):
                raise ConfigError(f"'{signature.name}': parameter {variable} has unknown type "
                                  f"'{kind}'{closest(kind, domain.types)}",
                                  file=signature.source.file, line=signature.source.line)
    for name, kind in domain.constants.items():
        if kind not in domain.types:
            where = domain.constant_sources[name]
            raise ConfigError(f"constant '{name}' has unknown type '{kind}'"
                              f"{closest(kind, domain.types)}", file=where.file, line=where.line)
    checker = ConditionChecker(domain)
    for action in domain.actions.values():
        variables = dict(action.parameters)
        for variable, kind in action.parameters:
            if not domain.has_type(kind):
                raise ConfigError(f"action '{action.name}': parameter {variable} has unknown "
                                  f"type '{kind}'{closest(kind, domain.types)}",
                                  file=action.source.file, line=action.source.line)
        fields = action.sections
        if action.durative:
            for _, bound in action.duration_constraints:
                checker.numeric(bound, variables)
            if ":condition" in fields:
                checker.condition(fields[":condition"], variables, timed=True)
            if ":effect" in fields:
                checker.effect(fields[":effect"], variables, timed=True)
        else:
            if ":precondition" in fields:
                checker.condition(fields[":precondition"], variables)
            if ":effect" in fields:
                checker.effect(fields[":effect"], variables)


def _check_types(domain: Domain) -> None:
    for name, parent in domain.types.items():
        if parent is None:
            continue
        where = domain.type_sources.get(name)
        file, line = (where.file, where.line) if where else (None, None)
        if parent not in domain.types:
            raise ConfigError(f"type '{name}' has unknown parent type '{parent}'"
                              f"{closest(parent, domain.types)}; declare it in (:types ...) "
                              f"of this or another fragment (merged: {', '.join(domain.files)})",
                              file=file, line=line)
        if name in domain.ancestors(parent):
            chain = " -> ".join(domain.ancestors(parent))
            raise ConfigError(f"type '{name}' is its own ancestor ({chain})", file=file, line=line)
