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
from cogarch.tier4_skills.people.person_detector import PersonDetector, make_person_detector
from cogarch.tier4_skills.people.projection import (CameraIntrinsics, optical_to_body,
                                                    torso_point)

#: Where faces are searched: in each person's head region (fast), or in the whole frame too.
FACE_SEARCH_MODES = ("people", "frame")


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

    Raises:
        ModelsMissingError: a default detector's weights are not fetched yet.
        ValueError: an unknown face_search mode.
    """

    def __init__(self, person_detector: PersonDetector | None = None,
                 face_detector: HaarFaceDetector | None = None,
                 mood_detector: MoodDetector | None = None, *,
                 models_dir: str | os.PathLike[str] | None = None, face_search: str = "people",
                 head_fraction: float = 0.5, min_face_fraction: float = 0.2,
                 max_face_fraction: float = 0.8, camera_frame: str = "camera_link") -> None:
        if face_search not in FACE_SEARCH_MODES:
            raise ValueError(f"face_search must be one of {FACE_SEARCH_MODES}, got '{face_search}'")
        self.person_detector = person_detector or make_person_detector(
            "ssdlite", models_dir=models_dir)
        self.face_detector = face_detector or HaarFaceDetector()
        self.mood_detector = mood_detector or MoodDetector(models_dir)
        self.face_search = face_search
        self.head_fraction = head_fraction
        self.min_face_fraction = min_face_fraction
        self.max_face_fraction = max_face_fraction
        self.camera_frame = camera_frame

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
        faces: list[tuple[float, float, float, float]] = []
        scores: list[float | None] = []
        searches = [(face_search_region(p.box, self.head_fraction,
                                        self.max_face_fraction * p.width),
                     self.min_face_fraction * p.width, self.max_face_fraction * p.width)
                    for p in people]
        if self.face_search == "frame":
            searches.append((None, None, None))
        for region, smallest, largest in searches:
            for face, score in self._faces(gray, region, smallest, largest):
                if not any(_same_face(face, f) for f in faces):
                    faces.append(face)
                    scores.append(score)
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


def _same_face(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    # Head regions of overlapping people overlap, so one face can be found twice.
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return union > 0 and inter / union > 0.5
