"""Write docs/api.md: the public classes of cogarch with their docstrings and methods.

    python docs/make_api.py [--out docs/api.md] [--check]

Every module of the ``cogarch`` package is imported; a class is public when its name does not
start with ``_`` and it is defined in that module (not imported into it). For each class the
reference gives the constructor's signature, the docstring (Google-style ``Args:`` and the
like become lists) and the public methods and properties with the first line of theirs.
``--check`` exits 1 when the file on disk differs from what would be written.
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import pkgutil
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
DEFAULT_OUT = ROOT / "docs" / "api.md"

#: Docstring section headers rendered as lists.
SECTIONS = ("Args", "Arguments", "Attributes", "Returns", "Yields", "Raises", "Example",
            "Examples", "Note", "Notes")


def modules(package: str = "cogarch") -> list[str]:
    """Every module of the package, sorted (subpackages included)."""
    root = importlib.import_module(package)
    names = [package]
    for info in pkgutil.walk_packages(root.__path__, prefix=package + "."):
        names.append(info.name)
    return sorted(names)


def public_classes(module: object) -> list[type]:
    name = module.__name__  # type: ignore[attr-defined]
    found = [obj for attr, obj in vars(module).items()
             if inspect.isclass(obj) and not attr.startswith("_") and obj.__module__ == name]
    return sorted(found, key=lambda c: _line(c))


def _line(obj: object) -> int:
    try:
        return inspect.getsourcelines(obj)[1]  # type: ignore[arg-type]
    except (OSError, TypeError):
        return 0


#: The folder that holds the ``cogarch`` package, with a trailing separator: a default path
#: inside the package is shown from ``cogarch/`` on.
_PACKAGE_ROOT = str(Path(__file__).resolve().parent.parent) + "/"


def signature(obj: object, drop_self: bool = True) -> str:
    try:
        sig = inspect.signature(obj)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return "(...)"
    params = list(sig.parameters.values())
    if drop_self and params and params[0].name in ("self", "cls"):
        params = params[1:]
    text = str(sig.replace(parameters=params, return_annotation=inspect.Signature.empty))
    # Postponed annotations are strings: show them as written, without quotes.
    text = re.sub(r"(: |\[|, )'([^'=]*)'", r"\1\2", text)
    # Object reprs carry memory addresses, and default paths the checkout's location: either
    # would make the file differ between machines and runs.
    text = text.replace(_PACKAGE_ROOT, "")
    return re.sub(r" at 0x[0-9a-f]+", "", text)


def render_docstring(doc: str) -> list[str]:
    """Paragraphs as text; ``Args:``-style sections as lists of ``name``: description."""
    out: list[str] = []
    section: str | None = None
    item: list[str] = []

    def flush() -> None:
        if item:
            head, _, rest = item[0].partition(":")
            text = " ".join([rest.strip(), *(i.strip() for i in item[1:])]).strip()
            if section in ("Returns", "Yields", "Note", "Notes", "Example", "Examples") \
                    or not rest:
                out.append(f"- {' '.join(i.strip() for i in item)}")
            else:
                out.append(f"- `{head.strip()}`: {text}")
            item.clear()

    for line in doc.splitlines():
        stripped = line.strip()
        header = stripped[:-1] if stripped.endswith(":") else None
        if header in SECTIONS and not line.startswith(" "):
            flush()
            section = header
            while out and not out[-1].strip():
                out.pop()
            out.extend(["", f"*{header}:*", ""])
            continue
        if section is not None:
            if not stripped:
                flush()
                continue
            if not line.startswith(" "):  # back to prose
                flush()
                section = None
                out.append(line)
                continue
            indent = len(line) - len(line.lstrip())
            if indent <= 4 and item:
                flush()
            item.append(stripped)
            continue
        out.append(line)
    flush()
    return out


def members(cls: type) -> list[str]:
    lines = []
    for name, value in vars(cls).items():
        if name.startswith("_"):
            continue
        if isinstance(value, property):
            kind, target, sig = "property", value.fget, ""
        elif isinstance(value, (staticmethod, classmethod)):
            kind, target = type(value).__name__, value.__func__
            sig = signature(target, drop_self=isinstance(value, classmethod))
        elif inspect.isfunction(value):
            kind, target, sig = "", value, signature(value)
        else:
            continue
        doc = inspect.getdoc(target) or ""
        first = doc.strip().split("\n\n")[0].replace("\n", " ") if doc else ""
        label = f"{kind} " if kind else ""
        lines.append(f"- {label}`{name}{sig}`" + (f": {first}" if first else ""))
    return lines


def render(names: list[str]) -> str:
    parts = ["# API reference", "",
             "Generated from the docstrings by `python docs/make_api.py`; do not edit by hand.",
             "The public classes of each module, with their constructor, docstring and public",
             "methods and properties. See the [user guide](index.md) for how they fit together.",
             ""]
    for name in names:
        module = importlib.import_module(name)
        classes = public_classes(module)
        if not classes:
            continue
        summary = (inspect.getdoc(module) or "").strip().split("\n")[0]
        parts += [f"## `{name}`", "", summary, ""] if summary else [f"## `{name}`", ""]
        for cls in classes:
            init = cls.__init__ if "__init__" in vars(cls) else None
            sig = signature(init) if init is not None else ""
            bases = [b.__name__ for b in cls.__bases__ if b is not object]
            parts.append(f"### class `{cls.__name__}{sig}`")
            parts.append("")
            if bases:
                parts += [f"Bases: {', '.join(f'`{b}`' for b in bases)}", ""]
            doc = inspect.getdoc(cls)
            if doc and doc != inspect.getdoc(cls.__base__):
                parts += render_docstring(doc) + [""]
            listed = members(cls)
            if listed:
                parts += ["*Members:*", ""] + listed + [""]
    return "\n".join(line.rstrip() for line in parts).rstrip() + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=DEFAULT_OUT)
    parser.add_argument("--check", action="store_true",
                        help="exit 1 when the file differs from what would be written")
    args = parser.parse_args(argv)
    text = render(modules())
    if args.check:
        current = args.out.read_text() if args.out.is_file() else ""
        if current != text:
            print(f"{args.out} is out of date: run python docs/make_api.py", file=sys.stderr)
            return 1
        return 0
    args.out.write_text(text)
    print(f"wrote {args.out} ({text.count('### class')} classes)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
