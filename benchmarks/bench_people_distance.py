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


def _share_runs(detector, runs: dict) -> None:  # type: ignore[no-untyped-def]
    """Let detectors of one run share the network's output on the same tile of the same image
    (the network is deterministic), so that the modes cost only the runs that differ."""
    network = detector._run

    def run(image, tile):  # type: ignore[no-untyped-def]
        key = (id(image), tuple(round(v) for v in tile), detector.score_threshold)
        if key not in runs:
            runs[key] = network(image, tile)
        return runs[key]

    detector._run = run


def run(quick: bool = False) -> list[dict]:
    import cv2
    import torch

    from bench_perception import _models_cache
    from cogarch.tier4_skills.people.models import fetch_models
    from cogarch.tier4_skills.people.person_detector import SSDLitePersonDetector
    from cogarch.tier4_skills.people.scenes import (HELD_OUT_BACKGROUNDS, PEOPLE_FREE,
                                                    sample_photo, scenes)

    torch.set_num_threads(1)
    cv2.setNumThreads(1)
    cache = _models_cache()
    fetch_models(cache)
    per_height = 8 if quick else 30
    frames = list(scenes(HEIGHTS, per_height, seed=0))
    # Scenes nothing was tuned on: another seed (places, people) and other backgrounds.
    targets = tuple(h for h in HEIGHTS if h >= 150)
    held_out = list(scenes(targets, per_height, seed=1, backgrounds=HELD_OUT_BACKGROUNDS))
    negatives = [sample_photo(name) for name in PEOPLE_FREE]
    rows: list[dict] = []
    results = {}
    # off: the detector before the far pass; no re-read: the far pass as it was before cut
    # boxes were read again; all: the detector now.
    modes = {"off": {"far_search": "off"}, "no re-read": {"max_rereads": 0}, "all": {}}
    runs: dict = {}
    for mode, options in modes.items():
        detector = SSDLitePersonDetector(cache, **options)
        _share_runs(detector, runs)
        recall, extra = recall_by_height(detector, frames)
        held, held_extra = recall_by_height(detector, held_out)
        false = sum(len(detector.detect(image)) for image in negatives)
        results[mode] = (recall, extra, false, held, held_extra)
    old, plain, new = results["off"], results["no re-read"], results["all"]
    for height in HEIGHTS:
        target = ">= 0.9" if height >= 150 else "(reported)"
        rows.append({"benchmark": f"person recall at {height} px tall, 640x480 "
                                  f"({per_height} scenes, IoU >= 0.5)",
                     "measured": round(new[0][height], 3), "unit": "recall", "target": target,
                     "passed": new[0][height] >= 0.9 if height >= 150 else True,
                     "reference": f"without the far pass (the detector before): "
                                  f"{old[0][height]:.3f}; far pass without re-reading cut "
                                  f"boxes: {plain[0][height]:.3f}"})
    for height in targets:
        rows.append({"benchmark": f"held-out scenes (other backgrounds, seed 1): person recall "
                                  f"at {height} px tall ({per_height} scenes)",
                     "measured": round(new[3][height], 3), "unit": "recall", "target": ">= 0.9",
                     "passed": new[3][height] >= 0.9,
                     "reference": f"without the far pass {old[3][height]:.3f}; without "
                                  f"re-reading {plain[3][height]:.3f}"})
    rows.append({"benchmark": f"false detections on the {len(negatives)} people-free sample "
                              "photos", "measured": new[2], "unit": "boxes",
                 "target": "<= without the far pass", "passed": new[2] <= old[2],
                 "reference": f"without the far pass {old[2]}, without re-reading {plain[2]}; "
                              f"boxes matching nobody in the scenes {new[1]} (before {old[1]}, "
                              f"without re-reading {plain[1]}), in the held-out scenes "
                              f"{new[4]} (before {old[4]}, without re-reading {plain[4]})"})
    return rows
