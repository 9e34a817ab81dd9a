"""The real people pipeline on the simulated camera's frames: recall against distance.

``python benchmarks/run.py --only bench_sim_camera [--quick]``. One person (each cut-out in
turn: the astronaut a positive person is drawn with, the cameraman of the neutral and
negative ones) stands in a 12 m x 8 m room at a distance and bearing in the camera's view,
the robot at the room's west end looking east (cogarch.sim.camera, default 640 x 480, 58
degrees, 1.1 m). The camera pipeline (SSDLite, Haar faces, mini-Xception mood, the depth
torso point) runs on each rendered frame with its depth. A person counts as found when a
detection's 3D point is within 0.5 m of their centre; every other detection is a false
one. Mood: the share of found people whose mood the pipeline read, and which.

The reference measured in the same run is the laser scan of the same world (ms per scan),
beside the camera's render time (ms per frame).
"""

from __future__ import annotations

import math
import os
import time
from collections import Counter

#: Distances (m) from the camera, and lateral offsets as a share of the half-width in view.
DISTANCES = (1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0)
BEARINGS = (-0.7, -0.35, 0.0, 0.35, 0.7)


def _room():  # type: ignore[no-untyped-def]
    from cogarch.sim.floor_plan import FloorPlan

    return FloorPlan.from_geometry((-1.0, -4.0, 11.0, 4.0), 0.05, walls=[
        (-1.0, -4.0, 11.0, -4.0, 0.1), (-1.0, 4.0, 11.0, 4.0, 0.1), (10.0, -4.0, 10.0, 4.0, 0.1)])


def measure(models_dir, distances=DISTANCES, bearings=BEARINGS) -> dict:  # type: ignore[no-untyped-def]
    """Recall per (look, distance), false detections, moods read, and what each frame cost."""
    from cogarch.sim.camera import Figure, SimCamera
    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline

    camera = SimCamera()
    pipeline = CameraPeoplePipeline(models_dir=models_dir)
    plan = _room()
    k = camera.spec.intrinsics()
    tan_half = math.tan(0.5 * camera.spec.hfov)
    found: dict[tuple[str, float], list[bool]] = {}
    moods: dict[str, Counter] = {}
    false = frames = 0
    for look in ("astronaut", "camera"):
        for d in distances:
            for share in bearings:
                y = share * d * tan_half
                frame = camera.render(plan, (0.0, 0.0, 0.0), [Figure(d, y, look)])
                people = pipeline.detect(frame.rgb, frame.depth, k)
                frames += 1
                hit = None
                for person in people:
                    if person.position is None:
                        false += 1
                        continue
                    x, yb = person.position[0], person.position[1]  # camera body frame
                    if hit is None and math.hypot(x - d, yb - y) < 0.5:
                        hit = person
                    else:
                        false += 1
                found.setdefault((look, d), []).append(hit is not None)
                if hit is not None:
                    moods.setdefault(look, Counter())[hit.mood or "none"] += 1
    empty = 0
    for yaw in (-0.4, 0.0, 0.4, math.pi / 2, -math.pi / 2, math.pi):  # no one in the room
        frame = camera.render(plan, (1.0, 0.0, yaw))
        empty += len(pipeline.detect(frame.rgb, frame.depth, k))
    return {"recall": {key: sum(v) / len(v) for key, v in found.items()}, "false": false,
            "frames": frames, "empty_false": empty, "empty_frames": 6, "moods": moods}


def render_cost(repeats: int) -> tuple[float, float]:
    """(ms per camera frame, ms per laser scan) in a room with three people."""
    from cogarch.sim.camera import Figure, SimCamera
    from cogarch.sim.laser import Laser, LaserSpec
    import numpy as np

    camera = SimCamera()
    laser = Laser(LaserSpec(), np.random.default_rng(0))
    plan = _room()
    people = [Figure(2.0, -0.5, "astronaut"), Figure(4.0, 1.0, "camera"), Figure(6.0, 0.0, "camera")]
    bodies = (np.array([2.0, 4.0, 6.0]), np.array([-0.5, 1.0, 0.0]), np.full(3, 0.25))
    camera.render(plan, (0.0, 0.0, 0.0), people)  # compiled, cut-outs segmented
    laser.scan(plan, (0.0, 0.0, 0.0), 0.0, bodies)
    start = time.perf_counter()
    for i in range(repeats):
        camera.render(plan, (0.01 * i, 0.0, 0.0), people)
    render = (time.perf_counter() - start) / repeats
    start = time.perf_counter()
    for i in range(repeats):
        laser.scan(plan, (0.01 * i, 0.0, 0.0), 0.0, bodies)
    scan = (time.perf_counter() - start) / repeats
    return render * 1000.0, scan * 1000.0


def run(quick: bool) -> list[dict]:
    from cogarch.tier4_skills.people.models import models_dir

    load = os.getloadavg()[0]
    render, scan = render_cost(10 if quick else 50)
    rows = [{"benchmark": "sim camera: render one 640 x 480 RGB-D frame (3 people)",
             "measured": render, "unit": "ms", "target": "<= 100 ms (a 5 Hz camera in a 20 % "
             "share of a core)", "passed": render <= 100.0,
             "reference": f"laser scan of the same world: {scan:.2f} ms; load average {load:.1f}"}]
    result = measure(models_dir(), DISTANCES[::2] if quick else DISTANCES,
                     BEARINGS[::2] if quick else BEARINGS)
    for (look, d), recall in sorted(result["recall"].items()):
        rows.append({"benchmark": f"sim camera: {look} found at {d:g} m (recall)",
                     "measured": 100.0 * recall, "unit": "%", "target": "reported",
                     "passed": True, "reference": ""})
    rows.append({"benchmark": "sim camera: false detections per frame with one person",
                 "measured": result["false"] / result["frames"], "unit": "per frame",
                 "target": "reported", "passed": True,
                 "reference": f"empty room: {result['empty_false']} in "
                              f"{result['empty_frames']} frames"})
    for look, counter in sorted(result["moods"].items()):
        rows.append({"benchmark": f"sim camera: moods read on the {look} found",
                     "measured": counter.get("positive", 0), "unit": "positive",
                     "target": "reported", "passed": True, "reference": dict(counter).__repr__()})
    return rows


if __name__ == "__main__":
    from cogarch.tier4_skills.people.models import models_dir

    print(render_cost(20), os.getloadavg())
    r = measure(models_dir())
    for key, v in sorted(r["recall"].items()):
        print(key, f"{100 * v:.0f} %")
    print({k: v for k, v in r.items() if k != "recall"})
