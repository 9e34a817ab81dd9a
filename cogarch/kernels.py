"""Compiled kernels shipped with cogarch, so a fresh install's first run does not compile them.

Every numba kernel in cogarch is decorated with this module's :func:`njit` (numba's, plus
one more place to look for the compiled code). numba caches a kernel's machine code beside its
source (``__pycache__``), keyed on the source file's content hash, the function's bytecode,
the argument types, numba's version and the CPU; a fresh install has no such cache, and
compiling the ~15 kernels one elevator run calls took most of its first 13-18 s. cogarch
therefore ships those cache entries under ``cogarch/_kernels/`` (same keys, same files numba
writes), and a kernel looks there when its own cache has no entry. A kernel whose source
changed, another numba version or another CPU finds no matching key there and is compiled
as before, so a shipped entry is never used for code it was not compiled from.

``python -m cogarch.kernels ship`` recompiles the kernels that the demo and the paper
experiments call, in a fresh process with an empty numba cache, and replaces the shipped
entries; ``python -m cogarch.kernels check`` says which kernels have fresh shipped entries.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numba
from numba.core.caching import FunctionCache, IndexDataCacheFile

PACKAGE_DIR = Path(__file__).resolve().parent
#: Where the shipped entries live (``COGARCH_KERNEL_DIR`` moves it, for tests of shipping).
SHIPPED_DIR = Path(os.environ.get("COGARCH_KERNEL_DIR") or PACKAGE_DIR / "_kernels")

#: Every kernel made with :func:`njit` (cache=True), in the order their modules were imported.
KERNELS: list[Any] = []


class ShippedFunctionCache(FunctionCache):
    """numba's per-kernel cache that also loads the entries shipped under :data:`SHIPPED_DIR`.

    Saving still goes to numba's own place only: the shipped files change only by ``ship``.
    """

    def __init__(self, py_func: Callable[..., Any]) -> None:
        super().__init__(py_func)
        source = Path(py_func.__code__.co_filename).resolve()
        try:
            relative = source.relative_to(PACKAGE_DIR).parent
        except ValueError:  # a kernel outside the package: nothing shipped for it
            self.shipped: IndexDataCacheFile | None = None
        else:
            self.shipped = IndexDataCacheFile(
                cache_path=str(SHIPPED_DIR / relative), filename_base=self._impl.filename_base,
                source_stamp=self._impl.locator.get_source_stamp())

    def _load_overload(self, sig: Any, target_context: Any) -> Any:
        if not self._enabled:
            return None
        key = self._index_key(sig, target_context.codegen())
        data = self._cache_file.load(key)
        if data is None and self.shipped is not None:
            data = self.shipped.load(key)
        if data is not None:
            data = self._impl.rebuild(target_context, data)
        return data


def njit(*args: Any, **options: Any) -> Any:
    """``numba.njit``; with ``cache=True`` the kernel also loads cogarch's shipped entries."""
    if args and callable(args[0]):
        return njit(**options)(args[0])

    def decorate(function: Callable[..., Any]) -> Any:
        dispatcher = numba.njit(*args, **options)(function)
        if options.get("cache"):
            dispatcher._cache = ShippedFunctionCache(function)
            KERNELS.append(dispatcher)
        return dispatcher

    return decorate


def kernel_modules() -> list[str]:
    """The modules holding cogarch's kernels (imported by ``ship`` and ``check``)."""
    return ["cogarch.sim.floor_plan", "cogarch.sim.laser", "cogarch.sim.people",
            "cogarch.sim.people_sensor", "cogarch.tier4_skills.navigation.global_planner",
            "cogarch.tier4_skills.navigation.inflation_layer",
            "cogarch.tier4_skills.navigation.local_planner",
            "cogarch.tier4_skills.navigation.obstacle_layer",
            "cogarch.tier4_skills.navigation.social_layer"]


def _import_kernels() -> list[Any]:
    import importlib

    for name in kernel_modules():
        importlib.import_module(name)
    # This module may also be running as __main__: the kernels registered in the imported one.
    return importlib.import_module("cogarch.kernels").KERNELS


def _name(dispatcher: Any) -> str:
    return f"{dispatcher.py_func.__module__}.{dispatcher.py_func.__name__}"


def copy_to_shipped(kernels: list[Any] | None = None) -> int:
    """Copy every fresh entry of the kernels' own numba cache into the shipped directory
    (replacing what was shipped for them); returns how many entries were copied."""
    copied = 0
    for dispatcher in kernels if kernels is not None else _import_kernels():
        cache = dispatcher._cache
        if cache.shipped is None:
            continue
        index = Path(cache.shipped._index_path)
        index.parent.mkdir(parents=True, exist_ok=True)
        for old in index.parent.glob(index.name[:-len(".nbi")] + ".*"):
            old.unlink()
        for key, data_name in cache._cache_file._load_index().items():
            cache.shipped.save(key, cache._cache_file._load_data(data_name))
            copied += 1
    return copied


def fresh_entries(kernels: list[Any] | None = None) -> dict[str, int]:
    """Kernel name -> number of shipped entries that match its current source (0: stale/none)."""
    return {_name(d): len(d._cache.shipped._load_index()) if d._cache.shipped else 0
            for d in (kernels if kernels is not None else _import_kernels())}


def _warm_up() -> None:
    """Call the kernels the way the demo and the paper experiments do (the signatures a user's
    first runs need)."""
    from dataclasses import replace

    from cogarch.elevator.run import run_challenge
    from cogarch.evaluation import experiments as ex

    run_challenge(PACKAGE_DIR.parent / "examples" / "elevator_challenge", seed=0, figures=False)
    specs = list(ex.load_experiments().values())
    for task in ex.tasks_for(specs, seeds=1):
        ex.run_once(replace(task, time_limit=2.0))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cogarch.kernels",
                                     description=__doc__.splitlines()[0])
    parser.add_argument("command", choices=("ship", "check", "_warm_and_copy"))
    args = parser.parse_args(argv)
    if args.command == "_warm_and_copy":  # the child of `ship`, with an empty numba cache
        _warm_up()
        print(f"shipped {copy_to_shipped()} compiled kernel entries to {SHIPPED_DIR}")
        return 0
    if args.command == "ship":
        with tempfile.TemporaryDirectory() as cache:
            shutil.rmtree(SHIPPED_DIR, ignore_errors=True)
            env = {**os.environ, "NUMBA_CACHE_DIR": cache}
            return subprocess.run([sys.executable, "-m", "cogarch.kernels", "_warm_and_copy"],
                                  env=env, check=False).returncode
    fresh = fresh_entries()
    for name, count in fresh.items():
        print(f"{'ok   ' if count else 'STALE'} {name}: {count} shipped entries")
    return 0 if all(fresh.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
