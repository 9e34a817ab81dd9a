"""Mood-adaptive social layer (the paper's contribution): concentric proxemic zones per person.

Each person known to the graph is written as three concentric zones whose radii follow the
person's mood. The personal-zone radius r_p comes from the mood table (0.6 m positive,
0.9 m neutral, 1.6 m negative by default); the intimate radius is ``intimate_ratio * r_p`` and
the social radius ``social_ratio * r_p``. The cost at distance d from the person is

* d <= r_i (intimate zone): LETHAL 254 -- the person's body and intimate space;
* r_i < d <= r_p (personal zone): INSCRIBED 253 -- kept out of: the global planner never
  expands a cell >= 253 and the local planner rejects any trajectory through one;
* r_p < d <= r_s (social zone): a Gaussian tail ``amplitude * exp(-(d - r_p)^2 / (2 sigma^2))``
  whose covariance follows the mood, ``sigma = (r_s - r_p) / sqrt(2 ln(amplitude / cutoff))``,
  so that the cost is ``amplitude`` (100) just outside the personal zone and falls to
  ``cutoff`` exactly at r_s; cells below the cutoff are not written.

"Radius" of a zone therefore means the distance at which the cost falls below that zone's
level: LETHAL for the intimate zone, INSCRIBED for the personal zone and ``cutoff`` for the
social zone. Distances are measured from the centre of the cell holding the person (zones are
stamped from a cached kernel per mood), so a zone edge is exact to within one cell. See
docs/social_layer.md.
"""

from __future__ import annotations

import math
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


class SocialLayer(PeopleLayer):
    """Writes every person's mood-dependent intimate / personal / social zones (max rule).

    Args:
        personal_zone_radius: mood -> personal radius (m); every mood in MOODS is needed.
        intimate_ratio: intimate radius as a fraction of the personal radius.
        social_ratio: social radius as a multiple of the personal radius.
        amplitude: cost of the social zone's Gaussian at the personal-zone edge (<= 252).
            100 lets the planners pass just outside the personal zone, as in the paper's
            figures; 252 makes them keep near the social-zone edge (long detours).
        cutoff: cost at which the social zone ends; lower costs are not written.
        keep_out_personal_zone: write the personal zone as INSCRIBED (the robot stays out).
            When false the Gaussian continues inside the personal zone instead (a soft zone).
    """

    combine_rule = CombineRule.MAX

    def __init__(self, name: str = "social_layer", *,
                 personal_zone_radius: Mapping[str, float] | None = None,
                 intimate_ratio: float = 0.5, social_ratio: float = 1.5,
                 amplitude: float = 100.0, cutoff: float = 10.0,
                 keep_out_personal_zone: bool = True, **kwargs: object) -> None:
        super().__init__(name, **kwargs)  # type: ignore[arg-type]
        radii = dict(PERSONAL_ZONE_RADIUS if personal_zone_radius is None else personal_zone_radius)
        for mood in radii:
            if mood not in MOODS:
                raise ConfigError(f"unknown mood '{mood}'; expected {', '.join(MOODS)}",
                                  key=f"{name}.personal_zone_radius.{mood}")
        for mood in MOODS:
            value = radii.get(mood)
            if not (isinstance(value, (int, float)) and value > 0):
                raise ConfigError(f"need a radius > 0 (m) for mood '{mood}', got {value!r}",
                                  key=f"{name}.personal_zone_radius.{mood}")
        if not 0 <= intimate_ratio <= 1:
            raise ConfigError(f"must be in [0, 1], got {intimate_ratio}",
                              key=f"{name}.intimate_ratio")
        if not social_ratio > 1:
            raise ConfigError(f"must be > 1, got {social_ratio}", key=f"{name}.social_ratio")
        if not 0 < cutoff < amplitude <= MAX_NON_OBSTACLE:
            raise ConfigError(f"need 0 < cutoff < amplitude <= {MAX_NON_OBSTACLE}, got cutoff "
                              f"{cutoff}, amplitude {amplitude}", key=f"{name}.amplitude")
        self.personal_zone_radius = {m: float(radii[m]) for m in MOODS}
        self.intimate_ratio = float(intimate_ratio)
        self.social_ratio = float(social_ratio)
        self.amplitude = float(amplitude)
        self.cutoff = float(cutoff)
        self.keep_out_personal_zone = bool(keep_out_personal_zone)
        self._stamps: dict[tuple[str, float], np.ndarray] = {}

    # ------------------------------------------------------------------ zone geometry
    def zone_radii(self, mood: str) -> tuple[float, float, float]:
        """(intimate, personal, social) radius in metres for a mood."""
        r_p = self.personal_zone_radius[normalise_mood(mood)]
        return self.intimate_ratio * r_p, r_p, self.social_ratio * r_p

    def sigma(self, mood: str) -> float:
        """Standard deviation (m) of the social zone's Gaussian for a mood."""
        _, r_p, r_s = self.zone_radii(mood)
        return (r_s - r_p) / math.sqrt(2.0 * math.log(self.amplitude / self.cutoff))

    def cost_at_distance(self, distance: np.ndarray | float, mood: str) -> np.ndarray:
        """The zone cost at distances (m) from a person of ``mood`` (0 where nothing is written)."""
        d = np.asarray(distance, dtype=np.float64)
        r_i, r_p, r_s = self.zone_radii(mood)
        sigma = self.sigma(mood)
        if self.keep_out_personal_zone:
            tail = self.amplitude * np.exp(-np.maximum(d - r_p, 0.0) ** 2 / (2 * sigma ** 2))
            cost = np.where(d <= r_p, INSCRIBED_INFLATED_OBSTACLE, tail)
        else:
            # A soft zone: one Gaussian from the centre that still ends at r_s.
            soft_sigma = r_s / math.sqrt(2.0 * math.log(self.amplitude / self.cutoff))
            cost = self.amplitude * np.exp(-d ** 2 / (2 * soft_sigma ** 2))
        cost = np.where(d <= r_i, LETHAL_OBSTACLE, cost)
        # A tiny tolerance keeps the cell exactly at r_s (cost == cutoff up to rounding) in.
        cost = np.where((cost < self.cutoff - 1e-9) | (d > r_s + 1e-9), 0, np.floor(cost + 1e-9))
        return cost.astype(np.uint8)

    def stamp(self, mood: str, resolution: float) -> np.ndarray:
        """The square kernel of a person of ``mood`` centred on a cell (cached)."""
        key = (normalise_mood(mood), float(resolution))
        kernel = self._stamps.get(key)
        if kernel is None:
            radius_cells = int(math.ceil(self.zone_radii(mood)[2] / resolution))
            offsets = np.arange(-radius_cells, radius_cells + 1) * resolution
            distance = np.hypot(offsets[None, :], offsets[:, None])
            kernel = self.cost_at_distance(distance, mood)
            self._stamps[key] = kernel
        return kernel

    # ---------------------------------------------------------------- layer protocol
    def reach(self, person: Person) -> float:
        # Kernels are centred on the person's cell, up to one cell from the person itself.
        margin = 1.5 * self.costmap.master.resolution if self.costmap is not None else 0.0
        return self.zone_radii(person.mood)[2] + margin

    def update_costs(self, master: Costmap2D, window: CellWindow) -> None:
        if window.empty:
            return
        grid = master.grid
        res = master.resolution
        self.keep_out.before(master, window)
        for person in self.people:
            kernel = self.stamp(person.mood, res)
            half = kernel.shape[0] // 2
            col = int(math.floor((person.x - master.origin_x) / res))
            row = int(math.floor((person.y - master.origin_y) / res))
            r0, r1 = max(window.row0, row - half), min(window.row1, row + half + 1)
            c0, c1 = max(window.col0, col - half), min(window.col1, col + half + 1)
            if r0 >= r1 or c0 >= c1:
                continue
            target = grid[r0:r1, c0:c1]
            part = kernel[r0 - row + half:r1 - row + half, c0 - col + half:c1 - col + half]
            # np.maximum is Nav2's max rule here: the kernel never holds NO_INFORMATION, and
            # an unknown master cell (255) stays unknown, as in Lu & Smart's layer.
            np.maximum(target, part, out=target)
        self.keep_out.after(master, window)

