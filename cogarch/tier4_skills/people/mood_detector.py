"""Mood from a face: mini-Xception's seven expressions folded into the paper's three moods."""

from __future__ import annotations

import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from cogarch.errors import ConfigError
from cogarch.tier4_skills.people.mood_model import EMOTIONS
from cogarch.observations import MOODS

Box = tuple[float, float, float, float]

#: Expression -> mood, after the paper: pleasant expressions are positive, neutral is neutral,
#: the unpleasant ones are negative.
DEFAULT_MOOD_OF_EMOTION: dict[str, str] = {
    "happy": "positive", "surprise": "positive", "neutral": "neutral",
    "angry": "negative", "disgust": "negative", "fear": "negative", "sad": "negative",
}


#: Where the mood network runs: OpenCV's dnn module (4-5x faster on one thread, the same
#: outputs to 1e-6; needs the onnx package to hand the network over) or torch.
MOOD_BACKENDS = ("opencv", "torch")

#: Pixels the ``fer`` package adds round each (squared) face box before reading it.
FER_OFFSET = 10
#: Border (pixels) ``fer`` pads the image with, so crops at the edge keep their size.
FER_PADDING = 40


@dataclass(frozen=True)
class MoodReading:
    """What one face says: the mood, its probabilities and the seven expression probabilities."""

    mood: str
    probabilities: dict[str, float]
    emotions: dict[str, float]


def check_mood_mapping(mapping: Mapping[str, str]) -> dict[str, str]:
    """Validate an expression -> mood table (every expression mapped to one of MOODS).

    Raises:
        ConfigError: an expression is unknown or missing, or a mood is not one of MOODS.
    """
    for emotion, mood in mapping.items():
        if emotion not in EMOTIONS:
            raise ConfigError(f"unknown expression '{emotion}'; expected one of "
                              f"{', '.join(EMOTIONS)}", key=f"mood_of_emotion.{emotion}")
        if mood not in MOODS:
            raise ConfigError(f"mood must be one of {', '.join(MOODS)}, got '{mood}'",
                              key=f"mood_of_emotion.{emotion}")
    missing = [e for e in EMOTIONS if e not in mapping]
    if missing:
        raise ConfigError(f"expressions without a mood: {', '.join(missing)}",
                          key="mood_of_emotion")
    return dict(mapping)


class MoodDetector:
    """Reads the mood of faces with the ported mini-Xception (FER2013, 64 x 64 gray).

    A mood's probability is the sum of the probabilities of its expressions; the mood read is
    the most probable mood.

    Args:
        models_dir: the models cache (default: $COGARCH_MODELS_DIR or ~/.cache/cogarch/models).
        mood_of_emotion: expression -> mood table (default :data:`DEFAULT_MOOD_OF_EMOTION`).
        face_offset: pixels added on each side of the squared face box before cropping, as
            the ``fer`` package does (its default, 10).
        backend: one of :data:`MOOD_BACKENDS`; "opencv" checks at load that it gives torch's
            outputs (see :func:`~cogarch.tier4_skills.people.mood_model.opencv_net`).

    Raises:
        ModelsMissingError: the weights are not fetched yet.
        ConfigError: a bad ``mood_of_emotion`` table or backend.
        CogarchError: the OpenCV backend without the onnx package, or not matching torch.
    """

    def __init__(self, models_dir: str | os.PathLike[str] | None = None,
                 mood_of_emotion: Mapping[str, str] | None = None,
                 face_offset: int = FER_OFFSET, backend: str = "opencv") -> None:
        from cogarch.tier4_skills.people.models import mood_model_file
        from cogarch.tier4_skills.people.mood_model import load_model, opencv_net

        if backend not in MOOD_BACKENDS:
            raise ConfigError(f"mood backend must be one of {', '.join(MOOD_BACKENDS)}, "
                              f"got '{backend}'", key="backend")

        self.mood_of_emotion = check_mood_mapping(mood_of_emotion or DEFAULT_MOOD_OF_EMOTION)
        if face_offset < 0:
            raise ValueError(f"face_offset must be >= 0 pixels, got {face_offset}")
        self.face_offset = int(face_offset)
        weights = mood_model_file(models_dir)
        self.model = load_model(weights)
        self.backend = backend
        self._net = opencv_net(self.model, weights) if backend == "opencv" else None
        # Column j of the fold matrix sums the expressions of mood j.
        self._fold = np.zeros((len(EMOTIONS), len(MOODS)), dtype=np.float64)
        for i, emotion in enumerate(EMOTIONS):
            self._fold[i, MOODS.index(self.mood_of_emotion[emotion])] = 1.0

    def expressions(self, gray: np.ndarray, faces: Sequence[Box]) -> np.ndarray:
        """(N, 7) expression probabilities of the face boxes in a gray uint8 image."""
        import torch

        from cogarch.tier4_skills.people.mood_model import preprocess_faces

        if not faces:
            return np.zeros((0, len(EMOTIONS)))
        crops = preprocess_faces([face_crop(gray, box, self.face_offset) for box in faces])
        if self._net is not None:
            self._net.setInput(crops)
            return np.asarray(self._net.forward(), dtype=np.float64).reshape(len(faces), -1)
        with torch.inference_mode():
            out = self.model(torch.from_numpy(crops))
        return out.numpy().astype(np.float64)

    def read(self, gray: np.ndarray, faces: Sequence[Box]) -> list[MoodReading]:
        """The mood of each face box in a gray uint8 image."""
        emotions = self.expressions(gray, faces)
        moods = emotions @ self._fold
        readings = []
        for row, mood_row in zip(emotions, moods):
            readings.append(MoodReading(
                mood=MOODS[int(np.argmax(mood_row))],
                probabilities={m: float(p) for m, p in zip(MOODS, mood_row)},
                emotions={e: float(p) for e, p in zip(EMOTIONS, row)}))
        return readings

    def _crop(self, gray: np.ndarray, box: Box) -> np.ndarray:
        return face_crop(gray, box, self.face_offset)


def face_crop(gray: np.ndarray, box: Box, offset: int = 10) -> np.ndarray:
    """The face crop the network was used with in the ``fer`` package.

    The box is made square by lengthening its short side about its centre, grown by
    ``offset`` pixels on every side, and cut from the image padded by :data:`FER_PADDING`
    pixels of the mean of its bottom two rows, so a face at the border keeps its size.

    Raises:
        ValueError: the box is outside the image.
    """
    import cv2

    h, w = gray.shape
    x, y = int(round(box[0])), int(round(box[1]))
    bw, bh = int(round(box[2] - box[0])), int(round(box[3] - box[1]))
    if bw <= 0 or bh <= 0 or x >= w or y >= h or x + bw <= 0 or y + bh <= 0:
        raise ValueError(f"face box {box} is outside the {w} x {h} image")
    if bh > bw:
        x -= (bh - bw) // 2
        bw = bh
    elif bw > bh:
        y -= (bw - bh) // 2
        bh = bw
    fill = float(gray[max(0, h - 2):h].mean())
    padded = cv2.copyMakeBorder(gray, FER_PADDING, FER_PADDING, FER_PADDING, FER_PADDING,
                                cv2.BORDER_CONSTANT, value=fill)
    x1, y1 = max(0, x - offset + FER_PADDING), max(0, y - offset + FER_PADDING)
    x2, y2 = x + bw + offset + FER_PADDING, y + bh + offset + FER_PADDING
    return padded[y1:y2, x1:x2]
