"""ROS 2 over DDS: command latency across the loop, scan published -> cmd_vel received.

``python benchmarks/run.py --only bench_ros2 [--quick]``. A robot process (this file run as a
script) publishes a 20 Hz LaserScan on ``rt/scan`` (best effort, as a driver does) and times
each one until a Twist answering it comes back on ``rt/cmd_vel``; this process is the
controller: a :class:`~cogarch.ros.ros2_robot.Ros2Robot` polled in a loop that answers every
new scan with a command computed from it (the nearest return ahead slows the robot). The
answer carries the scan's number in ``angular.z`` so the robot can match them; everything is
timed on the robot's clock alone. The reference, measured in the same run, is the same
controller on the in-process loop: the simulated robot's scan read through its adapter and
the command sent back through it. Loopback DDS on a random domain.

A mission adds its own tick phase on top (the navigation skill ticks at its rate, so a scan
waits up to one tick period before it is used); that is the same in one process and over DDS
and is not part of this figure.
"""

from __future__ import annotations

import json
import math
import os
import random
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _react(scan) -> float:  # noqa: ANN001
    """The controller: slow down for the nearest return ahead."""
    import numpy as np

    ahead = np.asarray(scan.ranges)[len(scan.ranges) // 3: 2 * len(scan.ranges) // 3]
    nearest = float(np.min(ahead)) if len(ahead) else math.inf
    return min(0.3, max(0.0, 0.3 * (nearest - 0.3)))


def robot_side(domain_id: int, count: int, rate_hz: float = 20.0) -> None:
    """The robot: publish ``count`` scans, time each until its command comes back; print
    the latencies (s) as JSON."""
    sys.path.insert(0, str(ROOT))
    import numpy as np

    from cogarch.robot import LaserScan
    from cogarch.ros import conversions as conv
    from cogarch.ros.dds import DdsNode

    node = DdsNode(domain_id, loopback=True)
    scans = node.writer("scan", "sensor_msgs/msg/LaserScan", "sensor_data")
    commands = node.reader("cmd_vel", "geometry_msgs/msg/Twist", "default")
    ranges = np.full(360, 4.0)
    sent: dict[int, float] = {}
    latency: dict[int, float] = {}
    time.sleep(1.0)  # discovery
    period = 1.0 / rate_hz
    next_at = time.perf_counter()
    k = 0
    deadline = time.perf_counter() + count * period + 10.0
    while len(latency) < count and time.perf_counter() < deadline:
        now = time.perf_counter()
        if k < count + 20 and now >= next_at:  # a few spare scans for lost best-effort ones
            scan = LaserScan(ranges, -math.pi, 2 * math.pi / 360, 0.05, 10.0, float(k))
            sent[k] = time.perf_counter()
            scans.write(conv.scan_msg(scan))
            k += 1
            next_at += period
        for twist in commands.take():
            seq = int(round(twist.angular.z))
            if seq in sent and seq not in latency:
                latency[seq] = time.perf_counter() - sent[seq]
        time.sleep(0.0005)
    node.close()
    print(json.dumps(sorted(latency.values())[:count]))


def _in_process(count: int) -> list[float]:
    """The same controller on the in-process loop: scan through the simulated robot's
    adapter, command back through it."""
    from cogarch.sim.adapter import SimulatedRobot
    from cogarch.sim.scenario import parse_scenario
    from cogarch.sim.world import World

    world = World.from_scenario(parse_scenario(
        "map: {rooms: [[0, 0, 6, 3]]}\nrobot: {start: [1.0, 1.5, 0.0]}\n"), 0)
    robot = SimulatedRobot(world)
    out = []
    for _ in range(count):
        world.step(0.05)
        started = time.perf_counter()
        scan = robot.laser_scan()  # the scan is made here: "published" when it exists
        robot.send_velocity(_react(scan), 0.0)
        out.append(time.perf_counter() - started)
    return out


def _p99(values: list[float]) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, int(math.ceil(0.99 * len(ordered))) - 1)]


def run(quick: bool) -> list[dict]:
    import threading

    count = 100 if quick else 400
    domain_id = random.Random(os.getpid()).randint(1, 232)
    stop = threading.Event()
    controller = threading.Thread(target=_controller, args=(domain_id, stop.is_set),
                                  daemon=True)
    controller.start()
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    started = time.perf_counter()
    robot = subprocess.run([sys.executable, __file__, "--robot-side", str(domain_id), str(count)],
                           capture_output=True, text=True, env=env, timeout=120)
    wall = time.perf_counter() - started
    stop.set()
    controller.join(timeout=10)
    if robot.returncode != 0:
        raise RuntimeError(f"the robot process failed: {robot.stderr[-2000:]}")
    dds = json.loads(robot.stdout.strip().splitlines()[-1])
    local = _in_process(count)
    load = os.getloadavg()[0]
    ms = 1000.0
    reference = (f"in-process loop: median {statistics.median(local) * ms:.3f} ms, p99 "
                 f"{_p99(local) * ms:.3f} ms; load average {load:.1f}")
    answered = 100.0 * len(dds) / count
    return [
        {"benchmark": "ros2: scan published -> cmd_vel received over DDS, median",
         "measured": statistics.median(dds) * ms, "unit": "ms",
         "target": "<= 10 ms (a 20 Hz scan's period is 50 ms)",
         "passed": statistics.median(dds) * ms <= 10.0, "reference": reference},
        {"benchmark": "ros2: scan published -> cmd_vel received over DDS, p99",
         "measured": _p99(dds) * ms, "unit": "ms", "target": "<= 50 ms (one scan period)",
         "passed": _p99(dds) * ms <= 50.0, "reference": reference},
        {"benchmark": "ros2: scans answered (best effort: a scan may be lost)",
         "measured": answered, "unit": "%", "target": ">= 95 %", "passed": answered >= 95.0,
         "reference": f"{len(dds)} of {count} scans in {wall:.1f} s"},
        _camera_row(10 if quick else 50),
    ]


def _camera_row(repeats: int) -> dict:
    """What the served simulator's camera costs a frame (cogarch sim --ros2 renders it at
    5 Hz by default), beside the laser scan of the same world."""
    from bench_sim_camera import render_cost

    render, scan = render_cost(repeats)
    return {"benchmark": "ros2: served camera, render one 640 x 480 RGB-D frame",
            "measured": render, "unit": "ms",
            "target": "<= 100 ms (half a 5 Hz camera's period)", "passed": render <= 100.0,
            "reference": f"laser scan: {scan:.2f} ms; load average {os.getloadavg()[0]:.1f}"}


def _controller(domain_id: int, stop) -> None:  # noqa: ANN001
    """The controller process's loop: answer every scan with a command numbered like it
    (the robot numbers its scans by their stamp: 0, 1, 2, ... seconds)."""
    from cogarch.ros import conversions as conv
    from cogarch.ros.dds import DdsNode
    from cogarch.ros.messages import TYPES, seconds
    from cogarch.ros.ros2_robot import Ros2Robot

    node = DdsNode(domain_id, loopback=True)
    robot = Ros2Robot(node)
    scans = robot._readers["scan"]
    try:
        while not stop():
            for msg in scans.take():  # every scan, each answered once
                scan = conv.scan_from_msg(msg)
                twist = TYPES.Twist(linear=TYPES.Vector3(x=_react(scan), y=0.0, z=0.0),
                                    angular=TYPES.Vector3(x=0.0, y=0.0,
                                                          z=float(round(seconds(msg.header.stamp)))))
                robot._cmd_vel.write(twist)
            time.sleep(0.0005)
    finally:
        robot.close()


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "--robot-side":
        robot_side(int(sys.argv[2]), int(sys.argv[3]))
    else:
        sys.exit("usage: python benchmarks/run.py --only bench_ros2")
