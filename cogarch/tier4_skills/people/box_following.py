"""People boxes on a video stream: the person detector on every Nth frame, optical flow between.

The person network is most of a frame's cost (docs/people.md, Speed). Between two of its runs
a person moves a few pixels, so their box is carried over by median flow (Kalal, Mikolajczyk
and Matas, "Forward-Backward Error", ICPR 2010): points on a grid over the body are followed
by pyramidal Lucas-Kanade optical flow to the new frame and back; points that do not come back
to where they started (occluded, on a background edge, on a texture-less patch) are dropped,
and the box moves by the median motion of the rest and scales by the median change of their
pairwise distances. It costs a few milliseconds a frame for every person together.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from cogarch.tier4_skills.people.person_detector import (Box, Detection, PersonDetector,
                                                         _check_image, _clip, _iou)

#: Grid points per side over a box's body region (36 points: 2 ms a person; 100 cost 5x more
#: and followed the benchmark's walkers no better).
FLOW_GRID = 6
#: The body region of a person box, as shares of its width and height (x1, y1, x2, y2): the
#: box's corners and the space between the legs are background, which does not move with them.
BODY_REGION = (0.3, 0.08, 0.7, 0.6)
#: Fewest points that must survive the forward-backward check for a box to be moved.
FLOW_MIN_POINTS = 6
#: Forward-backward error (pixels) a point may always have; above it, only points better
#: than the box's median error are kept (half the points, as median flow does).
FLOW_FB_ERROR = 1.0
#: Lucas-Kanade window side and pyramid levels: levels 0-3 follow motions up to about 40 px
#: a frame (a walker 400 px tall moves 24 px a frame at 10 fps).
FLOW_WINDOW = 11
FLOW_LEVELS = 3
#: A detection and a followed box are the same person when they overlap at least this much.
MATCH_IOU = 0.3
#: Frames between detector runs for a video stream (``cogarch perceive VIDEO``); see
#: docs/people.md, Speed: every third frame makes the network a third of a frame's cost.
VIDEO_DETECT_EVERY = 3


def follow_boxes(previous: np.ndarray, current: np.ndarray,
                 boxes: list[Box]) -> list[Box | None]:
    """Each box of the gray frame ``previous`` moved to the gray frame ``current`` by median
    flow; None where too few points could be followed (the person is lost or hidden)."""
    import cv2

    if not boxes:
        return []
    grid = (np.arange(FLOW_GRID) + 0.5) / FLOW_GRID
    points = []
    for x1, y1, x2, y2 in boxes:
        w, h = x2 - x1, y2 - y1
        xs = x1 + w * (BODY_REGION[0] + (BODY_REGION[2] - BODY_REGION[0]) * grid)
        ys = y1 + h * (BODY_REGION[1] + (BODY_REGION[3] - BODY_REGION[1]) * grid)
        points.append(np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2))
    start = np.concatenate(points).astype(np.float32).reshape(-1, 1, 2)
    options: dict[str, Any] = {"winSize": (FLOW_WINDOW, FLOW_WINDOW), "maxLevel": FLOW_LEVELS,
                               "criteria": (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT,
                                            20, 0.03)}
    ahead, found, _ = cv2.calcOpticalFlowPyrLK(previous, current, start, None, **options)
    back, returned, _ = cv2.calcOpticalFlowPyrLK(current, previous, ahead, None, **options)
    start, ahead = start.reshape(-1, 2), ahead.reshape(-1, 2)
    error = np.linalg.norm(back.reshape(-1, 2) - start, axis=1)
    ok = (found.reshape(-1) == 1) & (returned.reshape(-1) == 1) & np.isfinite(error)
    height, width = current.shape[:2]
    out: list[Box | None] = []
    per_box = FLOW_GRID * FLOW_GRID
    for i, box in enumerate(boxes):
        part = slice(i * per_box, (i + 1) * per_box)
        good, fb = ok[part], error[part]
        if good.sum() < FLOW_MIN_POINTS:
            out.append(None)
            continue
        good &= fb <= max(float(np.median(fb[good])), FLOW_FB_ERROR)
        if good.sum() < FLOW_MIN_POINTS:
            out.append(None)
            continue
        p, q = start[part][good], ahead[part][good]
        dx, dy = np.median(q - p, axis=0)
        a, b = np.triu_indices(len(p), 1)
        before = np.linalg.norm(p[a] - p[b], axis=1)
        after = np.linalg.norm(q[a] - q[b], axis=1)
        spread = before > 1.0
        scale = float(np.median(after[spread] / before[spread])) if spread.any() else 1.0
        cx, cy = (box[0] + box[2]) / 2 + dx, (box[1] + box[3]) / 2 + dy
        hw, hh = (box[2] - box[0]) * scale / 2, (box[3] - box[1]) * scale / 2
        moved = _clip((cx - hw, cy - hh, cx + hw, cy + hh), width, height)
        out.append(moved if moved[2] - moved[0] >= 2 and moved[3] - moved[1] >= 2 else None)
    return out


@dataclass
class _Followed:
    detection: Detection
    unseen: int  # detector runs since the detector last found this person


class FollowingPersonDetector:
    """A person detector for a video stream: runs ``detector`` on every ``detect_every``-th
    frame and follows its boxes by optical flow (:func:`follow_boxes`) on the frames between.
    When the flow loses a box (the person was hidden, or the view jumped), the detector runs
    on that frame at once. Someone who comes into view is found at the next detector run
    (within ``detect_every - 1`` frames).

    On a detector frame, each followed box is matched to the detection it overlaps most
    (IoU >= :data:`MATCH_IOU`), which replaces it. A followed box left unmatched is dropped
    if the detector would have found that person there (``detector.would_find(box)``, e.g.
    a far person's tile was read this frame); otherwise (a far person whose far tile comes
    round only every few frames) it is followed on, for at most ``max_unseen`` detector runs,
    so far people are reported on every frame instead of once a sweep. A detector without
    ``would_find`` is trusted to see everyone on each run.

    The detections' scores are those of the detector run that last found each person.

    Args:
        detector: the person detector (its own state, e.g. the far tiles' cycle, advances
            once per detector run).
        detect_every: frames per detector run (1: every frame, the boxes are the detector's).
        max_unseen: detector runs a followed box may go unconfirmed; default: one sweep of
            the detector's far tiles (``detector.sweep_runs``) or 1.

    Raises:
        ValueError: ``detect_every`` or ``max_unseen`` not a whole number >= 1.
    """

    def __init__(self, detector: PersonDetector, detect_every: int = VIDEO_DETECT_EVERY, *,
                 max_unseen: int | None = None) -> None:
        for name, value in (("detect_every", detect_every), ("max_unseen", max_unseen)):
            if value is not None and (int(value) != value or value < 1):
                raise ValueError(f"{name} must be a whole number >= 1, got {value}")
        self.detector = detector
        self.detect_every = int(detect_every)
        self.max_unseen = max_unseen
        self._followed: list[_Followed] = []
        self._gray: np.ndarray | None = None
        self._since = 0  # frames since the detector last ran
        #: Whether the last call ran the detector (True) or followed the boxes (False).
        self.last_was_detection = False

    def detect(self, image: np.ndarray) -> list[Detection]:
        import cv2

        _check_image(image)
        gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
        followed: list[_Followed] = []
        lost = False
        if self._gray is not None and self._gray.shape == gray.shape:
            moved = follow_boxes(self._gray, gray, [f.detection.box for f in self._followed])
            followed = [_Followed(Detection(box, f.detection.score), f.unseen)
                        for f, box in zip(self._followed, moved) if box is not None]
            lost = len(followed) < len(self._followed)
            due = lost or self._since + 1 >= self.detect_every
        else:
            due = True
        if due:  # a box the flow lost (hidden, or the view changed) is looked for at once
            self._followed = self._merge(followed, self.detector.detect(image),
                                         image.shape[1], image.shape[0])
            self._since = 0
        else:
            self._followed = followed
            self._since += 1
        self.last_was_detection = due
        self._gray = gray
        kept: list[Detection] = []
        for f in sorted(self._followed, key=lambda f: -f.detection.score):
            if all(_iou(f.detection.box, k.box) <= MATCH_IOU for k in kept):
                kept.append(f.detection)
        return kept

    def _merge(self, followed: list[_Followed], found: list[Detection], width: int,
               height: int) -> list[_Followed]:
        pairs = sorted(((_iou(f.detection.box, d.box), i, j) for i, f in enumerate(followed)
                        for j, d in enumerate(found)), reverse=True)
        matched_f: set[int] = set()
        matched_d: set[int] = set()
        for overlap, i, j in pairs:
            if overlap < MATCH_IOU:
                break
            if i not in matched_f and j not in matched_d:
                matched_f.add(i)
                matched_d.add(j)
        out = [_Followed(d, 0) for d in found]
        would_find = getattr(self.detector, "would_find", None)
        limit = self.max_unseen or int(getattr(self.detector, "sweep_runs", 1))
        for i, f in enumerate(followed):
            if i in matched_f or would_find is None or f.unseen + 1 > limit:
                continue
            if not would_find(f.detection.box, width, height):
                out.append(_Followed(f.detection, f.unseen + 1))
        return out
