"""cogarch's data as ROS 2 messages and back: scans, transforms, odometry, grids, paths, people, images.

The builders take cogarch's own types (LaserScan, Transform, OccupancyMap, Costmap2D, the
navigation layers' Person) and give :mod:`cogarch.ros.messages` classes; the ``*_from_msg``
functions go the other way for the bag replay (and a ROS robot adapter). Frames follow
REP 105 (``map``, ``odom``, ``base_link``); costmaps are published as Nav2 does.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from cogarch.proxemics import PERSONAL_ZONE_RADIUS
from cogarch.robot import LaserScan
from cogarch.ros.messages import TYPES, RosError, header, pose2d, quaternion_yaw, seconds, stamp

#: Nav2's costmap -> nav_msgs/OccupancyGrid translation (nav2_costmap_2d Costmap2DPublisher):
#: FREE 0 -> 0, 1..252 -> 1..98 linearly, INSCRIBED 253 -> 99, LETHAL 254 -> 100,
#: NO_INFORMATION 255 -> -1.
COST_TO_OCCUPANCY = np.array([0] + [1 + (97 * (i - 1)) // 251 for i in range(1, 253)]
                             + [99, 100, -1], dtype=np.int8)

#: Personal-zone colours (RGBA) by mood, as in the project's figures: green, amber, red.
MOOD_COLOURS: dict[str, tuple[float, float, float, float]] = {
    "positive": (0.17, 0.63, 0.17, 0.35),
    "neutral": (1.0, 0.6, 0.0, 0.35),
    "negative": (0.84, 0.15, 0.16, 0.35),
}


# ------------------------------------------------------------------------------ scans
def scan_msg(scan: LaserScan) -> Any:
    """sensor_msgs/LaserScan of a scan (``inf`` stays ``inf``: no return, as in REP 117)."""
    ranges = np.asarray(scan.ranges, dtype=np.float32)
    return TYPES.LaserScan(
        header=header(scan.stamp, scan.frame), angle_min=float(scan.angle_min),
        angle_max=float(scan.angle_min + scan.angle_increment * (len(ranges) - 1)),
        angle_increment=float(scan.angle_increment), time_increment=0.0, scan_time=0.0,
        range_min=float(scan.range_min), range_max=float(scan.range_max), ranges=ranges,
        intensities=np.zeros(0, dtype=np.float32))


def scan_from_msg(msg: Any, t: float | None = None) -> LaserScan:
    """A cogarch LaserScan from sensor_msgs/LaserScan (``t``: the stamp to use, else its own).

    Readings outside [range_min, range_max] and NaN become ``inf`` (no return), as drivers
    report them either way.
    """
    ranges = np.asarray(msg.ranges, dtype=np.float64).copy()
    bad = ~np.isfinite(ranges) | (ranges < msg.range_min) | (ranges > msg.range_max)
    ranges[bad] = np.inf
    return LaserScan(ranges=ranges, angle_min=float(msg.angle_min),
                     angle_increment=float(msg.angle_increment),
                     range_min=float(msg.range_min), range_max=float(msg.range_max),
                     stamp=seconds(msg.header.stamp) if t is None else t,
                     frame=msg.header.frame_id or "base_link")


# ------------------------------------------------------------------- transforms, odometry
def transform_stamped(parent: str, child: str, transform: Any, t: float) -> Any:
    """geometry_msgs/TransformStamped of a graph Transform ``parent -> child``."""
    x, y, z = (float(v) for v in transform.translation)
    qx, qy, qz, qw = (float(v) for v in transform.quaternion)
    return TYPES.TransformStamped(
        header=header(t, parent), child_frame_id=child,
        transform=TYPES.Transform(translation=TYPES.Vector3(x=x, y=y, z=z),
                                  rotation=TYPES.Quaternion(x=qx, y=qy, z=qz, w=qw)))


def tf_message(transforms: Iterable[Any]) -> Any:
    return TYPES.TFMessage(transforms=list(transforms))


def transform_from_msg(msg: Any) -> tuple[str, str, Any]:
    """(parent, child, Transform) of a geometry_msgs/TransformStamped."""
    from cogarch.knowledge_graph.transforms import Transform

    tr, q = msg.transform.translation, msg.transform.rotation
    return (msg.header.frame_id.lstrip("/"), msg.child_frame_id.lstrip("/"),
            Transform.from_quaternion((tr.x, tr.y, tr.z), (q.x, q.y, q.z, q.w)))


def _covariance(diagonal: Sequence[float]) -> np.ndarray:
    cov = np.zeros(36, dtype=np.float64)
    cov[[0, 7, 14, 21, 28, 35]] = diagonal
    cov.flags.writeable = False  # shared by every message
    return cov


#: Planar odometry: x, y and yaw known, z, roll and pitch not measured (REP 105 practice).
_POSE_COVARIANCE = _covariance([1e-3, 1e-3, 1e6, 1e6, 1e6, 1e-3])
_TWIST_COVARIANCE = _covariance([1e-3, 1e6, 1e6, 1e6, 1e6, 1e-3])


def odometry_msg(t: float, pose: tuple[float, float, float], linear: float, angular: float,
                 frame: str = "odom", child: str = "base_link") -> Any:
    """nav_msgs/Odometry: the odometry pose in ``frame``, the velocity in ``child``."""
    return TYPES.Odometry(
        header=header(t, frame), child_frame_id=child,
        pose=TYPES.PoseWithCovariance(pose=pose2d(*pose), covariance=_POSE_COVARIANCE),
        twist=TYPES.TwistWithCovariance(twist=twist_msg(linear, angular),
                                        covariance=_TWIST_COVARIANCE))


def odometry_from_msg(msg: Any) -> tuple[float, float, float]:
    """(x, y, yaw) of an Odometry's pose, in its header frame."""
    from cogarch.ros.messages import yaw_of

    p = msg.pose.pose
    return float(p.position.x), float(p.position.y), yaw_of(p.orientation)


def twist_msg(linear: float, angular: float) -> Any:
    zero = 0.0
    return TYPES.Twist(linear=TYPES.Vector3(x=float(linear), y=zero, z=zero),
                       angular=TYPES.Vector3(x=zero, y=zero, z=float(angular)))


# ---------------------------------------------------------------------------------- grids
def _grid(t: float, frame: str, resolution: float, origin: tuple[float, float, float],
          data: np.ndarray) -> Any:
    height, width = data.shape
    info = TYPES.MapMetaData(map_load_time=stamp(t), resolution=float(resolution),
                             width=int(width), height=int(height), origin=pose2d(*origin))
    # Row 0 is the lowest y in both cogarch's grids and OccupancyGrid: no flip.
    return TYPES.OccupancyGrid(header=header(t, frame), info=info,
                               data=np.ascontiguousarray(data, dtype=np.int8).reshape(-1))


def occupancy_grid_msg(occupancy_map: Any, t: float, frame: str = "map") -> Any:
    """nav_msgs/OccupancyGrid of a map (-1 unknown, 0..100)."""
    return _grid(t, frame, occupancy_map.resolution, tuple(occupancy_map.origin),
                 occupancy_map.data)


def costmap_msg(costmap: Any, t: float, frame: str = "map") -> Any:
    """nav_msgs/OccupancyGrid of a Costmap2D, costs scaled as Nav2 publishes them."""
    return _grid(t, frame, costmap.resolution, (costmap.origin_x, costmap.origin_y, 0.0),
                 COST_TO_OCCUPANCY[costmap.grid])


def occupancy_map_from_msg(msg: Any, source: str = "<bag>") -> Any:
    """An OccupancyMap from nav_msgs/OccupancyGrid."""
    from cogarch.ros.messages import yaw_of
    from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap

    info = msg.info
    data = np.asarray(msg.data, dtype=np.int8).reshape(int(info.height), int(info.width))
    o = info.origin
    return OccupancyMap(data.copy(), float(info.resolution),
                        (float(o.position.x), float(o.position.y), yaw_of(o.orientation)), source)


def path_msg(points: Sequence[tuple[float, float]], t: float, frame: str = "map") -> Any:
    """nav_msgs/Path through ``points``, each pose heading to the next."""
    poses = []
    n = len(points)
    head = header(t, frame)  # one header object for the path and all its poses
    for i, (x, y) in enumerate(points):
        nx, ny = points[min(i + 1, n - 1)]
        px, py = points[max(i - 1, 0)]
        yaw = math.atan2(ny - py, nx - px) if n > 1 else 0.0
        poses.append(TYPES.PoseStamped(header=head, pose=pose2d(x, y, yaw)))
    return TYPES.Path(header=head, poses=poses)


# ---------------------------------------------------------------------------------- people
def _marker(head: Any, ns: str, marker_id: int, kind: int, pose: Any,
            scale: tuple[float, float, float], colour: tuple[float, float, float, float],
            text: str = "", empty: tuple[Any, Any, Any] | None = None) -> Any:
    lifetime, texture, mesh = empty or _empty_parts(head)
    return TYPES.Marker(
        header=head, ns=ns, id=marker_id, type=kind, action=TYPES.Marker.ADD,
        pose=pose, scale=TYPES.Vector3(x=scale[0], y=scale[1], z=scale[2]),
        color=TYPES.ColorRGBA(r=colour[0], g=colour[1], b=colour[2], a=colour[3]),
        lifetime=lifetime, frame_locked=False, points=[], colors=[], texture_resource="",
        texture=texture, uv_coordinates=[], text=text, mesh_resource="", mesh_file=mesh,
        mesh_use_embedded_materials=False)


def _empty_parts(head: Any) -> tuple[Any, Any, Any]:
    """The parts every marker here leaves empty (no lifetime, texture or mesh), built once
    per message: the markers share them."""
    nothing = np.zeros(0, dtype=np.uint8)
    return (TYPES.Duration(sec=0, nanosec=0),
            TYPES.CompressedImage(header=head, format="", data=nothing),
            TYPES.MeshFile(filename="", data=nothing))


def people_markers(people: Sequence[Any], t: float, frame: str = "map",
                   zone_radius: dict[str, float] | None = None) -> Any:
    """visualization_msgs/MarkerArray: per person a disc of its personal zone coloured by mood
    and a label with id and mood above it. A DELETEALL first, so people who left vanish.

    Args:
        people: objects with ``id``, ``x``, ``y``, ``yaw`` and ``mood`` (navigation's Person).
        zone_radius: personal-zone radius by mood (the paper's by default).
    """
    radius = zone_radius or PERSONAL_ZONE_RADIUS
    head = header(t, frame)
    empty = _empty_parts(head)
    clear = _marker(head, "people", 0, TYPES.Marker.CUBE, pose2d(0, 0), (1, 1, 1),
                    (0, 0, 0, 0), empty=empty)
    clear.action = TYPES.Marker.DELETEALL
    markers = [clear]
    for i, person in enumerate(people):
        mood = person.mood if person.mood in MOOD_COLOURS else "neutral"
        r, g, b, a = MOOD_COLOURS[mood]
        zone = 2.0 * radius.get(mood, radius.get("neutral", 0.9))
        markers.append(_marker(head, "personal_zone", i, TYPES.Marker.CYLINDER,
                               pose2d(person.x, person.y, 0.0, 0.01), (zone, zone, 0.02),
                               (r, g, b, a), empty=empty))
        markers.append(_marker(head, "label", i, TYPES.Marker.TEXT_VIEW_FACING,
                               pose2d(person.x, person.y, 0.0, 1.8), (0.0, 0.0, 0.25),
                               (r, g, b, 1.0), text=f"{person.id} ({mood})", empty=empty))
    return TYPES.MarkerArray(markers=markers)


def people_poses(people: Sequence[Any], t: float, frame: str = "map") -> Any:
    """geometry_msgs/PoseArray of the people (position and heading), in ``people`` order."""
    return TYPES.PoseArray(header=header(t, frame),
                           poses=[pose2d(p.x, p.y, p.yaw) for p in people])


# ---------------------------------------------------------------------------------- images
#: sensor_msgs/Image encodings read, with their numpy dtype and channel count.
IMAGE_ENCODINGS: dict[str, tuple[str, int]] = {
    "rgb8": ("uint8", 3), "bgr8": ("uint8", 3), "rgba8": ("uint8", 4), "bgra8": ("uint8", 4),
    "mono8": ("uint8", 1), "8UC1": ("uint8", 1), "8UC3": ("uint8", 3),
    "mono16": ("uint16", 1), "16UC1": ("uint16", 1), "32FC1": ("float32", 1),
}


def image_msg(image: np.ndarray, t: float, frame: str, encoding: str | None = None) -> Any:
    """sensor_msgs/Image of an RGB uint8, a uint16 (mm) or a float32 (m) depth image."""
    image = np.ascontiguousarray(image)
    if encoding is None:
        encoding = {("uint8", 3): "rgb8", ("uint8", 1): "mono8", ("uint16", 1): "16UC1",
                    ("float32", 1): "32FC1"}.get(
            (image.dtype.name, 1 if image.ndim == 2 else image.shape[2]), "")
        if not encoding:
            raise RosError(f"no sensor_msgs/Image encoding for a {image.dtype} image of shape "
                           f"{image.shape}")
    height, width = image.shape[:2]
    return TYPES.Image(header=header(t, frame), height=height, width=width, encoding=encoding,
                       is_bigendian=0, step=int(image.strides[0]),
                       data=np.frombuffer(image.tobytes(), dtype=np.uint8))


def image_from_msg(msg: Any) -> np.ndarray:
    """An Image as RGB uint8 (colour encodings) or its single channel (depth, mono).

    Raises:
        RosError: an encoding not in IMAGE_ENCODINGS.
    """
    if msg.encoding not in IMAGE_ENCODINGS:
        raise RosError(f"image encoding '{msg.encoding}' is not supported (expected one of "
                       f"{', '.join(IMAGE_ENCODINGS)})")
    dtype, channels = IMAGE_ENCODINGS[msg.encoding]
    dt = np.dtype(dtype).newbyteorder(">" if msg.is_bigendian else "<")
    raw = np.frombuffer(np.asarray(msg.data, dtype=np.uint8).tobytes(), dtype=dt)
    row = int(msg.step) // dt.itemsize
    image = raw.reshape(int(msg.height), row)[:, :int(msg.width) * channels]
    image = image.reshape(int(msg.height), int(msg.width), channels).astype(dt.newbyteorder("="))
    if msg.encoding.startswith("bgr"):
        image = image[..., 2::-1]
    elif channels == 4:
        image = image[..., :3]
    return image[..., 0] if channels == 1 else np.ascontiguousarray(image[..., :3])


def compressed_image_from_msg(msg: Any) -> np.ndarray:
    """A CompressedImage (JPEG/PNG) as RGB uint8 (or one channel for a 16-bit depth PNG)."""
    import cv2

    image = cv2.imdecode(np.asarray(msg.data, dtype=np.uint8), cv2.IMREAD_UNCHANGED)
    if image is None:
        raise RosError(f"cannot decode a compressed image of format '{msg.format}'")
    if image.ndim == 3:
        return np.ascontiguousarray(cv2.cvtColor(image[..., :3], cv2.COLOR_BGR2RGB))
    return image


def camera_info_msg(intrinsics: Any, width: int, height: int, t: float, frame: str) -> Any:
    """sensor_msgs/CameraInfo of an undistorted pinhole camera (``plumb_bob``, zero
    distortion; K, the identity R, P = [K | 0], as a rectified monocular camera)."""
    from cogarch.ros.messages import typestore

    k = np.array([intrinsics.fx, 0.0, intrinsics.cx, 0.0, intrinsics.fy, intrinsics.cy,
                  0.0, 0.0, 1.0])
    p = np.array([intrinsics.fx, 0.0, intrinsics.cx, 0.0, 0.0, intrinsics.fy, intrinsics.cy,
                  0.0, 0.0, 0.0, 1.0, 0.0])
    roi = typestore().types["sensor_msgs/msg/RegionOfInterest"](
        x_offset=0, y_offset=0, height=0, width=0, do_rectify=False)
    return TYPES.CameraInfo(header=header(t, frame), height=int(height), width=int(width),
                            distortion_model="plumb_bob", d=np.zeros(5), k=k,
                            r=np.eye(3).reshape(-1), p=p, binning_x=0, binning_y=0, roi=roi)


def camera_intrinsics_from_msg(msg: Any) -> Any:
    """CameraIntrinsics (fx, fy, cx, cy) of a sensor_msgs/CameraInfo."""
    from cogarch.tier4_skills.people.projection import CameraIntrinsics

    k = np.asarray(msg.k, dtype=np.float64)
    return CameraIntrinsics(float(k[0]), float(k[4]), float(k[2]), float(k[5]))


__all__ = ["COST_TO_OCCUPANCY", "MOOD_COLOURS", "scan_msg", "scan_from_msg", "transform_stamped",
           "tf_message", "transform_from_msg", "odometry_msg", "odometry_from_msg", "twist_msg",
           "occupancy_grid_msg", "costmap_msg", "occupancy_map_from_msg", "path_msg",
           "people_markers", "people_poses", "image_msg", "image_from_msg",
           "compressed_image_from_msg", "camera_info_msg", "camera_intrinsics_from_msg", "quaternion_yaw"]


# ------------------------------------------------------------- cogarch_msgs (speech, people)
def utterance_msg(text: str, t: float, *, speaker: str = "", to: str | None = None,
                  at: tuple[float, float] | None = None) -> Any:
    """cogarch_msgs/Utterance: ``text`` said by ``speaker``, meant for ``to`` or aimed at the
    map point ``at``."""
    point = TYPES.Point(x=float(at[0]), y=float(at[1]), z=0.0) if at is not None \
        else TYPES.Point(x=0.0, y=0.0, z=0.0)
    return TYPES.Utterance(stamp=stamp(t), speaker=speaker, to=to or "", aimed=at is not None,
                           at=point, text=text)


def person_observations_msg(observations: Sequence[Any], t: float, frame: str = "base_link"
                            ) -> Any:
    """cogarch_msgs/PersonObservationArray of :class:`~cogarch.observations.PersonObservation`
    (all in ``frame``); an observation's ``extra["name"]`` is the recogniser's name."""
    from cogarch.observations import MOODS

    people = []
    for obs in observations:
        if obs.frame != frame:
            raise RosError(f"an observation in '{obs.frame}' cannot go into an array in "
                           f"'{frame}'")
        probabilities = obs.mood_probabilities
        people.append(TYPES.PersonObservation(
            position=TYPES.Point(x=float(obs.position[0]), y=float(obs.position[1]),
                                 z=float(obs.position[2])),
            confidence=float(obs.confidence), mood=obs.mood or "",
            mood_probabilities=np.array([probabilities.get(m, 0.0) for m in MOODS]
                                        if probabilities else [], dtype=np.float64),
            facing_robot=bool(obs.facing_robot), name=str(obs.extra.get("name", ""))))
    return TYPES.PersonObservationArray(header=header(t, frame), people=people)


def person_observations_from_msg(msg: Any, t: float | None = None) -> list[Any]:
    """The observations of a PersonObservationArray, stamped ``t`` (None: the header's).

    Raises:
        RosError: mood probabilities that are not one per mood.
    """
    from cogarch.observations import MOODS, PersonObservation

    when = seconds(msg.header.stamp) if t is None else t
    out = []
    for person in msg.people:
        probabilities = np.asarray(person.mood_probabilities, dtype=float)
        if len(probabilities) not in (0, len(MOODS)):
            raise RosError(f"a person observation with {len(probabilities)} mood "
                           f"probabilities (expected none or {len(MOODS)}: {', '.join(MOODS)})")
        p = person.position
        out.append(PersonObservation(
            position=(float(p.x), float(p.y), float(p.z)), frame=msg.header.frame_id,
            stamp=when, confidence=float(person.confidence), mood=person.mood or None,
            mood_probabilities={m: float(v) for m, v in zip(MOODS, probabilities)} or None,
            facing_robot=bool(person.facing_robot),
            extra={"name": person.name} if person.name else {}))
    return out
