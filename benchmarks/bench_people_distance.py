"""Person recall against height in pixels (distance), with and without the far-people pass.

Real people (scikit-image's cameraman and astronaut, cut out with GrabCut) are pasted at known
heights onto real background photos at 640 x 480 where a level head camera would see them
(see cogarch.tier4_skills.people.scenes). A person counts as found when a detection overlaps
their true box with IoU >= 0.5. The reference, measured in the same run, is the detector as it
was before the far pass (``far_search="off"``: the 640 x 480 frame squeezed to 300 x 300).
False detections are counted on the people-free sample photos.
"""

from __future__ import annotations

import numpy as np

#: Person heights (pixels in a 640 x 480 frame); 1.7 m at 5 m is about 180 px (fy 525).
HEIGHTS = (60, 90, 120, 150, 180, 240, 300, 400, 480)


def recall_by_height(detector, scenes) -> tuple[dict[int, float], int]:  # type: ignore[no-untyped-def]
    """Recall per person height, and the detections that matched nobody."""
    from cogarch.tier4_skills.people.scenes import iou

    hits: dict[int, list[bool]] = {}
    extra = 0
    for scene in scenes:
        found = detector.detect(scene.image)
        ok = max((iou(scene.box, d.box) for d in found), default=0.0) >= 0.5
        extra += len(found) - int(ok)
        hits.setdefault(scene.height, []).append(ok)
    return {h: float(np.mean(v)) for h, v in hits.items()}, extra


def run(quick: bool = False) -> list[dict]:
    import cv2
    import torch

    from bench_perception import _models_cache
    from cogarch.tier4_skills.people.models import fetch_models
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector
    from cogarch.tier4_skills.people.scenes import PEOPLE_FREE, sample_photo, scenes

    torch.set_num_threads(1)
    cv2.setNumThreads(1)
    cache = _models_cache()
    fetch_models(cache)
    per_height = 8 if quick else 30
    frames = list(scenes(HEIGHTS, per_height, seed=0))
    negatives = [sample_photo(name) for name in PEOPLE_FREE]
    rows: list[dict] = []
    results = {}
    for mode in ("off", "all"):
        detector = SSDLitePersonDetector(cache, far_search=mode)
        recall, extra = recall_by_height(detector, frames)
        false = sum(len(detector.detect(image)) for image in negatives)
        results[mode] = (recall, extra, false)
    old, new = results["off"], results["all"]
    for height in HEIGHTS:
        target = ">= 0.9" if height >= 150 else "(reported)"
        rows.append({"benchmark": f"person recall at {height} px tall, 640x480 "
                                  f"({per_height} scenes, IoU >= 0.5)",
                     "measured": round(new[0][height], 3), "unit": "recall", "target": target,
                     "passed": new[0][height] >= 0.9 if height >= 150 else True,
                     "reference": f"without the far pass (the detector before): "
                                  f"{old[0][height]:.3f}"})
    rows.append({"benchmark": f"false detections on the {len(negatives)} people-free sample "
                              "photos", "measured": new[2], "unit": "boxes",
                 "target": "<= without the far pass", "passed": new[2] <= old[2],
                 "reference": f"without the far pass {old[2]}; boxes matching nobody in the "
                              f"scenes {new[1]} (before {old[1]})"})
    return rows
