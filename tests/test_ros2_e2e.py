"""End to end over DDS: the simulator served as a ROS 2 robot in one process, a mission with
``--adapter ros2`` in another (loopback, a random domain): the same outcome as in one process."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds", reason="ROS 2 over DDS needs cyclonedds (the ros extra)")

from test_ros2_dds import domain  # noqa: E402

from cogarch.mission_runner import run_mission_on_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


def serve_and_run(tmp_path: Path, mission: Path, scenario: Path, rate: float,
                  time_limit: float, extra: tuple[str, ...] = (), d: int | None = None
                  ) -> tuple[subprocess.CompletedProcess, dict, float]:
    """Serve ``scenario`` on DDS, run ``mission`` against it in a second process; returns the
    mission's process, the server's served.json and the mission's wall seconds."""
    d = str(domain() if d is None else d)
    served = tmp_path / "served"
    server = subprocess.Popen(
        [sys.executable, "-m", "cogarch", "sim", str(scenario), "--ros2", "--loopback",
         "--domain-id", d, "--rate", str(rate), "--time-limit", str(10 * time_limit),
         "--out", str(served)],
        env=_env(), stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    try:
        started = time.monotonic()
        run = subprocess.run(
            [sys.executable, "-m", "cogarch", "mission", str(mission), "--scenario",
             str(scenario), "--adapter", "ros2", "--loopback", "--domain-id", d,
             "--robot-rate", str(rate), "--time-limit", str(time_limit), "--quiet",
             "--out", str(tmp_path / "mission"), *extra],
            env=_env(), capture_output=True, text=True, timeout=60 + 4 * time_limit / rate)
        wall = time.monotonic() - started
    finally:
        server.send_signal(signal.SIGTERM)
        log, _ = server.communicate(timeout=30)
    assert server.returncode == 0, log
    return run, json.loads((served / "served.json").read_text()), wall


@pytest.mark.slow  # ~70 s on a loaded 2-core machine: two processes start, plan and drive 3.5 m
def test_a_mission_over_dds_reaches_its_goal_as_in_one_process(tmp_path, one_room,
                                                               to_desk_mission):
    mission, scenario = tmp_path / "mission.yaml", tmp_path / "room.yaml"
    mission.write_text(to_desk_mission)
    scenario.write_text(one_room)
    alone = run_mission_on_scenario(mission, scenario, seed=0, figures=False)
    assert alone.success, alone.reason

    from cogarch.ros.dds import DdsNode

    d = domain()
    viewer = DdsNode(d, loopback=True)  # what RViz would see of the mission's outputs
    plans = viewer.reader("plan", "nav_msgs/msg/Path")
    costmaps = viewer.reader("global_costmap/costmap", "nav_msgs/msg/OccupancyGrid", "latched")
    try:
        run, served, wall = serve_and_run(tmp_path, mission, scenario, rate=1.0,
                                          time_limit=60, d=d)
        seen_plans, seen_costmaps = plans.take(), costmaps.take()
    finally:
        viewer.close()
    assert seen_plans and len(seen_plans[-1].poses) > 2
    assert seen_costmaps and seen_costmaps[-1].header.frame_id == "map"
    assert run.returncode == 0, run.stdout + run.stderr
    assert run.stdout.startswith("outcome: succeeded"), run.stdout
    summary = json.loads((tmp_path / "mission" / "summary.json").read_text())
    assert summary["outcome"] == alone.outcome
    # The robot is at the desk in the served world (ground truth) and in the mission's belief.
    x, y, _ = served["pose"]
    assert abs(x - 4.5) < 0.3 and abs(y - 1.5) < 0.3, served
    assert abs(summary["robot_pose"][0] - x) < 0.05 and abs(summary["robot_pose"][1] - y) < 0.05
    assert abs(alone.world.robot.x - x) < 0.3
    assert served["collisions"] == 0 and served["commands"] > 10
    assert not (tmp_path / "mission" / "metrics.json").exists()  # no ground truth on that side
