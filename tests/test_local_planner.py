"""DWA local planner: dynamic window, rejection of cells >= 253, path following, blocked robots."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.errors import ConfigError
from cogarch.tier4_skills.navigation.costmap import LETHAL_OBSTACLE, Costmap2D
from cogarch.tier4_skills.navigation.local_planner import DWAPlanner


def straight_path(x0: float, x1: float, y: float = 2.5) -> np.ndarray:
    xs = np.arange(x0, x1, 0.05 if x1 > x0 else -0.05)
    return np.stack([xs, np.full_like(xs, y)], axis=1)


def test_the_dynamic_window_respects_acceleration_and_speed_limits() -> None:
    planner = DWAPlanner(max_vel_x=0.3, acc_lim_x=1.0, acc_lim_theta=3.0, max_vel_theta=1.0,
                         controller_frequency=10.0)
    vs, ws = planner.dynamic_window(0.0, 0.0)
    assert vs.min() == 0.0 and vs.max() == pytest.approx(0.1)
    assert ws.min() == pytest.approx(-0.3) and ws.max() == pytest.approx(0.3)
    vs, _ = planner.dynamic_window(0.3, 0.0)
    assert vs.max() == pytest.approx(0.3) and vs.min() == pytest.approx(0.2)


def test_rollouts_are_exact_unicycle_arcs() -> None:
    planner = DWAPlanner(sim_time=math.pi / 2, sim_granularity=math.pi / 20)
    _, _, xs, ys = planner.rollout((0.0, 0.0, 0.0), np.array([1.0]), np.array([1.0, 0.0]))
    assert (xs[0, -1], ys[0, -1]) == pytest.approx((1.0, 1.0))
    assert (xs[1, -1], ys[1, -1]) == pytest.approx((math.pi / 2, 0.0))


def test_it_drives_along_a_free_path_at_full_speed() -> None:
    costmap = Costmap2D(200, 100, 0.05)
    planner = DWAPlanner()
    pose, velocity = (1.0, 2.5, 0.0), (0.0, 0.0)
    for _ in range(30):
        command = planner.compute_velocity(pose, velocity, straight_path(1.0, 9.0), costmap)
        assert command.valid
        velocity = (command.linear, command.angular)
        x, y, yaw = pose
        pose = (x + 0.1 * velocity[0] * math.cos(yaw), y + 0.1 * velocity[0] * math.sin(yaw),
                yaw + 0.1 * velocity[1])
    assert velocity[0] == pytest.approx(0.3)
    assert abs(pose[1] - 2.5) < 0.05 and pose[0] > 1.7


def test_trajectories_through_inscribed_or_lethal_cells_are_rejected() -> None:
    costmap = Costmap2D(200, 100, 0.05)
    costmap.grid[:, 30:34] = 253  # a personal zone right ahead (x 1.5 .. 1.7 m)
    planner = DWAPlanner(vtheta_samples=1, max_vel_theta=0.1)
    command = planner.compute_velocity((1.2, 2.5, 0.0), (0.3, 0.0),
                                       straight_path(1.2, 9.0), costmap)
    assert command.valid
    # The chosen rollout never enters a cell >= 253: it slows down instead.
    assert (costmap.costs_at(command.trajectory[:, 0], command.trajectory[:, 1]) < 253).all()
    assert command.linear < 0.3
    costmap.grid[:, 24:34] = LETHAL_OBSTACLE  # now the robot is at the wall at full speed
    blocked = planner.compute_velocity((1.15, 2.5, 0.0), (0.3, 0.0), straight_path(1.2, 9.0),
                                       costmap)
    assert not blocked.valid and "trajectories" in blocked.reason


def test_it_turns_towards_a_path_behind_it() -> None:
    costmap = Costmap2D(200, 100, 0.05)
    command = DWAPlanner().compute_velocity((5.0, 2.5, 0.0), (0.0, 0.0),
                                            straight_path(5.0, 1.0), costmap)
    assert command.valid and abs(command.angular) > 0.1


def test_a_robot_inside_a_personal_zone_may_leave_it() -> None:
    costmap = Costmap2D(200, 100, 0.05)
    costmap.grid[30:70, 80:120] = 253
    command = DWAPlanner().compute_velocity((5.0, 2.5, 0.0), (0.0, 0.0),
                                            straight_path(5.0, 9.0), costmap)
    assert command.valid and command.linear > 0


def test_bad_parameters_name_the_key() -> None:
    with pytest.raises(ConfigError) as info:
        DWAPlanner(max_vel_x=-1.0)
    assert info.value.key == "max_vel_x"
    with pytest.raises(ConfigError):
        DWAPlanner(sim_granularity=5.0)


def test_a_robot_on_a_lethal_cell_backs_out_of_it_not_deeper() -> None:
    costmap = Costmap2D(200, 100, 0.05)
    costmap.grid[40:60, 95:105] = LETHAL_OBSTACLE  # a person's core around the robot
    costmap.grid[:, 110:] = LETHAL_OBSTACLE  # and a wall ahead
    # 0.1 m inside the core's west edge (x = 4.75), facing west.
    command = DWAPlanner().compute_velocity((4.85, 2.5, math.pi), (0.0, 0.0),
                                            straight_path(4.85, 2.0), costmap)
    assert command.valid
    end = command.trajectory[-1]
    assert costmap.cost_at(end[0], end[1]) < LETHAL_OBSTACLE


def test_a_rollout_into_a_personal_zone_is_taken_only_when_nothing_else_is_admissible() -> None:
    from cogarch.tier4_skills.navigation.local_planner import zone_rows

    costmap = Costmap2D(200, 100, 0.05)
    planner = DWAPlanner()
    pose, velocity = (1.0, 2.5, 0.0), (0.3, 0.0)
    path = straight_path(1.0, 9.0)
    # A zone (r = 0.6 m: level ln(252/50) at sigma 0.334) just ahead and to the left of the path.
    level = math.log(252 / 50)
    zone = zone_rows([(1.6, 3.0, 1.0, 0.0, 0.334 ** 2, 0.334 ** 2, level)])
    free = planner.compute_velocity(pose, velocity, path, costmap)
    kept_out = planner.compute_velocity(pose, velocity, path, costmap, zone)
    assert free.valid and kept_out.valid

    def inside(command) -> bool:
        return bool((np.hypot(command.trajectory[:, 0] - 1.6,
                              command.trajectory[:, 1] - 3.0) < 0.6).any())
    assert inside(free) and not inside(kept_out)
    # Every rollout enters a zone round the robot's way: it still moves (a finite price).
    ring = zone_rows([(x, y, 1.0, 0.0, 0.334 ** 2, 0.334 ** 2, level)
                      for x, y in ((1.8, 2.5), (1.6, 3.1), (1.6, 1.9))])
    crossing = planner.compute_velocity(pose, velocity, path, costmap, ring)
    assert crossing.valid and crossing.linear > 0
    # Already inside a zone, the robot is free to leave it.
    inside_now = zone_rows([(1.2, 2.5, 1.0, 0.0, 0.334 ** 2, 0.334 ** 2, level)])
    assert planner.compute_velocity(pose, velocity, path, costmap, inside_now).linear > 0
