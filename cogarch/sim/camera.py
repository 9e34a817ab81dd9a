"""The simulated RGB-D camera: colour and registered depth rendered from the world's geometry.

A pinhole camera on the robot's head (TIAGo-like defaults: 640 x 480, 58 degrees across,
as the head's RGB-D sensor; level, 1.1 m above the floor) sees what the laser sees, in 3D:
every pixel's ray is cast against the same floor plan (walls and closed doors, rising from
the floor to the ceiling), the floor and the ceiling; people stand on the floor as upright
cut-outs of real photos (:mod:`cogarch.tier4_skills.people.scenes`: scikit-image's
astronaut and cameraman, segmented by GrabCut), turned to face the camera, drawn into a
z-buffer so walls and nearer people hide them. The real people pipeline runs on these frames
as on a camera's.

The depth image is exact for this geometry: each pixel holds the optical-axis distance Z (m)
of the first surface its ray meets (``32FC1``, NaN where nothing is within range, as REP 118
asks of ROS depth cameras), registered to the colour image (the same pixels, the same
intrinsics). A person's surface is the upright plane through their centre, so the 3D point
the pipeline finds on them is their centre, where the simulated people sensor puts them.

What is not modelled: lens distortion, noise, motion blur, lighting beyond a fixed shading;
a person's back (a cut-out always shows its face, whichever way the person looks); doors
are drawn as walls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from functools import lru_cache
from typing import Any, Sequence

import numpy as np

from cogarch.errors import ConfigError
from cogarch.kernels import njit
from cogarch.sim.floor_plan import FloorPlan

#: The cut-out each simulated mood is drawn with, and how much of a standing person's height
#: it covers from the top of the head (the astronaut's photo ends at the waist, the
#: cameraman's at the knees). Only the astronaut smiles: the mood a face reader gets from
#: these photos is theirs, not the simulated person's (docs/ros2.md has the figures).
APPEARANCE = {"positive": "astronaut", "neutral": "camera", "negative": "camera"}
CUTOUT_SHARE = {"astronaut": 0.45, "camera": 0.72}

#: Colours (RGB) of the rendered surfaces.
WALL_RGB = np.array([200.0, 190.0, 172.0])
SKIRTING_RGB = np.array([110.0, 92.0, 75.0])
FLOOR_RGB = np.array([[150.0, 142.0, 132.0], [118.0, 112.0, 104.0]])
CEILING_RGB = np.array([228.0, 228.0, 224.0])
TROUSERS_RGB = np.array([44.0, 48.0, 62.0])
#: Floor tile size (m) and skirting board height (m): texture the detector can see depth by.
TILE = 0.5
SKIRTING = 0.1


@dataclass(frozen=True)
class CameraSpec:
    """A pinhole RGB-D camera on the robot (colour and depth registered: one set of intrinsics).

    Attributes:
        width, height: image size (pixels).
        hfov: horizontal field of view (rad); square pixels, principal point at the centre.
        mount_x: forward offset (m) of the camera from base_link.
        mount_height: height (m) of the optical centre above the floor.
        pitch: downward tilt (rad; REP 103 pitch about the robot's y axis, positive looks down).
        range_min, range_max: depths (m) outside this range are NaN (no reading).
        ceiling: ceiling height (m); walls rise from the floor to it.
        person_height: a standing person's height (m).
        frame: the camera's body frame (x forward), the people pipeline's ``camera_frame``.
        optical_frame: the frame of the images (x right, y down, z forward).
    """

    width: int = 640
    height: int = 480
    hfov: float = math.radians(58.0)
    mount_x: float = 0.0
    mount_height: float = 1.1
    pitch: float = 0.0
    range_min: float = 0.4
    range_max: float = 8.0
    ceiling: float = 2.6
    person_height: float = 1.7
    frame: str = "camera_link"
    optical_frame: str = "camera_optical_frame"

    def __post_init__(self) -> None:
        checks = [("width", self.width >= 8 and int(self.width) == self.width,
                   "a whole number of pixels >= 8"),
                  ("height", self.height >= 8 and int(self.height) == self.height,
                   "a whole number of pixels >= 8"),
                  ("hfov", 0 < self.hfov < math.pi, "an angle between 0 and 180 degrees"),
                  ("mount_height", 0 < self.mount_height < self.ceiling,
                   "above the floor and below the ceiling"),
                  ("pitch", abs(self.pitch) < math.radians(80), "within +-80 degrees"),
                  ("range_min", 0 <= self.range_min < self.range_max,
                   "0 <= range_min < range_max"),
                  ("person_height", 0.5 < self.person_height < self.ceiling,
                   "between 0.5 m and the ceiling")]
        for key, ok, expected in checks:
            value = getattr(self, key)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and ok):
                shown = f"{math.degrees(value):g} degrees" if key in ("hfov", "pitch") \
                    and isinstance(value, (int, float)) else repr(value)
                raise ConfigError(f"camera setting '{key}': expected {expected}, got {shown}",
                                  key=f"camera.{key}")

    @classmethod
    def from_settings(cls, settings: dict[str, str], key: str = "--camera-setting") -> CameraSpec:
        """A spec with some settings changed, from ``name=value`` texts (angles in degrees).

        Raises:
            ConfigError: an unknown setting or a value that is not a number in range.
        """
        numbers = {f.name for f in fields(cls) if f.name not in ("frame", "optical_frame")}
        changes: dict[str, Any] = {}
        for name, text in settings.items():
            if name in ("frame", "optical_frame"):
                changes[name] = text
                continue
            if name not in numbers:
                raise ConfigError(f"unknown camera setting '{name}' (known: "
                                  f"{', '.join(f.name for f in fields(cls))})", key=key)
            try:
                value = float(text)
            except ValueError:
                raise ConfigError(f"camera setting '{name}': expected a number, got '{text}'",
                                  key=key) from None
            if name in ("hfov", "pitch"):
                value = math.radians(value)
            elif name in ("width", "height"):
                if value != int(value):
                    raise ConfigError(f"camera setting '{name}': expected a whole number of "
                                      f"pixels, got '{text}'", key=key)
                value = int(value)
            changes[name] = value
        return replace(cls(), **changes)

    @property
    def fx(self) -> float:
        return 0.5 * self.width / math.tan(0.5 * self.hfov)

    def intrinsics(self) -> Any:
        """The pinhole intrinsics (:class:`~cogarch.tier4_skills.people.projection.CameraIntrinsics`;
        pixel (0, 0) is the first pixel's centre)."""
        from cogarch.tier4_skills.people.projection import CameraIntrinsics

        return CameraIntrinsics(self.fx, self.fx, 0.5 * (self.width - 1), 0.5 * (self.height - 1))

    def mount(self) -> Any:
        """base_link -> camera body frame (:class:`~cogarch.knowledge_graph.transforms.Transform`)."""
        from cogarch.knowledge_graph.transforms import Transform

        return Transform.from_xyz_rpy((self.mount_x, 0.0, self.mount_height), (0.0, self.pitch, 0.0))


@dataclass(frozen=True)
class CameraFrame:
    """One rendered frame: RGB uint8 (H, W, 3) and depth float32 metres (H, W), NaN = none."""

    rgb: np.ndarray
    depth: np.ndarray
    stamp: float


@dataclass(frozen=True)
class Figure:
    """A person as the camera draws them: where they stand (map) and which cut-out."""

    x: float
    y: float
    look: str  # a key of scenes.PEOPLE


class SimCamera:
    """Renders :class:`CameraFrame` s for a robot pose.

    Args:
        spec: the camera's geometry.
    """

    def __init__(self, spec: CameraSpec | None = None) -> None:
        self.spec = spec or CameraSpec()
        s = self.spec
        k = s.intrinsics()
        u, v = np.meshgrid(np.arange(s.width, dtype=np.float64),
                           np.arange(s.height, dtype=np.float64))
        # Each pixel's ray in the camera body frame at optical depth Z = 1 (x fwd, y left, z up),
        # then tilted by the pitch: the ray parameter is the optical depth.
        bx, by, bz = np.ones_like(u), -(u - k.cx) / k.fx, -(v - k.cy) / k.fy
        cp, sp = math.cos(s.pitch), math.sin(s.pitch)
        self._fwd = bx * cp + bz * sp
        self._left = by
        self._up = -bx * sp + bz * cp
        self._flat = np.hypot(self._fwd, self._left)       # horizontal metres per metre of Z
        self._bearing = np.arctan2(self._left, self._fwd)  # relative to the robot's heading
        # Level camera: a column's rays share a bearing, one cast per column does.
        self._per_column = s.pitch == 0.0

    def prepare(self) -> None:
        """Load (the first time on a machine: cut out, 10-35 s) every look's picture now.
        A server calls this before it starts its clock: done lazily at the first person in
        view, it stalled the served robot long enough for a mission's watchdog to stop it."""
        for look in sorted(set(APPEARANCE.values())):
            cutout_texture(look)

    # ------------------------------------------------------------------------ geometry
    def camera_pose(self, pose: tuple[float, float, float]) -> tuple[float, float, float]:
        """(x, y, yaw) of the optical centre in the map for a base pose."""
        x, y, yaw = pose
        return (x + self.spec.mount_x * math.cos(yaw), y + self.spec.mount_x * math.sin(yaw), yaw)

    def render(self, plan: FloorPlan, pose: tuple[float, float, float],
               people: Sequence[Figure] = (), stamp: float = 0.0) -> CameraFrame:
        """The frame a camera on a robot at ``pose`` (base_link in the map) sees.

        Args:
            plan: the robot's floor (closed doors included): the walls.
            pose: the robot's true pose (x, y, yaw).
            people: the people on the robot's floor.
            stamp: the frame's time.
        """
        s = self.spec
        cx, cy, yaw = self.camera_pose(pose)
        h = s.mount_height
        far = s.range_max * float(self._flat.max()) + plan.resolution
        if self._per_column:
            d = plan.cast(cx, cy, self._bearing[0] + yaw, far)[None, :]
        else:
            d = plan.cast(cx, cy, (self._bearing + yaw).ravel(), far).reshape(self._bearing.shape)
        d = np.ascontiguousarray(np.broadcast_to(d, self._up.shape))
        rgb = np.empty(self._up.shape + (3,), dtype=np.float32)
        depth = np.empty(self._up.shape, dtype=np.float32)
        _render_room(rgb, depth, d, self._fwd, self._left, self._up, self._flat, cx, cy,
                     math.cos(yaw), math.sin(yaw), h, s.ceiling, plan.origin[0], plan.origin[1],
                     plan.resolution)
        for figure in sorted(people, key=lambda p: -math.hypot(p.x - cx, p.y - cy)):
            self._draw_person(rgb, depth, figure, cx, cy, yaw)
        depth[(depth < s.range_min) | (depth > s.range_max)] = np.nan
        return CameraFrame(np.clip(rgb, 0, 255).astype(np.uint8), depth, stamp)

    def _to_optical(self, points: np.ndarray, cx: float, cy: float, yaw: float) -> np.ndarray:
        """Map points (N, 3) in the optical frame (N, 3): x right, y down, z forward."""
        s = self.spec
        c, sn = math.cos(yaw), math.sin(yaw)
        px, py, pz = points[:, 0] - cx, points[:, 1] - cy, points[:, 2] - s.mount_height
        fwd, left = px * c + py * sn, -px * sn + py * c
        cp, sp = math.cos(s.pitch), math.sin(s.pitch)
        bx, bz = fwd * cp - pz * sp, fwd * sp + pz * cp  # undo the pitch
        return np.stack([-left, -bz, bx], axis=1)

    def _draw_person(self, rgb: np.ndarray, depth: np.ndarray, figure: Figure, cx: float,
                     cy: float, yaw: float) -> None:
        s = self.spec
        away = math.hypot(figure.x - cx, figure.y - cy)
        if away < 1e-6:
            return
        # The person's plane: upright through their centre, facing the camera; e runs along
        # it to the camera's right.
        nx, ny = (cx - figure.x) / away, (cy - figure.y) / away
        ex, ey = -ny, nx
        look = cutout_texture(figure.look)
        top, share = s.person_height, CUTOUT_SHARE[figure.look]
        half = 0.5 * share * top * look.rgb.shape[1] / look.rgb.shape[0]
        corners = np.array([[figure.x + a * ex, figure.y + a * ey, z]
                            for a in (-half, half) for z in (0.0, top)])
        optical = self._to_optical(corners, cx, cy, yaw)
        k = s.intrinsics()
        if np.all(optical[:, 2] <= 1e-3):
            return
        if np.all(optical[:, 2] > 1e-3):
            us = k.fx * optical[:, 0] / optical[:, 2] + k.cx
            vs = k.fy * optical[:, 1] / optical[:, 2] + k.cy
            c1, c2 = max(0, int(math.floor(us.min()))), min(s.width, int(math.ceil(us.max())) + 1)
            r1, r2 = max(0, int(math.floor(vs.min()))), min(s.height, int(math.ceil(vs.max())) + 1)
        else:  # the plane passes beside the camera: test every pixel
            c1, c2, r1, r2 = 0, s.width, 0, s.height
        if c2 <= c1 or r2 <= r1:
            return
        height_px = max(2, int(round(k.fy * share * top / max(away, 0.05))))
        width_px = max(2, int(round(height_px * look.rgb.shape[1] / look.rgb.shape[0])))
        tex_rgb, tex_alpha = _scaled(figure.look, width_px, height_px)
        _draw_figure(rgb, depth, self._fwd, self._left, self._up, r1, r2, c1, c2, cx, cy,
                     math.cos(yaw), math.sin(yaw), s.mount_height, figure.x, figure.y, nx, ny,
                     half, top, top * (1.0 - share), tex_rgb, tex_alpha, TROUSERS_RGB)


@njit(cache=True)
def _light(t: float) -> float:  # pragma: no cover - compiled
    """Farther surfaces a little darker (a room lit from its ceiling)."""
    return min(1.0, max(0.55, 1.0 - 0.035 * t))


@njit(cache=True)
def _render_room(rgb: np.ndarray, depth: np.ndarray, wall: np.ndarray, fwd: np.ndarray,
                 left: np.ndarray, up: np.ndarray, flat: np.ndarray, cx: float, cy: float,
                 c: float, s: float, h: float, ceiling: float, ox: float, oy: float,
                 res: float) -> None:  # pragma: no cover - compiled
    """Depth and colour of walls, floor and ceiling: per pixel the nearest of the wall its
    ray's bearing meets (``wall``: horizontal metres), the floor and the ceiling."""
    rows, cols = up.shape
    for r in range(rows):
        for k in range(cols):
            z = up[r, k]
            t_wall = wall[r, k] / flat[r, k]
            t_floor = -h / z if z < 0 else np.inf
            t_ceiling = (ceiling - h) / z if z > 0 else np.inf
            t = min(t_wall, t_floor, t_ceiling)
            depth[r, k] = t
            dx = fwd[r, k] * c - left[r, k] * s
            dy = fwd[r, k] * s + left[r, k] * c
            hx, hy, hz = cx + t * dx, cy + t * dy, h + t * z
            if not np.isfinite(t):
                red, green, blue = CEILING_RGB[0], CEILING_RGB[1], CEILING_RGB[2]
            elif t == t_floor:
                odd = (math.floor(hx / TILE) + math.floor(hy / TILE)) % 2
                red, green, blue = FLOOR_RGB[odd][0], FLOOR_RGB[odd][1], FLOOR_RGB[odd][2]
            elif t == t_wall:
                # The face the ray hit: the hit lies on a cell edge of constant x or y.
                fx = (hx - ox) / res
                fy = (hy - oy) / res
                face = 0.82 if abs(fx - round(fx)) < abs(fy - round(fy)) else 1.0
                base = SKIRTING_RGB if hz < SKIRTING else WALL_RGB
                red, green, blue = base[0] * face, base[1] * face, base[2] * face
            else:
                red, green, blue = CEILING_RGB[0], CEILING_RGB[1], CEILING_RGB[2]
            light = _light(t) if np.isfinite(t) else 0.55
            rgb[r, k, 0] = red * light
            rgb[r, k, 1] = green * light
            rgb[r, k, 2] = blue * light


@njit(cache=True)
def _draw_figure(rgb: np.ndarray, depth: np.ndarray, fwd: np.ndarray, left: np.ndarray,
                 up: np.ndarray, r1: int, r2: int, c1: int, c2: int, cx: float, cy: float,
                 c: float, s: float, h: float, px: float, py: float, nx: float, ny: float,
                 half: float, top: float, bottom: float, tex_rgb: np.ndarray,
                 tex_alpha: np.ndarray, trousers: np.ndarray) -> None:  # pragma: no cover
    """A person's upright plane into the z-buffer: the cut-out above ``bottom``, two
    trouser legs below it, blended by the cut-out's mask where nearer than the depth."""
    ex, ey = -ny, nx
    height_px, width_px = tex_alpha.shape
    along = (px - cx) * nx + (py - cy) * ny
    for r in range(r1, r2):
        for k in range(c1, c2):
            dx = fwd[r, k] * c - left[r, k] * s
            dy = fwd[r, k] * s + left[r, k] * c
            facing = dx * nx + dy * ny
            if facing >= 0:
                continue
            t = along / facing
            if not t < depth[r, k]:
                continue
            a = (cx + t * dx - px) * ex + (cy + t * dy - py) * ey
            z = h + t * up[r, k]
            if abs(a) >= half or z < 0.0 or z >= top:
                continue
            if z >= bottom:
                col = min(width_px - 1, int((a + half) / (2 * half) * width_px))
                row = min(height_px - 1, int((top - z) / (top - bottom) * height_px))
                alpha = tex_alpha[row, col]
                red, green, blue = tex_rgb[row, col, 0], tex_rgb[row, col, 1], tex_rgb[row, col, 2]
            elif 0.015 < abs(a) < 0.11:
                light = _light(t)
                alpha = 1.0
                red, green, blue = trousers[0] * light, trousers[1] * light, trousers[2] * light
            else:
                continue
            rgb[r, k, 0] = alpha * red + (1 - alpha) * rgb[r, k, 0]
            rgb[r, k, 1] = alpha * green + (1 - alpha) * rgb[r, k, 1]
            rgb[r, k, 2] = alpha * blue + (1 - alpha) * rgb[r, k, 2]
            if alpha > 0.5:
                depth[r, k] = t


@lru_cache(maxsize=None)
def cutout_texture(look: str) -> Any:
    """The cut-out a look is drawn with. GrabCut takes 10-35 s a photo on a loaded 2-core
    machine, so its result is kept in the models cache (``sim_camera/``, beside the vision
    weights) and computed once per machine, keyed on scikit-image's version and the box."""
    import hashlib

    import skimage

    from cogarch.tier4_skills.people.models import models_dir
    from cogarch.tier4_skills.people.scenes import PEOPLE, Cutout, cutout

    key = hashlib.sha256(repr((look, PEOPLE[look], skimage.__version__)).encode()).hexdigest()
    path = models_dir() / "sim_camera" / f"{look}-{key[:16]}.npz"
    if path.is_file():
        with np.load(path) as saved:
            return Cutout(look, saved["rgb"], saved["alpha"])
    person = cutout(look)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        partial = path.with_suffix(".part.npz")
        np.savez_compressed(partial, rgb=person.rgb, alpha=person.alpha)
        partial.replace(path)
    except OSError:
        pass  # a read-only cache: cut out again next time (slower, the same pixels)
    return person


@lru_cache(maxsize=256)
def _scaled(look: str, width: int, height: int) -> tuple[np.ndarray, np.ndarray]:
    """The cut-out resized to its size on screen (area averaging: no aliasing when far)."""
    import cv2

    person = cutout_texture(look)
    small = person.rgb.shape[0] > height
    interpolation = cv2.INTER_AREA if small else cv2.INTER_LINEAR
    return (cv2.resize(person.rgb, (width, height), interpolation=interpolation).astype(np.float64),
            cv2.resize(person.alpha, (width, height), interpolation=interpolation))


def camera_from_arguments(enabled: bool, settings: Sequence[str],
                          key: str = "--camera-setting") -> CameraSpec | None:
    """The camera ``cogarch sim --ros2`` serves: None with ``--no-camera``, else the default
    spec changed by ``KEY=VALUE`` texts.

    Raises:
        ConfigError: a text that is not KEY=VALUE, an unknown key, a bad value, settings
            with ``--no-camera``, or no scikit-image or OpenCV to draw people with.
    """
    if not enabled:
        if settings:
            raise ConfigError("--camera-setting with --no-camera: leave one out", key=key)
        return None
    import importlib.util

    missing = [name for name, module in (("scikit-image", "skimage"), ("opencv", "cv2"))
               if importlib.util.find_spec(module) is None]
    if missing:
        raise ConfigError(f"the simulated camera draws people from scikit-image's photos with "
                          f"OpenCV, and {' and '.join(missing)} is not installed: install the "
                          "vision extra (pip install 'cogarch[vision]') or serve with "
                          "--no-camera", key="--no-camera")
    pairs: dict[str, str] = {}
    for text in settings:
        name, sep, value = text.partition("=")
        if not sep or not name.strip():
            raise ConfigError(f"expected KEY=VALUE (e.g. hfov=58), got '{text}'", key=key)
        pairs[name.strip()] = value.strip()
    return CameraSpec.from_settings(pairs, key)


def figures(people: Sequence[Any], floor: int) -> list[Figure]:
    """The simulated people on ``floor`` as the camera draws them (a look per mood)."""
    return [Figure(float(p.x), float(p.y), APPEARANCE.get(p.mood, "camera"))
            for p in people if p.floor == floor]


__all__ = ["CameraSpec", "CameraFrame", "Figure", "SimCamera", "figures", "camera_from_arguments",
           "APPEARANCE"]
