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

A person's radius is their mood's, or, when the people tracker has a mood *belief* for them
(``mood_probabilities`` on the person node), :func:`~cogarch.proxemics.zone_radius_of_belief`
of it: the largest radius among the moods they may well be in (``belief_level``), so an unsure
reading never shrinks a zone. The covariance follows the radius exactly as it follows a mood.

Speed: each update stamps every person's cached kernel into the grid in one compiled pass
(:func:`_stamp_all`), and the cells the bodies make non-enterable are recorded there too, so
nothing walks the whole window in Python. See docs/social_layer.md.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Mapping

import numpy as np

from cogarch.errors import ConfigError
from cogarch.kernels import njit
from cogarch.proxemics import PERSONAL_ZONE_RADIUS, zone_radius_of_belief
from cogarch.tier4_skills.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    LETHAL_OBSTACLE,
    MAX_NON_OBSTACLE,
    Bounds,
    CellWindow,
    CombineRule,
    Costmap2D,
)
from cogarch.tier4_skills.navigation.people import DEFAULT_MOOD, Person, normalise_mood
from cogarch.tier4_skills.navigation.people_layer import PeopleLayer
from cogarch.observations import MOODS

#: Speeds below this (m/s) count as standing: tracker noise must not stretch a still person.
STILL_SPEED = 0.1
_SPEED_BIN = 0.05            # m/s
_HEADING_BINS = 72           # 5 degrees
_CACHE_SIZE = 1024           # kernels kept (a few kB each); then the bank starts afresh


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
        belief_level: a person with a mood belief gets the largest radius among the most
            probable moods holding this much of the probability
            (:func:`~cogarch.proxemics.zone_radius_of_belief`).
    """

    combine_rule = CombineRule.MAX

    def __init__(self, name: str = "social_layer", *,
                 personal_zone_radius: Mapping[str, float] | None = None,
                 amplitude: float = 252.0, radius_cost: float = 50.0, edge_margin: float = 0.25,
                 body_radius: float = 0.25, factor: float = 5.0, belief_level: float = 0.8,
                 **kwargs: object) -> None:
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
        if not 0 < belief_level <= 1:
            raise ConfigError(f"must be in (0, 1], got {belief_level}",
                              key=f"{name}.belief_level")
        self.personal_zone_radius = {m: float(radii[m]) for m in MOODS}
        self.amplitude = float(amplitude)
        self.radius_cost = float(radius_cost)
        self.edge_margin = float(edge_margin)
        self.body_radius = float(body_radius)
        self.factor = float(factor)
        self.belief_level = float(belief_level)
        self._stamps: OrderedDict[tuple, tuple[np.ndarray, int, int]] = OrderedDict()
        self._bank = _KernelBank()
        self._prepared: tuple | None = None  # (people, resolution) the arrays below are for
        self._kernel_of = np.zeros(0, dtype=np.int64)
        self._cells = np.zeros((0, 2), dtype=np.float64)  # person x, y
        self._radius_settings: tuple | None = None   # what ``_radii`` was worked out with
        self._radii: dict[tuple, float] = {}

    # ------------------------------------------------------------------ zone geometry
    def radius(self, mood: str) -> float:
        """The personal-zone radius r (m) of a mood: where the cost falls to ``radius_cost``."""
        return self.personal_zone_radius[normalise_mood(mood)]

    def zone_radius(self, person: Person) -> float:
        """A person's personal-zone radius (m): from their mood belief when the tracker has
        one (:func:`~cogarch.proxemics.zone_radius_of_belief` at ``belief_level``), else
        their mood's."""
        # Asked for every person several times a tick, with a handful of distinct beliefs:
        # remembered per (belief, mood) for the table and level it was worked out with.
        settings = (self.belief_level, tuple(self.personal_zone_radius.items()))
        if self._radius_settings != settings:
            self._radius_settings, self._radii = settings, {}
        key = (person.mood_probabilities, person.mood)
        try:
            radius = self._radii.get(key)
        except TypeError:  # a belief given as a list, not the tracker's tuple
            return self._zone_radius(person)
        if radius is None:
            radius = self._radii[key] = self._zone_radius(person)
            if len(self._radii) > 1024:  # beliefs of ever new probabilities: start afresh
                self._radii = {}
        return radius

    def _zone_radius(self, person: Person) -> float:
        if person.mood_probabilities:
            try:
                return zone_radius_of_belief(dict(person.mood_probabilities), self.belief_level,
                                             self.personal_zone_radius)
            except ValueError:  # a belief over moods without a radius: the mood decides
                pass
        return self.radius(person.mood)

    def sigma(self, mood: str) -> float:
        """Standard deviation (m) of a still person's Gaussian: the mood's covariance is its square."""
        return self.sigma_of(self.radius(mood))

    def sigma_of(self, radius: float) -> float:
        """Standard deviation (m) of the Gaussian of personal-zone radius ``radius``."""
        return radius / math.sqrt(2.0 * math.log(self.amplitude / self.radius_cost))

    def edge(self, mood: str) -> float:
        """Distance (m) from a still person at which the written zone ends, r + edge_margin."""
        return self.radius(mood) + self.edge_margin

    def cutoff(self, mood: str) -> float:
        """The Gaussian's value at the zone's edge: lower costs are not written."""
        return self._cutoff_of(self.radius(mood))

    def _cutoff_of(self, radius: float) -> float:
        edge = radius + self.edge_margin
        return self.amplitude * math.exp(-edge ** 2 / (2.0 * self.sigma_of(radius) ** 2))

    def collision_radius(self) -> float:
        """Distance (m) within which the robot's centre would touch the person's body."""
        inscribed = self.costmap.inscribed_radius if self.costmap is not None else 0.0
        return self.body_radius + inscribed

    def cost_at(self, dx: np.ndarray | float, dy: np.ndarray | float, mood: str,
                vx: float = 0.0, vy: float = 0.0, radius: float | None = None) -> np.ndarray:
        """The layer's cost at offsets (dx, dy) (m) from a person of ``mood`` walking at (vx, vy).

        0 where nothing is written (beyond the edge), LETHAL on the body, INSCRIBED where the
        robot would touch it. ``radius`` (m) replaces the mood's (a mood belief's radius).
        """
        dx = np.asarray(dx, dtype=np.float64)
        dy = np.asarray(dy, dtype=np.float64)
        radius = self.radius(mood) if radius is None else float(radius)
        var = self.sigma_of(radius) ** 2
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
        cost = np.where(cost < self._cutoff_of(radius) * (1 - 1e-9), 0.0, np.floor(cost + 1e-9))
        d = np.hypot(dx, dy)
        cost = np.where(d <= self.collision_radius() + 1e-9, INSCRIBED_INFLATED_OBSTACLE, cost)
        cost = np.where(d <= self.body_radius + 1e-9, LETHAL_OBSTACLE, cost)
        return cost.astype(np.uint8)

    def zone_row(self, person: Person) -> tuple[float, float, float, float, float, float, float]:
        """The person's personal zone (where the cost exceeds ``radius_cost``) as a row of
        :func:`~cogarch.tier4_skills.navigation.local_planner.zone_rows`."""
        var = self.sigma_of(self.zone_radius(person)) ** 2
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

    def reach_of(self, mood: str, speed: float, radius: float | None = None) -> float:
        """How far (m) the written zone of a person of ``mood`` (or personal-zone ``radius``)
        at ``speed`` reaches, any way."""
        stretch = 1.0 + self.factor * speed if speed >= STILL_SPEED else 1.0
        edge = (self.radius(mood) if radius is None else radius) + self.edge_margin
        return max(edge * math.sqrt(stretch), self.collision_radius())

    def stamp(self, person: Person, resolution: float) -> tuple[np.ndarray, int, int]:
        """The person's kernel (cached) and the cell offset of its centre (row, col)."""
        return self._kernel(self._key(person, resolution))

    def _key(self, person: Person, resolution: float) -> tuple:
        """The kernel a person needs: their radius, and their speed and heading bins."""
        return self._keys([person], resolution)[0]

    def _keys(self, people: list[Person], resolution: float) -> list[tuple]:
        """:meth:`_key` of each person, computed for all of them at once (numpy, not a Python
        loop of trigonometry: this runs on every change of the people)."""
        table = self.personal_zone_radius
        radii = [round(self.zone_radius(p), 6) if p.mood_probabilities
                 else table.get(p.mood, table[DEFAULT_MOOD]) for p in people]
        velocity = np.array([(p.vx, p.vy) for p in people], dtype=np.float64).reshape(-1, 2)
        speed_bin, heading_bin, walking = _bins(velocity, STILL_SPEED, self.factor, _SPEED_BIN,
                                                _HEADING_BINS)
        speed_bin, heading_bin, walking = speed_bin.tolist(), heading_bin.tolist(), walking.tolist()
        res = float(resolution)
        return [(r, res, sb, hb) if w else (r, res)
                for r, sb, hb, w in zip(radii, speed_bin, heading_bin, walking)]

    def _kernel(self, key: tuple) -> tuple[np.ndarray, int, int]:
        entry = self._stamps.get(key)
        if entry is not None:
            self._stamps.move_to_end(key)
            return entry
        radius, resolution = key[0], key[1]
        if len(key) == 2:
            speed = vx = vy = 0.0
        else:
            heading = key[3] * 2 * math.pi / _HEADING_BINS
            speed = max(key[2] * _SPEED_BIN, STILL_SPEED)
            vx, vy = speed * math.cos(heading), speed * math.sin(heading)
        n = int(math.ceil(self.reach_of("neutral", speed, radius) / resolution))
        offsets = np.arange(-n, n + 1) * resolution
        kernel = self.cost_at(offsets[None, :], offsets[:, None], "neutral", vx, vy, radius)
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
        self._bank = _KernelBank()
        self._prepared = None

    # ---------------------------------------------------------------- layer protocol
    def reach(self, person: Person) -> float:
        # Kernels are centred on the person's cell, up to one cell from the person itself.
        margin = 1.5 * self.costmap.master.resolution if self.costmap is not None else 0.0
        return self.reach_of(person.mood, person.speed, self.zone_radius(person)) + margin

    def set_people(self, people) -> None:  # type: ignore[no-untyped-def]
        super().set_people(people)
        if self._changed:
            self._prepared = None

    def _prepare(self, resolution: float) -> None:
        """Each person's kernel in the bank, their position and the area their kernels
        cover, once per people change."""
        if self._prepared is not None and self._prepared[0] is self.people \
                and self._prepared[1] == resolution:
            return
        bank = self._bank
        if len(bank) > _CACHE_SIZE:  # walkers of ever new headings: start afresh
            self._bank = bank = _KernelBank()
        people = self.people
        table, default = self.personal_zone_radius, self.personal_zone_radius[DEFAULT_MOOD]
        # One pass over the people in Python (this runs on every change of them); the
        # kernel keys are worked out for all of them at once, compiled.
        flat: list[float] = []
        extend = flat.extend  # a flat list: numpy reads it ~3x faster than tuples
        for p in people:
            extend((p.x, p.y, p.vx, p.vy, round(self.zone_radius(p), 6)
                    if p.mood_probabilities else table.get(p.mood, default)))
        state = np.array(flat, dtype=np.float64).reshape(-1, 5)
        codes = _codes(state, STILL_SPEED, self.factor, _SPEED_BIN, _HEADING_BINS).tolist()
        radii = state[:, 4].tolist()
        res = float(resolution)
        index = bank.index
        kernel_of = []
        for radius, code in zip(radii, codes):
            k = index.get((radius, res, code))
            if k is None:
                key = (radius, res) if code < 0 else \
                    (radius, res, code // _HEADING_BINS, code % _HEADING_BINS)
                k = bank.add((radius, res, code), *self._kernel(key))
            kernel_of.append(k)
        k = self._kernel_of = np.array(kernel_of, dtype=np.int64)
        cells = self._cells = np.ascontiguousarray(state[:, :2])
        self._area = Bounds()
        if len(k):
            # The kernels' own extents, in metres: every cell they may write, with one cell
            # to spare for where in its cell the person stands.
            self._area.include(*_extent(cells, k, bank.centre_row, bank.centre_col,
                                        bank.height, bank.width, res))
        self._prepared = (self.people, resolution)

    def update_bounds(self, robot_x: float, robot_y: float, robot_yaw: float,
                      bounds: Bounds) -> None:
        if not self._changed:
            return
        bounds.include_bounds(self._written)  # clear the zones drawn last time
        self._prepare(self.costmap.master.resolution if self.costmap is not None else 0.05)
        self._written = self._area
        bounds.include_bounds(self._written)
        self._changed = False

    def update_costs(self, master: Costmap2D, window: CellWindow) -> None:
        if window.empty:
            return
        record = self.keep_out
        if record.mask.shape != master.grid.shape:
            record.below = np.zeros_like(master.grid)
            record.mask = np.zeros(master.grid.shape, dtype=bool)
        self._prepare(master.resolution)
        bank = self._bank
        # np.maximum semantics (Nav2's max rule here): the kernel never holds NO_INFORMATION,
        # and an unknown master cell (255) stays unknown, as in Lu & Smart's layer.
        _stamp_all(master.grid, record.below, record.mask, window.row0, window.row1,
                   window.col0, window.col1, self._cells, master.origin_x, master.origin_y,
                   master.resolution, self._kernel_of, bank.data, bank.offset, bank.width,
                   bank.centre_row, bank.centre_col, bank.spans, bank.span_offset, bank.body)


class _KernelBank:
    """Every kernel in one flat array, for one compiled pass over all people.

    Per kernel: its offset in ``data``, width, centre cell, the rows and columns holding body
    cells (>= INSCRIBED) and, per row, the span of columns written (a kernel is an egg, not
    its bounding box: about a quarter of the box is zero).
    """

    def __init__(self) -> None:
        self.index: dict[tuple, int] = {}
        self.data = np.zeros(0, dtype=np.uint8)
        self.offset = np.zeros(0, dtype=np.int64)
        self.height = np.zeros(0, dtype=np.int64)
        self.width = np.zeros(0, dtype=np.int64)
        self.centre_row = np.zeros(0, dtype=np.int64)
        self.centre_col = np.zeros(0, dtype=np.int64)
        self.body = np.zeros((0, 4), dtype=np.int64)
        # Per kernel row: first, last + 1 written column; first, last + 1 body column (the
        # body is a disk, so its cells in a row are one span).
        self.spans = np.zeros((0, 4), dtype=np.int64)
        self.span_offset = np.zeros(1, dtype=np.int64)   # kernel k's rows: [k], [k + 1]

    def __len__(self) -> int:
        return len(self.index)

    def add(self, key: tuple, kernel: np.ndarray, centre_row: int, centre_col: int) -> int:
        k = len(self.index)
        self.index[key] = k
        solid = np.argwhere(kernel >= INSCRIBED_INFLATED_OBSTACLE)
        body = [solid[:, 0].min(), solid[:, 0].max() + 1, solid[:, 1].min(),
                solid[:, 1].max() + 1] if len(solid) else [0, 0, 0, 0]
        written = kernel > 0
        first = np.where(written.any(axis=1), written.argmax(axis=1), 0)
        last = np.where(written.any(axis=1),
                        kernel.shape[1] - written[:, ::-1].argmax(axis=1), 0)
        self.offset = np.append(self.offset, self.data.size)
        self.data = np.concatenate([self.data, kernel.ravel()])
        self.height = np.append(self.height, kernel.shape[0])
        self.width = np.append(self.width, kernel.shape[1])
        self.centre_row = np.append(self.centre_row, centre_row)
        self.centre_col = np.append(self.centre_col, centre_col)
        self.body = np.vstack([self.body, np.array([body], dtype=np.int64)])
        solid_rows = kernel >= INSCRIBED_INFLATED_OBSTACLE
        body_first = np.where(solid_rows.any(axis=1), solid_rows.argmax(axis=1), 0)
        body_last = np.where(solid_rows.any(axis=1),
                             kernel.shape[1] - solid_rows[:, ::-1].argmax(axis=1), 0)
        self.spans = np.vstack([self.spans, np.stack([first, last, body_first, body_last],
                                                     axis=1).astype(np.int64)])
        self.span_offset = np.append(self.span_offset, len(self.spans))
        return k


@njit(cache=True)
def _bins(velocity: np.ndarray, still_speed: float, factor: float, speed_bin: float,
          heading_bins: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # pragma: no cover
    """Per person: speed bin, heading bin and whether they count as walking (kernel keys)."""
    n = velocity.shape[0]
    speeds = np.empty(n, dtype=np.int64)
    headings = np.empty(n, dtype=np.int64)
    walking = np.empty(n, dtype=np.bool_)
    for j in range(n):
        speed = math.hypot(velocity[j, 0], velocity[j, 1])
        speeds[j] = int(np.rint(speed / speed_bin))
        headings[j] = int(np.rint(math.atan2(velocity[j, 1], velocity[j, 0])
                                  / (2 * math.pi / heading_bins))) % heading_bins
        walking[j] = speed >= still_speed and factor != 0
    return speeds, headings, walking


@njit(cache=True)
def _codes(state: np.ndarray, still_speed: float, factor: float, speed_bin: float,
           heading_bins: int) -> np.ndarray:  # pragma: no cover - compiled
    """Per person (rows of x, y, vx, vy, radius): speed bin * heading_bins + heading bin for
    a walker, -1 for someone standing (the kernel key besides the radius)."""
    codes = np.empty(state.shape[0], dtype=np.int64)
    for j in range(state.shape[0]):
        speed = math.hypot(state[j, 2], state[j, 3])
        if speed >= still_speed and factor != 0:
            heading = int(np.rint(math.atan2(state[j, 3], state[j, 2])
                                  / (2 * math.pi / heading_bins))) % heading_bins
            codes[j] = int(np.rint(speed / speed_bin)) * heading_bins + heading
        else:
            codes[j] = -1
    return codes


@njit(cache=True)
def _extent(cells: np.ndarray, kernel_of: np.ndarray, centre_row: np.ndarray,
            centre_col: np.ndarray, height: np.ndarray, width: np.ndarray,
            resolution: float) -> tuple[float, float, float, float]:  # pragma: no cover
    """(min x, min y, max x, max y) of every cell the people's kernels may write (m)."""
    min_x = min_y = math.inf
    max_x = max_y = -math.inf
    for j in range(kernel_of.shape[0]):
        k = kernel_of[j]
        min_x = min(min_x, cells[j, 0] - (centre_col[k] + 1) * resolution)
        min_y = min(min_y, cells[j, 1] - (centre_row[k] + 1) * resolution)
        max_x = max(max_x, cells[j, 0] + (width[k] - centre_col[k] + 1) * resolution)
        max_y = max(max_y, cells[j, 1] + (height[k] - centre_row[k] + 1) * resolution)
    return min_x, min_y, max_x, max_y


@njit(cache=True)
def _stamp_all(grid: np.ndarray, below: np.ndarray, mask: np.ndarray, row0: int, row1: int,
               col0: int, col1: int, people: np.ndarray, origin_x: float, origin_y: float,
               resolution: float, kernel_of: np.ndarray, data: np.ndarray, offset: np.ndarray,
               width: np.ndarray, centre_row: np.ndarray, centre_col: np.ndarray,
               spans: np.ndarray, span_offset: np.ndarray,
               body: np.ndarray) -> None:  # pragma: no cover - compiled
    """Max every person's kernel into ``grid[row0:row1, col0:col1]``, recording in ``mask`` /
    ``below`` the cells the bodies raise to >= INSCRIBED and the costs they had before
    (:class:`~cogarch.tier4_skills.navigation.people_layer.KeepOutRecord`)."""
    for r in range(row0, row1):
        mask[r, col0:col1] = False
    n = kernel_of.shape[0]
    tops = np.empty(n, dtype=np.int64)
    lefts = np.empty(n, dtype=np.int64)
    for j in range(n):
        k = kernel_of[j]
        # The person's cell, as Costmap2D.world_to_map floors it.
        tops[j] = int(math.floor((people[j, 1] - origin_y) / resolution)) - centre_row[k]
        lefts[j] = int(math.floor((people[j, 0] - origin_x) / resolution)) - centre_col[k]
    # First the bodies, against the costs before this layer wrote anything (nothing is
    # written in this pass, so a cell under two bodies is recorded the same way twice).
    for j in range(n):
        k = kernel_of[j]
        top, left = tops[j], lefts[j]
        first_row = span_offset[k]
        for kr in range(max(body[k, 0], row0 - top), min(body[k, 1], row1 - top)):
            c_lo = max(col0 - left, spans[first_row + kr, 2])
            c_hi = min(col1 - left, spans[first_row + kr, 3])
            if c_lo >= c_hi:
                continue
            r = top + kr
            was = grid[r, left + c_lo:left + c_hi]
            keep = below[r, left + c_lo:left + c_hi]
            raised = mask[r, left + c_lo:left + c_hi]
            for i in range(was.shape[0]):
                keep[i] = was[i]
                raised[i] = was[i] < INSCRIBED_INFLATED_OBSTACLE
    flat = grid.reshape(grid.size)  # a view: the master grid is C-contiguous
    stride = grid.shape[1]
    for j in range(n):
        k = kernel_of[j]
        top, left, w, base = tops[j], lefts[j], width[k], offset[k]
        first_row = span_offset[k]
        height = span_offset[k + 1] - first_row
        for kr in range(max(0, row0 - top), min(height, row1 - top)):
            c_lo = max(col0 - left, spans[first_row + kr, 0])
            c_hi = min(col1 - left, spans[first_row + kr, 1])
            if c_lo >= c_hi:
                continue
            # 1-D slices of the flat grid: a third cheaper per row than 2-D row slices
            # (measured), and a row of a kernel is short (~60 cells).
            at = (top + kr) * stride + left + c_lo
            out = flat[at:at + c_hi - c_lo]
            src = data[base + kr * w + c_lo:base + kr * w + c_hi]
            for i in range(c_hi - c_lo):
                out[i] = max(out[i], src[i])
