"""Reading and writing the files a user names: one clear error naming the file, never a traceback.

Every loader reads through :func:`read_text` (a missing, unreadable or binary file is a
ConfigError naming it) and reports YAML syntax with :func:`yaml_error` (one line, with its line).
Every command that writes checks its output file (:func:`check_writable`) or folder
(:func:`check_output_folder`) before it starts work, and writes with :func:`write_text`, which
replaces the file in one step so a failure never leaves it half-written.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import yaml

from cogarch.errors import ConfigError


def read_text(path: str | Path, what: str = "file") -> str:
    """The UTF-8 text of ``path``.

    Args:
        path: the file to read.
        what: what the file is, for messages ("mission file", "map file").

    Raises:
        ConfigError: the file is missing, unreadable, a folder, or not UTF-8 text (with the
            line of the first bad byte).
    """
    path = Path(path)
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ConfigError(f"{what} not found", file=str(path)) from None
    except IsADirectoryError:
        raise ConfigError(f"expected a {what}, got a folder", file=str(path)) from None
    except OSError as exc:
        raise ConfigError(f"cannot read {what}: {exc.strerror or exc}", file=str(path)) from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        raise ConfigError(f"{what} is not UTF-8 text (byte 0x{data[exc.start]:02x}); is it a "
                          f"binary file?", file=str(path), line=line) from None


def yaml_error(exc: yaml.YAMLError, text: str, file: str | None,
               prefix: str = "invalid YAML") -> ConfigError:
    """A PyYAML error as one line with the line it is on (PyYAML's own text spans lines)."""
    if isinstance(exc, yaml.reader.ReaderError):  # a character YAML does not allow
        character = exc.character if isinstance(exc.character, int) else ord(exc.character)
        return ConfigError(f"{prefix}: unacceptable character #x{character:04x}: {exc.reason}",
                           file=file, line=text.count("\n", 0, exc.position) + 1)
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    problem = getattr(exc, "problem", None) or getattr(exc, "context", None) \
        or str(exc).splitlines()[0]
    return ConfigError(f"{prefix}: {problem}", file=file,
                       line=mark.line + 1 if mark is not None else None)


def check_writable(path: str | Path, what: str = "output file") -> Path:
    """Fail now, before any work, if ``path`` cannot be written.

    Raises:
        ConfigError: the folder is missing or not writable, or ``path`` is a folder.
    """
    path = Path(path)
    folder = path.parent if str(path.parent) else Path(".")
    if path.is_dir():
        raise ConfigError(f"{what} is a folder; give a file name", file=str(path))
    if not folder.is_dir():
        raise ConfigError(f"cannot write the {what}: folder {folder} does not exist",
                          file=str(path))
    if not os.access(folder, os.W_OK) or (path.exists() and not os.access(path, os.W_OK)):
        raise ConfigError(f"cannot write the {what}: permission denied", file=str(path))
    return path


def check_output_folder(path: str | Path, what: str = "output folder") -> Path:
    """Fail now, before any work, if the folder ``path`` cannot be created or written into.
    Leaves nothing behind: folders made to find out are removed again (the command makes them
    when it writes).

    Raises:
        ConfigError: a file is in the way, or the folder cannot be created or written into.
    """
    path = Path(path)
    made: list[Path] = []
    probe = path
    while not probe.exists() and probe != probe.parent:
        made.append(probe)
        probe = probe.parent
    if not probe.is_dir():
        raise ConfigError(f"cannot use it as the {what}: {probe} is a file", file=str(path))
    try:
        path.mkdir(parents=True, exist_ok=True)
        fd, written = tempfile.mkstemp(dir=path, prefix=".cogarch-probe-")
        os.close(fd)
        os.unlink(written)
    except OSError as exc:
        raise ConfigError(f"cannot write the {what}: {exc.strerror or exc}",
                          file=str(path)) from None
    finally:
        for folder in made:  # deepest first
            try:
                folder.rmdir()
            except OSError:
                pass
    return path


def write_text(path: str | Path, text: str, what: str = "output file") -> None:
    """Write ``text`` to ``path`` in one step (a temporary file beside it, then a rename).

    Raises:
        ConfigError: the file cannot be written (see :func:`check_writable`).
    """
    write_bytes(path, text.encode("utf-8"), what)


def write_bytes(path: str | Path, data: bytes, what: str = "output file") -> None:
    """Like :func:`write_text` for bytes."""
    path = check_writable(path, what)
    try:
        fd, temporary = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
        try:
            with os.fdopen(fd, "wb") as out:
                out.write(data)
            os.chmod(temporary, 0o666 & ~_umask())  # mkstemp's 0600 is not what a user expects
            os.replace(temporary, path)
        except BaseException:
            os.unlink(temporary)
            raise
    except OSError as exc:
        raise ConfigError(f"cannot write the {what}: {exc.strerror or exc}",
                          file=str(path)) from None


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask
