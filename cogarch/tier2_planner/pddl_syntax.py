"""PDDL s-expressions that remember the file and line they came from."""

from __future__ import annotations

import re
from collections.abc import Iterator

from cogarch.errors import ConfigError

_TOKEN = re.compile(r";[^\n]*|\(|\)|[^\s();]+|\n")

#: Keywords that open a top-level section of a domain or problem. One of them found deeper
#: than right inside ``(define ...)`` means a ')' is missing before it: reporting that spot
#: beats reporting the ``(define`` at line 1 when the file ends unbalanced.
SECTION_KEYWORDS = frozenset({
    ":requirements", ":types", ":constants", ":predicates", ":functions", ":action",
    ":durative-action", ":derived", ":process", ":event", ":objects", ":init", ":goal",
    ":metric", ":constraints"})


class Atom(str):
    """One symbol (lower-cased, as PDDL is case-insensitive) with its source line."""

    file: str
    line: int

    def __new__(cls, text: str, file: str = "<string>", line: int = 0) -> Atom:
        atom = super().__new__(cls, text)
        atom.file = file
        atom.line = line
        return atom


class SList(list):
    """A parenthesised list of atoms and lists, with the line of its opening parenthesis."""

    def __init__(self, items: list | None = None, file: str = "<string>", line: int = 0) -> None:
        super().__init__(items or [])
        self.file = file
        self.line = line

    @property
    def head(self) -> str:
        """The first symbol (the keyword or predicate), or '' for an empty or nested head."""
        return self[0] if self and isinstance(self[0], str) else ""


SExpr = Atom | SList


def parse(text: str, file: str = "<string>") -> list[SExpr]:
    """Read every top-level expression of ``text``.

    Raises:
        ConfigError: unbalanced parentheses, naming the line of the culprit.
    """
    line = 1
    stack: list[SList] = []
    top: list[SExpr] = []
    for match in _TOKEN.finditer(text):
        token = match.group()
        if token == "\n":
            line += 1
        elif token[0] == ";":
            continue
        elif token == "(":
            stack.append(SList(file=file, line=line))
        elif token == ")":
            if not stack:
                raise ConfigError("unexpected ')' with no matching '('", file=file, line=line)
            done = stack.pop()
            (stack[-1] if stack else top).append(done)
        else:
            word = token.lower()
            if len(stack) > 2 and not stack[-1] and word in SECTION_KEYWORDS and \
                    stack[0].head == "define":
                # A section keyword opens this list, yet it sits inside another section:
                # the innermost list still open there is the likeliest to lack its ')'.
                outer, inner = stack[1], stack[-2]
                name = f" {outer[1]}" if len(outer) > 1 and isinstance(outer[1], str) else ""
                where = f"the '(' at line {inner.line}" if inner is not outer else \
                    f"a list between line {outer.line} and line {line}"
                raise ConfigError(
                    f"({word} ...) starts inside the ({outer.head}{name} ...) opened at line "
                    f"{outer.line}: a ')' is missing, probably for {where}", file=file,
                    line=inner.line if inner is not outer else line)
            (stack[-1] if stack else top).append(Atom(word, file, line))
    if stack:
        opened = stack[-1]
        raise ConfigError(f"'(' opened at line {opened.line} is never closed "
                          f"(missing {len(stack)} ')')", file=file, line=opened.line)
    return top


def parse_one(text: str, file: str = "<string>") -> SExpr:
    """Read exactly one expression (a condition, a fact, a goal).

    Raises:
        ConfigError: empty text, several expressions or unbalanced parentheses.
    """
    items = parse(text, file)
    if len(items) != 1:
        raise ConfigError(f"expected one PDDL expression, got {len(items)} in {text!r}", file=file)
    return items[0]


def line_of(expr: object, default: int | None = None) -> int | None:
    """The source line of an atom or list, when known."""
    line = getattr(expr, "line", None)
    return line if line else default


def file_of(expr: object, default: str | None = None) -> str | None:
    file = getattr(expr, "file", None)
    return file if file and file != "<string>" else default


def error(message: str, where: object) -> ConfigError:
    """A ConfigError located at ``where`` (an atom or list read from a file)."""
    return ConfigError(message, file=getattr(where, "file", None), line=line_of(where))


def to_text(expr: SExpr | list | str | float | int) -> str:
    """Write an expression back as PDDL on one line."""
    if isinstance(expr, list):
        return "(" + " ".join(to_text(e) for e in expr) + ")"
    if isinstance(expr, float):
        return repr(int(expr)) if expr.is_integer() else repr(expr)
    return str(expr)


def typed_list(items: list[SExpr], where: SList, default_type: str = "object"
               ) -> Iterator[tuple[Atom, Atom]]:
    """Pairs (name, type) of a PDDL typed list ``a b - t c - u d``.

    Raises:
        ConfigError: a '-' without a type, or a malformed ``(either ...)``.
    """
    pending: list[Atom] = []
    i = 0
    while i < len(items):
        item = items[i]
        if isinstance(item, SList):
            raise error(f"expected a name, got {to_text(item)}", item)
        if item == "-":
            if i + 1 >= len(items):
                raise error("'-' must be followed by a type name", item)
            kind = items[i + 1]
            if isinstance(kind, SList):
                kind = either_type(kind)
            for name in pending:
                yield name, kind
            pending = []
            i += 2
            continue
        pending.append(item)
        i += 1
    for name in pending:
        yield name, Atom(default_type, getattr(where, "file", "<string>"), line_of(name, 0) or 0)


def either_type(expr: SList) -> Atom:
    """``(either t1 t2 ...)`` as one type name, its members sorted: ``(either t1 t2)``.

    Raises:
        ConfigError: not an ``(either NAME NAME ...)``.
    """
    members = expr[1:]
    if expr.head != "either" or not members or any(isinstance(m, SList) for m in members):
        raise error(f"expected a type name or (either TYPE TYPE ...), got {to_text(expr)}", expr)
    unique = sorted(set(str(m) for m in members))
    if len(unique) == 1:
        return Atom(unique[0], expr.file, expr.line)
    return Atom("(either " + " ".join(unique) + ")", expr.file, expr.line)


def either_members(type_name: str) -> list[str] | None:
    """The member types of an ``(either ...)`` type name, None for a plain type."""
    if not type_name.startswith("(either "):
        return None
    return type_name[len("(either "):-1].split()
