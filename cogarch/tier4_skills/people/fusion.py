"""Fusion of person boxes, face boxes and moods into people of one image."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from cogarch.tier4_skills.people.mood_detector import MoodReading
from cogarch.tier4_skills.people.person_detector import Box, Detection


@dataclass(frozen=True)
class PersonDetection:
    """One person in one image, with the face and mood when a face was found.

    Attributes:
        box: person box (x1, y1, x2, y2) in pixels.
        score: detector score in [0, 1].
        face: the face box, or None when no face was associated (the mood is then unknown).
        face_score: the face detector's confidence in [0, 1], when it gives one.
        mood: the face's mood, or None without a face.
        mood_probabilities: probability per mood, with a face.
        emotions: probability per FER expression, with a face.
        position: torso point (x forward, y left, z up, metres) in the camera's body-convention
            frame, when depth gave one.
    """

    box: Box
    score: float
    face: Box | None = None
    mood: str | None = None
    mood_probabilities: dict[str, float] | None = None
    emotions: dict[str, float] | None = None
    position: tuple[float, float, float] | None = None
    face_score: float | None = None

    def to_dict(self) -> dict[str, object]:
        """A JSON-ready dict (rounded to what a camera can tell)."""
        return {
            "box": [round(v, 1) for v in self.box],
            "score": round(self.score, 4),
            "face": None if self.face is None else [round(v, 1) for v in self.face],
            "face_score": None if self.face_score is None else round(self.face_score, 3),
            "mood": self.mood,
            "mood_probabilities": None if self.mood_probabilities is None else
            {k: round(v, 4) for k, v in self.mood_probabilities.items()},
            "emotions": None if self.emotions is None else
            {k: round(v, 4) for k, v in self.emotions.items()},
            "position": None if self.position is None else [round(v, 3) for v in self.position],
        }


def head_region(box: Box, head_fraction: float = 0.5, widen: float = 0.1) -> Box:
    """Where a person box's face can be: its top ``head_fraction``, a little wider."""
    x1, y1, x2, y2 = box
    margin = (x2 - x1) * widen
    return (x1 - margin, y1, x2 + margin, y1 + (y2 - y1) * head_fraction)


def face_search_region(box: Box, head_fraction: float = 0.5,
                       max_face: float | None = None) -> Box:
    """Where to look for the face of a person box: every face whose centre is in the head
    region (the rule :func:`face_belongs_to` matches by) fits whole in it.

    The head region grows by half the largest face wanted (``max_face`` pixels, default the
    person's width) on every side; a face detector needs the whole face in the image it reads,
    so a head-and-shoulders close-up, whose face fills the top of the box, is searched whole.
    """
    hx1, hy1, hx2, hy2 = head_region(box, head_fraction)
    half = 0.5 * (box[2] - box[0] if max_face is None else max_face)
    return (hx1 - half, hy1 - half, hx2 + half, hy2 + half)


def face_belongs_to(face: Box, person: Box, head_fraction: float = 0.5) -> float:
    """How well a face fits a person box: the share of the face inside its head region.

    0 when the face's centre is outside the head region or the face is wider than the person.
    """
    hx1, hy1, hx2, hy2 = head_region(person, head_fraction)
    fx1, fy1, fx2, fy2 = face
    cx, cy = (fx1 + fx2) / 2, (fy1 + fy2) / 2
    if not (hx1 <= cx <= hx2 and hy1 <= cy <= hy2) or fx2 - fx1 > hx2 - hx1:
        return 0.0
    inter = max(0.0, min(fx2, hx2) - max(fx1, hx1)) * max(0.0, min(fy2, hy2) - max(fy1, hy1))
    area = (fx2 - fx1) * (fy2 - fy1)
    return inter / area if area > 0 else 0.0


def fuse(people: Sequence[Detection], faces: Sequence[Box],
         moods: Sequence[MoodReading] | None = None, *, head_fraction: float = 0.5,
         faces_make_people: bool = False, face_only_score: float = 0.5,
         image_size: tuple[int, int] | None = None,
         face_scores: Sequence[float | None] | None = None) -> list[PersonDetection]:
    """Associate faces (and their moods) with person boxes, one face per person at most.

    Pairs are taken best fit first; a person left without a face has no mood (the tracker
    makes it neutral until a mood is seen).

    Args:
        people: person boxes.
        faces: face boxes.
        moods: the reading of each face (same order), or None.
        head_fraction: top share of a person box where its face may be.
        faces_make_people: a face outside every person box becomes a person (for close-ups
            where the body is cut off), with a box grown from the face.
        face_only_score: the score of such a person.
        image_size: (width, height) to clip grown boxes to.
        face_scores: the face detector's confidence of each face (same order), or None.

    Raises:
        ValueError: ``moods`` does not have one reading per face.
    """
    if moods is not None and len(moods) != len(faces):
        raise ValueError(f"{len(moods)} mood readings for {len(faces)} faces")
    pairs = sorted(((fit, -faces[j][1], i, j) for i, person in enumerate(people)
                    for j, face in enumerate(faces)
                    if (fit := face_belongs_to(face, person.box, head_fraction)) > 0),
                   reverse=True)
    face_of: dict[int, int] = {}
    used: set[int] = set()
    for _, _, i, j in pairs:
        if i not in face_of and j not in used:
            face_of[i] = j
            used.add(j)

    def with_face(box: Box, score: float, j: int | None) -> PersonDetection:
        if j is None:
            return PersonDetection(box, score)
        reading = moods[j] if moods is not None else None
        return PersonDetection(box, score, face=faces[j],
                               face_score=face_scores[j] if face_scores is not None else None,
                               mood=reading.mood if reading else None,
                               mood_probabilities=reading.probabilities if reading else None,
                               emotions=reading.emotions if reading else None)

    fused = [with_face(p.box, p.score, face_of.get(i)) for i, p in enumerate(people)]
    if faces_make_people:
        for j, face in enumerate(faces):
            if j not in used:
                fused.append(with_face(_body_from_face(face, image_size), face_only_score, j))
    return fused


def _body_from_face(face: Box, image_size: tuple[int, int] | None) -> Box:
    # A standing adult is about 7 heads tall and 2-3 heads wide.
    x1, y1, x2, y2 = face
    w, h = x2 - x1, y2 - y1
    box = (x1 - w, y1 - 0.3 * h, x2 + w, y1 + 7 * h)
    if image_size is None:
        return box
    width, height = image_size
    return (max(0.0, box[0]), max(0.0, box[1]), min(float(width), box[2]),
            min(float(height), box[3]))
