"""End to end over DDS: the simulator served as a ROS 2 robot in one process, a mission with
``--adapter ros2`` in another (loopback, a random domain): the same outcome as in one process."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytest.importorskip("cyclonedds", reason="ROS 2 over DDS needs cyclonedds (the ros extra)")

from served_challenge import env as _env  # noqa: E402
from test_ros2_dds import domain  # noqa: E402

from cogarch.mission_runner import run_mission_on_scenario  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]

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
             *(() if "--use-sim-time" in extra else ("--robot-rate", str(rate))),
             "--time-limit", str(time_limit), "--quiet",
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


@pytest.mark.slow  # ~1 min: a simulator served at 3x, the mission on its /clock
def test_a_mission_on_the_robots_clock_keeps_the_pace_of_a_faster_simulator(
        tmp_path, one_room, to_desk_mission):
    mission, scenario = tmp_path / "mission.yaml", tmp_path / "room.yaml"
    mission.write_text(to_desk_mission)
    scenario.write_text(one_room)
    # Robot time passes 3x while the planner plans (13 s wall at load 12: 40 s of robot time).
    run, served, wall = serve_and_run(tmp_path, mission, scenario, rate=3.0, time_limit=240,
                                      extra=("--use-sim-time",))
    assert run.returncode == 0 and run.stdout.startswith("outcome: succeeded"), \
        run.stdout + run.stderr
    x, y, _ = served["pose"]
    assert abs(x - 4.5) < 0.3 and abs(y - 1.5) < 0.3, served
    summary = json.loads((tmp_path / "mission" / "summary.json").read_text())
    print(f"\non /clock at 3x: {summary.get('sim_time_s', summary.get('time'))} s robot time "
          f"in {wall:.1f} s wall, server late steps {served['late_steps']} of {served['steps']}")


@pytest.mark.slow  # ~6 min on a loaded 2-core machine: the run in one process, then ~240 s
# of the served challenge at real time (twice that if it is run again)
def test_the_elevator_challenge_over_dds_as_in_one_process(tmp_path):
    """The elevator challenge (seed 0) served by ``cogarch sim DIR --ros2`` and run with
    ``cogarch run DIR --robot ros2`` in another process: the same outcome as in one process,
    the robot at the end point on the goal floor in the served world's truth (run once more
    if the mission did not succeed, see tests/served_challenge.py: real time is not
    deterministic)."""
    from served_challenge import serve_and_run, why

    from cogarch.elevator.run import run_challenge

    challenge = ROOT / "examples" / "elevator_challenge"
    alone = run_challenge(challenge, seed=0, figures=False)
    assert alone.success, alone.score.reason
    d = str(domain())
    # --no-camera: this mission reads the served people sensor (people/observations), not
    # frames; rendering them for no reader costs 44-112 ms a frame on a 2-core machine, and a
    # served run's outcome depends on how late its steps are.
    done = serve_and_run(tmp_path, ["--ros2", "--loopback", "--domain-id", d, "--no-camera"],
                         ["--robot", "ros2", "--loopback", "--domain-id", d],
                         ok=lambda run: run.returncode == 0)
    run, wall = done.run, done.wall
    mission_dir = tmp_path / f"attempt_{done.attempts}" / "mission"
    served_dir = tmp_path / f"attempt_{done.attempts}" / "served"
    assert run.returncode == 0, why(run, done.report, done.served) + "\n" + run.stderr[-2000:]
    assert run.stdout.startswith("mission outcome: succeeded"), run.stdout
    report = json.loads((mission_dir / "report.json").read_text())
    served = json.loads((served_dir / "served.json").read_text())
    assert report["mission_outcome"] == alone.report["mission_outcome"] == "succeeded"
    assert report["target_floor_believed"] == alone.report["target_floor_believed"]
    # The truth on the served side: at the end point, on the goal floor, no collision.
    assert served["end_reached"] and served["floor"] == served["target_floor"], served
    assert served["collisions"] == 0
    states = [s["state"] for s in report["states"]]
    print(f"\nelevator over DDS: {report['mission_outcome']} in {report['sim_time_s']:.1f} s "
          f"mission time ({wall:.0f} s wall), in one process {alone.report['sim_time_s']:.1f} s "
          f"({alone.report['wall_time_s']:.0f} s wall); replans {report['replans']} vs "
          f"{alone.report['replans']}; states the same: "
          f"{states == [s['state'] for s in alone.report['states']]}; "
          f"server late steps {served['late_steps']} of {served['steps']}")
