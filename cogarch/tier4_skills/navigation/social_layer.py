"""Mood-adaptive social layer (the paper's contribution): one Gaussian per person, covariance by mood.

Ginés et al. 2019 (Section 4.2, Algorithm 1) write each person's zone as a Gaussian of
concentric circles into the costmap, and the parameter the person's mood changes is its
covariance. This layer writes exactly that, at distance d from a still person:

    cost(d) = amplitude * exp(-d^2 / (2 sigma^2)),   sigma = r / sqrt(2 ln(amplitude / radius_cost))

where r is the personal-zone radius of the person's mood (0.6 m positive, 0.9 m neutral, 1.6 m
negative by default). So **the radius is where the Gaussian falls to ``radius_cost``** (50 by
default): every cell nearer than r costs more, every cell farther costs less. The Gaussian is
written on out to ``r + edge_margin`` (0.25 m) and not beyond: the planners ride that edge
(the jump from 0 to the Gaussian's value there, 14 / 22 / 33, is what holds them off), so the
robot passes about ``edge_margin`` outside the zone, a margin for the people tracker's and the
controller's errors, which are absolute (measured 0.09-0.15 m), not proportional to the
zone. Every cost is below INSCRIBED (253), so a
zone is never a wall: crossing it has a finite, high price (up to ``amplitude`` = 252 at the
person), paid only when there is no way round.

Only the person's body is a collision: ``body_radius`` is LETHAL and the robot's inscribed
radius around it INSCRIBED, as the inflation layer does for any obstacle.

A walking person's Gaussian stretches in the direction of motion, as in Lu & Smart's layer:
in front, ``sigma_x^2 = sigma^2 * (1 + factor * speed)``; behind and to the sides it is the
mood's. Kernels are cached per (mood, speed bin, heading bin) and stamped centred on the
person's cell, so the written costs match :meth:`SocialLayer.cost_at` to within one cell.
See docs/social_layer.md.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping

import numpy as np

from cogarch.errors import ConfigError
from cogarch.proxemics import PERSONAL_ZONE_RADIUS
from cogarch.tier4_skills.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    MAX_NON_OBSTACLE,
    CellWindow,
    CombineRule,
    Costmap2D,
)
from cogarch.tier4_skills.navigation.people import Person, normalise_mood
from cogarch.tier4_skills.navigation.people_layer import PeopleLayer
from cogarch.observations import MOODS

#: Speeds below this (m/s) count as standing: tracker noise must not stretch a still person.
STILL_SPEED = 0.1
_SPEED_BIN = 0.05            # m/s
_HEADING_BINS = 72           # 5 degrees
_CACHE_SIZE = 1024           # kernels kept (a few kB each)


class SocialLayer(PeopleLayer):
    """Writes every person's mood-covariance Gaussian (max rule), stretched ahead of walkers.

    Args:
        personal_zone_radius: mood -> personal-zone radius r (m); every mood in MOODS is needed.
        amplitude: cost at the person's centre (<= 252: a zone is a cost, never a wall).
        radius_cost: the Gaussian's value at r; this fixes the covariance of each mood.
        edge_margin: the Gaussian is written out to ``r + edge_margin`` (m), not beyond.
        body_radius: the person's body (m), written LETHAL; the robot's inscribed radius
            around it is written INSCRIBED.
        factor: stretch of the front variance per m/s of the person's speed (Lu & Smart's 5).
    """

    combine_rule = CombineRule.MAX

    def __init__(self, name: str = "social_layer", *,
                 personal_zone_radius: Mapping[str, float] | None = None,
                 amplitude: float = 252.0, radius_cost: float = 50.0, edge_margin: float = 0.25,
                 body_radius: float = 0.25, factor: float = 5.0, **kwargs: object) -> None:
        super().__init__(name, **kwargs)  # type: ignore[arg-type]
        radii = dict(PERSONAL_ZONE_RADIUS if personal_zone_radius is None else personal_zone_radius)
        for mood in radii:
            if mood not in MOODS:
                raise ConfigError(f"unknown mood '{mood}'; expected {', '.join(MOODS)}",
                                  key=f"{name}.personal_zone_radius.{mood}")
        for mood in MOODS:
            value = radii.get(mood)
            if not (isinstance(value, (int, float)) and not isinstance(value, bool) and value > 0):
                raise ConfigError(f"need a radius > 0 (m) for mood '{mood}', got {value!r}",
                                  key=f"{name}.personal_zone_radius.{mood}")
        if not 0 < radius_cost < amplitude <= MAX_NON_OBSTACLE:
            raise ConfigError(f"need 0 < radius_cost < amplitude <= {MAX_NON_OBSTACLE}, got "
                              f"radius_cost {radius_cost}, amplitude {amplitude}",
                              key=f"{name}.radius_cost")
        if not 0 <= edge_margin <= 2.0:
            raise ConfigError(f"must be in [0, 2] (m), got {edge_margin}",
                              key=f"{name}.edge_margin")
        if not body_radius >= 0:
            raise ConfigError(f"must be >= 0 (m), got {body_radius}", key=f"{name}.body_radius")
        if not factor >= 0:
            raise ConfigError(f"must be >= 0, got {factor}", key=f"{name}.factor")
        self.personal_zone_radius = {m: float(radii[m]) for m in MOODS}
        self.amplitude = float(amplitude)
        self.radius_cost = float(radius_cost)
        self.edge_margin = float(edge_margin)
        self.body_radius = float(body_radius)
        self.factor = float(factor)
        self._stamps: OrderedDict[tuple, tuple[np.ndarray, int, int]] = OrderedDict()

    # ------------------------------------------------------------------ zone geometry
    def radius(self, mood: str) -> float:
        """The personal-zone radius r (m) of a mood: where the cost falls to ``radius_cost``."""
        return self.personal_zone_radius[normalise_mood(mood)]

    def sigma(self, mood: str) -> float:
        """Standard deviation (m) of a still person's Gaussian: the mood's covariance is its square."""
        return self.radius(mood) / math.sqrt(2.0 * math.log(self.amplitude / self.radius_cost))

    def edge(self, mood: str) -> float:
        """Distance (m) from a still person at which the written zone ends, r + edge_margin."""
        return self.radius(mood) + self.edge_margin

    def cutoff(self, mood: str) -> float:
        """The Gaussian's value at the zone's edge: lower costs are not written."""
        edge = self.edge(mood)
        return self.amplitude * math.exp(-edge ** 2 / (2.0 * self.sigma(mood) ** 2))

    def collision_radius(self) -> float:
        """Distance (m) within which the robot's centre would touch the person's body."""
        inscribed = self.costmap.inscribed_radius if self.costmap is not None else 0.0
        return self.body_radius + inscribed

    def cost_at(self, dx: np.ndarray | float, dy: np.ndarray | float, mood: str,
                vx: float = 0.0, vy: float = 0.0) -> np.ndarray:
        """The layer's cost at offsets (dx, dy) (m) from a person of ``mood`` walking at (vx, vy).

        0 where nothing is written (beyond the edge), LETHAL on the body, INSCRIBED where the
        robot would touch it.
        """
        dx = np.asarray(dx, dtype=np.float64)
        dy = np.asarray(dy, dtype=np.float64)
        var = self.sigma(mood) ** 2
        speed = math.hypot(vx, vy)
        if speed >= STILL_SPEED and self.factor > 0:
            c, s = vx / speed, vy / speed
            along = c * dx + s * dy
            across = -s * dx + c * dy
            var_along = np.where(along > 0, var * (1.0 + self.factor * speed), var)
            exponent = along ** 2 / (2 * var_along) + across ** 2 / (2 * var)
        else:
            exponent = (dx ** 2 + dy ** 2) / (2 * var)
        cost = self.amplitude * np.exp(-exponent)
        # A tiny tolerance keeps a cell exactly at the edge (up to rounding) in.
        cost = np.where(cost < self.cutoff(mood) * (1 - 1e-9), 0.0, np.floor(cost + 1e-9))
        d = np.hypot(dx, dy)
        cost = np.where(d <= self.collision_radius() + 1e-9, INSCRIBED_INFLATED_OBSTACLE, cost)
        cost = np.where(d <= self.body_radius + 1e-9, LETHAL_OBSTACLE, cost)
        return cost.astype(np.uint8)

    def zone_row(self, person: Person) -> tuple[float, float, float, float, float, float, float]:
        """The person's personal zone (where the cost exceeds ``radius_cost``) as a row of
        :func:`~cogarch.tier4_skills.navigation.local_planner.zone_rows`."""
        var = self.sigma(person.mood) ** 2
        speed = person.speed
        if speed >= STILL_SPEED and self.factor > 0:
            c, s = person.vx / speed, person.vy / speed
            front = var * (1.0 + self.factor * speed)
        else:
            c, s, front = 1.0, 0.0, var
        return (person.x, person.y, c, s, front, var,
                math.log(self.amplitude / self.radius_cost))

    def cost_at_distance(self, distance: np.ndarray | float, mood: str) -> np.ndarray:
        """The cost at distances (m) from a still person of ``mood``."""
        return self.cost_at(distance, 0.0, mood)

    def reach_of(self, mood: str, speed: float) -> float:
        """How far (m) the written zone of a person of ``mood`` at ``speed`` reaches, any way."""
        stretch = 1.0 + self.factor * speed if speed >= STILL_SPEED else 1.0
        return max(self.edge(mood) * math.sqrt(stretch), self.collision_radius())

    def stamp(self, person: Person, resolution: float) -> tuple[np.ndarray, int, int]:
        """The person's kernel (cached) and the cell offset of its centre (row, col)."""
        mood = normalise_mood(person.mood)
        speed = person.speed
        if speed < STILL_SPEED or self.factor == 0:
            key: tuple = (mood, float(resolution))
            vx = vy = 0.0
        else:
            speed_bin = int(round(speed / _SPEED_BIN))
            heading_bin = int(round(math.atan2(person.vy, person.vx)
                                    / (2 * math.pi / _HEADING_BINS))) % _HEADING_BINS
            key = (mood, float(resolution), speed_bin, heading_bin)
            heading = heading_bin * 2 * math.pi / _HEADING_BINS
            speed = max(speed_bin * _SPEED_BIN, STILL_SPEED)
            vx, vy = speed * math.cos(heading), speed * math.sin(heading)
        entry = self._stamps.get(key)
        if entry is not None:
            self._stamps.move_to_end(key)
            return entry
        n = int(math.ceil(self.reach_of(mood, speed) / resolution))
        offsets = np.arange(-n, n + 1) * resolution
        kernel = self.cost_at(offsets[None, :], offsets[:, None], mood, vx, vy)
        # Crop to the written cells: a walker's kernel is lopsided.
        rows = np.flatnonzero(kernel.any(axis=1))
        cols = np.flatnonzero(kernel.any(axis=0))
        kernel = np.ascontiguousarray(kernel[rows[0]:rows[-1] + 1, cols[0]:cols[-1] + 1])
        entry = (kernel, n - int(rows[0]), n - int(cols[0]))
        self._stamps[key] = entry
        if len(self._stamps) > _CACHE_SIZE:
            self._stamps.popitem(last=False)
        return entry

    def initialize(self, costmap) -> None:  # type: ignore[no-untyped-def]
        super().initialize(costmap)
        self._stamps.clear()  # the collision radius comes from the costmap's robot

    # ---------------------------------------------------------------- layer protocol
    def reach(self, person: Person) -> float:
        # Kernels are centred on the person's cell, up to one cell from the person itself.
        margin = 1.5 * self.costmap.master.resolution if self.costmap is not None else 0.0
        return self.reach_of(person.mood, person.speed) + margin

    def update_costs(self, master: Costmap2D, window: CellWindow) -> None:
        if window.empty:
            return
        grid = master.grid
        res = master.resolution
        self.keep_out.before(master, window)
        for person in self.people:
            kernel, centre_row, centre_col = self.stamp(person, res)
            col = int(math.floor((person.x - master.origin_x) / res)) - centre_col
            row = int(math.floor((person.y - master.origin_y) / res)) - centre_row
            r0, r1 = max(window.row0, row), min(window.row1, row + kernel.shape[0])
            c0, c1 = max(window.col0, col), min(window.col1, col + kernel.shape[1])
            if r0 >= r1 or c0 >= c1:
                continue
            target = grid[r0:r1, c0:c1]
            # np.maximum is Nav2's max rule here: the kernel never holds NO_INFORMATION, and
            # an unknown master cell (255) stays unknown, as in Lu & Smart's layer.
            np.maximum(target, kernel[r0 - row:r1 - row, c0 - col:c1 - col], out=target)
        self.keep_out.after(master, window)
