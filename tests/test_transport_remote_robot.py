"""The robot and its clock across processes (in-process bus): sensing, commands, shared time."""

from __future__ import annotations

import math
import time

import pytest

from cogarch.runtime import Runtime
from cogarch.sim.adapter import make_sim_runtime
from cogarch.sim.scenario import parse_scenario
from cogarch.transport.bus import InProcessBus, InProcessNetwork, TransportError
from cogarch.transport.remote_robot import RemoteRobot, RobotFeed
from cogarch.transport.shared_clock import ClockPublisher, FollowedClock, PacedClock

HALL = """
map:
  rooms: [[0, 0, 8, 3]]
robot:
  start: [1.0, 1.5, 0.0]
people_sensor: {fov_deg: 360, position_noise: 0.0, miss_rate: 0.0}
people:
  - {id: dora, position: [3.0, 1.5, 3.1416], mood: positive}
"""


@pytest.fixture()
def network() -> InProcessNetwork:
    return InProcessNetwork()


def test_people_and_laser_reach_the_other_process_and_commands_come_back(
        network: InProcessNetwork) -> None:
    runtime, world = make_sim_runtime(parse_scenario(HALL))
    runtime.add(RobotFeed(InProcessBus("main", network), streams=("people", "laser"),
                          controllers=["tracker"]))
    runtime.activate("robot_feed")
    remote = RemoteRobot(InProcessBus("tracker", network), "main")
    runtime.run(duration=0.1)
    (person,) = remote.people_observations()
    assert person.frame == "base_link" and person.mood == "positive" and person.facing_robot
    assert person.position[0] == pytest.approx(2.0, abs=0.05)
    assert remote.people_observations() == []  # each frame is handed out once
    scan = remote.laser_scan()
    assert scan is not None and len(scan.ranges) > 0
    assert math.isinf(max(scan.ranges)) or max(scan.ranges) <= scan.range_max
    assert remote.radius == pytest.approx(world.robot.radius)
    remote.send_velocity(0.2, 0.0)
    runtime.run(duration=1.0)
    assert world.robot.pose[0] > 1.05  # the command reached the simulated base


def test_unknown_stream_is_rejected() -> None:
    with pytest.raises(ValueError, match="unknown stream"):
        RobotFeed(InProcessBus("x", InProcessNetwork()), streams=("sonar",))


def test_followed_clock_runs_a_runtime_on_the_publishers_time(network: InProcessNetwork) -> None:
    main = Runtime()
    main.add(ClockPublisher(InProcessBus("main", network), rate_hz=20.0))
    main.activate("clock_publisher")
    clock = FollowedClock(InProcessBus("tracker", network), "main", stall_timeout=0.2)
    main.run(duration=1.0)
    assert clock.started and clock.now() == pytest.approx(0.95)
    clock.wait_until(0.5)  # already there: returns at once
    with pytest.raises(TransportError, match="did not advance"):
        clock.wait_until(2.0)


def test_followed_clock_reports_its_source_leaving(network: InProcessNetwork) -> None:
    bus = InProcessBus("main", network)
    clock = FollowedClock(InProcessBus("tracker", network), "main")
    bus.close()
    with pytest.raises(TransportError, match="left the network"):
        clock.wait_until(1.0)


def test_paced_clock_runs_simulated_time_at_its_speed() -> None:
    clock = PacedClock(speed=10.0)
    started = time.monotonic()
    clock.wait_until(0.5)
    assert clock.now() == 0.5
    assert 0.04 <= time.monotonic() - started < 0.5
    with pytest.raises(ValueError, match="speed"):
        PacedClock(speed=0)
