"""ROS 2 recording: what ``--record`` costs one elevator run, and the bag it writes.

``python benchmarks/run.py --only bench_ros [--quick]``. The same seeded run (the elevator
challenge, seed 0) alternates unrecorded and recorded, ``repeats`` times each, in this
process; the wall-time ratio of the medians is the side-by-side cost. The machine is shared, so
the publisher also times itself (sampling, encoding, writing): its share of the recorded run's
wall time is the direct measure, and the target applies to it and to the median ratio.
"""

from __future__ import annotations

import statistics
import tempfile
import time
from pathlib import Path

CHALLENGE = Path(__file__).resolve().parents[1] / "examples" / "elevator_challenge"


def run(quick: bool) -> list[dict]:
    from cogarch.elevator.run import run_challenge
    from cogarch.ros.session import RosOptions

    repeats = 1 if quick else 3
    plain, recorded, shares = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "elevator.mcap"
        for _ in range(repeats):
            started = time.perf_counter()
            run_challenge(CHALLENGE, seed=0, figures=False)
            plain.append(time.perf_counter() - started)
            started = time.perf_counter()
            result = run_challenge(CHALLENGE, seed=0, figures=False,
                                   ros=RosOptions(record=bag))
            wall = time.perf_counter() - started
            recorded.append(wall)
            publisher = result.runtime.components["ros_publisher"]
            shares.append(100.0 * publisher.wall_time / wall)
            size = bag.stat().st_size
            messages = result.report["ros"]["bag_messages"]
            write_time = publisher.sinks[0].write_time
            publish_time = publisher.wall_time
            sim_time = result.report["sim_time_s"]
    ratio = 100.0 * (statistics.median(recorded) / statistics.median(plain) - 1.0)
    share = statistics.median(shares)
    return [
        {"benchmark": "ros: recording cost, publisher's share of a recorded elevator run",
         "measured": share, "unit": "%", "target": "<= 10 %", "passed": share <= 10.0,
         "reference": f"publisher {publish_time:.2f} s of {recorded[-1]:.1f} s wall"},
        {"benchmark": "ros: recorded vs unrecorded elevator run, wall time (medians)",
         "measured": ratio, "unit": "%", "target": "<= 10 %", "passed": ratio <= 10.0,
         "reference": f"unrecorded {statistics.median(plain):.1f} s, recorded "
                      f"{statistics.median(recorded):.1f} s, {repeats} each"},
        {"benchmark": "ros: MCAP of one elevator run, size",
         "measured": size / 1e6, "unit": "MB", "target": "reported",
         "reference": f"{messages} messages, {sim_time:.0f} s simulated"},
        {"benchmark": "ros: MCAP of one elevator run, time in the writer (mcap, lz4)",
         "measured": write_time, "unit": "s", "target": "reported",
         "reference": f"encoding and sampling included: {publish_time:.2f} s"},
    ]
