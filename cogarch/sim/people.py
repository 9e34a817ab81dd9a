"""Simulated people and their motion: a vectorised social-force model (HuNavSim parameters)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from cogarch.kernels import njit
from cogarch.proxemics import PERSONAL_ZONE_RADIUS
from cogarch.sim.dialogue_behaviour import DialogueBehaviour
from cogarch.sim.floor_plan import FloorPlan, _lookup
from cogarch.sim.reactions import Reacting


#: How a person moves.
BEHAVIOURS = ("static", "walk")


@dataclass
class SimPerson:
    """One simulated person: true state, character and plan.

    Attributes:
        id: unique name (also the speaker name of what they say).
        x, y, yaw: pose in the map (yaw is where the face looks).
        vx, vy: velocity in the map (m/s).
        mood: "positive", "neutral" or "negative".
        floor: the floor they are on.
        behaviour: "static" (holds ``anchor``) or "walk" (follows ``waypoints``).
        waypoints: (x, y) points walked in order.
        loop: walk the waypoints forever (True) or stop at the last one.
        wait: seconds to pause at each waypoint.
        speed: preferred walking speed (m/s).
        radius: body radius (m) for the laser, collisions and the social force.
        group: the F-formation group id, or None.
        anchor: where a static person stands (they return there after being pushed).
        dialogue: scripted dialogue behaviour.
        reacting: how they react to the robot coming near (cogarch/sim/reactions.py).
    """

    id: str
    x: float
    y: float
    yaw: float = 0.0
    vx: float = 0.0
    vy: float = 0.0
    mood: str = "neutral"
    floor: int = 0
    behaviour: str = "static"
    waypoints: list[tuple[float, float]] = field(default_factory=list)
    loop: bool = True
    wait: float = 0.0
    speed: float = 1.0
    radius: float = 0.25
    group: str | None = None
    anchor: tuple[float, float] | None = None
    dialogue: DialogueBehaviour = field(default_factory=DialogueBehaviour)
    reacting: Reacting = field(default_factory=Reacting)
    waypoint_index: int = 0
    wait_until: float = 0.0

    def __post_init__(self) -> None:
        if self.anchor is None:
            self.anchor = (self.x, self.y)

    @property
    def personal_radius(self) -> float:
        """The paper's personal-zone radius for this person's mood."""
        return PERSONAL_ZONE_RADIUS[self.mood]

    @property
    def willing_to_interact(self) -> bool:
        return self.dialogue.willing_to_interact

    @property
    def pose(self) -> tuple[float, float, float]:
        return self.x, self.y, self.yaw

    @property
    def speed_now(self) -> float:
        return math.hypot(self.vx, self.vy)

    def target(self, now: float) -> tuple[float, float] | None:
        """Where the person is heading now, or None when they should stand still."""
        if self.reacting.active:
            return self.reacting.target
        if self.behaviour == "walk" and self.waypoints:
            if now < self.wait_until:
                return None
            return self.waypoints[self.waypoint_index]
        return self.anchor

    def advance_waypoint(self, now: float) -> None:
        """Called on reaching the current waypoint."""
        if self.behaviour != "walk" or not self.waypoints:
            return
        last = len(self.waypoints) - 1
        if self.waypoint_index < last:
            self.waypoint_index += 1
        elif self.loop:
            self.waypoint_index = 0
        else:
            self.behaviour = "static"
            self.anchor = self.waypoints[-1]
        self.wait_until = now + self.wait


@dataclass(frozen=True)
class SocialForceParams:
    """Social-force model weights (HuNavSim / lightsfm defaults).

    Attributes:
        desired: weight of the pull towards the goal.
        relaxation_time: tau (s) to reach the preferred velocity.
        obstacle: weight of the wall repulsion.
        obstacle_sigma: range (m) of the wall repulsion.
        social: weight of the person-person (and person-robot) interaction.
        lambda_importance: weight of the velocity difference in the interaction direction.
        gamma: scales the interaction range with the relative velocity.
        n: angular width of the sideways (evasion) component.
        n_prime: angular width of the deceleration component.
        body_repulsion: strength (m/s^2) of the short-range body repulsion (Helbing, Farkas
            & Vicsek 2000: 2000 N on an 80 kg person), on top of HuNavSim's terms.
        body_range: its range (m).
        arrival_distance: within this of a waypoint the person counts as arrived.
        max_speed_factor: speed is clamped to this multiple of the preferred speed.
    """

    desired: float = 2.0
    relaxation_time: float = 0.5
    obstacle: float = 10.0
    obstacle_sigma: float = 0.2
    social: float = 2.1
    lambda_importance: float = 2.0
    gamma: float = 0.35
    n: float = 2.0
    n_prime: float = 3.0
    body_repulsion: float = 25.0
    body_range: float = 0.08
    arrival_distance: float = 0.3
    max_speed_factor: float = 1.3


class SocialForceModel:
    """Moves everyone on one floor by one step of the social-force model, all at once.

    Forces (Helbing & Molnar 1995 with Moussaid et al. 2009's interaction term, as in
    HuNavSim's lightsfm): a pull towards the current target, a repulsion from the nearest
    wall (for walkers: someone standing stays where the scenario put them, even beside a
    wall), and an interaction with every other person and the robot that makes people
    slow down and swerve. Bodies that still overlap after the step are pushed apart, and
    nobody is moved deeper into a wall.

    Args:
        params: model weights.
    """

    def __init__(self, params: SocialForceParams | None = None) -> None:
        self.params = params or SocialForceParams()

    def forces(self, pos: np.ndarray, vel: np.ndarray, radius: np.ndarray,
               desired_vel: np.ndarray, plan: FloorPlan, others_pos: np.ndarray,
               others_vel: np.ndarray, others_radius: np.ndarray,
               walls: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
               wall_weight: np.ndarray | float = 1.0,
               ignores_robot: np.ndarray | None = None) -> np.ndarray:
        """Total force (acceleration, m/s^2) on each of the N people.

        Points and vectors are complex numbers (x + iy): a rotation by 90 degrees is a
        product by 1j and a relative angle the argument of a quotient, which halves the
        number of array operations on these small arrays.

        Args:
            pos, vel, radius: (N,) complex, (N,) complex, (N,) state of the people moved.
            desired_vel: (N,) complex preferred velocity (0 for someone standing still).
            plan: the floor's walls.
            others_pos, others_vel, others_radius: (M,) every agent they react to, the N
                people first (entry i is person i itself and is skipped), then the robot.
            walls: ``plan.wall_lookup`` at ``pos`` when the caller has it already.
            wall_weight: (N,) or scalar factor on the wall repulsion (0 for people standing
                where the scenario put them: a wall beside them does not push them away).
            ignores_robot: (N,) bool, people who leave the robot (the last of the others,
                when there are N + 1) out of their interaction: HuNavSim's impassive people.
        """
        p = self.params
        clearance, wx, wy = walls if walls is not None else plan.wall_lookup(pos.real, pos.imag)
        n = len(pos)
        weight = np.asarray(wall_weight, dtype=np.float64)
        if weight.shape != (n,):  # a scalar (broadcast_to costs more than the forces' maths)
            weight = np.broadcast_to(weight, (n,))
        robot_index = n if ignores_robot is not None and len(others_pos) > n else -1
        ignores = np.zeros(n, dtype=np.bool_) if robot_index < 0 else \
            np.ascontiguousarray(ignores_robot, dtype=np.bool_)
        # Compiled: with a handful of people every numpy call here cost more than its maths.
        return _social_forces(
            np.ascontiguousarray(pos, dtype=np.complex128),
            np.ascontiguousarray(vel, dtype=np.complex128),
            np.ascontiguousarray(radius, dtype=np.float64),
            np.ascontiguousarray(desired_vel, dtype=np.complex128),
            np.ascontiguousarray(others_pos, dtype=np.complex128),
            np.ascontiguousarray(others_vel, dtype=np.complex128),
            np.ascontiguousarray(others_radius, dtype=np.float64),
            np.ascontiguousarray(clearance, dtype=np.float64),
            np.ascontiguousarray(wx, dtype=np.float64), np.ascontiguousarray(wy, dtype=np.float64),
            np.ascontiguousarray(weight), ignores, robot_index,
            p.desired / p.relaxation_time, p.obstacle,
            p.obstacle_sigma, p.social, p.lambda_importance, p.gamma, p.n, p.n_prime,
            p.body_repulsion, p.body_range)

    def desired_velocities(self, people: list[SimPerson], now: float) -> np.ndarray:
        """Preferred velocity of each person towards their target (slowing on arrival)."""
        p = self.params
        out = np.zeros(len(people), dtype=complex)
        for i, person in enumerate(people):
            target = person.target(now)
            if target is None:
                continue
            dx, dy = target[0] - person.x, target[1] - person.y
            d = math.hypot(dx, dy)
            if person.reacting.active:
                # A reaction's target: go there at its speed and stop without overshoot.
                if d < 0.05:
                    continue
                speed = min(person.reacting.speed or person.speed, d / p.relaxation_time)
            elif person.behaviour == "walk":
                if d < p.arrival_distance:
                    person.advance_waypoint(now)
                    target = person.target(now)
                    if target is None:
                        continue
                    dx, dy = target[0] - person.x, target[1] - person.y
                    d = math.hypot(dx, dy)
                speed = person.speed
            else:
                # Standing people drift back to their spot, gently and without overshoot.
                if d < 0.05:
                    continue
                speed = min(person.speed, d / p.relaxation_time)
            if d > 1e-9:
                out[i] = complex(dx / d * speed, dy / d * speed)
        return out

    def step(self, people: list[SimPerson], plan: FloorPlan, dt: float, now: float,
             robot: tuple[float, float, float, float, float] | None = None) -> None:
        """Advance ``people`` (all on one floor) by ``dt``.

        Args:
            people: the people to move.
            plan: the walls of their floor.
            dt: time step (s).
            now: the world time (waypoint pauses).
            robot: (x, y, vx, vy, radius) of the robot when it is on this floor.
        """
        if not people:
            return
        p = self.params
        n = len(people)
        # One array for everyone the people react to: the people first, then the robot.
        xy = [complex(q.x, q.y) for q in people]
        v = [complex(q.vx, q.vy) for q in people]
        r = [q.radius for q in people]
        if robot is not None:
            xy.append(complex(robot[0], robot[1]))
            v.append(complex(robot[2], robot[3]))
            r.append(robot[4])
        others_pos, others_vel, others_radius = np.array(xy), np.array(v), np.array(r)
        max_speed = np.array([q.speed for q in people]) * p.max_speed_factor
        desired = self.desired_velocities(people, now)
        walking = np.array([q.behaviour == "walk" for q in people], dtype=float)
        ignores = np.array([q.reacting.ignores_robot for q in people], dtype=np.bool_) \
            if robot is not None else np.zeros(n, dtype=np.bool_)
        distance = plan.distance
        assert plan._nearest is not None
        nearest_r, nearest_c = plan._nearest
        rx, ry, rr = (float(robot[0]), float(robot[1]), float(robot[4])) if robot is not None \
            else (0.0, 0.0, 0.0)
        # One compiled call for the wall lookup, forces, integration, body separation and the
        # wall check (the same kernels as forces(), _integrate and _separate, called in the
        # same order): five calls' argument handling cost more than their maths.
        new_pos, new_vel, moving_speed = _people_step(
            others_pos, others_vel, others_radius, n, desired, max_speed, walking, ignores,
            n if robot is not None else -1, distance, nearest_r, nearest_c, plan.origin[0],
            plan.origin[1], plan.resolution, float(dt), rx, ry, rr, robot is not None,
            p.desired / p.relaxation_time, p.obstacle, p.obstacle_sigma, p.social,
            p.lambda_importance, p.gamma, p.n, p.n_prime, p.body_repulsion, p.body_range)
        moving = moving_speed.tolist()
        # Plain floats in one conversion each (indexing numpy scalars costs more per person).
        xs, ys = new_pos.real.tolist(), new_pos.imag.tolist()
        vxs, vys = new_vel.real.tolist(), new_vel.imag.tolist()
        for i, person in enumerate(people):
            person.x, person.y = xs[i], ys[i]
            person.vx, person.vy = vxs[i], vys[i]
            # Walkers look where they go; someone standing keeps facing the same way while
            # nudged about, and only turns when really walking (stepping aside).
            if moving[i] > (0.1 if person.behaviour == "walk" else 0.5):
                person.yaw = math.atan2(person.vy, person.vx)

    @staticmethod
    def _separate(pos: np.ndarray, radius: np.ndarray,
                  robot: tuple[float, float, float, float, float] | None) -> np.ndarray:
        """Push overlapping bodies apart (people move half each; the robot does not yield)."""
        if robot is None:
            return _separate_bodies(pos, radius, 0.0, 0.0, 0.0, False)
        return _separate_bodies(pos, radius, float(robot[0]), float(robot[1]), float(robot[4]),
                                True)


@njit(cache=True)
def _social_forces(pos: np.ndarray, vel: np.ndarray, radius: np.ndarray, desired_vel: np.ndarray,
                   others_pos: np.ndarray, others_vel: np.ndarray, others_radius: np.ndarray,
                   clearance: np.ndarray, wall_x: np.ndarray, wall_y: np.ndarray,
                   wall_weight: np.ndarray, ignores_robot: np.ndarray, robot_index: int,
                   pull: float, obstacle: float, obstacle_sigma: float,
                   social: float, lambda_importance: float, gamma: float, n_side: float,
                   n_prime: float, body_repulsion: float,
                   body_range: float) -> np.ndarray:  # pragma: no cover - compiled
    """The terms of :meth:`SocialForceModel.forces`, person by person (see there)."""
    n = len(pos)
    out = np.empty(n, dtype=np.complex128)
    for i in range(n):
        z = pos[i]
        force = pull * (desired_vel[i] - vel[i])
        # Wall repulsion from the nearest solid cell.
        away = complex(z.real - wall_x[i], z.imag - wall_y[i])
        gap = max(clearance[i] - radius[i], 0.0)
        force += (wall_weight[i] * obstacle * math.exp(-gap / obstacle_sigma)
                  / max(abs(away), 1e-9)) * away
        # Interaction with the other agents (Moussaid et al. 2009, as in lightsfm).
        pair_sum = 0j
        for j in range(len(others_pos)):
            if j == i or (j == robot_index and ignores_robot[i]):
                continue
            diff = others_pos[j] - z
            # sqrt rather than abs(): hypot's overflow care costs more than the rest of a pair.
            dist = max(math.sqrt(diff.real * diff.real + diff.imag * diff.imag), 1e-9)
            diff_dir = complex(diff.real / dist, diff.imag / dist)
            inter = lambda_importance * (vel[i] - others_vel[j]) + diff_dir
            inter_len = max(math.sqrt(inter.real * inter.real + inter.imag * inter.imag), 1e-9)
            inter_dir = complex(inter.real / inter_len, inter.imag / inter_len)
            # Signed angle from the interaction direction to the other; a tiny bias breaks the
            # symmetry of a head-on encounter (people pass on their right).
            rel = diff_dir * inter_dir.conjugate()
            theta = math.atan2(rel.imag, rel.real) + 0.005
            b = gamma * inter_len
            base = -dist / b
            f_vel = math.exp(base - (n_prime * b * theta) ** 2)
            f_ang = np.sign(theta) * math.exp(base - (n_side * b * theta) ** 2)
            pair = (-social) * inter_dir * complex(f_vel, f_ang)  # 1j * dir: the left normal
            # Short-range body repulsion: what keeps shoulders from touching in a tight pass.
            reach = radius[i] + others_radius[j]
            pair -= (body_repulsion * math.exp((reach - dist) / body_range)) * diff_dir
            pair_sum += pair
        out[i] = force + pair_sum
    return out


@njit(cache=True)
def _people_step(others_pos: np.ndarray, others_vel: np.ndarray, others_radius: np.ndarray,
                 n: int, desired_vel: np.ndarray, max_speed: np.ndarray, wall_weight: np.ndarray,
                 ignores_robot: np.ndarray, robot_index: int, distance: np.ndarray,
                 nearest_r: np.ndarray, nearest_c: np.ndarray, origin_x: float, origin_y: float,
                 resolution: float, dt: float, robot_x: float, robot_y: float,
                 robot_radius: float, has_robot: bool, pull: float, obstacle: float,
                 obstacle_sigma: float, social: float, lambda_importance: float, gamma: float,
                 n_side: float, n_prime: float, body_repulsion: float,
                 body_range: float) -> tuple[np.ndarray, np.ndarray,
                                             np.ndarray]:  # pragma: no cover - compiled
    """:meth:`SocialForceModel.step`'s arithmetic: (new positions, velocities, speeds) of the
    first ``n`` of ``others_*`` (the people; the robot, if any, is the last)."""
    pos = others_pos[:n].copy()
    vel = others_vel[:n].copy()
    radius = others_radius[:n].copy()
    xs = np.empty(n)
    ys = np.empty(n)
    for i in range(n):
        xs[i] = pos[i].real
        ys[i] = pos[i].imag
    clearance, wall_x, wall_y = _lookup(distance, nearest_r, nearest_c, origin_x, origin_y,
                                        resolution, xs, ys)
    force = _social_forces(pos, vel, radius, desired_vel, others_pos, others_vel, others_radius,
                           clearance, wall_x, wall_y, wall_weight, ignores_robot, robot_index,
                           pull, obstacle, obstacle_sigma, social, lambda_importance, gamma,
                           n_side, n_prime, body_repulsion, body_range)
    new_vel, moving_speed = _integrate(vel, force, max_speed, dt)
    moved = np.empty(n, dtype=np.complex128)
    for i in range(n):
        moved[i] = pos[i] + new_vel[i] * dt
    new_pos = _separate_bodies(moved, radius, robot_x, robot_y, robot_radius, has_robot)
    # Never step deeper into a wall: stay put (and stop) rather than tunnel.
    for i in range(n):
        xs[i] = new_pos[i].real
        ys[i] = new_pos[i].imag
    clear_new = _lookup(distance, None, None, origin_x, origin_y, resolution, xs, ys)[0]
    for i in range(n):
        if clear_new[i] < radius[i] * 0.9 and clear_new[i] < clearance[i]:
            new_pos[i] = pos[i]
            new_vel[i] = 0.0
    return new_pos, new_vel, moving_speed


@njit(cache=True)
def _integrate(vel: np.ndarray, force: np.ndarray, max_speed: np.ndarray,
               dt: float) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - compiled
    """New velocities (clamped to ``max_speed``) and their speeds."""
    new_vel = np.empty_like(vel)
    speed_now = np.empty(len(vel))
    for i in range(len(vel)):
        v = vel[i] + force[i] * dt
        speed = abs(v)
        scale = min(1.0, max_speed[i] / max(speed, 1e-9))
        new_vel[i] = v * scale
        speed_now[i] = speed * scale
    return new_vel, speed_now


@njit(cache=True)
def _separate_bodies(pos: np.ndarray, radius: np.ndarray, robot_x: float, robot_y: float,
                     robot_radius: float, has_robot: bool) -> np.ndarray:  # pragma: no cover
    """:meth:`SocialForceModel._separate` as one loop (all pushes from the positions given)."""
    n = len(pos)
    out = pos.copy()
    for i in range(n):
        push = 0j
        for j in range(n):
            if j == i:
                continue
            diff = pos[i] - pos[j]
            dist = abs(diff)
            if dist < 1e-9:
                # Two people on the very same spot: part them along x, by their order.
                diff = complex(1e-6 * (i - j), 0.0)
                dist = abs(diff)
            overlap = radius[i] + radius[j] - dist
            if overlap > 0.0:
                push += overlap * diff / max(dist, 1e-9)
        out[i] = out[i] + 0.5 * push
    if has_robot:
        for i in range(n):
            diff = out[i] - complex(robot_x, robot_y)
            dist = abs(diff)
            overlap = radius[i] + robot_radius - dist
            if overlap > 0.0:
                out[i] = out[i] + overlap / max(dist, 1e-9) * diff
    return out
