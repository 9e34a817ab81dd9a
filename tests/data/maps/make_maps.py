"""Draw the project's own ROS map_server test maps (YAML + PGM): run it to rebuild them.

    python tests/data/maps/make_maps.py

The maps are drawn from a few rectangles and a circle so a reader can check every test's
expectation against this file: pixel 254 is free, 0 occupied, 205 unknown (map_saver's values).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from PIL import Image

FREE, OCCUPIED, UNKNOWN = 254, 0, 205
HERE = Path(__file__).resolve().parent


class Drawing:
    """A map image being drawn in map-frame metres (the origin is the lower-left pixel)."""

    def __init__(self, width_m: float, height_m: float, resolution: float,
                 origin: tuple[float, float], fill: int) -> None:
        self.resolution, self.origin = resolution, origin
        self.pixels = np.full((round(height_m / resolution), round(width_m / resolution)), fill,
                              dtype=np.uint8)

    def box(self, x0: float, y0: float, x1: float, y1: float, value: int) -> None:
        """Fill the axis-aligned box [x0, x1] x [y0, y1] (metres, map frame)."""
        res, (ox, oy) = self.resolution, self.origin
        c0, c1 = round((x0 - ox) / res), round((x1 - ox) / res)
        r0, r1 = round((y0 - oy) / res), round((y1 - oy) / res)
        rows = self.pixels.shape[0]
        self.pixels[rows - r1:rows - r0, c0:c1] = value  # image rows run top-down

    def disc(self, cx: float, cy: float, radius: float, value: int) -> None:
        rows, cols = np.indices(self.pixels.shape)
        x = self.origin[0] + (cols + 0.5) * self.resolution
        y = self.origin[1] + (self.pixels.shape[0] - rows - 0.5) * self.resolution
        self.pixels[np.hypot(x - cx, y - cy) <= radius] = value

    def save(self, name: str, header: str, extra: str = "", *, free_thresh: float = 0.196,
             yaw: float = 0.0) -> None:
        Image.fromarray(self.pixels).save(HERE / f"{name}.pgm")
        ox, oy = self.origin
        (HERE / f"{name}.yaml").write_text(
            f"# {header}\n# Drawn by make_maps.py.\n"
            f"image: {name}.pgm\nmode: trinary\nresolution: {self.resolution}\n"
            f"origin: [{ox}, {oy}, {yaw}]\nnegate: 0\noccupied_thresh: 0.65\n"
            f"free_thresh: {free_thresh}\n{extra}")


def house() -> None:
    """A 20 x 16 m flat: a living room round the origin, two bedrooms, a kitchen."""
    d = Drawing(20.0, 16.0, 0.05, (-10.0, -8.0), UNKNOWN)
    d.box(-9.6, -7.6, 9.6, 7.6, OCCUPIED)  # outer walls, 0.1 m thick
    d.box(-9.5, -7.5, 9.5, 7.5, FREE)
    d.box(6.0, -7.5, 6.1, 7.5, OCCUPIED)  # kitchen wall, door at y 0 .. 1
    d.box(6.0, 0.0, 6.1, 1.0, FREE)
    d.box(-9.5, -5.1, 6.0, -5.0, OCCUPIED)  # bedroom wall, doors at x -8 .. -7 and 2 .. 3
    d.box(-8.0, -5.1, -7.0, -5.0, FREE)
    d.box(2.0, -5.1, 3.0, -5.0, FREE)
    d.box(-2.0, -7.5, -1.9, -5.0, OCCUPIED)  # between the two bedrooms
    d.box(-8.5, 5.0, -6.5, 6.5, OCCUPIED)  # a sideboard in the living room
    d.box(7.0, 5.5, 9.5, 7.5, OCCUPIED)  # kitchen counter
    d.save("house", "A 20 x 16 m flat; the living room spans x -9.5 .. 6, y -5 .. 7.5.")


def warehouse() -> None:
    """A 30 x 15 m warehouse with its origin at the lower-left corner and racks in rows."""
    d = Drawing(30.0, 15.0, 0.05, (0.0, 0.0), FREE)
    d.box(0.0, 0.0, 30.0, 0.2, OCCUPIED)
    d.box(0.0, 14.8, 30.0, 15.0, OCCUPIED)
    d.box(0.0, 0.0, 0.2, 15.0, OCCUPIED)
    d.box(29.8, 0.0, 30.0, 15.0, OCCUPIED)
    for y in (3.0, 7.0, 11.0):  # three rows of racks; the aisle x < 9 is clear
        d.box(10.0, y, 27.0, y + 1.0, OCCUPIED)
    # A loading bay never mapped; 180, not 205, because this map's free_thresh 0.25 reads 205
    # as free.
    d.box(27.5, 12.0, 29.8, 14.8, 180)
    d.save("warehouse", "A 30 x 15 m warehouse, origin at its lower-left corner.",
           free_thresh=0.25)


def circle_room() -> None:
    """A 6 x 6 m room with a round pillar, written as Nav2's tools do, with a key map_server
    does not read (``map_type``): a loader must accept it with a warning."""
    d = Drawing(6.0, 6.0, 0.05, (-3.0, -3.0), FREE)
    d.box(-3.0, -3.0, 3.0, -2.9, OCCUPIED)
    d.box(-3.0, 2.9, 3.0, 3.0, OCCUPIED)
    d.box(-3.0, -3.0, -2.9, 3.0, OCCUPIED)
    d.box(2.9, -3.0, 3.0, 3.0, OCCUPIED)
    d.disc(0.0, 0.0, 0.5, OCCUPIED)
    d.save("circle_room", "A 6 x 6 m room with a 0.5 m round pillar at its centre.",
           "map_type: occupancy\n")


def rotated_corridor() -> None:
    """An 8 x 2 m corridor whose map frame is turned 90 degrees (origin yaw pi/2)."""
    d = Drawing(8.0, 2.0, 0.05, (0.0, 0.0), FREE)
    d.box(0.0, 0.0, 8.0, 0.1, OCCUPIED)
    d.box(0.0, 1.9, 8.0, 2.0, OCCUPIED)
    d.save("rotated_corridor", "An 8 x 2 m corridor drawn along x, its origin turned 90 degrees.",
           yaw=1.5707963)


if __name__ == "__main__":
    house()
    warehouse()
    circle_room()
    rotated_corridor()
