"""The camera people pipeline: image (+ depth) -> people with box, mood and 3D torso point."""

from __future__ import annotations

import os
from dataclasses import replace
from typing import Any

import numpy as np

from cogarch.tier4_skills.people.face_detector import HaarFaceDetector
from cogarch.tier4_skills.people.fusion import PersonDetection, face_search_region, fuse
from cogarch.tier4_skills.people.mood_belief import FACE_SCORE_KEY, FACE_SIZE_KEY
from cogarch.tier4_skills.people.mood_detector import MoodDetector
from cogarch.observations import PersonObservation
from cogarch.tier4_skills.people.person_detector import (Box, PersonDetector,
                                                         make_person_detector)
from cogarch.tier4_skills.people.projection import (CameraIntrinsics, optical_to_body,
                                                    torso_point)

#: Where faces are searched: in each person's head region (fast), or in the whole frame too.
FACE_SEARCH_MODES = ("people", "frame")
#: A face found in the last frame is looked for again round where it was, at sizes from
#: 1 / FACE_TRACK_SCALE to FACE_TRACK_SCALE times its width, in a window FACE_TRACK_MARGIN
#: face widths wider on each side: at 10 fps a walking person's face moves a few pixels and
#: barely changes size, and this costs a small share of a search of the whole head region.
#: The cascade can miss a face in that window that it sees in the head region (where the
#: window starts changes its scan grid): on the benchmark's three walking people it did in
#: 10 of 54 frames. Before the whole head region (40-55 ms a person, against 1-2 ms for the
#: window), the face is looked for once more in a window FACE_TRACK_RETRY_MARGIN wider.
FACE_TRACK_SCALE = 1.25
FACE_TRACK_MARGIN = 0.5
FACE_TRACK_RETRY_MARGIN = 1.0
#: ``face_recheck`` for a video stream (``cogarch perceive VIDEO``): a person whose face is
#: not seen is searched whole every third frame (within 0.3 s at 10 fps).
VIDEO_FACE_RECHECK = 3
#: A person box matches the last frame's person when the boxes overlap at least this much.
FACE_TRACK_IOU = 0.3


class CameraPeoplePipeline:
    """Runs person detection, face detection, mood reading, fusion and the 3D step on a frame.

    Faces are searched round the head region of each person box (wide enough to hold whole
    any face whose centre is in it: fusion matches a face by its centre), scaled to the box (a face is
    ``min_face_fraction`` to ``max_face_fraction`` of the person's width: a head is about
    0.16 m wide, a frontal person's box 0.45-0.8 m), which costs a small fraction of a
    whole-frame search; ``face_search="frame"`` also looks everywhere and turns
    faces outside every person box into people (close-ups where the body is cut off).

    Args:
        person_detector: a person detector; the SSDLite one from ``models_dir`` by default.
        face_detector: a face detector; Haar by default.
        mood_detector: a mood detector; the mini-Xception from ``models_dir`` by default.
        models_dir: the models cache for the default detectors.
        face_search: one of FACE_SEARCH_MODES.
        head_fraction: top share of a person box where its face may be.
        min_face_fraction: smallest face width, as a share of the person box width.
        max_face_fraction: largest face width, as a share of the person box width.
        camera_frame: the graph frame of the camera body (x forward); observations are in it.
        face_recheck: for a video stream, frames between whole searches of a person's head
            region (None: every frame, as for unrelated still images). In between, a face
            seen in the last frame is looked for only round where it was (see
            :data:`FACE_TRACK_SCALE`; lost, the whole region is searched at once), and a
            person whose face was not seen (turned away) is not searched. 3 at 10 fps: a
            person turning round is read within 0.3 s, and the face search costs a fraction.

    Raises:
        ModelsMissingError: a default detector's weights are not fetched yet.
        ValueError: an unknown face_search mode.
    """

    def __init__(self, person_detector: PersonDetector | None = None,
                 face_detector: HaarFaceDetector | None = None,
                 mood_detector: MoodDetector | None = None, *,
                 models_dir: str | os.PathLike[str] | None = None, face_search: str = "people",
                 head_fraction: float = 0.5, min_face_fraction: float = 0.2,
                 max_face_fraction: float = 0.8, camera_frame: str = "camera_link",
                 face_recheck: int | None = None) -> None:
        if face_search not in FACE_SEARCH_MODES:
            raise ValueError(f"face_search must be one of {FACE_SEARCH_MODES}, got '{face_search}'")
        if face_recheck is not None and (int(face_recheck) != face_recheck or face_recheck < 1):
            raise ValueError(f"face_recheck must be None or a whole number >= 1, "
                             f"got {face_recheck}")
        self.person_detector = person_detector or make_person_detector(
            "ssdlite", models_dir=models_dir)
        self.face_detector = face_detector or HaarFaceDetector()
        self.mood_detector = mood_detector or MoodDetector(models_dir)
        self.face_search = face_search
        self.head_fraction = head_fraction
        self.min_face_fraction = min_face_fraction
        self.max_face_fraction = max_face_fraction
        self.camera_frame = camera_frame
        self.face_recheck = face_recheck
        # The last frame's people: (person box, face box or None, frames since a whole search).
        self._last: list[tuple[Box, Box | None, int]] = []

    def detect(self, image: np.ndarray, depth: np.ndarray | None = None,
               intrinsics: CameraIntrinsics | None = None) -> list[PersonDetection]:
        """People in an RGB uint8 frame.

        Args:
            image: RGB uint8 (H, W, 3).
            depth: depth in metres (NaN unknown) registered to ``image``, or None.
            intrinsics: the camera intrinsics, needed with ``depth``.

        Raises:
            ValueError: depth without intrinsics, or a depth image of another size.
        """
        import cv2

        if depth is not None:
            if intrinsics is None:
                raise ValueError("a depth image needs the camera intrinsics")
            if depth.shape[:2] != image.shape[:2]:
                raise ValueError(f"depth image {depth.shape[1]} x {depth.shape[0]} is not "
                                 f"registered to the {image.shape[1]} x {image.shape[0]} image")
        people = self.person_detector.detect(image)
        gray = cv2.cvtColor(image, cv2.COLOR_RGB2GRAY)
        faces: list[Box] = []
        scores: list[float | None] = []

        def add(found: list[tuple[Box, float | None]]) -> list[tuple[Box, float | None]]:
            for face, score in found:
                if not any(_same_face(face, f) for f in faces):
                    faces.append(face)
                    scores.append(score)
            return found

        previous = self._previous(people)
        memory: list[tuple[Box, Box | None, int]] = []
        for person, (last_face, age) in zip(people, previous):
            found: list[tuple[Box, float | None]] = []
            if last_face is not None:  # seen last frame: look round where it was
                found = add(self._faces(gray, *_track_search(last_face)))
                if not found:
                    found = add(self._faces(gray, *_track_search(last_face,
                                                                FACE_TRACK_RETRY_MARGIN)))
            if not found and (last_face is not None or age >= (self.face_recheck or 1)):
                found = add(self._faces(gray, face_search_region(
                    person.box, self.head_fraction, self.max_face_fraction * person.width),
                    self.min_face_fraction * person.width,
                    self.max_face_fraction * person.width))
                age = 0
            memory.append((person.box, found[0][0] if found else None, age + 1))
        self._last = memory if self.face_recheck is not None else []
        if self.face_search == "frame":
            add(self._faces(gray, None, None, None))
        moods = self.mood_detector.read(gray, faces)
        fused = fuse(people, faces, moods, head_fraction=self.head_fraction,
                     faces_make_people=self.face_search == "frame",
                     image_size=(image.shape[1], image.shape[0]), face_scores=scores)
        if depth is None:
            return fused
        out = []
        for person in fused:
            point = torso_point(depth, person.box, intrinsics)  # type: ignore[arg-type]
            out.append(replace(person, position=None if point is None else optical_to_body(point)))
        return out

    def _previous(self, people: list[Any]) -> list[tuple[Box | None, int]]:
        """For each person, the face seen in the last frame (None) and the frames since their
        head region was searched whole (a large number: search it now); best overlaps first."""
        out: list[tuple[Box | None, int]] = [(None, 1 << 30)] * len(people)
        pairs = sorted(((_iou(p.box, box), i, j) for i, p in enumerate(people)
                        for j, (box, _, _) in enumerate(self._last)), reverse=True)
        taken: set[int] = set()
        for overlap, i, j in pairs:
            if overlap < FACE_TRACK_IOU:
                break
            if out[i][1] == 1 << 30 and j not in taken:
                _, face, age = self._last[j]
                out[i] = (face, age)
                taken.add(j)
        return out

    def _faces(self, gray: np.ndarray, region: Any, smallest: float | None,
               largest: float | None) -> list[tuple[Any, float | None]]:
        scored = getattr(self.face_detector, "detect_scored", None)
        if scored is not None:
            return list(scored(gray, region, min_size=smallest, max_size=largest))
        return [(f, None) for f in self.face_detector.detect(gray, region, min_size=smallest,
                                                             max_size=largest)]

    def observations(self, detections: list[PersonDetection], stamp: float,
                     **extra: Any) -> list[PersonObservation]:
        """The detections that have a 3D point, as observations in the camera frame."""
        return observations_from(detections, self.camera_frame, stamp, **extra)


def video_pipeline(person_detector: PersonDetector | None = None, *,
                   models_dir: str | os.PathLike[str] | None = None,
                   detect_every: int | None = None, face_recheck: int | None = VIDEO_FACE_RECHECK,
                   **options: Any) -> CameraPeoplePipeline:
    """The camera pipeline set up for a video stream, as ``cogarch perceive VIDEO`` runs it.

    The person detector runs on every ``detect_every``-th frame (default
    :data:`~cogarch.tier4_skills.people.box_following.VIDEO_DETECT_EVERY`) and its boxes are
    followed by optical flow between (``FollowingPersonDetector``); faces are followed from
    frame to frame (``face_recheck``). The default detector is SSDLite reading one far tile on
    each of its runs (one every :data:`VIDEO_FAR_INTERVAL` frames with ``detect_every=1``).

    Args:
        person_detector: the detector to run (default: SSDLite from ``models_dir`` as above).
        models_dir: the models cache for the default detectors.
        detect_every: frames per person detector run (1: on every frame, nothing followed).
        face_recheck: see :class:`CameraPeoplePipeline`.
        **options: passed on to :class:`CameraPeoplePipeline`.

    Raises:
        ModelsMissingError: a default detector's weights are not fetched yet.
        ValueError: ``detect_every`` not a whole number >= 1.
    """
    from cogarch.tier4_skills.people.box_following import (VIDEO_DETECT_EVERY,
                                                           FollowingPersonDetector)
    from cogarch.tier4_skills.people.person_detector import VIDEO_FAR_INTERVAL

    every = VIDEO_DETECT_EVERY if detect_every is None else detect_every
    if int(every) != every or every < 1:
        raise ValueError(f"detect_every must be a whole number >= 1, got {every}")
    if person_detector is None:
        person_detector = make_person_detector(
            "ssdlite", models_dir=models_dir, far_search="cycle",
            far_interval=1 if every > 1 else VIDEO_FAR_INTERVAL)
    if every > 1:
        person_detector = FollowingPersonDetector(person_detector, int(every))
    return CameraPeoplePipeline(person_detector, models_dir=models_dir,
                                face_recheck=face_recheck, **options)


def observations_from(detections: list[PersonDetection], frame: str, stamp: float,
                      **extra: Any) -> list[PersonObservation]:
    """People observations (what the tracker reads) from the detections that have a 3D point.

    Args:
        detections: the people of one frame, with ``position`` in ``frame``.
        frame: the camera's body-convention frame in the graph.
        stamp: the frame time.
        **extra: copied into each observation's ``extra``.
    """
    return [PersonObservation(
        position=d.position, frame=frame, stamp=stamp, confidence=d.score,
        mood=d.mood, mood_probabilities=d.mood_probabilities, box=d.box,
        facing_robot=d.face is not None, extra={**extra, **_face_quality(d)})
        for d in detections if d.position is not None]


def _face_quality(detection: PersonDetection) -> dict[str, float]:
    # What the tracker's mood gates read (see mood_belief.MoodGates).
    if detection.face is None:
        return {}
    quality = {FACE_SIZE_KEY: float(min(detection.face[2] - detection.face[0],
                                        detection.face[3] - detection.face[1]))}
    if detection.face_score is not None:
        quality[FACE_SCORE_KEY] = float(detection.face_score)
    return quality


def _track_search(face: Box, margin: float = FACE_TRACK_MARGIN) -> tuple[Box, float, float]:
    # Where, and at which sizes, to look for a face seen in the last frame.
    size = max(face[2] - face[0], face[3] - face[1])
    grow = margin * size
    return ((face[0] - grow, face[1] - grow, face[2] + grow, face[3] + grow),
            size / FACE_TRACK_SCALE, size * FACE_TRACK_SCALE)


def _iou(a: tuple[float, ...], b: tuple[float, ...]) -> float:
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


def _same_face(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    # Head regions of overlapping people overlap, so one face can be found twice.
    return _iou(a, b) > 0.5
