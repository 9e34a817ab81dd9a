"""People perception speed, single thread: SSDLite person detector, mood net, the whole pipeline."""

from __future__ import annotations

import os
import statistics
import sys
import time
from pathlib import Path

import numpy as np


def _models_cache() -> Path:
    # The same cache the tests use, so one fetch serves both.
    if os.environ.get("COGARCH_MODELS_DIR"):
        return Path(os.environ["COGARCH_MODELS_DIR"])
    if sys.prefix != sys.base_prefix:
        return Path(sys.prefix) / "cogarch-models"
    from cogarch.tier4_skills.people.models import models_dir

    return models_dir()


def _three_people_frame() -> np.ndarray:
    """640 x 480: three astronauts (scikit-image's photo, the middle one mirrored) in a row."""
    import cv2
    from skimage import data

    person = data.astronaut()[:, :380]
    frame = np.full((480, 640, 3), 200, dtype=np.uint8)
    x = 10
    for i, width in enumerate((200, 190, 200)):
        height = round(512 * width / 380)
        small = cv2.resize(person, (width, height), interpolation=cv2.INTER_AREA)
        frame[480 - height:, x:x + width] = small[:, ::-1] if i == 1 else small
        x += width + 15
    return frame


def _median_seconds(fn, repeats: int) -> tuple[float, float]:  # type: ignore[no-untyped-def]
    """Median CPU seconds and median wall seconds of one call.

    The machine is shared, so wall time also counts the waits for a core. With one thread
    the process's CPU time is the cost itself (any helper thread would only add to it); the
    wall time is reported beside it.
    """
    fn()  # warm-up: first calls allocate
    cpu, wall = [], []
    for _ in range(repeats):
        started_cpu, started = time.process_time(), time.perf_counter()
        fn()
        cpu.append(time.process_time() - started_cpu)
        wall.append(time.perf_counter() - started)
    return statistics.median(cpu), statistics.median(wall)


def _mean_over_sweeps(cache: Path, frame: np.ndarray, interval: int, sweeps: int,
                      face_recheck: int | None = None) -> tuple[float, float, dict[str, float]]:
    """Mean CPU and wall seconds per frame of the cycling pipeline over whole far sweeps, and
    the mean CPU seconds per frame of each stage (person detector, face search, moods)."""
    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline
    from cogarch.tier4_skills.people.person_detector import make_person_detector

    detector = make_person_detector("ssdlite", models_dir=cache, far_search="cycle",
                                    far_interval=interval)
    pipeline = CameraPeoplePipeline(detector, models_dir=cache, face_recheck=face_recheck)
    stages = {"person detector": 0.0, "face search": 0.0, "moods": 0.0}
    # Each stage's CPU time, read round the pipeline's own calls (instance attributes, so
    # nothing outside this pipeline is touched).
    for stage, owner, name in (("person detector", detector, "detect"),
                               ("face search", pipeline, "_faces"),
                               ("moods", pipeline.mood_detector, "read")):
        def timed(*args, _fn=getattr(owner, name), _stage=stage, **kwargs):  # type: ignore[no-untyped-def]
            started_cpu = time.process_time()
            try:
                return _fn(*args, **kwargs)
            finally:
                stages[_stage] += time.process_time() - started_cpu
        setattr(owner, name, timed)
    calls = len(detector.far_tiles(frame.shape[1], frame.shape[0])) * interval
    for _ in range(calls):  # warm-up: one whole sweep
        pipeline.detect(frame)
    stages.update({k: 0.0 for k in stages})
    started_cpu, started = time.process_time(), time.perf_counter()
    for _ in range(calls * sweeps):
        pipeline.detect(frame)
    n = calls * sweeps
    return ((time.process_time() - started_cpu) / n, (time.perf_counter() - started) / n,
            {k: v / n for k, v in stages.items()})


def _stages_text(total: float, stages: dict[str, float]) -> str:
    rest = total - sum(stages.values())
    return ", ".join(f"{k} {v * 1e3:.1f}" for k, v in {**stages, "rest": rest}.items())


def run(quick: bool = False) -> list[dict]:
    import cv2
    import torch
    from skimage import data

    from cogarch.tier4_skills.people.camera_pipeline import CameraPeoplePipeline
    from cogarch.tier4_skills.people.models import fetch_models
    from cogarch.tier4_skills.people.person_detector import (HogPersonDetector,
                                                             make_person_detector)
    from cogarch.tier4_skills.people.projection import CameraIntrinsics, torso_point

    torch.set_num_threads(1)
    cv2.setNumThreads(1)
    cache = _models_cache()
    fetch_models(cache)
    repeats = 5 if quick else 30
    pipeline = CameraPeoplePipeline(models_dir=cache)
    detector = pipeline.person_detector
    rows: list[dict] = []

    square = cv2.resize(data.astronaut(), (300, 300), interpolation=cv2.INTER_AREA)
    hog = HogPersonDetector()
    person_s, person_wall = _median_seconds(lambda: detector.detect(square), repeats)
    hog_s, _ = _median_seconds(lambda: hog.detect(square), max(3, repeats // 5))
    rows.append({"benchmark": "person detection (SSDLite, 300x300 input, 1 thread, CPU time)",
                 "measured": round(1 / person_s, 1), "unit": "fps", "target": ">= 20 fps",
                 "passed": 1 / person_s >= 20,
                 "reference": f"wall clock {1 / person_wall:.1f} fps; HOG fallback on the same "
                              f"image {1 / hog_s:.1f} fps"})

    frame = _three_people_frame()
    found = pipeline.detect(frame)
    faces = sum(p.face is not None for p in found)
    whole_s, whole_wall = _median_seconds(lambda: pipeline.detect(frame), repeats)
    frame_person_s, _ = _median_seconds(lambda: detector.detect(frame), repeats)
    rows.append({"benchmark": f"whole pipeline, 640x480, {len(found)} people / {faces} faces "
                              "(person incl. every far tile + faces + moods + fusion, "
                              "1 thread, CPU time)",
                 "measured": round(1 / whole_s, 1), "unit": "fps", "target": ">= 10 fps",
                 "passed": 1 / whole_s >= 10 and faces == 3,
                 "reference": f"wall clock {1 / whole_wall:.1f} fps; person detector alone on "
                              f"this frame {frame_person_s * 1e3:.1f} ms"})

    # A video stream reads one far tile every VIDEO_FAR_INTERVAL frames in turn (the tracker
    # bridges the sweep). Frames with and without a far tile cost differently, so the figure
    # is the mean over whole sweeps, not a median of single frames.
    from cogarch.tier4_skills.people.person_detector import VIDEO_FAR_INTERVAL

    sweeps = 1 if quick else 3
    track_s, track_wall, track_stages = _mean_over_sweeps(cache, frame, VIDEO_FAR_INTERVAL,
                                                          sweeps, face_recheck=3)
    cycle_s, cycle_wall, cycle_stages = _mean_over_sweeps(cache, frame, VIDEO_FAR_INTERVAL,
                                                          sweeps)
    every_s, _, _ = _mean_over_sweeps(cache, frame, 1, sweeps)
    plain = CameraPeoplePipeline(make_person_detector("ssdlite", models_dir=cache,
                                                      far_search="off"), models_dir=cache)
    plain_s, _ = _median_seconds(lambda: plain.detect(frame), repeats)
    rows.append({"benchmark": f"whole pipeline, 640x480, one far tile every "
                              f"{VIDEO_FAR_INTERVAL} frames, faces followed from frame to "
                              "frame (video stream: far_search='cycle', face_recheck=3; "
                              "1 thread, CPU time, mean over whole sweeps)",
                 "measured": round(1 / track_s, 1), "unit": "fps", "target": ">= 10 fps",
                 "passed": 1 / track_s >= 10,
                 "reference": f"load average {os.getloadavg()[0]:.1f}; wall clock "
                              f"{1 / track_wall:.1f} fps; CPU ms per frame: "
                              f"{_stages_text(track_s, track_stages)}; person detector alone "
                              f"at its 300x300 input {person_s * 1e3:.1f} ms"})
    rows.append({"benchmark": f"the same, each head region searched whole on every frame "
                              f"(face_recheck=None, as before)",
                 "measured": round(1 / cycle_s, 1), "unit": "fps", "target": "(reported)",
                 "passed": True,
                 "reference": f"wall clock {1 / cycle_wall:.1f} fps; CPU ms per frame: "
                              f"{_stages_text(cycle_s, cycle_stages)}; without the far pass "
                              f"{1 / plain_s:.1f} fps; a far tile every frame "
                              f"{1 / every_s:.1f} fps"})

    gray = cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY)
    boxes = [p.face for p in found if p.face is not None]
    mood_s, _ = _median_seconds(lambda: pipeline.mood_detector.read(gray, boxes[:1]), repeats)
    rows.append({"benchmark": "mood network (mini-Xception 64x64, one face, 1 thread, CPU time)",
                 "measured": round(mood_s * 1e3, 2), "unit": "ms", "target": "<= 10 ms",
                 "passed": mood_s <= 0.010})

    k = CameraIntrinsics(525.0, 525.0, 319.5, 239.5)
    depth = np.full((480, 640), 5.0)
    depth[100:480, 250:390] = 2.5
    box = (200.0, 90.0, 440.0, 480.0)
    depth_s, _ = _median_seconds(lambda: torso_point(depth, box, k), repeats * 10)
    rows.append({"benchmark": "box + depth -> 3D torso point (640x480, CPU time)",
                 "measured": round(depth_s * 1e3, 3), "unit": "ms", "target": "<= 2 ms",
                 "passed": depth_s <= 0.002})
    return rows
