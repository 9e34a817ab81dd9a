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

Speed: a change of the people costs one Python pass over them (their position, velocity and
radius slot, packed into one array); one compiled call (:func:`_assign`) finds every person's
kernel and the area they cover, and one more (:func:`_stamp_all`) maxes the kernels into the
grid with 8-32 byte vector operations and records the cells the bodies make non-enterable, so
nothing walks the whole window in Python. The bytes written are those of stamping each
person's kernel with np.maximum (tests/test_social_layer.py checks it). See
docs/social_layer.md.
"""

from __future__ import annotations

import math
import struct
from collections import OrderedDict
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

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
        self._bank = _KernelBank(0.0)
        self._prepared: tuple | None = None  # (people, resolution) the arrays below are for
        self._kernel_of = np.zeros(0, dtype=np.int64)   # per person: their kernel in the bank
        self._codes = np.zeros(0, dtype=np.int64)       # and its code (see _KernelBank)
        self._state = np.zeros((0, 5), dtype=np.float64)  # per person: x, y, vx, vy, slot
        self._area = Bounds()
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
        self._bank = _KernelBank(0.0)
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
        res = float(resolution)
        bank = self._bank
        if len(bank) > _CACHE_SIZE or bank.resolution != res:
            # Walkers of ever new headings, or another grid: start afresh.
            self._bank = bank = _KernelBank(res)
        people = self.people
        # The one pass over the people in Python (this runs on every change of them): a
        # flat list of x, y, vx, vy and the bank's slot for the person's radius, packed
        # with struct (2.5x faster than np.array of the list, measured). Everything else
        # is compiled.
        slot_of_mood = bank.slots_of_moods(self.personal_zone_radius)
        default = slot_of_mood[DEFAULT_MOOD]
        flat: list[float] = []
        extend = flat.extend
        for p in people:
            if p.mood_probabilities:
                slot = bank.slot(round(self.zone_radius(p), 6))
            else:
                slot = slot_of_mood.get(p.mood, default)
            extend((p.x, p.y, p.vx, p.vy, slot))
        n = len(people)
        state = self._state = np.frombuffer(_packer(5 * n)(*flat)).reshape(n, 5)
        kernel_of, codes = self._kernel_of, self._codes
        if kernel_of.shape[0] != n:
            kernel_of = self._kernel_of = np.empty(n, dtype=np.int64)
            codes = self._codes = np.empty(n, dtype=np.int64)
        misses, *extent = _assign(state, STILL_SPEED, self.factor, _SPEED_BIN, _HEADING_BINS,
                                  bank.keys, bank.kernel_at, bank.meta, res, kernel_of, codes)
        if misses:  # kernels not made yet: make them, then the extent over everyone
            for j in np.flatnonzero(kernel_of < 0).tolist():
                slot, code = int(state[j, 4]), int(codes[j])
                radius = bank.radius_of_slot[slot]
                k = bank.index.get((radius, code))
                if k is None:
                    key = (radius, res) if code < 0 else \
                        (radius, res, code // _HEADING_BINS, code % _HEADING_BINS)
                    k = bank.add((radius, code), slot, *self._kernel(key))
                kernel_of[j] = k
            extent = list(_extent(state, kernel_of, bank.meta, res))
        # The kernels' own extents, in metres: every cell they may write, with one cell to
        # spare for where in its cell the person stands.
        self._area = Bounds(*extent) if n else Bounds()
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
                   window.col0, window.col1, self._state, master.origin_x, master.origin_y,
                   master.resolution, self._kernel_of, bank.data, bank.meta, bank.spans)


def _packer(count: int) -> Callable[..., bytes]:
    """struct's packing of ``count`` doubles (made once per count)."""
    pack = _PACKERS.get(count)
    if pack is None:
        pack = _PACKERS[count] = struct.Struct(f"={count}d").pack
    return pack


_PACKERS: dict[int, Callable[..., bytes]] = {}


class _KernelBank:
    """Every kernel of one grid resolution in one flat array, for one compiled pass over all
    people.

    Per kernel (a row of ``meta``): its offset in ``data``, width, centre cell, height, the
    rows holding body cells (>= INSCRIBED), and where its rows start in ``spans``, which
    holds per kernel row the span of columns written (a kernel is an egg, not its bounding
    box: about a quarter of the box is zero) and the span of body columns (the body is a
    disk, so its cells in a row are one span).

    A kernel is found by the slot of its radius (a small integer per distinct radius) and
    its code (speed bin * heading bins + heading bin for a walker, -1 for someone standing):
    ``keys`` holds ``slot * 2**40 + code + 1`` sorted, ``kernel_at`` the kernel of each, so
    that the compiled :func:`_assign` looks everyone up in one call.
    """

    def __init__(self, resolution: float) -> None:
        self.resolution = resolution
        self.index: dict[tuple, int] = {}          # (radius, code) -> kernel
        self.slot_of_radius: dict[float, int] = {}
        self.radius_of_slot: list[float] = []
        self._moods: tuple[tuple, dict[str, int]] | None = None
        self.keys = np.zeros(0, dtype=np.int64)
        self.kernel_at = np.zeros(0, dtype=np.int64)
        self.data = np.zeros(0, dtype=np.uint8)
        self.meta = np.zeros((0, 8), dtype=np.int64)
        self.spans = np.zeros((0, 4), dtype=np.int64)

    def __len__(self) -> int:
        return len(self.index)

    def slot(self, radius: float) -> int:
        """The slot of a personal-zone radius (m), a new one for a radius not seen yet."""
        slot = self.slot_of_radius.get(radius)
        if slot is None:
            slot = self.slot_of_radius[radius] = len(self.radius_of_slot)
            self.radius_of_slot.append(radius)
        return slot

    def slots_of_moods(self, table: Mapping[str, float]) -> dict[str, int]:
        """mood -> the slot of its radius in ``table`` (worked out again when it changes)."""
        items = tuple(table.items())
        if self._moods is None or self._moods[0] != items:
            self._moods = (items, {mood: self.slot(radius) for mood, radius in items})
        return self._moods[1]

    def add(self, key: tuple, slot: int, kernel: np.ndarray, centre_row: int,
            centre_col: int) -> int:
        """Store ``kernel`` for ``key`` = (radius, code) of radius slot ``slot``."""
        k = len(self.index)
        self.index[key] = k
        code = key[1]
        if 0 <= code + 1 < _CODE_SPAN:  # else found in Python each time (absurd speeds)
            lookup = slot * _CODE_SPAN + code + 1
            at = int(np.searchsorted(self.keys, lookup))
            self.keys = np.insert(self.keys, at, lookup)
            self.kernel_at = np.insert(self.kernel_at, at, k)
        solid = kernel >= INSCRIBED_INFLATED_OBSTACLE
        solid_rows = np.flatnonzero(solid.any(axis=1))
        body = (solid_rows[0], solid_rows[-1] + 1) if len(solid_rows) else (0, 0)
        self.meta = np.vstack([self.meta, np.array(
            [[self.data.size, kernel.shape[1], centre_row, centre_col, kernel.shape[0],
              body[0], body[1], len(self.spans)]], dtype=np.int64)])
        self.data = np.concatenate([self.data, kernel.ravel()])
        written = kernel > 0
        first = np.where(written.any(axis=1), written.argmax(axis=1), 0)
        last = np.where(written.any(axis=1),
                        kernel.shape[1] - written[:, ::-1].argmax(axis=1), 0)
        body_first = np.where(solid.any(axis=1), solid.argmax(axis=1), 0)
        body_last = np.where(solid.any(axis=1), kernel.shape[1] - solid[:, ::-1].argmax(axis=1), 0)
        self.spans = np.vstack([self.spans, np.stack([first, last, body_first, body_last],
                                                     axis=1).astype(np.int64)])
        return k


#: Codes per radius slot in :attr:`_KernelBank.keys` (walkers up to ~7e11 m/s).
_CODE_SPAN = 1 << 40

# Columns of _KernelBank.meta.
_OFFSET, _WIDTH, _CENTRE_ROW, _CENTRE_COL, _HEIGHT, _BODY_ROW0, _BODY_ROW1, _FIRST_SPAN = range(8)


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
def _assign(state: np.ndarray, still_speed: float, factor: float, speed_bin: float,
            heading_bins: int, keys: np.ndarray, kernel_at: np.ndarray, meta: np.ndarray,
            resolution: float, kernel_of: np.ndarray,
            codes: np.ndarray) -> tuple[int, float, float, float, float]:  # pragma: no cover
    """Each person's kernel (rows of ``state``: x, y, vx, vy, radius slot) into
    ``kernel_of``, -1 for one not in the bank yet, and their code (speed bin * heading bins
    + heading bin for a walker, -1 for someone standing) into ``codes``.

    Returns how many were not in the bank and, when none, :func:`_extent`."""
    misses = 0
    for j in range(state.shape[0]):
        speed = math.hypot(state[j, 2], state[j, 3])
        if speed >= still_speed and factor != 0:
            heading = int(np.rint(math.atan2(state[j, 3], state[j, 2])
                                  / (2 * math.pi / heading_bins))) % heading_bins
            code = int(np.rint(speed / speed_bin)) * heading_bins + heading
        else:
            code = -1
        codes[j] = code
        k = -1
        if 0 <= code + 1 < _CODE_SPAN:
            lookup = int(state[j, 4]) * _CODE_SPAN + code + 1
            at = np.searchsorted(keys, lookup)
            if at < keys.shape[0] and keys[at] == lookup:
                k = kernel_at[at]
        kernel_of[j] = k
        if k < 0:
            misses += 1
    if misses:
        return misses, math.inf, math.inf, -math.inf, -math.inf
    min_x, min_y, max_x, max_y = _extent(state, kernel_of, meta, resolution)
    return misses, min_x, min_y, max_x, max_y


@njit(cache=True)
def _extent(state: np.ndarray, kernel_of: np.ndarray, meta: np.ndarray,
            resolution: float) -> tuple[float, float, float, float]:  # pragma: no cover
    """(min x, min y, max x, max y) of every cell the people's kernels may write (m)."""
    min_x = min_y = math.inf
    max_x = max_y = -math.inf
    for j in range(kernel_of.shape[0]):
        k = kernel_of[j]
        min_x = min(min_x, state[j, 0] - (meta[k, _CENTRE_COL] + 1) * resolution)
        min_y = min(min_y, state[j, 1] - (meta[k, _CENTRE_ROW] + 1) * resolution)
        max_x = max(max_x, state[j, 0] + (meta[k, _WIDTH] - meta[k, _CENTRE_COL] + 1) * resolution)
        max_y = max(max_y, state[j, 1] + (meta[k, _HEIGHT] - meta[k, _CENTRE_ROW] + 1) * resolution)
    return min_x, min_y, max_x, max_y


# ------------------------------------------------------------------ byte spans, vectorised
# A kernel row is short (~20-100 cells). numba's loop `out[i] = max(out[i], src[i])` is
# vectorised by LLVM 128 cells at a time and falls back to narrower or scalar code below
# that, so a 60-cell row cost more than a 130-cell one (measured: 17 vs 12 ns a row, ~1000
# rows an update). These intrinsics do a span in 8/16/32-byte vectors instead: a span of n
# >= W cells is covered by chunks of W, the last one ending at the span's end and so maybe
# overlapping the one before it. Both are loaded before either is stored (no store-to-load
# stall), and every operation here gives the same bytes when done twice, so the overlap
# changes nothing. The caller keeps every chunk inside the arrays (no bounds checks here).


def _bytes(*arrays: Any) -> bool:
    """Whether every argument is typed as a 1-D array of bytes (uint8 or bool): the only
    arrays these intrinsics may address (anything else is a numba typing error)."""
    return all(isinstance(a, types.Array) and a.ndim == 1 and a.dtype in (types.uint8,
                                                                          types.boolean)
               for a in arrays)


def _chunks(context: Any, builder: Any, array_type: Any, array: Any, offsets: Any,
            width: int) -> list[Any]:
    """Pointers to the ``width``-byte vectors at ``offsets`` of a 1-D byte array."""
    data = context.make_array(array_type)(context, builder, array).data
    vector = ir.VectorType(ir.IntType(8), width).as_pointer()
    return [builder.bitcast(builder.gep(data, [at]), vector) for at in offsets]


def _max_pair(width: int) -> Any:
    """``dst[a:a+W] = max(dst[a:a+W], src[s:s+W])`` at (a0, s0) and at (a1, s1)."""
    @intrinsic
    def max_pair(typingctx, dst, a0, a1, src, s0, s1):  # type: ignore[no-untyped-def]
        if not _bytes(dst, src):
            return None
        def codegen(context, builder, sig, args):  # type: ignore[no-untyped-def]
            out = _chunks(context, builder, sig.args[0], args[0], args[1:3], width)
            kernel = _chunks(context, builder, sig.args[3], args[3], args[4:6], width)
            loaded = [(builder.load(o, align=1), builder.load(k, align=1))
                      for o, k in zip(out, kernel)]
            for o, (was, cost) in zip(out, loaded):
                builder.store(builder.select(builder.icmp_unsigned(">", was, cost), was, cost),
                              o, align=1)
            return context.get_dummy_value()
        return types.void(dst, a0, a1, src, s0, s1), codegen
    return max_pair


def _record_pair(width: int) -> Any:
    """``below[a:a+W] = grid[a:a+W]`` and ``mask[a:a+W] = grid[a:a+W] < INSCRIBED`` at a0 and
    at a1 (the keep-out record of cells about to be covered by a body)."""
    @intrinsic
    def record_pair(typingctx, below, mask, grid, a0, a1):  # type: ignore[no-untyped-def]
        if not _bytes(below, mask, grid):
            return None
        def codegen(context, builder, sig, args):  # type: ignore[no-untyped-def]
            vector = ir.VectorType(ir.IntType(8), width)
            level = ir.Constant(vector, [INSCRIBED_INFLATED_OBSTACLE] * width)
            kept = _chunks(context, builder, sig.args[0], args[0], args[3:5], width)
            raised = _chunks(context, builder, sig.args[1], args[1], args[3:5], width)
            was = [builder.load(g, align=1)
                   for g in _chunks(context, builder, sig.args[2], args[2], args[3:5], width)]
            for k, r, cost in zip(kept, raised, was):
                builder.store(cost, k, align=1)
                builder.store(builder.zext(builder.icmp_unsigned("<", cost, level), vector), r,
                              align=1)
            return context.get_dummy_value()
        return types.void(below, mask, grid, a0, a1), codegen
    return record_pair


_max32, _max16, _max8 = _max_pair(32), _max_pair(16), _max_pair(8)
_record32, _record16, _record8 = _record_pair(32), _record_pair(16), _record_pair(8)


@njit(inline="always")
def _max_span(out: np.ndarray, at: int, kernel: np.ndarray, src: int,
              n: int) -> None:  # pragma: no cover - compiled
    """``out[at:at+n] = max(out[at:at+n], kernel[src:src+n])``."""
    if n >= 32:
        i = 0
        while n - i > 64:
            _max32(out, at + i, at + i + 32, kernel, src + i, src + i + 32)
            i += 64
        # The rest, n - i in (0, 64]: two chunks ending at the span's end (one if <= 32).
        first = min(i, n - 32)
        _max32(out, at + first, at + n - 32, kernel, src + first, src + n - 32)
    elif n >= 16:
        _max16(out, at, at + n - 16, kernel, src, src + n - 16)
    elif n >= 8:
        _max8(out, at, at + n - 8, kernel, src, src + n - 8)
    else:
        for i in range(n):
            out[at + i] = max(out[at + i], kernel[src + i])


@njit(inline="always")
def _record_span(below: np.ndarray, mask: np.ndarray, grid: np.ndarray, at: int,
                 n: int) -> None:  # pragma: no cover - compiled
    """``below[at:at+n] = grid[at:at+n]``, ``mask[at:at+n] = grid[at:at+n] < INSCRIBED``."""
    if n >= 32:
        i = 0
        while n - i > 64:
            _record32(below, mask, grid, at + i, at + i + 32)
            i += 64
        _record32(below, mask, grid, at + min(i, n - 32), at + n - 32)  # as in _max_span
    elif n >= 16:
        _record16(below, mask, grid, at, at + n - 16)
    elif n >= 8:
        _record8(below, mask, grid, at, at + n - 8)
    else:
        for i in range(n):
            below[at + i] = grid[at + i]
            mask[at + i] = grid[at + i] < INSCRIBED_INFLATED_OBSTACLE


@njit(cache=True)
def _stamp_all(grid: np.ndarray, below: np.ndarray, mask: np.ndarray, row0: int, row1: int,
               col0: int, col1: int, people: np.ndarray, origin_x: float, origin_y: float,
               resolution: float, kernel_of: np.ndarray, data: np.ndarray, meta: np.ndarray,
               spans: np.ndarray) -> None:  # pragma: no cover - compiled
    """Max every person's kernel into ``grid[row0:row1, col0:col1]``, recording in ``mask`` /
    ``below`` the cells the bodies raise to >= INSCRIBED and the costs they had before
    (:class:`~cogarch.tier4_skills.navigation.people_layer.KeepOutRecord`).

    Two passes over the people: first the bodies, against the costs before this layer writes
    anything (a body is always >= INSCRIBED, so a body cell is raised where its cost was
    below that; nothing is written in this pass, so a cell under two bodies is recorded the
    same way twice), then every kernel. The grid, ``mask`` and ``below`` under ``mask`` are
    those of stamping person by person and comparing the window before and after.
    """
    flat = grid.reshape(grid.size)  # views: the master grid and the record are C-contiguous
    flat_below = below.reshape(below.size)
    flat_mask = mask.reshape(mask.size)
    stride = grid.shape[1]
    if col0 == 0 and col1 == stride:  # whole rows: one span (half the time of row by row)
        flat_mask[row0 * stride:row1 * stride] = False
    else:
        for r in range(row0, row1):
            flat_mask[r * stride + col0:r * stride + col1] = False
    n = kernel_of.shape[0]
    tops = np.empty(n, dtype=np.int64)
    lefts = np.empty(n, dtype=np.int64)
    for j in range(n):
        k = kernel_of[j]
        # The person's cell, as Costmap2D.world_to_map floors it.
        tops[j] = int(math.floor((people[j, 1] - origin_y) / resolution)) - meta[k, _CENTRE_ROW]
        lefts[j] = int(math.floor((people[j, 0] - origin_x) / resolution)) - meta[k, _CENTRE_COL]
    for j in range(n):  # the bodies' keep-out record
        k = kernel_of[j]
        top, left, first_row = tops[j], lefts[j], meta[k, _FIRST_SPAN]
        for kr in range(max(meta[k, _BODY_ROW0], row0 - top),
                        min(meta[k, _BODY_ROW1], row1 - top)):
            c_lo = max(col0 - left, spans[first_row + kr, 2])
            c_hi = min(col1 - left, spans[first_row + kr, 3])
            if c_lo < c_hi:
                _record_span(flat_below, flat_mask, flat, (top + kr) * stride + left + c_lo,
                             c_hi - c_lo)
    for j in range(n):  # the kernels
        k = kernel_of[j]
        top, left, first_row = tops[j], lefts[j], meta[k, _FIRST_SPAN]
        w, base = meta[k, _WIDTH], meta[k, _OFFSET]
        for kr in range(max(0, row0 - top), min(meta[k, _HEIGHT], row1 - top)):
            c_lo = max(col0 - left, spans[first_row + kr, 0])
            c_hi = min(col1 - left, spans[first_row + kr, 1])
            if c_lo < c_hi:
                _max_span(flat, (top + kr) * stride + left + c_lo, data, base + kr * w + c_lo,
                          c_hi - c_lo)
