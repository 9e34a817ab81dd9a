"""The simulated RGB-D camera: exact depth of walls and floor, people where their bearing puts
them, occlusion by walls and by nearer people, the camera_info it is served with, bad settings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.errors import ConfigError
from cogarch.sim.camera import CameraSpec, Figure, SimCamera, camera_from_arguments
from cogarch.sim.floor_plan import FloorPlan

RES = 0.05


def _room(*walls):
    """A 12 m x 8 m room (west wall at x = -1, east wall from x = 10) with more walls."""
    return FloorPlan.from_geometry((-1.0, -4.0, 11.0, 4.0), RES, walls=[
        (-1.0, -4.0, 11.0, -4.0, 0.1), (-1.0, 4.0, 11.0, 4.0, 0.1),
        (10.0, -4.0, 10.0, 4.0, 0.1), *walls])


def _wall_x(plan: FloorPlan, x: float) -> float:
    """Where a ray east along y = 0 enters the first solid cell from x (the laser's truth)."""
    return float(plan.cast(0.0, 0.0, np.array([0.0]), 20.0)[0]) + 0.0 * x


def test_a_wall_straight_ahead_is_at_its_distance_across_the_whole_row():
    plan = _room((3.0, -1.5, 3.0, 1.5, 0.1))
    camera = SimCamera()
    frame = camera.render(plan, (0.0, 0.0, 0.0))
    assert frame.rgb.shape == (480, 640, 3) and frame.rgb.dtype == np.uint8
    assert frame.depth.shape == (480, 640) and frame.depth.dtype == np.float32
    truth = _wall_x(plan, 3.0)
    assert abs(truth - 3.0) <= RES  # the wall's face, within a cell of its segment
    k = camera.spec.intrinsics()
    # The wall spans y in [-1.5, 1.5] at 3 m: columns within fx * 1.5 / 3 of the centre.
    half = int(k.fx * 1.45 / truth)
    row = frame.depth[240, int(k.cx) - half:int(k.cx) + half]
    assert np.allclose(row, truth, atol=1e-4)  # optical depth Z: the same along a plane
    # Above and below: the wall rises from the floor to the ceiling (2.6 m) at 3 m.
    top = k.cy - k.fy * (2.6 - 1.1) / truth
    assert np.allclose(frame.depth[int(top) + 2:int(k.cy), int(k.cx)], truth, atol=1e-4)


def test_the_floor_depth_is_exact_and_a_pitched_camera_sees_it_on_its_axis():
    camera = SimCamera(CameraSpec(width=641, height=481))  # the principal point on a pixel
    frame = camera.render(_room(), (0.0, 0.0, 0.0))
    k = camera.spec.intrinsics()
    for v in (340, 400, 480):  # below the horizon: the floor at Z = h fy / (v - cy)
        assert frame.depth[v, 320] == pytest.approx(1.1 * k.fy / (v - k.cy), rel=1e-5)
    pitch = math.radians(20.0)
    tilted = SimCamera(CameraSpec(width=641, height=481, pitch=pitch))
    down = tilted.render(_room(), (0.0, 0.0, 0.0))
    assert down.depth[240, 320] == pytest.approx(1.1 / math.sin(pitch), rel=1e-5)
    assert tilted.spec.mount().rpy[1] == pytest.approx(pitch)  # REP 103: pitch > 0 looks down


def test_a_person_at_a_known_bearing_is_drawn_in_the_columns_it_projects_to():
    camera = SimCamera()
    k = camera.spec.intrinsics()
    plan = _room()
    empty = camera.render(plan, (0.0, 0.0, 0.0))
    frame = camera.render(plan, (0.0, 0.0, 0.0), [Figure(3.0, 1.0, "astronaut")])
    on_person = ~np.isclose(frame.depth, empty.depth, equal_nan=True)
    cols = np.nonzero(on_person.any(axis=0))[0]
    centre = k.cx - k.fx * 1.0 / 3.0  # y = 1 m to the left at 3 m
    assert abs(0.5 * (cols.min() + cols.max()) - centre) < 6
    assert 40 < cols.max() - cols.min() < 120  # about half a metre wide at 3 m
    rows = np.nonzero(on_person.any(axis=1))[0]
    head = k.cy - k.fy * (1.7 - 1.1) / 3.0  # the top of a 1.7 m person
    assert abs(rows.min() - head) < 3
    assert np.any(frame.rgb != empty.rgb) and not np.any(frame.rgb[:, :int(cols.min()) - 1]
                                                         != empty.rgb[:, :int(cols.min()) - 1])
    # Turned towards them, they stand in the middle.
    pose = (0.0, 0.0, math.atan2(1.0, 3.0))
    turned = camera.render(plan, pose, [Figure(3.0, 1.0, "camera")])
    moved = ~np.isclose(turned.depth, camera.render(plan, pose).depth, equal_nan=True)
    cols = np.nonzero(moved.any(axis=0))[0]
    assert abs(0.5 * (cols.min() + cols.max()) - k.cx) < 6


def test_walls_and_nearer_people_hide_people():
    camera = SimCamera()
    plan = _room()
    behind = _room((2.0, -0.5, 2.0, 0.5, 0.1))  # a wall between the robot and the person
    empty = camera.render(behind, (0.0, 0.0, 0.0))
    hidden = camera.render(behind, (0.0, 0.0, 0.0), [Figure(4.0, 0.0, "astronaut")])
    assert np.array_equal(hidden.rgb, empty.rgb)
    assert np.array_equal(hidden.depth, empty.depth, equal_nan=True)
    # Beside the wall's end the same person is seen.
    aside = camera.render(behind, (0.0, 0.0, 0.0), [Figure(4.0, 1.5, "astronaut")])
    assert not np.array_equal(aside.depth, empty.depth, equal_nan=True)
    both = camera.render(plan, (0.0, 0.0, 0.0), [Figure(4.0, 0.0, "camera"),
                                                 Figure(2.0, 0.0, "astronaut")])
    near = camera.render(plan, (0.0, 0.0, 0.0), [Figure(2.0, 0.0, "astronaut")])
    k = camera.spec.intrinsics()
    torso = (int(k.cy + 10), int(k.cx))
    assert both.depth[torso] == pytest.approx(2.0, abs=1e-4)  # the nearer one in front
    solid = np.abs(near.depth - 2.0) < 1e-3
    assert solid.sum() > 1000 and np.array_equal(both.depth[solid], near.depth[solid])
    far_seen = np.abs(both.depth - 4.0) < 1e-3
    assert far_seen.any() and not (far_seen & solid).any()  # around, never through them


def test_depth_outside_the_range_is_no_reading():
    camera = SimCamera(CameraSpec(range_max=4.0))
    frame = camera.render(_room(), (0.0, 0.0, 0.0))
    assert np.isnan(frame.depth[240, 320])  # the east wall is 10 m away
    assert np.nanmax(frame.depth) <= 4.0


def test_the_camera_info_carries_the_intrinsics():
    from cogarch.ros import conversions as conv

    spec = CameraSpec()
    k = spec.intrinsics()
    assert k.fx == pytest.approx(320.0 / math.tan(math.radians(29.0)))  # 58 degrees across
    msg = conv.camera_info_msg(k, spec.width, spec.height, 1.5, spec.optical_frame)
    assert conv.camera_intrinsics_from_msg(msg) == k
    assert (msg.width, msg.height, msg.header.frame_id) == (640, 480, "camera_optical_frame")


def test_bad_camera_settings_are_one_clear_error():
    assert camera_from_arguments(True, ["hfov=70", "width=320", "pitch=10"]).width == 320
    assert camera_from_arguments(False, []) is None
    for settings, match in ((["hfov=200"], "hfov.*200 degrees"), (["fov=50"], "unknown camera "
                            "setting 'fov'"), (["width=abc"], "expected a number"),
                            (["width=10.5"], "whole number"), (["hfov"], "KEY=VALUE"),
                            (["mount_height=3"], "below the ceiling"),
                            (["range_min=9"], "range_min < range_max")):
        with pytest.raises(ConfigError, match=match):
            camera_from_arguments(True, settings)
    with pytest.raises(ConfigError, match="--no-camera"):
        camera_from_arguments(False, ["hfov=60"])


def test_without_scikit_image_the_camera_is_one_error_naming_the_fix(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "skimage" else real(name, *a))
    with pytest.raises(ConfigError, match=r"scikit-image is not installed.*cogarch\[vision\].*"
                                          r"--no-camera"):
        camera_from_arguments(True, [])
    assert camera_from_arguments(False, []) is None  # --no-camera needs neither
