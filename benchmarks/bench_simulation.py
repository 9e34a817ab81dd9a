"""Closed-loop simulation speed: Experiment 2 in one process, and the whole paper comparison."""

from __future__ import annotations

import cProfile
import json
import math
import os
import pstats
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from cogarch.evaluation import experiments as ex

REPO = Path(__file__).resolve().parents[1]

#: Where the time of one closed-loop run goes: label -> (file suffix, function name).
HOT_SPOTS = {
    "navigation costmaps": ("navigation/skill.py", "_update_costmaps"),
    "local planner (DWA)": ("navigation/local_planner.py", "compute_velocity"),
    "global planner": ("navigation/skill.py", "_plan"),
    "simulator world step": ("sim/world.py", "_advance"),
    "simulated laser": ("sim/world.py", "laser_scan"),
    "people detector": ("people/skill.py", "step"),
}


def _exp2_task(method: str = "mood") -> ex.RunTask:
    spec = ex.load_experiments()["exp2"]
    return ex.tasks_for([spec], seeds=1)[ex.METHODS.index(method)]


def _real_time_factor(method: str) -> tuple[float, float, float]:
    """(simulated s / wall s, simulated s / CPU s, simulated s) of one Experiment 2 run."""
    task = _exp2_task(method)
    ex.run_once(replace_time(task, 2.0))  # warm caches (numba, imports) outside the timing
    cpu = time.process_time()
    outcome = ex.run_once(task)
    cpu = time.process_time() - cpu
    return outcome.sim_time / outcome.wall_time, outcome.sim_time / cpu, outcome.sim_time


def replace_time(task: ex.RunTask, limit: float) -> ex.RunTask:
    from dataclasses import replace

    return replace(task, time_limit=limit)


#: One Experiment 2 run in a child process: warm (numba, imports) on a 2 s run, then timed.
_CHILD = """
import json, sys, time
from dataclasses import replace
from cogarch.evaluation import experiments as ex
spec = ex.load_experiments(sys.argv[1])["exp2"]
task = ex.tasks_for([spec], seeds=1)[ex.METHODS.index(sys.argv[2])]
ex.run_once(replace(task, time_limit=2.0))
cpu = time.process_time()
outcome = ex.run_once(task)
cpu = time.process_time() - cpu
print(json.dumps({"sim": outcome.sim_time, "cpu": cpu, "psi": outcome.metrics.get("psi")}))
"""


def _child_factor(package: Path, method: str) -> tuple[float, float]:
    """(simulated s per CPU s, Psi) of one Experiment 2 run with ``package`` first on the path."""
    env = {**os.environ, "PYTHONPATH": str(package)}
    done = subprocess.run([sys.executable, "-c", _CHILD, str(ex.PAPER_EXPERIMENTS), method],
                          capture_output=True, text=True, env=env, cwd=package, check=True)
    result = json.loads(done.stdout.strip().splitlines()[-1])
    return result["sim"] / result["cpu"], result["psi"]


def _against_reference(method: str, rounds: int) -> tuple[float, float | None, str]:
    """Experiment 2's simulated s per CPU s for this checkout and the reference commit, in
    alternating child processes (the best of ``rounds`` each: on a loaded machine the
    slower runs measure the others), and the reference's name."""
    from reference_code import reference_commit, reference_package

    with tempfile.TemporaryDirectory() as root:
        reference = reference_package(Path(root) / "reference")
        mine, theirs = [], []
        for _ in range(rounds):
            if reference is not None:
                theirs.append(_child_factor(reference, method)[0])
            mine.append(_child_factor(REPO, method)[0])
    return max(mine), (max(theirs) if theirs else None), reference_commit()


def _profile_shares(method: str) -> dict[str, float]:
    """Percent of one run's time spent in each hot spot (cumulative, so nested calls overlap)."""
    task = _exp2_task(method)
    profiler = cProfile.Profile()
    profiler.enable()
    ex.run_once(task)
    profiler.disable()
    stats = pstats.Stats(profiler).stats  # type: ignore[attr-defined]
    total = max(v[3] for v in stats.values())
    shares = {}
    for label, (suffix, function) in HOT_SPOTS.items():
        cumulative = sum(v[3] for (file, _, name), v in stats.items()
                         if file.endswith(suffix) and name == function)
        shares[label] = 100.0 * cumulative / total
    return shares


def _paper_command(seeds: int, jobs: int) -> tuple[float, int, float, float]:
    """Wall seconds of ``cogarch experiment paper --seeds N --jobs J``, its exit code, the CPU
    seconds of the command and its workers, and the simulated seconds it ran.

    On a shared machine the wall time mostly measures the other processes; simulated seconds
    per CPU second is the command's own speed (the target's 40 s on 2 cores needs ~100x)."""
    with tempfile.TemporaryDirectory() as out:
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        started = time.perf_counter()
        done = subprocess.run([sys.executable, "-m", "cogarch.cli", "experiment", "paper",
                               "--seeds", str(seeds), "--jobs", str(jobs), "--out", out],
                              cwd=REPO, capture_output=True, text=True)
        wall = time.perf_counter() - started
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
        try:
            simulated = float(json.loads((Path(out) / "results.json").read_text())
                              ["config"]["simulated_s"])
        except (OSError, KeyError, ValueError):
            simulated = math.nan
        return wall, done.returncode, cpu, simulated


def run(quick: bool) -> list[dict]:
    rows: list[dict] = []
    wall_factor, cpu_factor, simulated = _real_time_factor("mood")
    rows.append({"benchmark": "Experiment 2, mood-adaptive, all layers: simulated / wall time",
                 "measured": wall_factor, "unit": "x real time", "target": ">= 150x",
                 "passed": wall_factor >= 150,
                 "reference": f"{cpu_factor:.0f}x per CPU second (this process's CPU time); "
                              f"{simulated:.0f} s simulated; load average "
                              f"{os.getloadavg()[0]:.1f}"})
    mine, theirs, ref = _against_reference("mood", 1 if quick else 3)
    rows.append({"benchmark": "Experiment 2, mood-adaptive, all layers: simulated / CPU second "
                              "(child processes, best of alternating runs)",
                 "measured": mine, "unit": "x per CPU s", "target": ">= 150x",
                 "passed": mine >= 150,
                 "reference": (f"{ref}: {theirs:.1f}x per CPU s in the same run "
                               f"({mine / theirs:.2f}x faster); " if theirs else
                               f"no reference ({ref} not found); ")
                              + f"load average {os.getloadavg()[0]:.1f}"})
    default_factor, _, _ = _real_time_factor("default")
    rows.append({"benchmark": "Experiment 2, ROS default (inflation only): simulated / wall time",
                 "measured": default_factor, "unit": "x real time", "target": "(reference)",
                 "passed": True})
    for label, share in _profile_shares("mood").items():
        rows.append({"benchmark": f"share of one Experiment 2 run in {label}", "measured": share,
                     "unit": "%", "target": "(profile)", "passed": True})
    jobs = min(2, ex.default_jobs())
    seeds = 2 if quick else 10
    wall, code, cpu, simulated = _paper_command(seeds, jobs)
    target = 40.0 * seeds / 10
    rows.append({"benchmark": f"cogarch experiment paper --seeds {seeds} --jobs {jobs}",
                 "measured": wall, "unit": "s", "target": f"<= {target:.0f} s (40 s for 10 seeds)",
                 "passed": code == 0 and wall <= target,
                 "reference": f"exit code {code}; {cpu:.0f} CPU s for {simulated:.0f} simulated s "
                              f"({simulated / max(cpu, 1e-9):.0f}x per CPU second); "
                              f"{os.cpu_count()} CPUs visible, load average "
                              f"{os.getloadavg()[0]:.1f}"})
    return rows
