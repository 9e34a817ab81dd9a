"""The distributed example end to end: people tracker in one process, the rest in another."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("zenoh")

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "distributed" / "split_people_tracker.py"


@pytest.mark.slow
def test_remote_people_tracker_feeds_the_social_layer_of_the_main_process() -> None:
    result = subprocess.run([sys.executable, str(EXAMPLE), "--speed", "6"], timeout=120,
                            capture_output=True, text=True)
    summary = json.loads(result.stdout)
    assert result.returncode == 0, (summary, result.stderr)
    assert summary["status"] == "SUCCEEDED" and not summary["failed_components"]
    # The person nodes came from the tracker process, with the mood read from her face ...
    assert "negative" in summary["people_from_tracker"].values()
    # ... and main's social layer kept the negative zone (1.6 m) around her, give or take.
    assert summary["closest_approach_m"] > 1.4


TWO_ROBOTS = EXAMPLE.with_name("two_robots.py")


@pytest.mark.slow
def test_two_robots_and_a_watcher_share_one_network_without_mixing_up() -> None:
    result = subprocess.run([sys.executable, str(TWO_ROBOTS), "--speed", "8"], timeout=180,
                            capture_output=True, text=True)
    summary = json.loads(result.stdout)
    assert result.returncode == 0, (summary, result.stderr)
    robots, watcher = summary["robots"], summary["watcher"]
    assert {r["status"] for r in robots.values()} == {"SUCCEEDED"}
    for robot, mood in (("robot_a", "negative"), ("robot_b", "positive")):
        seen = watcher[robot]
        # The watcher saw each robot's own graph (both are called 'robot'), never the other's.
        assert seen["writer_process"] == robot and "conflict" not in seen["health_seen"]
        assert set(seen["people"].values()) == {mood}
        assert seen["last_pose"][0] == pytest.approx(robots[robot]["end_pose"][0], abs=0.05)
