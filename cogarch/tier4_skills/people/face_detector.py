"""Frontal face detector: OpenCV's Haar cascade, searched in whole frames or in regions."""

from __future__ import annotations

import math

import numpy as np

Box = tuple[float, float, float, float]

#: Side of the cascade's own detection window (the smallest face it can see unscaled).
CASCADE_WINDOW = 24
#: Side (pixels) the smallest face wanted is scaled to before searching. Scaling it down to
#: the 24-pixel window itself is cheapest but the cascade then misses faces near that size
#: (two head-and-shoulders close-ups of the astronaut were missed); 36 finds them, at about
#: twice the cost of the search.
SEARCH_FACE_PX = 36


class HaarFaceDetector:
    """Viola-Jones frontal faces with the cascade that ships in opencv-python.

    Search cost grows with the pixels scanned and the number of scales, so a region is first
    downscaled until the smallest face wanted is :data:`SEARCH_FACE_PX` pixels wide.

    Args:
        scale_factor: image pyramid step.
        min_neighbors: overlapping hits needed to accept a face (higher: fewer false faces).
        min_size: smallest face side in pixels.
        cascade: path of a cascade XML (default: haarcascade_frontalface_default.xml).

    Raises:
        ValueError: the cascade cannot be loaded or a parameter is out of range.
    """

    def __init__(self, scale_factor: float = 1.1, min_neighbors: int = 5, min_size: int = 24,
                 cascade: str | None = None) -> None:
        import cv2

        if scale_factor <= 1.0 or min_neighbors < 0 or min_size < 1:
            raise ValueError(f"HaarFaceDetector: need scale_factor > 1, min_neighbors >= 0, "
                             f"min_size >= 1 (got {scale_factor}, {min_neighbors}, {min_size})")
        path = cascade or cv2.data.haarcascades + "haarcascade_frontalface_default.xml"
        self.cascade = cv2.CascadeClassifier(path)
        if self.cascade.empty():
            raise ValueError(f"cannot load the face cascade {path}")
        self.scale_factor = scale_factor
        self.min_neighbors = min_neighbors
        self.min_size = min_size

    def detect(self, gray: np.ndarray, region: Box | None = None,
               min_size: float | None = None, max_size: float | None = None) -> list[Box]:
        """Faces in a gray uint8 image, as (x1, y1, x2, y2) boxes in its pixels (see
        :meth:`detect_scored` for the arguments)."""
        return [box for box, _ in self.detect_scored(gray, region, min_size, max_size)]

    def detect_scored(self, gray: np.ndarray, region: Box | None = None,
                      min_size: float | None = None, max_size: float | None = None
                      ) -> list[tuple[Box, float]]:
        """Faces with a confidence in [0, 1), from how many overlapping windows found them.

        The cascade accepts a face seen by ``min_neighbors`` windows or more; a real face is
        usually seen by tens, a face-like patch of texture by a few. The confidence is
        ``n / (n + 10)`` for ``n`` windows: 0.33 at 5, 0.5 at 10, 0.75 at 30.

        Args:
            gray: the image (H, W) uint8.
            region: search only inside this box.
            min_size: smallest face side wanted (pixels), at least the detector's ``min_size``.
            max_size: largest face side wanted (pixels).
        """
        import cv2

        if gray.ndim != 2 or gray.dtype != np.uint8:
            raise ValueError(f"expected a gray uint8 image (H, W), got {gray.dtype} {gray.shape}")
        x0 = y0 = 0
        if region is not None:
            x0, y0 = max(0, int(region[0])), max(0, int(region[1]))
            x1 = min(gray.shape[1], int(math.ceil(region[2])))
            y1 = min(gray.shape[0], int(math.ceil(region[3])))
            if x1 - x0 < self.min_size or y1 - y0 < self.min_size:
                return []
            gray = gray[y0:y1, x0:x1]
        smallest = max(float(self.min_size), float(min_size or 0.0))
        scale = min(1.0, SEARCH_FACE_PX / smallest)
        if scale < 1.0:
            gray = cv2.resize(gray, (max(1, round(gray.shape[1] * scale)),
                                     max(1, round(gray.shape[0] * scale))),
                              interpolation=cv2.INTER_AREA)
        window = max(CASCADE_WINDOW, round(smallest * scale))
        largest = (0, 0) if max_size is None else (round(float(max_size) * scale),) * 2
        if max_size is not None and largest[0] < window:
            return []
        found, windows = self.cascade.detectMultiScale2(
            gray, scaleFactor=self.scale_factor, minNeighbors=self.min_neighbors,
            minSize=(window, window), maxSize=largest)
        return [((x0 + x / scale, y0 + y / scale, x0 + (x + w) / scale, y0 + (y + h) / scale),
                 n / (n + 10.0))
                for (x, y, w, h), n in zip(np.asarray(found).reshape(-1, 4).tolist(),
                                           np.asarray(windows).reshape(-1).tolist())]
