"""Another commit's cogarch, to measure beside this checkout in the same benchmark run.

On the shared 2-core machine a figure means something only beside a reference measured in
the same run under the same load. For a speed-up the natural reference is the code before it:
``reference_package()`` unpacks ``cogarch/`` of a git ref (``COGARCH_BENCH_REF``, by default
``main``) into a temporary folder, so that a child process with it first on its path runs the
reference's code on this checkout's inputs.
"""

from __future__ import annotations

import io
import os
import subprocess
import tarfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]

#: The git ref measured as the reference (a branch, tag or commit).
REFERENCE_REF = os.environ.get("COGARCH_BENCH_REF", "main")


def reference_package(into: Path, ref: str = REFERENCE_REF) -> Path | None:
    """Unpack ``cogarch/`` of ``ref`` into ``into``; returns ``into`` (put it first on
    PYTHONPATH), or None when this is no git checkout or ``ref`` is unknown."""
    try:
        archive = subprocess.run(["git", "-C", str(REPO), "archive", "--format=tar", ref,
                                  "cogarch"], capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return None
    into.mkdir(parents=True, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(archive)) as tar:
        tar.extractall(into, filter="data")
    return into


def reference_commit(ref: str = REFERENCE_REF) -> str:
    """``ref`` and its short commit, for a row's text."""
    try:
        commit = subprocess.run(["git", "-C", str(REPO), "rev-parse", "--short", ref],
                                capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return ref
    return f"{ref} {commit}"
