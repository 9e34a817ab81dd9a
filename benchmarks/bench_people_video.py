"""Person recall on video: the network on every third frame with optical-flow following, against
the network on every frame.

Walking videos (cogarch.tier4_skills.people.scenes.walking_video): a real person (the
cameraman or the astronaut, cut out with GrabCut) pasted at a known height on a real
background photo, walking sideways at 1 m/s at 10 fps, turning at the frame's edges; the true
box is known on every frame. A frame counts as found when a box overlaps the true one with
IoU >= 0.5. The default video detector (``FollowingPersonDetector``, what ``cogarch perceive
VIDEO`` uses: the network on every third frame, a far tile on each of its runs, boxes followed
by median flow between) is measured beside the video detector before it (the network on every
frame, a far tile every second frame), in the same run on the same frames.

Limits of these videos: the walker is a rigid cut-out sliding over a still background (no leg
swing, no camera motion, no other people), which optical flow follows more easily than a real
walker; a far person is found only when the far tile over them comes round, so recall over
all frames also counts the frames before the first sighting (reported apart).
"""

from __future__ import annotations

import numpy as np

#: Walker heights (pixels in a 640 x 480 frame; 180 px is 1.7 m at 5 m with fy 525).
HEIGHTS = (120, 150, 180, 240, 300, 400)


def _score(detector, video) -> tuple[list[bool], int]:  # type: ignore[no-untyped-def]
    """Per frame whether the walker was found, and the boxes that matched nobody."""
    from cogarch.tier4_skills.people.scenes import iou

    found, extra = [], 0
    for frame in video:
        boxes = detector.detect(frame.image)
        ok = max((iou(frame.box, d.box) for d in boxes), default=0.0) >= 0.5
        found.append(ok)
        extra += len(boxes) - int(ok)
    return found, extra


def run(quick: bool = False) -> list[dict]:
    import cv2
    import torch

    from bench_perception import _models_cache
    from cogarch.tier4_skills.people.box_following import VIDEO_DETECT_EVERY
    from cogarch.tier4_skills.people.camera_pipeline import video_pipeline
    from cogarch.tier4_skills.people.models import fetch_models
    from cogarch.tier4_skills.people.scenes import walking_video

    torch.set_num_threads(1)
    cv2.setNumThreads(1)
    cache = _models_cache()
    fetch_models(cache)
    videos, frames = (2, 40) if quick else (6, 60)
    # The person detectors of the video pipeline as shipped, and with the network on every
    # frame (detect_every=1: a far tile every second frame, as the video pipeline was before).
    variants = {
        "default": lambda: video_pipeline(models_dir=cache).person_detector,
        "before": lambda: video_pipeline(models_dir=cache, detect_every=1).person_detector,
    }
    # Per variant and height: found flags of every frame of every video, frames to the first
    # sighting of each video, boxes matching nobody.
    results: dict[str, dict[int, tuple[list[bool], list[bool], list[int], int]]] = {
        name: {} for name in variants}
    for height in HEIGHTS:
        for seed in range(videos):
            video = walking_video(height, frames, seed=seed)
            for name, make in variants.items():
                found, extra = _score(make(), video)
                first = found.index(True) if any(found) else len(found)
                every, since, firsts, extras = results[name].get(height, ([], [], [], 0))
                results[name][height] = (every + found, since + found[first:],
                                         firsts + [first], extras + extra)
    rows: list[dict] = []

    def recall(flags: list[bool]) -> float:
        return float(np.mean(flags)) if flags else 0.0

    for height in HEIGHTS:
        every, since, firsts, extra = results["default"][height]
        b_every, b_since, b_firsts, b_extra = results["before"][height]
        target = height >= 150
        rows.append({"benchmark": f"video, walker {height} px tall: recall from the first "
                                  f"sighting on, network every {VIDEO_DETECT_EVERY}rd frame + "
                                  f"optical flow ({videos} videos x {frames} frames, IoU >= 0.5)",
                     "measured": round(recall(since), 3), "unit": "recall",
                     "target": ">= 0.9" if target else "(reported)",
                     "passed": recall(since) >= 0.9 if target else True,
                     "reference": f"network on every frame (before) {recall(b_since):.3f}; "
                                  f"over all frames {recall(every):.3f} (before "
                                  f"{recall(b_every):.3f}); frames to the first sighting "
                                  f"{firsts} (before {b_firsts}); boxes matching nobody "
                                  f"{extra} (before {b_extra})"})
    return rows
