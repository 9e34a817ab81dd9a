"""YAML sections that remember where each value came from, for errors naming file, line and key."""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import yaml

from cogarch.errors import ConfigError, closest
from cogarch.user_files import read_text, yaml_error

_REQUIRED = object()


class Located:
    """A YAML value with its file, 1-based line and key path (``people[2].mood``)."""

    def __init__(self, value: Any, line: int | None, path: str, file: str | None) -> None:
        self.value = value
        self.line = line
        self.path = path
        self.file = file

    def error(self, message: str) -> ConfigError:
        return ConfigError(message, file=self.file, line=self.line, key=self.path or None)

    # ------------------------------------------------------------------ typed conversions
    def number(self, minimum: float | None = None, maximum: float | None = None,
               strict_minimum: bool = False) -> float:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise self.error(f"expected a number, got {v!r}")
        if minimum is not None and (v < minimum or (strict_minimum and v == minimum)):
            raise self.error(f"expected a number {'>' if strict_minimum else '>='} {minimum}, got {v}")
        if maximum is not None and v > maximum:
            raise self.error(f"expected a number <= {maximum}, got {v}")
        return float(v)

    def integer(self, minimum: int | None = None) -> int:
        v = self.value
        if isinstance(v, bool) or not isinstance(v, int):
            raise self.error(f"expected an integer, got {v!r}")
        if minimum is not None and v < minimum:
            raise self.error(f"expected an integer >= {minimum}, got {v}")
        return int(v)

    def boolean(self) -> bool:
        if not isinstance(self.value, bool):
            raise self.error(f"expected true or false, got {self.value!r}")
        return self.value

    def text(self) -> str:
        if not isinstance(self.value, str) or not self.value:
            raise self.error(f"expected a non-empty string, got {self.value!r}")
        return self.value

    def choice(self, options: tuple[str, ...] | list[str]) -> str:
        v = self.value
        if not isinstance(v, str) or v not in options:
            raise self.error(f"expected one of {', '.join(options)}, got {v!r}"
                             f"{closest(str(v), options)}")
        return v

    def numbers(self, lengths: tuple[int, ...], what: str) -> tuple[float, ...]:
        """A list of numbers of one of ``lengths``, e.g. [x, y] or [x, y, yaw]."""
        items = self.items()
        if len(items) not in lengths:
            raise self.error(f"expected {what}, got {self.value!r}")
        return tuple(item.number() for item in items)

    def items(self) -> list[Located]:
        if not isinstance(self.value, list):
            raise self.error(f"expected a list, got {self._kind()}")
        return list(self.value)

    def section(self) -> Section:
        if not isinstance(self.value, dict):
            raise self.error(f"expected a mapping, got {self._kind()}")
        return Section(self)

    def plain(self) -> Any:
        """The value with locations stripped."""
        v = self.value
        if isinstance(v, list):
            return [item.plain() for item in v]
        if isinstance(v, dict):
            return {k: item.plain() for k, item in v.items()}
        return v

    def _kind(self) -> str:
        v = self.value
        if isinstance(v, dict):
            return "a mapping"
        if isinstance(v, list):
            return "a list"
        return repr(v)


class Section:
    """A mapping read key by key; ``finish()`` rejects keys nobody asked for."""

    def __init__(self, node: Located) -> None:
        self.node = node
        self.mapping: dict[str, Located] = node.value
        self._known: list[str] = []

    @property
    def path(self) -> str:
        return self.node.path

    def error(self, message: str) -> ConfigError:
        return self.node.error(message)

    def has(self, key: str) -> bool:
        self._known.append(key)
        return key in self.mapping

    def get(self, key: str, default: Any = _REQUIRED) -> Located | None:
        """The value at ``key``; missing required keys raise, optional ones return ``default``."""
        self._known.append(key)
        if key in self.mapping:
            return self.mapping[key]
        if default is _REQUIRED:
            where = f"{self.path}.{key}" if self.path else key
            raise ConfigError(f"missing required key '{key}'", file=self.node.file,
                              line=self.node.line, key=where)
        return default

    def value(self, key: str, convert: Callable[[Located], Any], default: Any = _REQUIRED) -> Any:
        node = self.get(key, _REQUIRED if default is _REQUIRED else None)
        return default if node is None else convert(node)

    def finish(self) -> None:
        """Raise on the first key this section's reader did not expect."""
        for key, node in self.mapping.items():
            if key not in self._known:
                options = sorted(set(self._known))
                raise ConfigError(f"unknown key '{key}'{closest(key, options)}; expected one of "
                                  f"{', '.join(options)}", file=node.file, line=node.line,
                                  key=node.path)

    def __iter__(self) -> Iterator[tuple[str, Located]]:
        return iter(self.mapping.items())


def load_yaml(path: str | Path) -> Located:
    """Read a YAML file into Located values.

    Raises:
        ConfigError: missing, unreadable or binary file, or invalid YAML (with the line of
            the problem).
    """
    return parse_yaml(read_text(path, "YAML file"), str(path))


def parse_yaml(text: str, file: str | None = None) -> Located:
    """Parse YAML text into Located values (``file`` is only used in messages)."""
    try:
        root = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        raise yaml_error(exc, text, file) from None
    if root is None:
        return Located({}, 1, "", file)
    constructor = yaml.SafeLoader("")
    return _convert(root, "", file, constructor)


def _convert(node: yaml.Node, path: str, file: str | None, constructor: yaml.SafeLoader) -> Located:
    line = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out: dict[str, Located] = {}
        for key_node, value_node in node.value:
            key = str(constructor.construct_object(key_node, deep=True))
            if key in out:
                raise ConfigError(f"duplicate key '{key}'", file=file,
                                  line=key_node.start_mark.line + 1,
                                  key=f"{path}.{key}" if path else key)
            child = _convert(value_node, f"{path}.{key}" if path else key, file, constructor)
            child.line = key_node.start_mark.line + 1
            out[key] = child
        return Located(out, line, path, file)
    if isinstance(node, yaml.SequenceNode):
        return Located([_convert(item, f"{path}[{i}]", file, constructor)
                        for i, item in enumerate(node.value)], line, path, file)
    try:
        value = constructor.construct_object(node, deep=True)
    except yaml.YAMLError as exc:
        raise ConfigError(f"invalid value: {exc}", file=file, line=line, key=path or None) from None
    return Located(value, line, path, file)
