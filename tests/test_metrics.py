"""Social-navigation metrics on hand-made trajectories with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cogarch.evaluation import metrics as m
from cogarch.evaluation.metrics import PersonTrack, Trajectory


def straight(x0: float, x1: float, y: float = 0.0, speed: float = 1.0, n: int = 2001) -> Trajectory:
    duration = abs(x1 - x0) / speed
    t = np.linspace(0.0, duration, n)
    x = np.linspace(x0, x1, n)
    return Trajectory(t, x, np.full(n, y), np.full(n, 0.0 if x1 >= x0 else math.pi))


def circle(radius: float, speed: float, n: int = 4001) -> Trajectory:
    duration = 2 * math.pi * radius / speed
    t = np.linspace(0.0, duration, n)
    a = speed * t / radius
    return Trajectory(t, radius * np.cos(a), radius * np.sin(a), a + math.pi / 2)


def test_straight_line_length_time_and_no_turning() -> None:
    robot = straight(0.0, 3.0, speed=0.3)
    assert m.path_length(robot) == pytest.approx(3.0)
    assert m.navigation_time(robot) == pytest.approx(10.0)
    assert m.cumulative_heading_change(robot) == 0.0
    assert m.mean_jerk(robot) == pytest.approx(0.0, abs=1e-6)


def test_circle_length_heading_change_and_jerk() -> None:
    radius, speed = 2.0, 0.5
    robot = circle(radius, speed)
    assert m.path_length(robot) == pytest.approx(2 * math.pi * radius, rel=1e-5)
    assert m.cumulative_heading_change(robot) == pytest.approx(2 * math.pi, rel=1e-9)
    # uniform circular motion: |jerk| = v^3 / r^2
    assert m.mean_jerk(robot) == pytest.approx(speed ** 3 / radius ** 2, rel=1e-3)


def test_heading_change_wraps_across_pi() -> None:
    robot = Trajectory.from_rows([[0, 0, 0, 3.1], [1, 0, 0, -3.1]])
    assert m.cumulative_heading_change(robot) == pytest.approx(2 * math.pi - 6.2)


def test_pass_by_closest_approach_centre_and_surface() -> None:
    robot = straight(-5.0, 5.0)
    person = PersonTrack.standing("p", 0.0, 1.0, radius=0.25)
    assert m.min_centre_distance(robot, person) == pytest.approx(1.0)
    assert m.min_surface_distance(robot, person, robot_radius=0.3) == pytest.approx(0.45)
    touching = PersonTrack.standing("q", 0.0, 0.3, radius=0.25)
    assert m.min_surface_distance(robot, touching, robot_radius=0.3) == 0.0


@pytest.mark.parametrize("mood, expected", [
    ("negative", 100 * 2 * math.sqrt(1.6 ** 2 - 1) / 10),  # chord of the 1.6 m zone
    ("neutral", 0.0),                                      # 0.9 m zone is never reached
    ("positive", 0.0),
])
def test_pass_by_personal_space_intrusion_is_the_chord(mood: str, expected: float) -> None:
    robot = straight(-5.0, 5.0)
    person = PersonTrack.standing("p", 0.0, 1.0, mood=mood)
    assert m.personal_space_intrusion(robot, [person]) == pytest.approx(expected, abs=1e-6)
    assert 100 * m.time_fraction_inside(robot, person) == pytest.approx(expected, abs=1e-6)


def test_hall_zones_are_nested_chords() -> None:
    robot = straight(-5.0, 5.0)
    person = PersonTrack.standing("p", 0.0, 1.0)
    hall = m.hall_zone_intrusion(robot, [person])
    assert hall["intimate"] == 0.0
    assert hall["personal"] == pytest.approx(100 * 2 * math.sqrt(1.2 ** 2 - 1) / 10, abs=1e-6)
    assert hall["social"] == pytest.approx(100 * 2 * math.sqrt(3.6 ** 2 - 1) / 10, abs=1e-6)


def test_intrusion_counts_overlapping_zones_once() -> None:
    robot = straight(-5.0, 5.0)
    both = [PersonTrack.standing("a", 0.0, 1.0, "negative"),
            PersonTrack.standing("b", 0.0, -1.0, "negative")]
    single = m.personal_space_intrusion(robot, both[:1])
    assert m.personal_space_intrusion(robot, both) == pytest.approx(single)


def test_mood_change_shrinks_the_zone_mid_run() -> None:
    robot = straight(-5.0, 5.0)  # at x = 0 at t = 5 s
    # negative until t = 5 s, then positive: only the first half of the 1.6 m chord counts
    person = PersonTrack("p", np.array([0.0, 5.0]), np.array([0.0, 0.0]), np.array([1.0, 1.0]),
                         mood=["negative", "positive"])
    half_chord = 100 * math.sqrt(1.6 ** 2 - 1) / 10
    assert m.personal_space_intrusion(robot, [person]) == pytest.approx(half_chord, abs=1e-6)


def test_collisions_count_contact_episodes() -> None:
    there = straight(-3.0, 3.0, n=601)
    back = Trajectory(there.t + there.t[-1] + 0.01, there.x[::-1], there.y, there.yaw + math.pi)
    robot = Trajectory(np.concatenate([there.t, back.t]), np.concatenate([there.x, back.x]),
                       np.concatenate([there.y, back.y]), np.concatenate([there.yaw, back.yaw]))
    in_the_way = PersonTrack.standing("p", 0.0, 0.1)
    aside = PersonTrack.standing("q", 0.0, 2.0)
    assert m.collisions(robot, [in_the_way], robot_radius=0.3) == 2
    assert m.collisions(robot, [aside], robot_radius=0.3) == 0


def test_time_to_collision_head_on_and_passing() -> None:
    robot = straight(0.0, 2.0, speed=1.0)
    ahead = PersonTrack.standing("p", 5.0, 0.0)
    # at the start: gap 5 - 0.55 closed at 1 m/s; at the end 3 m further... 2.45 s
    ttc = m.time_to_collision(robot, ahead, robot_radius=0.3)
    assert ttc[0] == pytest.approx(4.45, abs=1e-6)
    assert m.min_time_to_collision(robot, [ahead], 0.3) == pytest.approx(2.45, abs=1e-6)
    beside = PersonTrack.standing("q", 5.0, 1.0)
    assert math.isinf(m.min_time_to_collision(robot, [beside], 0.3))


def test_time_to_collision_with_a_walking_person() -> None:
    robot = straight(0.0, 1.0, speed=1.0)
    t = np.linspace(0.0, 1.0, 11)
    walker = PersonTrack("w", t, 6.0 - t, np.zeros_like(t))  # walks towards the robot at 1 m/s
    assert m.time_to_collision(robot, walker, 0.3)[0] == pytest.approx((6.0 - 0.55) / 2.0)


def test_visited_in_order() -> None:
    robot = straight(0.0, 4.0)
    assert m.visited_in_order(robot, [(1.0, 0.0), (3.0, 0.1)], tolerance=0.2)
    assert not m.visited_in_order(robot, [(3.0, 0.0), (1.0, 0.0)], tolerance=0.2)
    assert not m.visited_in_order(robot, [(1.0, 1.0)], tolerance=0.2)


def test_evaluate_run_flat_names() -> None:
    robot = straight(-5.0, 5.0)
    people = [PersonTrack.standing("alice", 0.0, 1.0, "negative")]
    run = m.evaluate_run(robot, people, robot_radius=0.3, waypoints=[(5.0, 0.0)],
                         goal_tolerance=0.2)
    flat = run.flat()
    assert run.success and flat["success"] == 1.0
    assert flat["d_min[alice]"] == pytest.approx(1.0)
    assert flat["psi"] == pytest.approx(flat["psi_person[alice]"])
    assert flat["hall_social"] > flat["hall_personal"] > flat["hall_intimate"] == 0.0
    failed = m.evaluate_run(robot, people, 0.3, [(5.0, 0.0)], 0.2, reached=False)
    assert not failed.success


def test_bad_inputs_are_rejected() -> None:
    with pytest.raises(ValueError, match="increasing"):
        Trajectory.from_rows([[0, 0, 0, 0], [0, 1, 0, 0]])
    with pytest.raises(ValueError, match="unknown mood"):
        PersonTrack.standing("p", 0, 0, mood="angry")


def test_zone_time_does_not_depend_on_the_sampling_rate() -> None:
    person = PersonTrack.standing("p", 0.0, 1.0, "negative")
    coarse = m.personal_space_intrusion(straight(-5.0, 5.0, n=11), [person])
    fine = m.personal_space_intrusion(straight(-5.0, 5.0, n=10001), [person])
    assert coarse == pytest.approx(fine, abs=1e-9)
    assert coarse == pytest.approx(100 * 2 * math.sqrt(1.6 ** 2 - 1) / 10, abs=1e-9)


# ------------------------------------------------------------- beyond the paper (HuNavSim)
def test_hunavsim_metrics_on_a_hand_built_run() -> None:
    from cogarch.evaluation.metrics import (
        PersonTrack, Trajectory, evaluate_run, path_length_ratio, social_force_on_agents,
        time_not_moving)

    # 10 s along y = 0 at 1 m/s, then 5 s standing still at x = 10.
    t = np.concatenate([np.linspace(0, 10, 101), np.linspace(10.1, 15, 50)])
    x = np.minimum(t, 10.0)
    robot = Trajectory(t, x, np.zeros_like(t), np.zeros_like(t))
    assert time_not_moving(robot) == pytest.approx(5.0, abs=1e-6)
    assert path_length_ratio(robot, [(10.0, 0.0)]) == pytest.approx(1.0)
    assert path_length_ratio(robot, [(5.0, 5.0), (10.0, 0.0)]) == pytest.approx(
        10.0 / (2 * np.hypot(5, 5)))
    near = PersonTrack.standing("near", 5.0, 1.0)
    far = PersonTrack.standing("far", 5.0, 4.0)
    # The robot pushes on whoever it passes closer to, harder.
    assert social_force_on_agents(robot, [near]) > 3 * social_force_on_agents(robot, [far]) > 0
    flat = evaluate_run(robot, [near, far], 0.3, [(10.0, 0.0)], 0.3).flat()
    assert flat["minimum_distance_to_people"] == pytest.approx(1.0 - 0.3 - 0.25, abs=1e-6)
    assert flat["time_to_reach_goal"] == pytest.approx(15.0)
    # Exclusive bands add up to the nested social-zone time.
    bands = [flat[f"{z}_space_intrusions"] for z in ("intimate", "personal", "social")]
    assert sum(bands) == pytest.approx(flat["hall_social"])
