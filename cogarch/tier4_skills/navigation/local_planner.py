"""Local planner: the Dynamic Window Approach (ROS dwa_local_planner's scoring) on the local costmap.

Each control cycle samples forward speeds v and turn rates w reachable within the acceleration
limits in one control period, rolls each pair out for ``sim_time`` seconds, rejects any
trajectory entering a cell >= INSCRIBED (253: obstacles, the inscribed zone and personal zones
of the social layer), and picks the lowest
``path_distance_bias * d_path + goal_distance_bias * d_goal + occdist_scale * max_cost``,
where d_path is the endpoint's distance to the global path and d_goal its distance to a
carrot point ``lookahead`` metres along the path. People's personal zones (given as
Gaussians, see :func:`zone_rows`) add ``zone_penalty`` to any trajectory that enters one from
outside: the robot keeps out whenever some admissible trajectory does, and crosses (the
cheapest way) only when none does -- the paper's "keep the robot in the cell with less cost"
without turning a zone into a wall.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cogarch.kernels import njit
from cogarch.errors import ConfigError
from cogarch.tier4_skills.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    NO_INFORMATION,
    Costmap2D,
)


@dataclass
class VelocityCommand:
    """The chosen command and why.

    Attributes:
        linear, angular: m/s and rad/s.
        valid: false when every sampled trajectory was rejected (the robot is blocked).
        trajectory: (x, y) points of the chosen rollout.
        reason: why no valid command was found.
    """

    linear: float = 0.0
    angular: float = 0.0
    valid: bool = True
    trajectory: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    reason: str = ""


class DWAPlanner:
    """Dynamic Window Approach controller.

    Args:
        max_vel_x, min_vel_x: forward speed limits (m/s); the paper's experiments use 0.3.
        max_vel_theta: turn-rate limit (rad/s), both directions.
        acc_lim_x, acc_lim_theta: acceleration limits (m/s^2, rad/s^2).
        vx_samples, vtheta_samples: samples of v and w in the dynamic window.
        sim_time: rollout horizon (s); sim_granularity: rollout step (s).
        path_distance_bias, goal_distance_bias, occdist_scale: score weights (per metre, per
            metre, per cost unit).
        lookahead: distance (m) along the path of the carrot point the goal term pulls to.
        controller_frequency: control rate (Hz), the dynamic window's time step.
        zone_penalty: score added to a trajectory entering a personal zone from outside
            (100 outweighs ~3 m of path distance: a zone is entered only when every other
            trajectory is rejected).
    """

    def __init__(self, *, max_vel_x: float = 0.3, min_vel_x: float = 0.0,
                 max_vel_theta: float = 1.0, acc_lim_x: float = 1.0, acc_lim_theta: float = 3.0,
                 vx_samples: int = 6, vtheta_samples: int = 21, sim_time: float = 1.5,
                 sim_granularity: float = 0.1, path_distance_bias: float = 32.0,
                 goal_distance_bias: float = 20.0, occdist_scale: float = 0.02,
                 lookahead: float = 1.0, controller_frequency: float = 10.0,
                 zone_penalty: float = 100.0) -> None:
        checks = {"max_vel_x": max_vel_x > 0, "min_vel_x": min_vel_x <= max_vel_x,
                  "max_vel_theta": max_vel_theta > 0, "acc_lim_x": acc_lim_x > 0,
                  "acc_lim_theta": acc_lim_theta > 0, "vx_samples": vx_samples >= 1,
                  "vtheta_samples": vtheta_samples >= 1, "sim_time": sim_time > 0,
                  "sim_granularity": 0 < sim_granularity <= sim_time,
                  "lookahead": lookahead > 0, "controller_frequency": controller_frequency > 0,
                  "zone_penalty": zone_penalty >= 0}
        for key, ok in checks.items():
            if not ok:
                raise ConfigError(f"invalid value {locals()[key]!r}", key=key)
        self.max_vel_x = float(max_vel_x)
        self.min_vel_x = float(min_vel_x)
        self.max_vel_theta = float(max_vel_theta)
        self.acc_lim_x = float(acc_lim_x)
        self.acc_lim_theta = float(acc_lim_theta)
        self.vx_samples = int(vx_samples)
        self.vtheta_samples = int(vtheta_samples)
        self.sim_time = float(sim_time)
        self.sim_granularity = float(sim_granularity)
        self.path_distance_bias = float(path_distance_bias)
        self.goal_distance_bias = float(goal_distance_bias)
        self.occdist_scale = float(occdist_scale)
        self.lookahead = float(lookahead)
        self.controller_frequency = float(controller_frequency)
        self.zone_penalty = float(zone_penalty)

    def dynamic_window(self, v: float, w: float) -> tuple[np.ndarray, np.ndarray]:
        """The sampled speeds and turn rates reachable in one control period."""
        dt = 1.0 / self.controller_frequency
        v_lo = max(self.min_vel_x, v - self.acc_lim_x * dt)
        v_hi = min(self.max_vel_x, v + self.acc_lim_x * dt)
        w_lo = max(-self.max_vel_theta, w - self.acc_lim_theta * dt)
        w_hi = min(self.max_vel_theta, w + self.acc_lim_theta * dt)
        vs = _linspace(v_lo, max(v_lo, v_hi), self.vx_samples)
        ws = _linspace(w_lo, max(w_lo, w_hi), self.vtheta_samples)
        # Always offer "stop turning" and "stand still" when they are reachable.
        if w_lo <= 0.0 <= w_hi:
            ws = sorted(set(ws) | {0.0})
        if v_lo <= 0.0 <= v_hi:
            vs = sorted(set(vs) | {0.0})
        return np.array(vs, dtype=np.float64), np.array(ws, dtype=np.float64)

    def rollout(self, pose: tuple[float, float, float], vs: np.ndarray,
                ws: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Trajectories for every (v, w) pair: (v, w, xs, ys) with xs, ys of shape (K, steps)."""
        v, w = np.meshgrid(vs, ws, indexing="ij")
        v, w = v.ravel(), w.ravel()
        steps = max(1, int(round(self.sim_time / self.sim_granularity)))
        t = np.arange(1, steps + 1) * (self.sim_time / steps)
        x0, y0, yaw0 = pose
        yaw = yaw0 + w[:, None] * t[None, :]
        turning = np.abs(w) > 1e-6
        safe_w = np.where(turning, w, 1.0)[:, None]
        # Exact arcs of a unicycle at constant (v, w); straight lines when w is ~0.
        xs = np.where(turning[:, None], x0 + v[:, None] / safe_w * (np.sin(yaw) - math.sin(yaw0)),
                      x0 + v[:, None] * t[None, :] * math.cos(yaw0))
        ys = np.where(turning[:, None], y0 - v[:, None] / safe_w * (np.cos(yaw) - math.cos(yaw0)),
                      y0 + v[:, None] * t[None, :] * math.sin(yaw0))
        return v, w, xs, ys

    def compute_velocity(self, pose: tuple[float, float, float], velocity: tuple[float, float],
                         path: np.ndarray | list[tuple[float, float]],
                         costmap: Costmap2D, zones: np.ndarray | None = None) -> VelocityCommand:
        """The best command from ``pose`` (map frame) at ``velocity`` (v, w) to follow ``path``.

        ``zones``: personal zones as rows of :func:`zone_rows` (None: none).
        """
        path = np.asarray(path, dtype=np.float64).reshape(-1, 2)
        if len(path) == 0:
            return VelocityCommand(valid=False, reason="no path to follow")
        vs, ws = self.dynamic_window(*velocity)
        # meshgrid(ij).ravel() (concatenate: np.tile's Python wrapper cost more than the copy)
        v, w = np.repeat(vs, len(ws)), np.concatenate([ws] * len(vs))
        steps = max(1, int(round(self.sim_time / self.sim_granularity)))
        here = costmap.cost_at(pose[0], pose[1])
        nearest = self._nearest_index(path, pose)
        rest = path[nearest:]
        along = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(rest, axis=0).T))])
        carrot = rest[min(int(np.searchsorted(along, self.lookahead)), len(rest) - 1)]
        # The path beyond twice the lookahead cannot matter to a rollout of this horizon.
        segment = np.ascontiguousarray(
            rest[along <= 2.0 * self.lookahead + self.max_vel_x * self.sim_time])
        # One compiled pass rolls out, looks up and scores every (v, w) pair: the numpy
        # version spent most of its time allocating (K, steps) temporaries.
        best = _best_rollout(float(pose[0]), float(pose[1]), float(pose[2]), v, w, steps,
                             self.sim_time / steps, costmap.grid, costmap.origin_x,
                             costmap.origin_y, costmap.resolution, here, segment,
                             float(carrot[0]), float(carrot[1]), self.path_distance_bias,
                             self.goal_distance_bias, self.occdist_scale,
                             _NO_ZONES if zones is None or len(zones) == 0
                             else np.ascontiguousarray(zones, dtype=np.float64),
                             self.zone_penalty)
        if best < 0:
            return VelocityCommand(valid=False, reason=f"all {len(v)} trajectories collide or "
                                                       f"enter a personal zone")
        return VelocityCommand(float(v[best]), float(w[best]), True,
                               _arc(float(pose[0]), float(pose[1]), float(pose[2]),
                                    float(v[best]), float(w[best]), steps,
                                    self.sim_time / steps))

    @staticmethod
    def _nearest_index(path: np.ndarray, pose: tuple[float, float, float]) -> int:
        return int(np.argmin(np.hypot(path[:, 0] - pose[0], path[:, 1] - pose[1])))


_NO_ZONES = np.zeros((0, 7))


def zone_rows(zones: list[tuple[float, float, float, float, float, float, float]]) -> np.ndarray:
    """Personal zones for :meth:`DWAPlanner.compute_velocity`, one row per person:
    (x, y, cos heading, sin heading, front variance, variance, level). A point is inside when
    ``along^2 / (2 var_along) + across^2 / (2 var) < level`` (var_along the front variance
    ahead of the person, the variance behind)."""
    return np.asarray(zones, dtype=np.float64).reshape(-1, 7)


@njit(cache=True)
def _in_zone(zones: np.ndarray, x: float, y: float) -> bool:  # pragma: no cover - compiled
    for j in range(zones.shape[0]):
        dx = x - zones[j, 0]
        dy = y - zones[j, 1]
        along = zones[j, 2] * dx + zones[j, 3] * dy
        across = -zones[j, 3] * dx + zones[j, 2] * dy
        var_along = zones[j, 4] if along > 0 else zones[j, 5]
        if along * along / (2 * var_along) + across * across / (2 * zones[j, 5]) < zones[j, 6]:
            return True
    return False


def _linspace(start: float, stop: float, num: int) -> list[float]:
    """``np.linspace(start, stop, num)`` with the same arithmetic, as a list (no array
    overhead: it runs twice per control cycle on ~20 numbers)."""
    div = num - 1
    delta = stop - start
    if div > 0:
        step = delta / div
        raw = [(i / div) * delta for i in range(num)] if step == 0 \
            else [float(i) * step for i in range(num)]
    else:
        raw = [float(i) * delta for i in range(num)]
    out = [y + start for y in raw]
    if num > 1:
        out[-1] = stop
    return out


@njit(cache=True)
def _arc(x0: float, y0: float, yaw0: float, v: float, w: float, steps: int,
         step_time: float) -> np.ndarray:  # pragma: no cover - compiled
    """(steps, 2) points of one rollout, with the arithmetic of :meth:`DWAPlanner.rollout`."""
    out = np.empty((steps, 2))
    sin0, cos0 = math.sin(yaw0), math.cos(yaw0)
    turning = abs(w) > 1e-6
    for i in range(steps):
        t = (i + 1) * step_time
        if turning:
            yaw = yaw0 + w * t
            out[i, 0] = x0 + v / w * (math.sin(yaw) - sin0)
            out[i, 1] = y0 - v / w * (math.cos(yaw) - cos0)
        else:
            out[i, 0] = x0 + v * t * cos0
            out[i, 1] = y0 + v * t * sin0
    return out


@njit(cache=True)
def _best_rollout(x0: float, y0: float, yaw0: float, v: np.ndarray, w: np.ndarray, steps: int,
                  step_time: float, grid: np.ndarray, origin_x: float, origin_y: float,
                  resolution: float, here: int, segment: np.ndarray, carrot_x: float,
                  carrot_y: float, path_bias: float, goal_bias: float,
                  occdist_scale: float, zones: np.ndarray,
                  zone_penalty: float) -> int:  # pragma: no cover - compiled
    """Index of the lowest-scoring admissible (v, w) pair, or -1 when every one is rejected.

    Same arithmetic as :meth:`DWAPlanner.rollout` and the scoring it replaced: exact unicycle
    arcs, a cell's cost by flooring, NO_INFORMATION outside the grid.
    """
    height, width = grid.shape
    inside_zone = INSCRIBED_INFLATED_OBSTACLE <= here <= LETHAL_OBSTACLE
    # Zones are only penalised when entered from outside: a robot already in one leaves it.
    check_zones = zones.shape[0] > 0 and not _in_zone(zones, x0, y0)
    sin0, cos0 = math.sin(yaw0), math.cos(yaw0)
    best = -1
    best_score = math.inf
    for k in range(len(v)):
        vk, wk = v[k], w[k]
        turning = abs(wk) > 1e-6
        rejected = False
        entered = False
        occupancy = 0
        cost = 0
        ex, ey = x0, y0
        for i in range(steps):
            t = (i + 1) * step_time
            if turning:
                yaw = yaw0 + wk * t
                ex = x0 + vk / wk * (math.sin(yaw) - sin0)
                ey = y0 - vk / wk * (math.cos(yaw) - cos0)
            else:
                ex = x0 + vk * t * cos0
                ey = y0 + vk * t * sin0
            col = int(math.floor((ex - origin_x) / resolution))
            row = int(math.floor((ey - origin_y) / resolution))
            if 0 <= col < width and 0 <= row < height:
                cost = int(grid[row, col])
            else:
                cost = NO_INFORMATION
            if inside_zone:
                # Already inside a zone: allow leaving it, never going deeper.
                if cost > here:
                    rejected = True
                    break
            elif cost >= INSCRIBED_INFLATED_OBSTACLE:
                rejected = True
                break
            if cost != NO_INFORMATION and cost > occupancy:
                occupancy = cost
            if check_zones and not entered and _in_zone(zones, ex, ey):
                entered = True
        if rejected or (here == LETHAL_OBSTACLE and cost >= LETHAL_OBSTACLE):
            continue
        d_path = math.inf
        for j in range(segment.shape[0]):
            dx = ex - segment[j, 0]
            dy = ey - segment[j, 1]
            d = math.sqrt(dx * dx + dy * dy)
            if d < d_path:
                d_path = d
        d_goal = math.hypot(ex - carrot_x, ey - carrot_y)
        score = path_bias * d_path + goal_bias * d_goal + occdist_scale * float(occupancy)
        if entered:
            score += zone_penalty
        if score < best_score or best < 0:
            best_score = score
            best = k
    return best
