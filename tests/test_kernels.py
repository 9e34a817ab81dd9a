"""Shipped compiled kernels: a fresh numba cache loads them instead of compiling."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Calls one small kernel, optionally ships its cache entries, and reports numba's counters.
PROBE = """
import json, sys
import numpy as np
from cogarch import kernels
from cogarch.sim import floor_plan
lookup = floor_plan._lookup
clearance = lookup(np.arange(9.0).reshape(3, 3), None, None, 0.0, 0.0, 1.0,
                   np.array([0.5, 2.5]), np.array([1.5, 2.5]))[0]
shipped = kernels.copy_to_shipped([lookup]) if sys.argv[1] == "ship" else 0
print(json.dumps({"hits": sum(lookup.stats.cache_hits.values()),
                  "misses": sum(lookup.stats.cache_misses.values()),
                  "shipped": shipped, "clearance": clearance.tolist()}))
"""


def _probe(mode: str, numba_cache: Path, shipped: Path) -> dict:
    env = {**os.environ, "NUMBA_CACHE_DIR": str(numba_cache), "COGARCH_KERNEL_DIR": str(shipped),
           "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    done = subprocess.run([sys.executable, "-c", PROBE, mode], env=env, capture_output=True,
                          text=True, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_a_fresh_cache_loads_the_shipped_kernel_instead_of_compiling(tmp_path: Path) -> None:
    shipped = tmp_path / "shipped"
    built = _probe("ship", tmp_path / "cache_a", shipped)
    assert built["misses"] == 1 and built["shipped"] == 1  # compiled once, then shipped
    fresh = _probe("use", tmp_path / "cache_b", shipped)
    assert (fresh["hits"], fresh["misses"]) == (1, 0)
    assert fresh["clearance"] == built["clearance"]
    # Nothing was compiled, so nothing was written to the fresh cache.
    assert not list((tmp_path / "cache_b").rglob("*.nbc"))


def test_without_shipped_entries_the_kernel_is_compiled(tmp_path: Path) -> None:
    fresh = _probe("use", tmp_path / "cache", tmp_path / "nothing_shipped")
    assert (fresh["hits"], fresh["misses"]) == (0, 1)
