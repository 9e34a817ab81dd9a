"""The elevator challenge: wall time of one full run, and success rates over many seeds.

``python benchmarks/run.py --only bench_elevator [--quick]``: one cold run, the default
(less helpful) world over 200 seeds, each fault variant over 50, the helpful world over 200
beside them (``--quick``: 10 and 5). The cold run is the user's ``cogarch run
examples/elevator_challenge`` in a fresh process (imports, planner start, the report and its
figures); the seed sweeps run in this process, so their per-run time is warm.

The first run of a fresh install is measured on a copy of the package without any
``__pycache__`` (no bytecode, no numba cache: what a fresh clone has), then again in that
copy (warm), and on a copy without the shipped kernels too (every kernel compiled, as before
they were shipped): see :mod:`cogarch.kernels`.

``python benchmarks/bench_elevator.py --seeds 0:20 [--world helpful] [--fault NAME]`` runs one
sweep and prints every failure with its reason (for measuring while working).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

CHALLENGE = Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge"
FAULT_VARIANTS = ("doors_stay_closed", "door_blocked", "no_press", "no_answer")


def _cold_run(package: Path | None = None) -> tuple[float, int, float]:
    """Wall seconds, exit code and CPU seconds of ``cogarch run`` on the challenge in a new
    process (with ``package`` first on the path: a copy of cogarch; None: this checkout).

    The CPU seconds (the child's user + system time, its own children included) are the
    figure to compare when the machine is loaded: the wall time then mostly measures the
    other processes."""
    env = dict(os.environ)
    if package is not None:
        env["PYTHONPATH"] = os.pathsep.join([str(package), env.get("PYTHONPATH", "")])
        env.pop("NUMBA_CACHE_DIR", None)  # the copy's own __pycache__, as on a fresh clone
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.perf_counter()
        # From the copy's folder: `python -m` puts the working directory first on the path.
        done = subprocess.run([sys.executable, "-m", "cogarch.cli", "run", str(CHALLENGE),
                               "--seed", "0", "--out", out, "--quiet"],
                              capture_output=True, text=True, check=False, env=env, cwd=package)
        wall = time.perf_counter() - started
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        return wall, done.returncode, cpu


def first_runs() -> dict[str, tuple[float, int, float]]:
    """The first run of a fresh install, the second one (warm), and the first one without
    the shipped kernels (the reference: every kernel compiled on the user's machine)."""
    package = CHALLENGE.parents[1] / "cogarch"
    times = {}
    with tempfile.TemporaryDirectory() as root:
        fresh = Path(root) / "fresh"
        shutil.copytree(package, fresh / "cogarch", ignore=shutil.ignore_patterns("__pycache__"))
        times["first"] = _cold_run(fresh)
        times["second"] = _cold_run(fresh)
        unshipped = Path(root) / "unshipped"
        shutil.copytree(package, unshipped / "cogarch",
                        ignore=shutil.ignore_patterns("__pycache__", "_kernels"))
        times["compiling"] = _cold_run(unshipped)
        # The reference commit's code on the same challenge, warm as the second run above
        # (its first run fills its caches): the same-run figure a speed-up is judged by.
        from reference_code import reference_package

        reference = reference_package(Path(root) / "reference")
        if reference is not None:
            _cold_run(reference)
            times["reference"] = _cold_run(reference)
    return times


def sweep(seeds: range | list[int], world: str = "less_helpful", faults: tuple[str, ...] = (),
          echo: bool = False) -> dict:
    """Run the challenge once per seed: successes, failures with reasons, times, crashes."""
    from cogarch.elevator.run import run_challenge

    walls, sims, failures, crashes = [], [], [], 0
    for seed in seeds:
        started = time.perf_counter()
        result = run_challenge(CHALLENGE, seed=seed, figures=False, faults=faults, world=world)
        walls.append(time.perf_counter() - started)
        sims.append(result.report["sim_time_s"])
        if not result.success:
            reason = result.score.reason
            crashes += "crashed" in reason
            failures.append((seed, reason))
            if echo:
                print(f"  seed {seed}: {reason}", flush=True)
        elif echo:
            print(f"  seed {seed}: ok, simulated {sims[-1]:.0f} s, wall {walls[-1]:.1f} s",
                  flush=True)
    n = len(walls)
    return {"runs": n, "successes": n - len(failures), "rate": 100.0 * (n - len(failures)) / n,
            "failures": failures, "crashes": crashes, "walls": walls, "sims": sims}


def _reasons(failures: list[tuple[int, str]]) -> str:
    counts = Counter(r[:90] for _, r in failures)
    return "; ".join(f"{n}x {r}" for r, n in counts.most_common(4)) or "none"


def run(quick: bool) -> list[dict]:
    first = first_runs()
    (cold, code, cold_cpu), (warm, warm_code, warm_cpu), (compiling, _, compiling_cpu) = (
        first["first"], first["second"], first["compiling"])
    cold_load = os.getloadavg()[0]
    from reference_code import reference_commit

    from cogarch.kernels import fresh_entries

    fresh = fresh_entries()
    stale = [name for name, count in fresh.items() if not count]
    plain = sweep(range(10 if quick else 200))
    rows = [
        {"benchmark": "elevator: first run of a fresh install (cogarch run, report and figures)",
         "measured": cold, "unit": "s", "target": "<= 8 s",
         "passed": cold <= 8.0 and code == 0 and warm_code == 0,
         "reference": f"the second run (warm) {warm:.1f} s; the first run without the shipped "
                      f"kernels (all compiled) {compiling:.1f} s; CPU seconds first / warm / "
                      f"all compiled {cold_cpu:.1f} / {warm_cpu:.1f} / {compiling_cpu:.1f}; "
                      f"exit code {code}; load "
                      f"average {cold_load:.1f}; shipped kernels fresh: "
                      f"{len(fresh) - len(stale)} of {len(fresh)}"
                      + (f" (stale: {', '.join(stale)}; run python -m cogarch.kernels ship)"
                         if stale else "")},
        {"benchmark": "elevator: one run in a new process, warm (cogarch run, seed 0): CPU s",
         "measured": warm_cpu, "unit": "CPU s", "target": "<= 5 s wall",
         "passed": warm <= 5.0 and warm_code == 0,
         "reference": f"wall {warm:.1f} s; "
                      + (f"{reference_commit()}: {first['reference'][2]:.1f} CPU s, wall "
                         f"{first['reference'][0]:.1f} s in the same run; "
                         if "reference" in first else "no reference commit found; ")
                      + f"load average {os.getloadavg()[0]:.1f}"},
        {"benchmark": "elevator: one run, warm (median over the seeds)",
         "measured": statistics.median(plain["walls"]), "unit": "s", "target": "<= 5 s",
         "passed": statistics.median(plain["walls"]) <= 5.0,
         "reference": f"max {max(plain['walls']):.1f} s; simulated "
                      f"{statistics.median(plain['sims']):.0f} s median"},
        {"benchmark": f"elevator: success rate, default (less helpful) world, {plain['runs']} seeds",
         "measured": plain["rate"], "unit": "%", "target": ">= 95 %, 0 crashes",
         "passed": plain["rate"] >= 95.0 and plain["crashes"] == 0,
         "reference": f"failures: {_reasons(plain['failures'])}"},
    ]
    for fault in FAULT_VARIANTS:
        result = sweep(range(5 if quick else 50), faults=(fault,))
        rows.append({"benchmark": f"elevator: success rate, {fault}, {result['runs']} seeds",
                     "measured": result["rate"], "unit": "%", "target": ">= 90 %, 0 crashes",
                     "passed": result["rate"] >= 90.0 and result["crashes"] == 0,
                     "reference": f"failures: {_reasons(result['failures'])}"})
    helpful = sweep(range(10 if quick else 200), world="helpful")
    rows.append({"benchmark": f"elevator: success rate, helpful world, {helpful['runs']} seeds "
                              "(for comparison)",
                 "measured": helpful["rate"], "unit": "%", "target": "reported",
                 "passed": helpful["crashes"] == 0,
                 "reference": f"failures: {_reasons(helpful['failures'])}"})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--seeds", default="0:20",
                        help="first:last (exclusive), or a list a,b,c (in that order); default 0:20")
    parser.add_argument("--world", default="less_helpful", choices=("less_helpful", "helpful"))
    parser.add_argument("--fault", action="append", default=[])
    args = parser.parse_args()
    if ":" in args.seeds:
        first, last = (int(v) for v in args.seeds.split(":"))
        seeds: range | list[int] = range(first, last)
    else:
        seeds = [int(v) for v in args.seeds.split(",")]
    result = sweep(seeds, args.world, tuple(args.fault), echo=True)
    print(f"{args.world} {'+'.join(args.fault) or 'plain'} seeds {args.seeds}: "
          f"{result['successes']}/{result['runs']} ({result['rate']:.0f} %), "
          f"{result['crashes']} crashes, warm wall median {statistics.median(result['walls']):.1f} s, "
          f"sim median {statistics.median(result['sims']):.0f} s")


if __name__ == "__main__":
    main()
