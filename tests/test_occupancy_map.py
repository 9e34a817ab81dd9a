"""ROS map_server maps: every shared map loads with the right geometry; bad files name the problem."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from cogarch.errors import ConfigError, InputWarning
from cogarch.tier4_skills.navigation.occupancy_map import OccupancyMap, load_map



def expected_counts(image: Path, free_thresh: float, occupied_thresh: float) -> dict[str, int]:
    """Counts computed straight from the image with map_server's formula."""
    pixels = np.asarray(Image.open(image), dtype=np.float64)
    p = (255.0 - pixels) / 255.0
    occupied = int((p > occupied_thresh).sum())
    free = int((p < free_thresh).sum())
    return {"free": free, "occupied": occupied, "unknown": pixels.size - free - occupied}


@pytest.mark.parametrize("where, name, size, origin, free_thresh", [
    ("project", "maps/house", (400, 320), (-10.0, -8.0, 0.0), 0.196),
    ("project", "maps/warehouse", (600, 300), (0.0, 0.0, 0.0), 0.25),
    ("project", "maps/circle_room", (120, 120), (-3.0, -3.0, 0.0), 0.196),
    ("shared", "maps/small_house", (500, 500), (-12.5, -12.5, 0.0), 0.196),
    ("shared", "maps/depot", (604, 307), (0.0, 0.0, 0.0), 0.25),
    ("shared", "maps/tb3_sandbox", (384, 384), (-10.0, -10.0, 0.0), 0.196),
])
@pytest.mark.filterwarnings("ignore::cogarch.errors.InputWarning")  # circle_room's map_type
def test_every_map_loads_with_its_geometry_and_cell_counts(corpus, where, name, size, origin,
                                                           free_thresh) -> None:
    m = load_map(corpus(where) / f"{name}.yaml")
    assert (m.width, m.height) == size
    assert m.resolution == pytest.approx(0.05)
    assert m.origin == pytest.approx(origin)
    assert m.counts() == expected_counts(corpus(where) / f"{name}.pgm", free_thresh, 0.65)
    assert m.counts()["occupied"] > 0 and m.counts()["free"] > 0


@pytest.mark.parametrize("where, name, lower_left", [
    ("project", "maps/house", (-10.0, -8.0)),
    ("shared", "maps/small_house", (-12.5, -12.5)),
])
def test_pixel_rows_run_top_down_and_map_y_runs_up(corpus, where, name, lower_left) -> None:
    m = load_map(corpus(where) / f"{name}.yaml")
    pixels = np.asarray(Image.open(corpus(where) / f"{name}.pgm"))
    # The image's first row is the top of the map: the largest y, the last grid row.
    assert np.array_equal(m.data[-1] == 100, pixels[0] < 50)
    assert np.array_equal(m.data[0] == 100, pixels[-1] < 50)
    # The origin is the lower-left corner of cell (0, 0).
    x0, y0 = lower_left
    assert m.world_to_cell(x0 + 0.01, y0 + 0.01) == (0, 0)
    assert m.cell_to_world(0, 0) == pytest.approx((x0 + 0.025, y0 + 0.025))
    assert m.world_to_cell(*m.cell_to_world(123, 221)) == (123, 221)


def test_the_house_is_drawn_where_its_generator_says(test_data) -> None:
    m = load_map(test_data / "maps" / "house.yaml")

    def at(x: float, y: float) -> int:
        col, row = m.world_to_cell(x, y)
        return int(m.data[row, col])

    assert at(0.0, 0.0) == 0 and at(6.05, 3.0) == 100 and at(6.05, 0.5) == 0  # kitchen door
    assert at(-9.8, 0.0) == -1  # outside the outer wall


def write_map(tmp_path: Path, yaml_text: str, pixels: np.ndarray | None = None,
              image_name: str = "m.pgm") -> Path:
    if pixels is not None:
        Image.fromarray(pixels).save(tmp_path / image_name)
    path = tmp_path / "m.yaml"
    path.write_text(yaml_text)
    return path


PIXELS = np.array([[0, 254, 205], [128, 254, 0]], dtype=np.uint8)
BASE = ("image: m.pgm\nresolution: 0.1\norigin: [1.0, 2.0, 0.0]\nnegate: {negate}\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n{extra}")


def test_modes_trinary_scale_raw_and_negate(tmp_path: Path) -> None:
    trinary = load_map(write_map(tmp_path, BASE.format(negate=0, extra=""), PIXELS))
    # Bottom grid row is the last image row.
    assert trinary.data.tolist() == [[-1, 0, 100], [100, 0, -1]]
    scale = load_map(write_map(tmp_path, BASE.format(negate=0, extra="mode: scale"), PIXELS))
    p = (255 - 128) / 255
    assert scale.data[0, 0] == round(99 * (p - 0.196) / (0.65 - 0.196))
    # Pixel 205 gives p = 0.19608, just above free_thresh: the lowest "between" value, 1.
    assert scale.data[1].tolist() == [100, 0, 1]
    negated = load_map(write_map(tmp_path, BASE.format(negate=1, extra=""), PIXELS))
    assert negated.data[1].tolist() == [0, 100, 100]
    raw = load_map(write_map(tmp_path, BASE.format(negate=0, extra="mode: raw"),
                             np.array([[0, 100, 101]], dtype=np.uint8)))
    assert raw.data.tolist() == [[0, 100, -1]]


def test_png_images_load(tmp_path: Path) -> None:
    rgb = np.stack([PIXELS] * 3, axis=2)
    m = load_map(write_map(tmp_path, BASE.format(negate=0, extra="").replace("m.pgm", "m.png"),
                           rgb, "m.png"))
    assert m.data.tolist() == [[-1, 0, 100], [100, 0, -1]]


@pytest.mark.parametrize("text, key", [
    ("resolution: 0.1\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.2\n", "image"),
    (BASE.format(negate=0, extra="").replace("0.1", "-1"), "resolution"),
    (BASE.format(negate=0, extra="").replace("[1.0, 2.0, 0.0]", "[1.0, 2.0]"), "origin"),
    (BASE.format(negate=0, extra="mode: tri"), "mode"),
    (BASE.format(negate=0, extra="").replace("free_thresh: 0.196", "free_thresh: 0.9"),
     "free_thresh"),
    (BASE.format(negate=2, extra=""), "negate"),
])
def test_bad_map_files_name_the_key(tmp_path: Path, text: str, key: str) -> None:
    path = write_map(tmp_path, text, PIXELS)
    with pytest.raises(ConfigError) as info:
        load_map(path)
    assert info.value.key == key
    assert str(path) in str(info.value)


def test_a_key_map_server_ignores_is_a_warning_with_its_line_and_a_suggestion(
        tmp_path: Path) -> None:
    path = write_map(tmp_path, BASE.format(negate=0, extra="modee: scale"), PIXELS)
    with pytest.warns(InputWarning, match="did you mean 'mode'") as caught:
        m = load_map(path)
    assert caught[0].message.location.line == 7 and caught[0].message.location.key == "modee"
    assert m.data.tolist() == [[-1, 0, 100], [100, 0, -1]]  # read as trinary, like map_server


def test_nav2s_map_type_key_loads_with_one_warning_line_from_the_cli(test_data, tmp_path,
                                                                      capsys) -> None:
    from cogarch.cli import main

    source = test_data / "maps" / "circle_room.yaml"
    assert main(["costmap", str(source), "--out", str(tmp_path / "c.png")]) == 0
    warning, = [line for line in capsys.readouterr().err.splitlines() if line]
    assert warning.startswith(f"cogarch costmap: warning: {source}:10: map_type: key ignored")


def test_missing_or_broken_image_names_the_image(tmp_path: Path) -> None:
    path = write_map(tmp_path, BASE.format(negate=0, extra="").replace("m.pgm", "nope.pgm"))
    with pytest.raises(ConfigError, match="nope.pgm"):
        load_map(path)
    (tmp_path / "bad.pgm").write_bytes(b"not an image")
    path = write_map(tmp_path, BASE.format(negate=0, extra="").replace("m.pgm", "bad.pgm"))
    with pytest.raises(ConfigError, match="cannot read image") as info:
        load_map(path)
    assert info.value.key == "image"


def test_unreadable_yaml_and_missing_file(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="map file not found"):
        load_map(tmp_path / "missing.yaml")
    path = write_map(tmp_path, "image: [unclosed\n")
    with pytest.raises(ConfigError, match="invalid YAML"):
        load_map(path)


def test_array_maps_are_validated() -> None:
    with pytest.raises(ConfigError):
        OccupancyMap(np.zeros((2, 2)), resolution=0.0)
    with pytest.raises(ConfigError):
        OccupancyMap(np.zeros(4), resolution=0.05)
