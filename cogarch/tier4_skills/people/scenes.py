"""Evaluation scenes: real people cut out of sample photos, pasted at known heights on real backgrounds.

The sample data of scikit-image and matplotlib hold photos of people (the astronaut, the
cameraman, Grace Hopper) and photos without any (a rocket, a coffee cup, bricks...). A person
is cut out of their photo with GrabCut started from the box around them, scaled to a chosen
height in pixels and blended onto a 640 x 480 crop of a background photo, so the true box is
known exactly. That measures recall against a person's size in the image, i.e. against their
distance from the camera (a 1.7 m person is about ``1.7 * fy / d`` pixels tall: 180 px at
5 m with a 525 px focal length).
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

Box = tuple[float, float, float, float]

#: People photos: name -> (the box round the whole visible person, a box surely on them
#: (face and chest)), drawn by hand; GrabCut refines the first to the person's outline.
PEOPLE = {
    "camera": ((40, 30, 330, 512), (120, 60, 200, 300)),  # the cameraman, cut at the knees
    "astronaut": ((100, 10, 400, 512), (180, 60, 280, 300)),  # Eileen Collins, waist up
}

#: Photos with nobody in them, used as backgrounds and for counting false detections.
PEOPLE_FREE = ("brick", "chelsea", "clock", "coffee", "coins", "colorwheel", "grass", "gravel",
               "hubble_deep_field", "immunohistochemistry", "moon", "page", "retina", "rocket",
               "text", "stereo_motorcycle", "cell")

#: Backgrounds a robot could see people in front of: outdoors, a garage, a wall, the ground
#: (not a microscope slide, a page of text, or a close-up of a cup a person would be smaller than).
BACKGROUNDS = ("rocket", "stereo_motorcycle", "brick", "grass", "gravel")
#: Backgrounds kept out of the benchmark's scenes (people-free photos nothing was tuned on).
HELD_OUT_BACKGROUNDS = ("coffee", "chelsea", "clock", "page", "moon")


def sample_photo(name: str) -> np.ndarray:
    """A scikit-image sample photo as RGB uint8 (gray and boolean ones are expanded)."""
    from skimage import data

    image = getattr(data, name)()
    if isinstance(image, tuple):  # stereo pairs
        image = image[0]
    image = np.asarray(image)
    if image.dtype == bool:
        image = image.astype(np.uint8) * 255
    if image.ndim == 2:
        image = np.stack([image] * 3, axis=-1)
    return np.ascontiguousarray(image[..., :3])


@dataclass(frozen=True)
class Cutout:
    """A person cut out of a photo: the pixels of their bounding box and a soft mask."""

    name: str
    rgb: np.ndarray
    alpha: np.ndarray  # float32 in [0, 1], same height and width as rgb


@lru_cache(maxsize=None)
def cutout(name: str) -> Cutout:
    """The person of a :data:`PEOPLE` photo, segmented by GrabCut from their box."""
    import cv2

    image = sample_photo(name)
    (x1, y1, x2, y2), (s1, t1, s2, t2) = PEOPLE[name]
    mask = np.full(image.shape[:2], cv2.GC_BGD, np.uint8)
    mask[y1:y2, x1:x2] = cv2.GC_PR_FGD
    mask[t1:t2, s1:s2] = cv2.GC_FGD
    # A fixed seed: GrabCut's GMM initialisation draws random samples.
    cv2.setRNGSeed(0)
    cv2.grabCut(cv2.cvtColor(image, cv2.COLOR_RGB2BGR), mask, None, np.zeros((1, 65)),
                np.zeros((1, 65)), 5, cv2.GC_INIT_WITH_MASK)
    person = np.isin(mask, (cv2.GC_FGD, cv2.GC_PR_FGD)).astype(np.uint8)
    # Keep the largest blob (the person), drop specks of background GrabCut kept.
    count, labels, stats, _ = cv2.connectedComponentsWithStats(person)
    if count > 1:
        person = (labels == 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))).astype(np.uint8)
    ys, xs = np.nonzero(person)
    r1, r2, c1, c2 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    alpha = cv2.GaussianBlur(person[r1:r2, c1:c2].astype(np.float32), (5, 5), 0)
    return Cutout(name, image[r1:r2, c1:c2].copy(), alpha)


def background(name: str, size: tuple[int, int] = (640, 480)) -> np.ndarray:
    """A background photo scaled to cover ``size`` (width, height) and centre-cropped to it."""
    import cv2

    image = sample_photo(name)
    width, height = size
    scale = max(width / image.shape[1], height / image.shape[0])
    scaled = cv2.resize(image, (max(width, round(image.shape[1] * scale)),
                                max(height, round(image.shape[0] * scale))),
                        interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR)
    top = (scaled.shape[0] - height) // 2
    left = (scaled.shape[1] - width) // 2
    return np.ascontiguousarray(scaled[top:top + height, left:left + width])


def paste(frame: np.ndarray, person: Cutout, height: int, left: int, bottom: int) -> Box:
    """Blend ``person`` scaled to ``height`` pixels into ``frame`` (in place); their true box.

    The person stands with their feet (the bottom of the cut-out) at row ``bottom``; what
    falls outside the frame is cut off, and the box is clipped the same way.
    """
    import cv2

    scale = height / person.rgb.shape[0]
    width = max(1, round(person.rgb.shape[1] * scale))
    interpolation = cv2.INTER_AREA if scale < 1 else cv2.INTER_LINEAR
    rgb = cv2.resize(person.rgb, (width, height), interpolation=interpolation).astype(np.float32)
    alpha = cv2.resize(person.alpha, (width, height), interpolation=interpolation)[..., None]
    top = bottom - height
    r1, c1 = max(0, top), max(0, left)
    r2, c2 = min(frame.shape[0], bottom), min(frame.shape[1], left + width)
    if r2 <= r1 or c2 <= c1:
        raise ValueError(f"a {width} x {height} person at ({left}, {top}) is outside the frame")
    part = frame[r1:r2, c1:c2].astype(np.float32)
    a = alpha[r1 - top:r2 - top, c1 - left:c2 - left]
    frame[r1:r2, c1:c2] = np.clip(a * rgb[r1 - top:r2 - top, c1 - left:c2 - left]
                                  + (1 - a) * part, 0, 255).astype(np.uint8)
    return (float(c1), float(r1), float(c2), float(r2))


@dataclass(frozen=True)
class Scene:
    """One evaluation frame with its true person box."""

    image: np.ndarray
    box: Box
    height: int
    person: str
    background: str


#: Where a standing person's box ends in a frame from a level camera at a robot's head height
#: (about 1.1 m): the feet are ``1.1 / 1.7`` of the person's height below the horizon (the
#: middle row); visible parts of a person end the same way, give or take the jitter.
FEET_BELOW_HORIZON = 1.1 / 1.7


def scenes(heights: tuple[int, ...], per_height: int, seed: int = 0,
           size: tuple[int, int] = (640, 480), jitter: float = 0.08,
           people: tuple[str, ...] | None = None,
           backgrounds: tuple[str, ...] = BACKGROUNDS) -> Iterator[Scene]:
    """``per_height`` frames per person height: random person, background and place (seeded).

    ``people`` (default: those of :data:`PEOPLE`) and ``backgrounds`` choose what is drawn
    from; :data:`HELD_OUT_BACKGROUNDS` (with another seed) checks a setting on scenes it was
    not tuned on.

    The box's bottom is at the row a level head camera would see the feet of a standing
    person that tall at (see :data:`FEET_BELOW_HORIZON`), moved by up to ``jitter`` of the
    frame height (camera pitch, uneven floor); a near person is cut off by the frame's bottom.
    """
    rng = np.random.default_rng(seed)
    names = sorted(PEOPLE) if people is None else list(people)
    width, frame_height = size
    for height in heights:
        for _ in range(per_height):
            name = names[int(rng.integers(len(names)))]
            back = backgrounds[int(rng.integers(len(backgrounds)))]
            person = cutout(name)
            person_width = round(person.rgb.shape[1] * height / person.rgb.shape[0])
            shift = float(rng.uniform(-jitter, jitter)) * frame_height
            bottom = round(frame_height / 2 + FEET_BELOW_HORIZON * height + shift)
            bottom = max(height // 2, bottom) if bottom - height < 0 else bottom
            left = int(rng.integers(0, max(1, width - person_width) + 1))
            frame = background(back, size).copy()
            box = paste(frame, person, height, left, bottom)
            yield Scene(frame, box, height, name, back)


def iou(a: Box, b: Box) -> float:
    """Intersection over union of two boxes."""
    ix = max(0.0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0.0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


@dataclass(frozen=True)
class WalkFrame:
    """One frame of a walking video with the walker's true box."""

    image: np.ndarray
    box: Box


def walking_video(height: int, frames: int, seed: int = 0, *, fps: float = 10.0,
                  speed: float = 1.0, person_height_m: float = 1.7,
                  size: tuple[int, int] = (640, 480),
                  backgrounds: tuple[str, ...] = BACKGROUNDS) -> list[WalkFrame]:
    """A person ``height`` pixels tall walking across a background, ``frames`` frames long.

    The walker (a random :data:`PEOPLE` cut-out on a random background, seeded) stands where
    :func:`scenes` puts people of that height and walks sideways at ``speed`` m/s, i.e.
    ``speed / person_height_m * height / fps`` pixels a frame (10.6 px at 180 px and 10 fps),
    turning back at the frame's edges. A static camera; the walker's height stays the same.
    """
    rng = np.random.default_rng(seed)
    names = sorted(PEOPLE)
    person = cutout(names[int(rng.integers(len(names)))])
    scene = background(backgrounds[int(rng.integers(len(backgrounds)))], size)
    width, frame_height = size
    person_width = round(person.rgb.shape[1] * height / person.rgb.shape[0])
    shift = float(rng.uniform(-0.08, 0.08)) * frame_height
    bottom = round(frame_height / 2 + FEET_BELOW_HORIZON * height + shift)
    bottom = max(height // 2, bottom) if bottom - height < 0 else bottom
    room = max(1, width - person_width)
    step = speed / person_height_m * height / fps * (1 if rng.random() < 0.5 else -1)
    x = float(rng.uniform(0, room))
    out = []
    for _ in range(frames):
        frame = scene.copy()
        out.append(WalkFrame(frame, paste(frame, person, height, round(x), bottom)))
        if not 0 <= x + step <= room:
            step = -step
        x += step
    return out
