"""The part every people layer shares: the people to draw, the bounds they touch, keep-out cells."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from cogarch.tier4_skills.navigation.costmap import (
    INSCRIBED_INFLATED_OBSTACLE,
    Bounds,
    CellWindow,
    Costmap2D,
    Layer,
)
from cogarch.tier4_skills.navigation.people import Person


class KeepOutRecord:
    """The cells a people layer raised to >= INSCRIBED, with the costs underneath them.

    The navigation skill uses it to tell "blocked by people" (wait for them to move) from
    "blocked by walls" (recover, then fail): it replans on the grid with those cells restored.
    """

    def __init__(self) -> None:
        self.below = np.zeros((0, 0), dtype=np.uint8)
        self.mask = np.zeros((0, 0), dtype=bool)

    def before(self, master: Costmap2D, window: CellWindow) -> None:
        """Remember the window's costs before the layer writes."""
        if self.below.shape != master.grid.shape:
            self.below = np.zeros_like(master.grid)
            self.mask = np.zeros(master.grid.shape, dtype=bool)
        self.below[window.slices] = master.grid[window.slices]

    def after(self, master: Costmap2D, window: CellWindow) -> None:
        """Record which of the window's cells the layer made non-enterable."""
        self.mask[window.slices] = ((master.grid[window.slices] >= INSCRIBED_INFLATED_OBSTACLE)
                                    & (self.below[window.slices] < INSCRIBED_INFLATED_OBSTACLE))

    def clear(self) -> None:
        self.mask[...] = False

    def any(self) -> bool:
        return bool(self.mask.any())

    def restore(self, grid: np.ndarray) -> None:
        """Put back, in ``grid`` (a copy of the master), the costs under the recorded cells."""
        if self.mask.shape == grid.shape:
            grid[self.mask] = self.below[self.mask]


class PeopleLayer(Layer):
    """A layer that draws a zone round each person (the social and Lu & Smart layers).

    It redraws only when the people or the window change, and then reports as touched both
    where the zones were last time (so they are cleared) and where they are now. Subclasses
    say how far a person's zone reaches (:meth:`reach`) and write the costs (``update_costs``).
    """

    def __init__(self, name: str, **kwargs: object) -> None:
        super().__init__(name, **kwargs)  # type: ignore[arg-type]
        self.people: list[Person] = []
        self._written = Bounds()  # where the zones of the last update were
        self._changed = True
        self.keep_out = KeepOutRecord()

    def reach(self, person: Person) -> float:
        """How far (m) from the person this layer may write."""
        raise NotImplementedError

    def set_people(self, people: Iterable[Person]) -> None:
        """The people to draw from now on; the zones of those gone are cleared at the update.

        Raises:
            ValueError: a person whose zone cannot be drawn (:meth:`Person.problem`: a
                position or velocity that is not finite, a speed no person has), named.
        """
        people = list(people)
        for person in people:
            problem = person.problem()
            if problem is not None:
                raise ValueError(f"{self.name}: person {person.id!r}: {problem}")
        if people != self.people:
            self.people = people
            self._changed = True

    def on_origin_moved(self) -> None:
        self._changed = True

    def reset(self) -> None:
        self._changed = True
        self.keep_out.clear()

    def update_bounds(self, robot_x: float, robot_y: float, robot_yaw: float,
                      bounds: Bounds) -> None:
        if not self._changed:
            return
        bounds.include_bounds(self._written)  # clear the zones drawn last time
        self._written = Bounds()
        for person in self.people:
            self._written.include_circle(person.x, person.y, self.reach(person))
        bounds.include_bounds(self._written)
        self._changed = False
