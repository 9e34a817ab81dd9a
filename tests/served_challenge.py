"""The elevator challenge served as a ROS robot in one process and run against it in another,
at real time: what the slow transport tests (ROS 1, ROS 2 over DDS) share.

A run at real time over a transport is not deterministic: when a message arrives, and so at
which simulated instant a command takes effect, depends on the machine's scheduling, and the
mission may then meet another situation than in one process (miss a cab, find the doorway
taken). In one process, seed 0 succeeds; served, a run is a fresh draw. So a served run whose
mission does not succeed is run once more, and the first run's failure is reported as a
warning (in pytest's warnings summary) with its reasons, so that a rare failure stays
visible and one that repeats fails the test.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
CHALLENGE = ROOT / "examples" / "elevator_challenge"


@dataclass
class ServedRun:
    run: subprocess.CompletedProcess
    served: dict[str, Any]
    report: dict[str, Any]
    wall: float
    attempts: int


def env() -> dict[str, str]:
    out = dict(os.environ)
    out["PYTHONPATH"] = os.pathsep.join([str(ROOT), out.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return out


def _read(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text())
    except (OSError, ValueError):
        return {}


def why(run: subprocess.CompletedProcess, report: dict[str, Any],
        served: dict[str, Any]) -> str:
    """One paragraph on a served run that did not succeed: the outcome, its replans, how late
    the server was and the last things said."""
    replans = "; ".join(f"{r['time']:.0f} s {r['reason']}" for r in report.get("replan_reasons", []))
    said = served.get("transcript", [])[-6:]
    return (f"{run.stdout.strip().splitlines()[0] if run.stdout.strip() else run.stderr[-400:]}"
            f" | replans: {replans or 'none'} | server late steps "
            f"{served.get('late_steps')} of {served.get('steps')} | last said: {said}")


def serve_and_run(tmp_path: Path, serve_args: list[str], run_args: list[str],
                  ok: Callable[[subprocess.CompletedProcess], bool], attempts: int = 2,
                  environ: dict[str, str] | None = None) -> ServedRun:
    """``cogarch sim CHALLENGE --seed 0 *serve_args`` served, ``cogarch run CHALLENGE
    *run_args`` run against it; again (at most ``attempts`` runs in all) while ``ok(run)`` is
    False, each failure but the last reported as a warning. The server must exit cleanly.
    ``environ``: both processes' environment (default :func:`env`)."""
    environ = env() if environ is None else environ
    for attempt in range(1, attempts + 1):
        base = tmp_path / f"attempt_{attempt}"
        served_dir, mission_dir = base / "served", base / "mission"
        server = subprocess.Popen(
            [sys.executable, "-m", "cogarch", "sim", str(CHALLENGE), *serve_args, "--seed", "0",
             "--time-limit", "900", "--out", str(served_dir)],
            env=environ, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        try:
            started = time.monotonic()
            run = subprocess.run(
                [sys.executable, "-m", "cogarch", "run", str(CHALLENGE), *run_args, "--quiet",
                 "--out", str(mission_dir)],
                env=environ, capture_output=True, text=True, timeout=1200)
            wall = time.monotonic() - started
        finally:
            server.send_signal(signal.SIGTERM)
            log, _ = server.communicate(timeout=60)
        assert server.returncode == 0, log
        served = _read(served_dir / "served.json")
        report = _read(mission_dir / "report.json")
        result = ServedRun(run, served, report, wall, attempt)
        if ok(run) or attempt == attempts:
            return result
        warnings.warn(f"served elevator run {attempt} of {attempts} did not succeed (run "
                      f"again): {why(run, report, served)}", stacklevel=2)
    raise AssertionError("unreachable")
