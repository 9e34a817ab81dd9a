"""ROS map_server maps (YAML + PGM/PNG) loaded into an occupancy grid with map-frame geometry."""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from cogarch.errors import ConfigError, InputWarning, closest
from cogarch.user_files import read_text, yaml_error

#: Occupancy values, as in nav_msgs/OccupancyGrid.
UNKNOWN = -1
FREE = 0
OCCUPIED = 100

MODES = ("trinary", "scale", "raw")
_REQUIRED_KEYS = ("image", "resolution", "origin", "occupied_thresh", "free_thresh")
_OPTIONAL_KEYS = ("negate", "mode")


@dataclass
class OccupancyMap:
    """A 2D occupancy grid in the ``map`` frame (nav_msgs/OccupancyGrid semantics).

    ``data[row, col]`` is -1 (unknown), 0 (free) .. 100 (occupied). Row 0 is the bottom of the
    map (smallest y), unlike the image, whose first pixel row is the top: map y runs up.

    Attributes:
        data: int8 array of shape (height, width).
        resolution: metres per cell.
        origin: (x, y, yaw) of the lower-left corner of cell (0, 0) in the map frame.
        source: the file the map came from, for messages.
        key_lines: line of each key in ``source``, for messages.
    """

    data: np.ndarray
    resolution: float
    origin: tuple[float, float, float] = (0.0, 0.0, 0.0)
    source: str = "<array>"
    key_lines: dict[str, int] = field(default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        self.data = np.asarray(self.data, dtype=np.int8)
        if self.data.ndim != 2:
            raise ConfigError(f"occupancy data must be 2D, got shape {self.data.shape}",
                              file=self.source)
        if not self.resolution > 0:
            raise ConfigError(f"resolution must be > 0, got {self.resolution}", file=self.source,
                              key="resolution")
        self.origin = tuple(float(v) for v in self.origin)  # type: ignore[assignment]

    @property
    def width(self) -> int:
        return int(self.data.shape[1])

    @property
    def height(self) -> int:
        return int(self.data.shape[0])

    @property
    def size_m(self) -> tuple[float, float]:
        """(width, height) of the map in metres."""
        return self.width * self.resolution, self.height * self.resolution

    def world_to_cell(self, x: float, y: float) -> tuple[int, int]:
        """(col, row) of the cell containing map-frame point (x, y); may lie outside the grid."""
        dx, dy = x - self.origin[0], y - self.origin[1]
        yaw = self.origin[2]
        if yaw:
            c, s = math.cos(yaw), math.sin(yaw)
            dx, dy = c * dx + s * dy, -s * dx + c * dy
        return int(math.floor(dx / self.resolution)), int(math.floor(dy / self.resolution))

    def cell_to_world(self, col: float, row: float) -> tuple[float, float]:
        """Map-frame centre of cell (col, row)."""
        lx, ly = (col + 0.5) * self.resolution, (row + 0.5) * self.resolution
        yaw = self.origin[2]
        if yaw:
            c, s = math.cos(yaw), math.sin(yaw)
            lx, ly = c * lx - s * ly, s * lx + c * ly
        return self.origin[0] + lx, self.origin[1] + ly

    def require_axis_aligned(self, user: str) -> None:
        """Refuse a map whose origin is turned (yaw != 0), naming the map file and line.

        Nav2's costmap_2d does not rotate maps either (it ignores the yaw); cogarch's costmap
        and simulator say so instead of drawing the map in the wrong place.

        Raises:
            ConfigError: the origin's yaw is not 0.
        """
        if abs(self.origin[2]) > 1e-9:
            raise ConfigError(f"origin yaw is {self.origin[2]:g} rad, but {user} needs a map "
                              "drawn along the map frame (yaw 0); rotate the image instead",
                              file=self.source, line=self.key_lines.get("origin"), key="origin")

    def counts(self) -> dict[str, int]:
        """Number of free, occupied (> 0) and unknown cells."""
        return {"free": int((self.data == FREE).sum()),
                "occupied": int((self.data > FREE).sum()),
                "unknown": int((self.data == UNKNOWN).sum())}


def load_map(yaml_path: str | Path) -> OccupancyMap:
    """Load a ROS map_server map: the YAML file and the image it names.

    Args:
        yaml_path: the map's YAML file (``image``, ``resolution``, ``origin``, ``negate``,
            ``occupied_thresh``, ``free_thresh``, optional ``mode``).

    Raises:
        ConfigError: unreadable file, missing key, bad value, or unreadable image; the
            message names the file, the key (with its line) or the image.

    Warns:
        InputWarning: a key map_server does not read (such as Nav2's ``map_type``); the map
            loads, as in map_server.
    """
    path = Path(yaml_path)
    text = read_text(path, "map file")
    try:
        doc = yaml.safe_load(text)
        lines = _key_lines(text)
    except yaml.YAMLError as exc:
        raise yaml_error(exc, text, str(path)) from None
    if not isinstance(doc, dict):
        raise ConfigError("a map file must be a mapping with keys " + ", ".join(_REQUIRED_KEYS),
                          file=str(path))

    def bad(key: str, message: str) -> ConfigError:
        return ConfigError(message, file=str(path), line=lines.get(key), key=key)

    known = _REQUIRED_KEYS + _OPTIONAL_KEYS
    for key in doc:
        if key not in known:  # map_server reads only its keys; Nav2's tools add others
            warnings.warn(InputWarning(
                f"key ignored, as map_server ignores it{closest(str(key), known)}; map_server "
                f"reads {', '.join(known)}", file=str(path), line=lines.get(str(key)),
                key=str(key)), stacklevel=2)
    for key in _REQUIRED_KEYS:
        if key not in doc:
            raise ConfigError(f"missing required key '{key}'", file=str(path), key=key)

    resolution = _number(doc["resolution"], bad, "resolution")
    if resolution <= 0:
        raise bad("resolution", f"must be > 0 (metres per cell), got {resolution}")
    origin = doc["origin"]
    if (not isinstance(origin, list) or len(origin) != 3
            or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in origin)):
        raise bad("origin", f"must be a list [x, y, yaw] of three numbers, got {origin!r}")
    occupied = _number(doc["occupied_thresh"], bad, "occupied_thresh")
    free = _number(doc["free_thresh"], bad, "free_thresh")
    if not 0.0 <= free < occupied <= 1.0:
        raise bad("free_thresh", f"need 0 <= free_thresh < occupied_thresh <= 1, got "
                                 f"free_thresh {free}, occupied_thresh {occupied}")
    negate = doc.get("negate", 0)
    if negate not in (0, 1, True, False):
        raise bad("negate", f"must be 0 or 1, got {negate!r}")
    mode = doc.get("mode", "trinary")
    if mode not in MODES:
        raise bad("mode", f"must be one of {', '.join(MODES)}, got {mode!r}"
                          f"{closest(str(mode), MODES)}")
    image_name = doc["image"]
    if not isinstance(image_name, str) or not image_name:
        raise bad("image", f"must be an image file name, got {image_name!r}")
    image_path = Path(image_name) if Path(image_name).is_absolute() else path.parent / image_name
    pixels, alpha = _read_image(image_path, bad)
    data = occupancy_from_pixels(pixels, alpha, negate=bool(negate), occupied_thresh=occupied,
                                 free_thresh=free, mode=mode)
    return OccupancyMap(data=data, resolution=resolution,
                        origin=(float(origin[0]), float(origin[1]), float(origin[2])),
                        source=str(path), key_lines=lines)


def occupancy_from_pixels(pixels: np.ndarray, alpha: np.ndarray | None = None, *,
                          negate: bool = False, occupied_thresh: float = 0.65,
                          free_thresh: float = 0.196, mode: str = "trinary") -> np.ndarray:
    """Convert image pixel values (rows top-down, 0..255) into occupancy values (rows bottom-up).

    Follows map_server: ``p = (255 - v) / 255`` (or ``v / 255`` when negated); p above
    ``occupied_thresh`` is 100, below ``free_thresh`` is 0, in between unknown (trinary) or
    scaled linearly to 1..99 (scale); ``raw`` takes the pixel value itself (values above 100
    are unknown). A fully transparent pixel is unknown in scale mode.
    """
    values = pixels.astype(np.float64)
    if mode == "raw":
        out = np.where(pixels <= 100, pixels, UNKNOWN).astype(np.int8)
        return np.ascontiguousarray(out[::-1])
    p = values / 255.0 if negate else (255.0 - values) / 255.0
    out = np.full(pixels.shape, UNKNOWN, dtype=np.int8)
    out[p > occupied_thresh] = OCCUPIED
    out[p < free_thresh] = FREE
    if mode == "scale":
        between = (p >= free_thresh) & (p <= occupied_thresh)
        scaled = 99.0 * (p - free_thresh) / (occupied_thresh - free_thresh)
        out[between] = np.clip(np.rint(scaled[between]), 1, 99).astype(np.int8)
        if alpha is not None:
            out[alpha == 0] = UNKNOWN
    return np.ascontiguousarray(out[::-1])


def _read_image(image_path: Path, bad: Any) -> tuple[np.ndarray, np.ndarray | None]:
    from PIL import Image, UnidentifiedImageError

    try:
        with Image.open(image_path) as image:
            image.load()
            alpha = None
            if image.mode in ("RGBA", "LA", "PA"):
                alpha = np.asarray(image.getchannel("A"))
            if image.mode in ("I;16", "I"):
                pixels = np.asarray(image).astype(np.float64)
                pixels = np.rint(pixels * 255.0 / max(float(pixels.max()), 1.0)).astype(np.uint8)
            else:
                # map_server averages the colour channels.
                rgb = np.asarray(image.convert("RGB"), dtype=np.float64)
                pixels = np.rint(rgb.mean(axis=2)).astype(np.uint8) if image.mode != "L" \
                    else np.asarray(image)
    except FileNotFoundError:
        raise bad("image", f"image file not found: {image_path}") from None
    except (UnidentifiedImageError, OSError, ValueError, SyntaxError, EOFError,
            Image.DecompressionBombError) as exc:  # what Pillow's decoders raise on a bad file
        raise bad("image", f"cannot read image {image_path}: {exc}") from None
    if pixels.ndim != 2 or pixels.size == 0:
        raise bad("image", f"image {image_path} has no pixels")
    return pixels, alpha


def _number(value: Any, bad: Any, key: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise bad(key, f"must be a number, got {value!r}")
    return float(value)


def _key_lines(text: str) -> dict[str, int]:
    """1-based line of each top-level key, for error messages."""
    node = yaml.compose(text)
    if not isinstance(node, yaml.MappingNode):
        return {}
    return {str(k.value): k.start_mark.line + 1 for k, _ in node.value}
