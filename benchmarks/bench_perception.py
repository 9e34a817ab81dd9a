"""People perception speed, single thread: SSDLite person detector, mood net, the whole pipeline.

The video pipeline's recall on walking people is measured by bench_people_video.py.
"""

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


def _three_people_video(frames: int) -> list[np.ndarray]:
    """640 x 480 frames of three astronauts (the middle one mirrored) walking side by side,
    4 px a frame to the right and back (an 80-px stretch), so the boxes really move."""
    import cv2
    from skimage import data

    person = data.astronaut()[:, :380]
    widths = (170, 160, 170)
    smalls = [cv2.resize(person, (w, round(512 * w / 380)), interpolation=cv2.INTER_AREA)
              for w in widths]
    out = []
    for k in range(frames):
        phase = (4 * k) % 160
        x = 10 + (phase if phase <= 80 else 160 - phase)
        frame = np.full((480, 640, 3), 200, dtype=np.uint8)
        for i, small in enumerate(smalls):
            frame[480 - small.shape[0]:, x:x + small.shape[1]] = small[:, ::-1] if i == 1 else small
            x += small.shape[1] + 15
        out.append(frame)
    return out


def _video_pipeline(cache: Path, *, detect_every: int | None = None,  # type: ignore[no-untyped-def]
                    mood_backend: str = "opencv"):
    """The video pipeline as shipped (camera_pipeline.video_pipeline) with this many frames
    per person network run (None: its default), and the detector that runs the network."""
    from cogarch.tier4_skills.people.camera_pipeline import video_pipeline
    from cogarch.tier4_skills.people.mood_detector import MoodDetector

    pipeline = video_pipeline(models_dir=cache, detect_every=detect_every,
                              mood_detector=MoodDetector(cache, backend=mood_backend))
    detector = pipeline.person_detector
    return pipeline, getattr(detector, "detector", detector)


def _mean_over_sweeps(pipeline, network, frames: list[np.ndarray],  # type: ignore[no-untyped-def]
                      sweeps: int) -> tuple[float, float, dict[str, float]]:
    """Mean CPU and wall seconds per frame of a video pipeline over whole far sweeps (a sweep
    spans the frames in which every far tile is read once), and the mean CPU seconds per frame
    of each stage (person network with its tiles, box following, face search, moods)."""
    detector = pipeline.person_detector
    stages = {"person network": 0.0, "face search": 0.0, "moods": 0.0}
    if detector is not network:
        stages["box following"] = 0.0
    # Each stage's CPU time, read round the pipeline's own calls (instance attributes, so
    # nothing outside this pipeline is touched). The following stage is the outer detector's
    # time less the network's.
    for stage, owner, name in (("person network", network, "detect"),
                               ("box following", detector, "detect"),
                               ("face search", pipeline, "_faces"),
                               ("moods", pipeline.mood_detector, "read")):
        if stage not in stages:
            continue
        def timed(*args, _fn=getattr(owner, name), _stage=stage, **kwargs):  # type: ignore[no-untyped-def]
            started_cpu = time.process_time()
            try:
                return _fn(*args, **kwargs)
            finally:
                stages[_stage] += time.process_time() - started_cpu
        setattr(owner, name, timed)
    per_sweep = len(network.far_tiles(640, 480)) * network.far_interval * getattr(
        detector, "detect_every", 1)
    for k in range(per_sweep):  # warm-up: one whole sweep
        pipeline.detect(frames[k % len(frames)])
    stages.update({k: 0.0 for k in stages})
    n = per_sweep * sweeps
    started_cpu, started = time.process_time(), time.perf_counter()
    for k in range(n):
        pipeline.detect(frames[(per_sweep + k) % len(frames)])
    result = ((time.process_time() - started_cpu) / n, (time.perf_counter() - started) / n,
              {k: v / n for k, v in stages.items()})
    if "box following" in stages:  # the outer detector's time includes the network's
        result[2]["box following"] -= result[2]["person network"]
    return result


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

    # A video stream: the three people walking. The default video pipeline (cogarch perceive
    # VIDEO) runs the person network on every third frame, a far tile on each of its runs,
    # and follows the boxes by optical flow between; the rows after it are the same run's
    # references: the pipeline before (the network on every frame, a far tile every second
    # frame), each change alone, and a network run every second frame. Frames with and
    # without a network run cost differently, so each figure is a mean over whole sweeps.
    from cogarch.tier4_skills.people.box_following import VIDEO_DETECT_EVERY

    sweeps = 1 if quick else 3
    video = _three_people_video(160)
    variants: dict[str, dict] = {
        "default": {},
        "before": dict(detect_every=1, mood_backend="torch"),
        "before, mood in OpenCV": dict(detect_every=1),
        "following, mood in torch": dict(mood_backend="torch"),
        "network every 2nd frame": dict(detect_every=2),
    }
    measured = {name: _mean_over_sweeps(*_video_pipeline(cache, **options), video, sweeps)
                for name, options in variants.items()}
    load = os.getloadavg()[0]
    video_s, video_wall, video_stages = measured["default"]
    rows.append({"benchmark": f"video pipeline (the default for a video), 640x480, three people "
                              f"walking: person network on every {VIDEO_DETECT_EVERY}rd frame "
                              "with a far tile, boxes followed by optical flow between, faces "
                              "followed, moods in OpenCV's dnn (1 thread, CPU time, mean over "
                              "whole sweeps)",
                 "measured": round(1 / video_s, 1), "unit": "fps", "target": ">= 10 fps",
                 "passed": 1 / video_s >= 10,
                 "reference": f"load average {load:.1f}; wall clock {1 / video_wall:.1f} fps; "
                              f"CPU ms per frame: {_stages_text(video_s, video_stages)}; person "
                              f"network alone at its 300x300 input {person_s * 1e3:.1f} ms"})
    for name, label in (("before", "the video pipeline before: person network on every frame, "
                                   "a far tile every 2nd frame, moods in torch"),
                        ("before, mood in OpenCV", "the same with moods in OpenCV's dnn"),
                        ("following, mood in torch", "the default with moods in torch"),
                        ("network every 2nd frame", "the default with the person network on "
                                                    "every 2nd frame")):
        cpu, wall, stages = measured[name]
        rows.append({"benchmark": f"reference: {label}", "measured": round(1 / cpu, 1),
                     "unit": "fps", "target": "(reported)", "passed": True,
                     "reference": f"wall clock {1 / wall:.1f} fps; CPU ms per frame: "
                                  f"{_stages_text(cpu, stages)}"})

    gray = cv2.cvtColor(frame, cv2.COLOR_RGB2GRAY)
    boxes = [p.face for p in found if p.face is not None]
    mood_s, _ = _median_seconds(lambda: pipeline.mood_detector.read(gray, boxes[:1]), repeats)
    from cogarch.tier4_skills.people.mood_detector import MoodDetector

    in_torch = MoodDetector(cache, backend="torch")
    torch_s, _ = _median_seconds(lambda: in_torch.read(gray, boxes[:1]), repeats)
    rows.append({"benchmark": f"mood network (mini-Xception 64x64, one face, "
                              f"{pipeline.mood_detector.backend} backend, 1 thread, CPU time)",
                 "measured": round(mood_s * 1e3, 2), "unit": "ms", "target": "<= 10 ms",
                 "passed": mood_s <= 0.010,
                 "reference": f"the torch backend on the same face {torch_s * 1e3:.2f} ms"})

    k = CameraIntrinsics(525.0, 525.0, 319.5, 239.5)
    depth = np.full((480, 640), 5.0)
    depth[100:480, 250:390] = 2.5
    box = (200.0, 90.0, 440.0, 480.0)
    depth_s, _ = _median_seconds(lambda: torso_point(depth, box, k), repeats * 10)
    rows.append({"benchmark": "box + depth -> 3D torso point (640x480, CPU time)",
                 "measured": round(depth_s * 1e3, 3), "unit": "ms", "target": "<= 2 ms",
                 "passed": depth_s <= 0.002})
    return rows
