"""Social-navigation metrics: pure functions on robot and people trajectories (see docs/metrics.md)."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

# The paper's mood-dependent personal-zone radii (metres, from the person's centre) and Hall's
# fixed distances as HuNavSim's evaluator uses them; re-exported for the metrics' users.
from cogarch.proxemics import HALL_ZONES, PERSONAL_ZONE_RADIUS

#: HuNavSim counts a collision when the surface gap is below this (metres).
COLLISION_GAP = 0.02


@dataclass(frozen=True)
class Trajectory:
    """A robot's sampled 2D pose over time, in the map frame.

    Attributes:
        t: sample times (s), strictly increasing.
        x, y: positions (m).
        yaw: headings (rad).
    """

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    yaw: np.ndarray

    def __post_init__(self) -> None:
        arrays = [np.asarray(a, dtype=float) for a in (self.t, self.x, self.y, self.yaw)]
        n = len(arrays[0])
        if any(a.ndim != 1 or len(a) != n for a in arrays):
            raise ValueError("trajectory arrays t, x, y, yaw must be 1-D and of equal length")
        if n == 0:
            raise ValueError("trajectory has no samples")
        if n > 1 and np.any(np.diff(arrays[0]) <= 0):
            raise ValueError("trajectory times must be strictly increasing")
        for name, a in zip(("t", "x", "y", "yaw"), arrays):
            object.__setattr__(self, name, a)

    @classmethod
    def from_rows(cls, rows: Sequence[Sequence[float]] | np.ndarray) -> Trajectory:
        """Build from rows (t, x, y, yaw)."""
        a = np.asarray(rows, dtype=float).reshape(-1, 4)
        return cls(a[:, 0], a[:, 1], a[:, 2], a[:, 3])

    @property
    def xy(self) -> np.ndarray:
        return np.column_stack([self.x, self.y])

    def __len__(self) -> int:
        return len(self.t)


@dataclass(frozen=True)
class PersonTrack:
    """One person's ground-truth positions and mood over time.

    Attributes:
        id: the person's name.
        t, x, y: sample times (s) and positions (m); a standing person may give one sample.
        mood: one mood for the whole run, or one per sample (a person may change mood).
        radius: body radius (m), for surface distances and collisions.
    """

    id: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    mood: str | Sequence[str] = "neutral"
    radius: float = 0.25

    def __post_init__(self) -> None:
        for name in ("t", "x", "y"):
            object.__setattr__(self, name, np.atleast_1d(np.asarray(getattr(self, name), float)))
        if not (len(self.t) == len(self.x) == len(self.y)) or len(self.t) == 0:
            raise ValueError(f"person '{self.id}': t, x, y must be non-empty and equal length")
        moods = [self.mood] if isinstance(self.mood, str) else list(self.mood)
        if not isinstance(self.mood, str) and len(moods) != len(self.t):
            raise ValueError(f"person '{self.id}': one mood per sample expected")
        for m in moods:
            if m not in PERSONAL_ZONE_RADIUS:
                raise ValueError(f"person '{self.id}': unknown mood {m!r}; "
                                 f"expected one of {sorted(PERSONAL_ZONE_RADIUS)}")

    @classmethod
    def standing(cls, id: str, x: float, y: float, mood: str = "neutral",
                 radius: float = 0.25) -> PersonTrack:
        """A person who does not move."""
        return cls(id, np.array([0.0]), np.array([x]), np.array([y]), mood, radius)

    def positions_at(self, times: np.ndarray) -> np.ndarray:
        """Positions (N x 2) at ``times``, linearly interpolated (held outside the samples)."""
        return np.column_stack([np.interp(times, self.t, self.x), np.interp(times, self.t, self.y)])

    def zone_radius_at(self, times: np.ndarray) -> np.ndarray:
        """The mood-dependent personal-zone radius at ``times`` (the last mood before each time)."""
        if isinstance(self.mood, str):
            return np.full(len(times), PERSONAL_ZONE_RADIUS[self.mood])
        radii = np.array([PERSONAL_ZONE_RADIUS[m] for m in self.mood])
        index = np.clip(np.searchsorted(self.t, times, side="right") - 1, 0, len(self.t) - 1)
        return radii[index]


# --------------------------------------------------------------------------- efficiency
def path_length(robot: Trajectory) -> float:
    """d_t: distance travelled, the sum of the straight segments between samples (m)."""
    return float(np.sum(np.hypot(np.diff(robot.x), np.diff(robot.y))))


def navigation_time(robot: Trajectory) -> float:
    """tau: time from the first to the last sample (s)."""
    return float(robot.t[-1] - robot.t[0])


def cumulative_heading_change(robot: Trajectory) -> float:
    """CHC: sum of absolute heading changes between samples, each wrapped to (-pi, pi] (rad)."""
    dyaw = np.diff(robot.yaw)
    return float(np.sum(np.abs(np.arctan2(np.sin(dyaw), np.cos(dyaw)))))


def mean_jerk(robot: Trajectory) -> float:
    """Mean magnitude of the third time derivative of position (m/s^3).

    Successive divided differences, each placed at the midpoint of its interval, so no
    one-sided edge formula distorts the ends. Fewer than four samples give 0.
    """
    if len(robot) < 4:
        return 0.0
    t, x, y = robot.t, robot.x, robot.y
    for _ in range(3):
        dt = np.diff(t)
        x, y = np.diff(x) / dt, np.diff(y) / dt
        t = 0.5 * (t[:-1] + t[1:])
    return float(np.mean(np.hypot(x, y)))


def visited_in_order(robot: Trajectory, waypoints: Sequence[tuple[float, float]],
                     tolerance: float) -> bool:
    """Whether the robot came within ``tolerance`` of each waypoint, in the given order."""
    start = 0
    xy = robot.xy
    for wx, wy in waypoints:
        near = np.flatnonzero(np.hypot(xy[start:, 0] - wx, xy[start:, 1] - wy) <= tolerance)
        if len(near) == 0:
            return False
        start += int(near[0])
    return True


# ------------------------------------------------------------------------------ distances
def centre_distances(robot: Trajectory, person: PersonTrack) -> np.ndarray:
    """Distance between the robot's and the person's centres at each robot sample (m)."""
    p = person.positions_at(robot.t)
    return np.hypot(robot.x - p[:, 0], robot.y - p[:, 1])


def min_centre_distance(robot: Trajectory, person: PersonTrack) -> float:
    """d_min as in the paper (and Vega et al.): closest centre-to-centre distance (m).

    Compared directly with the personal-zone radius, which is measured from the centre.
    """
    return float(np.min(centre_distances(robot, person)))


def surface_distances(robot: Trajectory, person: PersonTrack, robot_radius: float) -> np.ndarray:
    """HuNavSim's distance |xr - xp| - rr - rp, floored at 0, at each robot sample (m)."""
    return np.maximum(centre_distances(robot, person) - robot_radius - person.radius, 0.0)


def min_surface_distance(robot: Trajectory, person: PersonTrack, robot_radius: float) -> float:
    """Closest body-to-body gap (HuNavSim's closest-person distance), 0 when they touch (m)."""
    return float(np.min(surface_distances(robot, person, robot_radius)))


def _fraction_inside(robot: Trajectory, person: PersonTrack,
                     radius: float | np.ndarray) -> np.ndarray:
    """For each sample interval, the fraction of it the robot's centre is inside ``radius``.

    Robot and person move linearly between the robot's samples, so their offset is
    q(s) = q0 + s dq for s in [0, 1], and |q(s)| < r is a quadratic inequality solved exactly:
    no error from the sample spacing, for any sampling.
    """
    q = robot.xy - person.positions_at(robot.t)
    q0, dq = q[:-1], np.diff(q, axis=0)
    r = np.broadcast_to(np.asarray(radius, dtype=float), (len(q0),))
    a = np.sum(dq * dq, axis=1)
    b = 2.0 * np.sum(q0 * dq, axis=1)
    c = np.sum(q0 * q0, axis=1) - r * r
    moving = a > 1e-15
    fraction = np.where(c < 0, 1.0, 0.0)  # robot and person not moving relative to each other
    disc = b * b - 4 * a * c
    ok = moving & (disc > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        root = np.sqrt(np.where(ok, disc, 0.0))
        s1 = (-b - root) / (2 * np.where(moving, a, 1.0))
        s2 = (-b + root) / (2 * np.where(moving, a, 1.0))
    crossing = np.clip(np.minimum(s2, 1.0) - np.maximum(s1, 0.0), 0.0, 1.0)
    fraction[moving] = np.where(ok[moving], crossing[moving], 0.0)
    return fraction


def _interval_midpoints(robot: Trajectory) -> np.ndarray:
    return 0.5 * (robot.t[:-1] + robot.t[1:])


def time_fraction_inside(robot: Trajectory, person: PersonTrack,
                         radius: float | np.ndarray | None = None) -> float:
    """Fraction of navigation time the robot's centre is strictly inside a circle round the person.

    Args:
        radius: the circle (m); None means the person's mood-dependent personal zone (the mood
            at the middle of each sample interval).
    """
    if len(robot) < 2:
        return 0.0
    r = person.zone_radius_at(_interval_midpoints(robot)) if radius is None else radius
    dt = np.diff(robot.t)
    return float(np.sum(dt * _fraction_inside(robot, person, r)) / np.sum(dt))


def _time_inside_anyone(robot: Trajectory, people: Sequence[PersonTrack],
                        radius_of: Callable[[PersonTrack], float | np.ndarray]) -> float:
    """Percentage of time inside at least one person's circle.

    Within one interval two people's zones may both be entered; the union is bounded below by
    the larger fraction, which is exact unless two crossings fall inside the same interval.
    """
    dt = np.diff(robot.t)
    inside = np.zeros(len(dt))
    for person in people:
        inside = np.maximum(inside, _fraction_inside(robot, person, radius_of(person)))
    return float(100.0 * np.sum(dt * inside) / np.sum(dt))


def personal_space_intrusion(robot: Trajectory, people: Sequence[PersonTrack]) -> float:
    """Psi: percentage of time inside at least one person's mood-dependent personal zone."""
    if len(robot) < 2 or not people:
        return 0.0
    mid = _interval_midpoints(robot)
    return _time_inside_anyone(robot, people, lambda p: p.zone_radius_at(mid))


def hall_zone_intrusion(robot: Trajectory, people: Sequence[PersonTrack],
                        zones: Mapping[str, float] = HALL_ZONES) -> dict[str, float]:
    """Percentage of time anyone is within each fixed Hall distance (centre distance).

    Zones are nested (inside "personal" includes inside "intimate"); HuNavSim's exclusive
    bands are differences of consecutive values.
    """
    if len(robot) < 2 or not people:
        return {name: 0.0 for name in zones}
    return {name: _time_inside_anyone(robot, people, lambda p, r=r: r)
            for name, r in zones.items()}


def collisions(robot: Trajectory, people: Sequence[PersonTrack], robot_radius: float,
               gap: float = COLLISION_GAP) -> int:
    """Number of contact episodes: times a person's surface gap falls below ``gap``."""
    count = 0
    for person in people:
        touching = surface_distances(robot, person, robot_radius) < gap
        count += int(touching[0]) + int(np.sum(touching[1:] & ~touching[:-1]))
    return count


# -------------------------------------------------------------------------- time to collision
def _velocities(t: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    if len(t) < 2:
        return np.zeros((len(t), 2))
    return np.column_stack([np.gradient(x, t), np.gradient(y, t)])


def _person_velocities_at(person: PersonTrack, times: np.ndarray) -> np.ndarray:
    """(N, 2) the person's velocity (finite differences) interpolated to ``times``; zero for
    someone given by a single sample (standing)."""
    if len(person.t) < 2:
        return np.zeros((len(times), 2))
    pv = _velocities(person.t, person.x, person.y)
    return np.column_stack([np.interp(times, person.t, pv[:, 0]),
                            np.interp(times, person.t, pv[:, 1])])


def time_to_collision(robot: Trajectory, person: PersonTrack, robot_radius: float) -> np.ndarray:
    """Constant-velocity time until the two discs touch, at each robot sample (s; inf if never).

    Solves |p + v s| = rr + rp for the smallest s >= 0, with p and v the person's position and
    velocity relative to the robot; 0 when already touching.
    """
    pp = person.positions_at(robot.t)
    pv = _person_velocities_at(person, robot.t)
    p = pp - robot.xy
    v = pv - _velocities(robot.t, robot.x, robot.y)
    r = robot_radius + person.radius
    a = np.sum(v * v, axis=1)
    b = 2.0 * np.sum(p * v, axis=1)
    c = np.sum(p * p, axis=1) - r * r
    disc = b * b - 4 * a * c
    ttc = np.full(len(p), np.inf)
    approaching = (a > 1e-12) & (disc >= 0) & (b < 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        s = (-b - np.sqrt(np.where(disc > 0, disc, 0.0))) / (2 * a)
    ttc[approaching] = s[approaching]
    ttc[c <= 0] = 0.0
    return ttc


def min_time_to_collision(robot: Trajectory, people: Sequence[PersonTrack],
                          robot_radius: float) -> float:
    """The smallest constant-velocity time to collision with anyone over the run (s; inf if never)."""
    if not people:
        return math.inf
    return float(min(np.min(time_to_collision(robot, p, robot_radius)) for p in people))


# ------------------------------------------------------------- beyond the paper (HuNavSim)
#: Below this speed (m/s) the robot counts as not moving (HuNavSim's time_not_moving).
STILL_SPEED = 0.01


def shortest_route_length(start: tuple[float, float],
                          waypoints: Sequence[tuple[float, float]]) -> float:
    """Length of the straight legs start -> waypoint 1 -> ... (m): the shortest route when no
    wall stands between consecutive waypoints, as in the paper's experiments' room."""
    points = np.array([start, *waypoints], dtype=float)
    return float(np.sum(np.hypot(*np.diff(points, axis=0).T))) if len(points) > 1 else 0.0


def path_length_ratio(robot: Trajectory, waypoints: Sequence[tuple[float, float]]) -> float:
    """SocNavBench's path_length_ratio: d_t over the shortest route through the waypoints."""
    shortest = shortest_route_length((float(robot.x[0]), float(robot.y[0])), waypoints)
    return path_length(robot) / shortest if shortest > 0 else math.nan


def closest_person_distances(robot: Trajectory, people: Sequence[PersonTrack],
                             robot_radius: float) -> np.ndarray:
    """At each robot sample, the surface gap to the closest person (m; inf with nobody)."""
    if not people:
        return np.full(len(robot), np.inf)
    return np.min([surface_distances(robot, p, robot_radius) for p in people], axis=0)


def time_not_moving(robot: Trajectory, still_speed: float = STILL_SPEED) -> float:
    """HuNavSim's time_not_moving: seconds spent below ``still_speed`` (interval midpoints)."""
    if len(robot) < 2:
        return 0.0
    dt = np.diff(robot.t)
    speed = np.hypot(np.diff(robot.x), np.diff(robot.y)) / dt
    return float(np.sum(dt[speed < still_speed]))


def hall_band_intrusion(hall: Mapping[str, float]) -> dict[str, float]:
    """HuNavSim's exclusive bands from the nested Hall percentages (intimate, then personal
    beyond intimate, then social beyond personal)."""
    return {"intimate_space_intrusions": hall.get("intimate", 0.0),
            "personal_space_intrusions": hall.get("personal", 0.0) - hall.get("intimate", 0.0),
            "social_space_intrusions": hall.get("social", 0.0) - hall.get("personal", 0.0)}


def social_force_on_agents(robot: Trajectory, people: Sequence[PersonTrack],
                           social: float = 2.1, lambda_importance: float = 2.0,
                           gamma: float = 0.35, n: float = 2.0, n_prime: float = 3.0) -> float:
    """The robot's effect on people: the social force it exerts on them, summed over people
    and integrated over time (m/s; HuNavSim's social_force_on_agents, with its model's
    weights: Moussaid et al. 2009's interaction term, the robot as the other agent)."""
    if len(robot) < 2 or not people:
        return 0.0
    rv = _velocities(robot.t, robot.x, robot.y)
    mid_dt = np.gradient(robot.t)
    total = 0.0
    for person in people:
        pp = person.positions_at(robot.t)
        pv = _person_velocities_at(person, robot.t)
        diff = robot.xy - pp                      # from the person to the robot
        dist = np.maximum(np.hypot(diff[:, 0], diff[:, 1]), 1e-9)
        e = diff / dist[:, None]
        inter = lambda_importance * (pv - rv) + e
        inter_len = np.maximum(np.hypot(inter[:, 0], inter[:, 1]), 1e-9)
        t_dir = inter / inter_len[:, None]
        theta = np.arctan2(t_dir[:, 0] * e[:, 1] - t_dir[:, 1] * e[:, 0],
                           np.sum(t_dir * e, axis=1))
        b = gamma * inter_len
        f_v = np.exp(-dist / b - (n_prime * b * theta) ** 2)
        f_a = np.exp(-dist / b - (n * b * theta) ** 2)
        total += float(np.sum(social * np.hypot(f_v, f_a) * mid_dt))
    return total


# ------------------------------------------------------------------------------ one run
@dataclass
class RunMetrics:
    """Every metric of one run, ready for tables (see docs/metrics.md for each formula)."""

    success: bool
    d_t: float
    tau: float
    psi: float
    chc: float
    jerk: float
    collisions: int
    ttc_min: float
    d_min: dict[str, float] = field(default_factory=dict)
    d_min_surface: dict[str, float] = field(default_factory=dict)
    psi_person: dict[str, float] = field(default_factory=dict)
    hall: dict[str, float] = field(default_factory=dict)
    path_length_ratio: float = math.nan
    avg_closest_person: float = math.inf
    minimum_distance_to_people: float = math.inf
    time_not_moving: float = 0.0
    social_force_on_agents: float = 0.0

    def flat(self) -> dict[str, float]:
        """One name -> number mapping (per-person values as ``d_min[<id>]``)."""
        out: dict[str, float] = {
            "success": float(self.success), "d_t": self.d_t, "tau": self.tau, "psi": self.psi,
            "chc": self.chc, "jerk": self.jerk, "collisions": float(self.collisions),
            "ttc_min": self.ttc_min, "time_to_reach_goal": self.tau if self.success else math.nan,
            "path_length_ratio": self.path_length_ratio,
            "avg_closest_person": self.avg_closest_person,
            "minimum_distance_to_people": self.minimum_distance_to_people,
            "time_not_moving": self.time_not_moving,
            "social_force_on_agents": self.social_force_on_agents}
        out.update(hall_band_intrusion(self.hall))
        for key in ("d_min", "d_min_surface", "psi_person"):
            for pid, value in getattr(self, key).items():
                out[f"{key}[{pid}]"] = value
        for zone, value in self.hall.items():
            out[f"hall_{zone}"] = value
        return out


def evaluate_run(robot: Trajectory, people: Sequence[PersonTrack], robot_radius: float,
                 waypoints: Sequence[tuple[float, float]], goal_tolerance: float,
                 reached: bool | None = None) -> RunMetrics:
    """All metrics of one run.

    Args:
        robot: the robot's ground-truth trajectory.
        people: everyone in the scene (ground truth, not what the robot perceived).
        robot_radius: the robot's footprint radius (m).
        waypoints: the goals in order; success needs all visited and no collision.
        goal_tolerance: how close counts as reaching a waypoint (m).
        reached: the navigation skill's own verdict, AND-ed in when given (a run that timed out
            may still pass near the goal).
    """
    n_collisions = collisions(robot, people, robot_radius)
    visited = visited_in_order(robot, waypoints, goal_tolerance)
    ok = visited and n_collisions == 0 and (reached is None or reached)
    closest = closest_person_distances(robot, people, robot_radius)
    return RunMetrics(
        path_length_ratio=path_length_ratio(robot, waypoints),
        avg_closest_person=float(np.mean(closest)),
        minimum_distance_to_people=float(np.min(closest)),
        time_not_moving=time_not_moving(robot),
        social_force_on_agents=social_force_on_agents(robot, people),
        success=ok, d_t=path_length(robot), tau=navigation_time(robot),
        psi=personal_space_intrusion(robot, people), chc=cumulative_heading_change(robot),
        jerk=mean_jerk(robot), collisions=n_collisions,
        ttc_min=min_time_to_collision(robot, people, robot_radius),
        d_min={p.id: min_centre_distance(robot, p) for p in people},
        d_min_surface={p.id: min_surface_distance(robot, p, robot_radius) for p in people},
        psi_person={p.id: 100.0 * time_fraction_inside(robot, p) for p in people},
        hall=hall_zone_intrusion(robot, people))
