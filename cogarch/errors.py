"""User-facing errors: every one names where the bad input is and what was expected."""

from __future__ import annotations

import difflib
from collections.abc import Iterable


class CogarchError(Exception):
    """Base of every error cogarch reports to a user instead of a traceback."""


class ConfigError(CogarchError):
    """Bad user input (a file, a key, a value), located as precisely as known.

    Args:
        message: what is wrong and what was expected.
        file: the file the input came from.
        line: 1-based line number in ``file``.
        key: dotted key path inside a YAML/JSON document (``states.approach.goal``).
    """

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 key: str | None = None) -> None:
        self.message = message
        self.file = file
        self.line = line
        self.key = key
        super().__init__(self._format())

    def _format(self) -> str:
        where = ""
        if self.file:
            where = str(self.file)
            if self.line is not None:
                where += f":{self.line}"
        if self.key:
            where = f"{where}: {self.key}" if where else self.key
        return f"{where}: {self.message}" if where else self.message


class InputWarning(UserWarning):
    """Input cogarch accepts but does not use (a map key map_server ignores), located like a
    ConfigError; the ``cogarch`` command prints it as one line."""

    def __init__(self, message: str, *, file: str | None = None, line: int | None = None,
                 key: str | None = None) -> None:
        self.location = ConfigError(message, file=file, line=line, key=key)
        super().__init__(str(self.location))


class WiringError(CogarchError):
    """A component graph that cannot be wired: unknown name, duplicate name or dependency cycle."""


def closest(name: str, known: Iterable[str]) -> str:
    """Return ' (did you mean 'x'?)' for the closest known name, or '' when nothing is close."""
    matches = difflib.get_close_matches(name, list(known), n=1, cutoff=0.6)
    return f" (did you mean '{matches[0]}'?)" if matches else ""
