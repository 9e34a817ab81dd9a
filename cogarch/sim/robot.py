"""The simulated differential-drive base: kinematics, speed limits and noisy odometry."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


def wrap_angle(angle: float) -> float:
    """Angle in [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def integrate_unicycle(x: float, y: float, yaw: float, v: float, w: float,
                       dt: float) -> tuple[float, float, float]:
    """Exact pose after driving at (v, w) for dt (an arc, or a straight line when w is ~0)."""
    if abs(w) < 1e-9:
        return x + v * dt * math.cos(yaw), y + v * dt * math.sin(yaw), yaw
    new_yaw = yaw + w * dt
    r = v / w
    return (x + r * (math.sin(new_yaw) - math.sin(yaw)),
            y - r * (math.cos(new_yaw) - math.cos(yaw)),
            wrap_angle(new_yaw))


@dataclass(frozen=True)
class RobotSpec:
    """The base's geometry and limits (TIAGo-like defaults; the paper drove at 0.3 m/s).

    Attributes:
        radius: footprint radius (m).
        max_linear_speed: forward speed limit (m/s); reverse is limited to half of it.
        max_angular_speed: turn-rate limit (rad/s).
        max_linear_accel: m/s^2 (0 means instantaneous).
        max_angular_accel: rad/s^2 (0 means instantaneous).
        odometry_noise_linear: std (m) of the odometry's distance error after one metre
            driven; the error is a random walk, so after d metres it is this times sqrt(d).
        odometry_noise_angular: std (rad) of the heading error after turning one radian
            (times sqrt(angle) after more).
        odometry_noise_heading: std (rad) of the heading error after one metre driven
            straight (unequal wheels; times sqrt(d) after more): what makes odometry drift
            sideways on a long run.

    The three add up independently per step, so the drift does not depend on the simulation
    rate (a per-step relative error would average out at a higher rate). 0 is exact odometry.
    """

    radius: float = 0.27
    max_linear_speed: float = 0.3
    max_angular_speed: float = 1.0
    max_linear_accel: float = 1.0
    max_angular_accel: float = 2.0
    odometry_noise_linear: float = 0.0
    odometry_noise_angular: float = 0.0
    odometry_noise_heading: float = 0.0

    @property
    def odometry_drifts(self) -> bool:
        return (self.odometry_noise_linear > 0.0 or self.odometry_noise_angular > 0.0
                or self.odometry_noise_heading > 0.0)


class SimRobot:
    """The robot's true state, its velocity command and its odometry estimate.

    The true pose is what the world uses for physics and what the ground-truth log records;
    the odometry pose drifts with the configured noise, as wheel odometry does.

    Args:
        spec: geometry and limits.
        pose: start pose (x, y, yaw) in the map.
        floor: start floor.
        rng: generator for the odometry noise.
    """

    def __init__(self, spec: RobotSpec, pose: tuple[float, float, float], floor: int = 0,
                 rng: np.random.Generator | None = None) -> None:
        self.spec = spec
        self.x, self.y, self.yaw = float(pose[0]), float(pose[1]), wrap_angle(float(pose[2]))
        self.floor = int(floor)
        self.v = 0.0
        self.w = 0.0
        self.cmd_v = 0.0
        self.cmd_w = 0.0
        self.odom_x, self.odom_y, self.odom_yaw = 0.0, 0.0, 0.0
        self.distance_travelled = 0.0
        self.rng = rng if rng is not None else np.random.default_rng(0)

    @property
    def radius(self) -> float:
        return self.spec.radius

    @property
    def pose(self) -> tuple[float, float, float]:
        return self.x, self.y, self.yaw

    @property
    def odom_pose(self) -> tuple[float, float, float]:
        """base_link in the odom frame (starts at the origin)."""
        return self.odom_x, self.odom_y, self.odom_yaw

    @property
    def velocity(self) -> tuple[float, float]:
        """(vx, vy) of the base in the map frame."""
        return self.v * math.cos(self.yaw), self.v * math.sin(self.yaw)

    def command(self, linear: float, angular: float) -> None:
        """Set the velocity command, clamped to the speed limits."""
        if not (math.isfinite(linear) and math.isfinite(angular)):
            raise ValueError(f"velocity command must be finite, got ({linear}, {angular})")
        s = self.spec
        self.cmd_v = min(max(float(linear), -0.5 * s.max_linear_speed), s.max_linear_speed)
        self.cmd_w = min(max(float(angular), -s.max_angular_speed), s.max_angular_speed)

    def stop(self) -> None:
        self.cmd_v = self.cmd_w = 0.0
        self.v = self.w = 0.0

    def next_velocity(self, dt: float) -> tuple[float, float]:
        """The velocity after ``dt`` of acceleration towards the command."""
        s = self.spec
        v, w = self.cmd_v, self.cmd_w
        if s.max_linear_accel > 0:
            dv = s.max_linear_accel * dt
            v = min(max(v, self.v - dv), self.v + dv)
        if s.max_angular_accel > 0:
            dw = s.max_angular_accel * dt
            w = min(max(w, self.w - dw), self.w + dw)
        return v, w

    def propose(self, dt: float) -> tuple[float, float, float, float, float]:
        """Where the base would be after dt: (x, y, yaw, v, w); the world checks collisions."""
        v, w = self.next_velocity(dt)
        x, y, yaw = integrate_unicycle(self.x, self.y, self.yaw, v, w, dt)
        return x, y, yaw, v, w

    def apply(self, x: float, y: float, yaw: float, v: float, w: float, dt: float) -> None:
        """Accept a move (the wheels turned by v*dt, w*dt) and update the odometry."""
        self.x, self.y, self.yaw = x, y, yaw
        self.v, self.w = v, w
        self.distance_travelled += abs(v) * dt
        self._integrate_odometry(v, w, dt)

    def block(self) -> None:
        """The base hit something: it does not move and its speed drops to zero."""
        self.v = self.w = 0.0

    def _integrate_odometry(self, v: float, w: float, dt: float) -> None:
        s = self.spec
        dv, dw = v, w
        if s.odometry_drifts:
            noise = self.rng.normal(0.0, 1.0, 2)
            distance, turned = abs(v) * dt, abs(w) * dt
            # Variances add per step, so the error after a path depends on the path only.
            dv = v + s.odometry_noise_linear * math.sqrt(distance) * noise[0] / dt
            dw = w + math.sqrt(s.odometry_noise_angular ** 2 * turned
                               + s.odometry_noise_heading ** 2 * distance) * noise[1] / dt
        self.odom_x, self.odom_y, self.odom_yaw = integrate_unicycle(
            self.odom_x, self.odom_y, self.odom_yaw, dv, dw, dt)

    def teleport(self, x: float, y: float, yaw: float | None = None, floor: int | None = None) -> None:
        """Move the base without driving (the elevator carrying it between floors keeps x, y)."""
        self.x, self.y = float(x), float(y)
        if yaw is not None:
            self.yaw = wrap_angle(float(yaw))
        if floor is not None:
            self.floor = int(floor)
